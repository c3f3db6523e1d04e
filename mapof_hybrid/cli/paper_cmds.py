"""Subcommands about the paper as a whole: ``check-paper``, ``reproduce``, ``analyze``."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ._common import (
    input_file,
    output_dir,
    output_file,
    positive_int,
    read_scenario,
    write_json,
    write_report,
)
from ._progress import add_quiet_argument, step_printer
from ._sections import section_progress

#: Sections of ``reproduce`` in the order build_report runs them (``analyze``: no claims).
_SECTIONS = ("claims", "bounds", "certificates", "scenarios", "figures")


def _add_check_paper(sub: Any) -> None:
    p = sub.add_parser("check-paper", help="recompute every checkable claim of the paper")
    p.add_argument("--json", metavar="FILE", type=output_file,
                   help="also write {claims: [...]} as JSON")
    p.add_argument("--strict", action="store_true",
                   help="exit 1 if any claim is not reproduced")
    p.add_argument("--verbose", "-v", action="store_true", help="print the explanations")


def _cmd_check_paper(args: argparse.Namespace) -> int:
    from ..claims.registry import Status, check_claims

    results = check_claims()
    w = max(len(r.id) for r in results)
    print(f"{'claim':{w}s}  {'status':15s}  where")
    for r in results:
        print(f"{r.id:{w}s}  {r.status.value:15s}  {r.equation}")
        if args.verbose:
            print(f"{'':{w}s}  paper: {r.paper_value}")
            print(f"{'':{w}s}  recomputed: {r.recomputed}")
            print(f"{'':{w}s}  {r.explanation}")
    counts: dict[str, int] = {}
    for r in results:
        counts[r.status.value] = counts.get(r.status.value, 0) + 1
    print("\n" + ", ".join(f"{k}: {v}" for k, v in sorted(counts.items())))
    if args.json:
        write_json(args.json, {"claims": [r.as_dict() for r in results]})
    if args.strict and any(r.status is not Status.REPRODUCED for r in results):
        return 1
    return 0


def _add_reproduce(sub: Any) -> None:
    p = sub.add_parser(
        "reproduce",
        help="the main job: claims, bounds, dwell times, LMI certificates and both scenarios "
        "of the paper, as report.md, report.json and PNG figures",
    )
    p.add_argument("--out", default="mapof-report", metavar="DIR", type=output_dir,
                   help="output directory (default mapof-report/; created if missing, "
                   "its parent must exist)")
    p.add_argument("--quick", action="store_true",
                   help="coarser LMI certificates (4 segments) for CI; same sections")
    p.add_argument("--workers", type=positive_int, default=1, metavar="N",
                   help="worker processes of the two region maps of the safety section "
                   "(default 1: in this process; the maps are the same for any N)")
    add_quiet_argument(p)


def _cmd_reproduce(args: argparse.Namespace) -> int:
    import time

    from ..report.build import build_report

    t0 = time.perf_counter()
    with section_progress(args, _SECTIONS, "reproduce") as say:
        report = build_report(quick=args.quick, progress=say, workers=args.workers)
    out = Path(args.out)
    step_printer(args)(f"writing {out}/report.md, report.json and {len(report.figures)} figures")
    write_report(report, out)
    counts: dict[str, int] = {}
    for c in report.data.get("claims", []):
        counts[c["status"]] = counts.get(c["status"], 0) + 1
    print(f"report: {out / 'report.md'}")
    print("claims: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    cert = report.data.get("certificates", {})
    for key in ("T_D1", "T_D2"):
        if key in cert:
            v = cert[key]
            print(f"{key}: printed {v['paper_printed']:g} s; formula with the paper's constants "
                  f"{v['paper']:.4f} s; certified bracket [{v['lower_bound'] or 0:.4f}, "
                  f"{v['certified']:.4f}] s")
    print(f"done in {time.perf_counter() - t0:.1f} s")
    return 0


def _add_analyze(sub: Any) -> None:
    p = sub.add_parser(
        "analyze",
        help="the full report (bounds, dwell times, certificates, a simulation) for your "
        "own gains and geometry",
    )
    for name in ("k-eta", "k-zeta", "k-d", "k-g"):
        p.add_argument(f"--{name}", type=float, required=True, metavar="VALUE")
    p.add_argument("--r-m", type=float, default=None, help="security radius, m (default 3)")
    p.add_argument("--r-d", type=float, default=None, help="detection radius, m (default 8)")
    p.add_argument("--goal-offset", type=float, default=None,
                   help="distance of the virtual goals from the obstacle, m (default 4.5)")
    p.add_argument("--T-D1", dest="T_D1", type=float, default=None,
                   help="T_D1 for the simulation and the T_D2 certificate (default 1.60 s)")
    p.add_argument("--T-D2", dest="T_D2", type=float, default=None,
                   help="T_D2 for the simulation (default 6.25 s)")
    p.add_argument("--scenario", metavar="FILE.json", default=None, type=input_file,
                   help="scenario to simulate: {\"start\", \"target\", \"obstacles\"} "
                   "(default the paper's Scenario 1)")
    p.add_argument("--out", default="mapof-analysis", metavar="DIR", type=output_dir,
                   help="output directory (default mapof-analysis/; created if missing, "
                   "its parent must exist)")
    p.add_argument("--quick", action="store_true", help="coarser LMI certificates")
    add_quiet_argument(p)


def _cmd_analyze(args: argparse.Namespace) -> int:
    from ..model import paper
    from ..model.params import DwellTimes, Gains, Geometry
    from ..report.build import build_report

    gains = Gains(k_eta=args.k_eta, k_zeta=args.k_zeta, k_d=args.k_d, k_g=args.k_g)
    g0 = paper.GEOMETRY
    geometry = Geometry(
        r_m=g0.r_m if args.r_m is None else args.r_m,
        r_d=g0.r_d if args.r_d is None else args.r_d,
        goal_offset=g0.goal_offset if args.goal_offset is None else args.goal_offset,
    )
    dwell = DwellTimes(
        T_D1=paper.DWELL.T_D1 if args.T_D1 is None else args.T_D1,
        T_D2=paper.DWELL.T_D2 if args.T_D2 is None else args.T_D2,
    )
    scenario = None if args.scenario is None else read_scenario(args.scenario)
    with section_progress(args, _SECTIONS[1:], "analyze") as say:
        report = build_report(gains, geometry, paper_comparison=False, scenario=scenario,
                              dwell=dwell, quick=args.quick, progress=say)
    out = Path(args.out)
    write_report(report, out)
    print(f"report: {out / 'report.md'}")
    return 0


COMMANDS = {
    "check-paper": (_add_check_paper, _cmd_check_paper),
    "reproduce": (_add_reproduce, _cmd_reproduce),
    "analyze": (_add_analyze, _cmd_analyze),
}
