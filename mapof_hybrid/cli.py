"""Command line interface ``mapof-hybrid``: the only place that prints or writes files.

Each subcommand is a pair ``_add_<name>(subparsers)`` / ``_cmd_<name>(args) -> int``
registered in :data:`_COMMANDS`. Errors of the :class:`MapofError` family become a
one-line message on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from . import __version__
from .errors import MapofError
from .params import Gains

__all__ = ["main"]


# --------------------------------------------------------------------------- helpers
def add_gain_arguments(p: argparse.ArgumentParser) -> None:
    """``--gains paper`` or the four ``--k-*`` gains (shared by several subcommands)."""
    p.add_argument(
        "--gains",
        choices=["paper"],
        default=None,
        help="use the paper's gains (Section V); default when no --k-* is given",
    )
    for name in ("k-eta", "k-zeta", "k-d", "k-g"):
        p.add_argument(f"--{name}", type=float, default=None, metavar="VALUE")


def gains_from_args(args: argparse.Namespace) -> Gains:
    """Build :class:`Gains` from ``--gains paper`` or ``--k-*`` (missing ones from the paper)."""
    from . import paper

    given = {
        "k_eta": args.k_eta,
        "k_zeta": args.k_zeta,
        "k_d": args.k_d,
        "k_g": args.k_g,
    }
    if args.gains == "paper" and any(v is not None for v in given.values()):
        raise MapofError("use either --gains paper or --k-eta/--k-zeta/--k-d/--k-g, not both")
    base = paper.GAINS
    return Gains(**{k: (getattr(base, k) if v is None else v) for k, v in given.items()})


def jsonable(obj: Any) -> Any:
    """Convert numpy values, complex numbers, enums and dataclasses for ``json.dump``."""
    import dataclasses
    import enum

    if isinstance(obj, dict):
        return {str(jsonable(k)) if not isinstance(k, str) else k: jsonable(v)
                for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, enum.IntEnum):
        return int(obj)
    if isinstance(obj, enum.Enum):
        return obj.value
    if isinstance(obj, complex | np.complexfloating):
        return {"re": float(obj.real), "im": float(obj.imag)}
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.floating | float):
        f = float(obj)
        if f != f or f in (float("inf"), float("-inf")):
            return str(f)
        return f
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return jsonable(dataclasses.asdict(obj))
    return obj


def write_json(path: str | Path, payload: Any) -> None:
    """Write ``payload`` as indented JSON (parents created)."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(json.dumps(jsonable(payload), indent=2) + "\n")


def _fmt_eig(z: complex) -> str:
    if abs(z.imag) < 1e-12:
        return f"{z.real:+.6f}"
    return f"{z.real:+.6f}{z.imag:+.6f}j"


# --------------------------------------------------------------------------- modes
def _add_modes(sub: Any) -> None:
    p = sub.add_parser(
        "modes", help="mode matrices A_1..A_4 (Eq. 17), eigenvalues, Hurwitz flags"
    )
    add_gain_arguments(p)
    p.add_argument("--json", metavar="FILE", help="also write the result as JSON")


def _cmd_modes(args: argparse.Namespace) -> int:
    from .modes import is_hurwitz, mode_matrices

    gains = gains_from_args(args)
    As = mode_matrices(gains)
    eig = {str(int(m)): np.linalg.eigvals(A) for m, A in As.items()}
    hurwitz = {str(int(m)): is_hurwitz(A) for m, A in As.items()}
    print(
        f"gains: k_eta={gains.k_eta:g} k_zeta={gains.k_zeta:g} "
        f"k_d={gains.k_d:g} k_g={gains.k_g:g}"
    )
    print("state x = [eta - xi; -xi'] (Eq. 14); A_p = block (x) I_2 (Eq. 17)")
    for m, A in As.items():
        k = str(int(m))
        ev = sorted(set(np.round(eig[k], 12)), key=lambda z: (z.real, z.imag))
        print(f"\nmode {k} ({m.name.lower()}): Hurwitz={hurwitz[k]}")
        for row in A:
            print("  [" + " ".join(f"{v:9.4f}" for v in row) + " ]")
        print("  eigenvalues (each twice): " + ", ".join(_fmt_eig(complex(z)) for z in ev))
    if args.json:
        write_json(
            args.json,
            {
                "gains": gains,
                "A": {str(int(m)): A for m, A in As.items()},
                "eigenvalues": eig,
                "hurwitz": hurwitz,
            },
        )
    return 0


# --------------------------------------------------------------------------- bounds
def _add_bounds(sub: Any) -> None:
    p = sub.add_parser(
        "bounds",
        help="constants a, alpha^-, alpha^+ (Eq. 20-24) and dwell times (Eq. 26-28, 37) "
        "under the paper's, the tight and the classical readings",
    )
    add_gain_arguments(p)
    p.add_argument("--rho", type=float, default=None, help="rho of Eq. (27) (default 0.1)")
    p.add_argument("--mu", type=float, default=None, help="mu of Eq. (26), m (default 0.05)")
    p.add_argument("--T-t", dest="T_t", type=float, default=None,
                   help="T_t for Eq. (28), (37); default: each reading's Eq. (26)")
    p.add_argument("--json", metavar="FILE", help="also write the result as JSON")


def _fmt_num(x: float, width: int = 9) -> str:
    return f"{x:{width}.4f}" if x == x and abs(x) != float("inf") else f"{x!s:>{width}}"


def _cmd_bounds(args: argparse.Namespace) -> int:
    from . import paper
    from .dwell import dwell_report
    from .expbounds import CONSTANT_LABELS, mode_constants

    gains = gains_from_args(args)
    rho = paper.RHO if args.rho is None else args.rho
    mu = paper.MU_MIN if args.mu is None else args.mu
    rep = dwell_report(gains, paper.GEOMETRY, rho, mu, T_t=args.T_t)
    print(
        f"gains: k_eta={gains.k_eta:g} k_zeta={gains.k_zeta:g} k_d={gains.k_d:g} "
        f"k_g={gains.k_g:g}; rho={rho:g}, mu={mu:g} m, r_m={paper.GEOMETRY.r_m:g} m, "
        f"T_t={'Eq. (26)' if args.T_t is None else args.T_t}"
    )
    print("\nper-mode bounds ||e^{A_p t}|| <= e^{a_p + c_p t}:")
    consts = {}
    for lab in rep.by_label:
        mc = mode_constants(gains, lab)
        consts[lab] = mc
        row = "  ".join(
            f"p{int(m)}: a={_fmt_num(b.a, 7)} c={_fmt_num(b.c, 8)}" for m, b in mc.bounds.items()
        )
        print(f"  {lab:9s} {row}")
    hdr = ("label", "a", "alpha^-", "alpha^+", "T_t", "T_D1", "T_D2(28)", "T_D2(37)")
    print("\n" + f"{hdr[0]:9s}" + "".join(f"{h:>10s}" for h in hdr[1:]))
    for lab, v in rep.by_label.items():
        vals = (v.a, v.alpha_minus, v.alpha_plus, v.T_t, v.T_D1, v.T_D2_theorem,
                v.T_D2_corollary)
        print(f"{lab:9s}" + "".join(" " + _fmt_num(x) for x in vals))
    print("\npaper (Section V): T_t = 0.5, T_D1 = 1.60, T_D2 = 6.25")
    for lab in rep.by_label:
        print(f"  {lab}: {CONSTANT_LABELS[lab]}")
        for n in rep.by_label[lab].notes:
            print(f"    note: {n}")
    for n in rep.notes:
        print(f"note: {n}")
    if args.json:
        write_json(args.json, {"gains": gains, "rho": rho, "mu": mu, "T_t": args.T_t,
                               "by_label": rep.by_label,
                               "per_mode": {lab: {str(int(m)): b for m, b in mc.bounds.items()}
                                            for lab, mc in consts.items()}})
    return 0


# --------------------------------------------------------------------------- check-paper
def _add_check_paper(sub: Any) -> None:
    p = sub.add_parser("check-paper", help="recompute every checkable claim of the paper")
    p.add_argument("--json", metavar="FILE", help="also write {claims: [...]} as JSON")
    p.add_argument("--strict", action="store_true",
                   help="exit 1 if any claim is not reproduced")
    p.add_argument("--verbose", "-v", action="store_true", help="print the explanations")


def _cmd_check_paper(args: argparse.Namespace) -> int:
    from .claims import Status, check_claims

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


# --------------------------------------------------------------------------- certify
def _add_certify(sub: Any) -> None:
    p = sub.add_parser(
        "certify",
        help="LMI dwell-time certificates for T_D1 and T_D2, verified without the solver, "
        "with lower bounds, beside the paper's formulas (Eq. 27, 28, 37)",
    )
    add_gain_arguments(p)
    p.add_argument("--T-t", dest="T_t", type=float, default=None,
                   help="maximum time in mode 4, s (default: the paper's 0.5)")
    p.add_argument("--T-D1", dest="T_D1", type=float, default=None,
                   help="T_D1 used in the T_D2 certificate, s (default: the paper's 1.60)")
    p.add_argument("--segments", type=int, default=16,
                   help="pieces of the piecewise-linear P(tau) (default 16)")
    p.add_argument("--rules", choices=["corollary1", "theorem1", "eq11"], default="corollary1",
                   help="switching rules for T_D2 (see switching_graph.mapof_automaton)")
    p.add_argument("--json", metavar="FILE", help="also write values and certificates as JSON")


def _cmd_certify(args: argparse.Namespace) -> int:
    from .compare import compare_dwell_times

    gains = gains_from_args(args)
    cmp = compare_dwell_times(
        gains, T_t=args.T_t, T_D1=args.T_D1, segments=args.segments, rules=args.rules
    )
    out = cmp.as_dict()
    T_t, K = cmp.T_t, cmp.segments
    c1_pwl_value = cmp.T_D1["certified_pwl"]
    witness = cmp.T_D2["witness"]
    print(
        f"gains: k_eta={gains.k_eta:g} k_zeta={gains.k_zeta:g} k_d={gains.k_d:g} "
        f"k_g={gains.k_g:g}; T_t={T_t:g} s; rules {args.rules}; {K} segments"
    )
    print(f"\n{'':6s}{'lower':>10s}{'certified':>11s}{'paper fmla':>12s}"
          f"{'tight fmla':>12s}{'printed':>9s}")
    for key in ("T_D1", "T_D2"):
        v: dict[str, Any] = out[key]
        cells = [v["lower_bound"], v["certified"], v["paper"], v["theorem_tight"]]
        print(f"{key:6s}" + "".join(f"{'-' if c is None else format(c, '.4f'):>11s} "
                                     for c in cells) + f"{v['paper_printed']:>8.2f}")
    print(f"\nT_D1: {out['T_D1']['method']}; PWL ({K} segments): {c1_pwl_value:.4f} s")
    print(f"T_D2: {out['T_D2']['method']}")
    print("bracket: the true minimum lies in [lower, certified]; lower from a periodic "
          "switching signal with spectral radius > 1")
    if witness:
        w = witness
        seq = ", ".join(f"{n} {t:.3f} s" for n, t in zip(w["locations"], w["dwells"],
                                                          strict=True))
        print(f"T_D2 witness: {seq} (rho = {w['spectral_radius']:.6f})")
    print("each certificate re-verified in exact rational / interval arithmetic")
    if args.json:
        write_json(args.json, out)
    return 0


# --------------------------------------------------------------------------- validate
def _add_validate(sub: Any) -> None:
    p = sub.add_parser(
        "validate",
        help="hold Theorem 1 / Corollary 1 (Eq. 36, 41), the LMI certificates and the "
        "mode-4 passage predictions against simulated trajectories",
    )
    p.add_argument("which", choices=["scenario1", "scenario2", "random"])
    p.add_argument("--runs", type=int, default=200, help="random: number of runs (200)")
    p.add_argument("--seed", type=int, default=0, help="random: seed (0)")
    p.add_argument("--gain-sets", type=int, default=3,
                   help="random: size of the gain pool, set 0 = the paper's (3)")
    p.add_argument("--horizon", type=float, default=None,
                   help="simulated time per run, s (60 for the scenarios, 40 random)")
    p.add_argument("--no-certificates", action="store_true",
                   help="skip the LMI certificates (no cvxpy)")
    p.add_argument("--json", metavar="FILE", help="write checks, summary and tables as JSON")
    p.add_argument("--plot", metavar="FILE.png",
                   help="||z(t_k)|| against the bounds over k, and V(x(t)) over t")
    p.add_argument("--out-dir", metavar="DIR", default=None,
                   help="where each violating run is saved as a scenario JSON "
                   "(default: FILE_violations/ beside --json)")


def _cmd_validate(args: argparse.Namespace) -> int:
    from .validate import switch_records
    from .validate_campaign import campaign, scenario_reports

    certs = not args.no_certificates
    if args.which == "random":
        rep = campaign(args.runs, args.seed, n_gain_sets=args.gain_sets,
                       horizon=40.0 if args.horizon is None else args.horizon,
                       use_certificates=certs)
    else:
        rep = scenario_reports(args.which, horizon=60.0 if args.horizon is None
                               else args.horizon, use_certificates=certs)
    print(f"validate {args.which}: {len(rep.reports)} runs, {len(rep.checks)} checks")
    hdr = f"{'check':32s}{'checks':>7s}{'fail':>6s}{'fail|prem':>10s}{'worst margin':>14s}  run"
    print(hdr)
    for cid, d in rep.summary.items():
        print(f"{cid:32s}{d['checks']:7d}{d['violations']:6d}"
              f"{d['violations_premises_hold']:10d}{_fmt_num(d['worst_margin'], 14)}"
              f"  {d['worst_run']}")
    print("fail|prem: failures with every premise of the result holding on the run")
    if args.which != "random":
        for r in rep.reports:
            print(f"\n{r.name}: modes {[int(m) for m in r.run.modes]}, switches at "
                  + ", ".join(f"{t:.3f}" for t in r.run.times[1:-1]) + " s")
            print(f"  {'result':11s}{'label':9s}{'k':>3s}{'||z(t_k)||':>12s}{'bound':>13s}"
                  f"{'margin':>13s}  premises")
            for row in r.table():
                if row["label"] in ("rho=0.1", "tight"):
                    print(f"  {row['result']:11s}{row['label']:9s}{row['k']:3d}"
                          f"{row['norm_z']:12.4f}{row['bound']:13.4f}{row['margin']:13.4f}"
                          f"  {'ok' if not row['premises_failed'] else row['premises_failed'][0]}")
    for n in rep.notes:
        print(f"note: {n}")
    out_dir = args.out_dir
    if out_dir is None and args.json:
        out_dir = str(Path(args.json).with_suffix("")) + "_violations"
    if rep.violations:
        if out_dir is None:
            print(f"{len(rep.violations)} runs with violations (pass --json or --out-dir "
                  "to save them)")
        else:
            for i, v in enumerate(rep.violations):
                write_json(Path(out_dir) / f"violation_{i:04d}.json", v)
            print(f"{len(rep.violations)} runs with violations saved in {out_dir}/")
    if args.json:
        runs = [] if args.which == "random" else [
            {"name": r.name, "modes": [int(m) for m in r.run.modes],
             "times": r.run.times, "instants": switch_records(r.run), "table": r.table(),
             "eq30_residuals": r.eq30} for r in rep.reports]
        write_json(args.json, {"which": args.which, "seed": args.seed,
                               "checks": [c.as_dict() for c in rep.checks],
                               "summary": rep.summary, "runs": runs,
                               "violations": list(rep.violations), "notes": list(rep.notes)})
    if args.plot:
        from .plotting import plot_validation
        from .validate_campaign import PREMISE_IDS

        # the first run with a failing prediction, else the first run
        pick = next((r for r in rep.reports
                     if any(not c.holds and c.id not in PREMISE_IDS for c in r.checks)),
                    rep.reports[0] if rep.reports else None)
        if pick is not None:
            fig = plot_validation(pick)
            Path(args.plot).parent.mkdir(parents=True, exist_ok=True)
            fig.savefig(args.plot, dpi=120)
            print(f"figure ({pick.name}) written to {args.plot}")
    return 0


# --------------------------------------------------------------------------- simulate
def _add_simulate(sub: Any) -> None:
    p = sub.add_parser(
        "simulate", help="exact hybrid simulation of the paper's scenarios (Section V)"
    )
    p.add_argument("scenario", choices=["scenario1", "scenario2"])
    p.add_argument("--reading", choices=["literal", "corrected", "minimal"], default="corrected")
    p.add_argument("--rules", choices=["theorem", "corollary"], default="corollary")
    p.add_argument("--method", choices=["exact", "solve_ivp"], default="exact")
    p.add_argument("--horizon", type=float, default=60.0, metavar="SECONDS")
    add_gain_arguments(p)
    p.add_argument("--json", metavar="FILE", help="write events and facts as JSON")
    p.add_argument("--plot", metavar="FILE.png", help="trajectory and mode figure (Fig. 4-7)")


def _cmd_simulate(args: argparse.Namespace) -> int:
    from . import paper
    from .scenarios import run_scenario1, run_scenario2

    gains = gains_from_args(args)
    kw = {"reading": args.reading, "rules": args.rules, "method": args.method,
          "horizon": args.horizon}
    runs = ((run_scenario1(gains, **kw),) if args.scenario == "scenario1"
            else run_scenario2(gains, **kw))
    print(f"{args.scenario}: reading={args.reading} rules={args.rules} method={args.method} "
          f"T_D1={paper.DWELL.T_D1:g} s T_D2={paper.DWELL.T_D2:g} s")
    for tr in runs:
        seq = " ".join(f"{int(e.from_mode)}->{int(e.to_mode)}@{e.t:.4f}" for e in tr.events)
        dmin = ", ".join(f"{d:.3f}" for d, _ in tr.min_distance)
        ttt = "-" if tr.time_to_target is None else f"{tr.time_to_target:.3f} s"
        print(f"  start {tr.scenario.start}: {tr.termination.value}, time to target {ttt}, "
              f"{tr.switches} switches [{seq}], min distance [{dmin}] m")
    if args.json:
        recs = [tr.summary() for tr in runs]
        write_json(args.json, recs[0] if args.scenario == "scenario1" else {"runs": recs})
        print(f"JSON written to {args.json}")
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from .plotting import plot_modes, plot_trajectories

        pick = max(range(len(runs)), key=lambda i: runs[i].switches)
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 8), height_ratios=[2.2, 1])
        plot_trajectories(runs, a1, highlight=pick if len(runs) > 1 else None)
        plot_modes(runs[pick], a2)
        fig.tight_layout()
        Path(args.plot).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(args.plot, dpi=120)
        plt.close(fig)
        print(f"figure written to {args.plot}")
    return 0


# --------------------------------------------------------------------------- reproduce
def _progress(step: str) -> None:
    print(f"[mapof-hybrid] {step}", file=sys.stderr, flush=True)


def _write_report(report: Any, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    for name, fig in report.figures.items():
        fig.savefig(out / f"{name}.png", dpi=110, bbox_inches="tight")
        plt.close(fig)
    (out / "report.md").write_text(report.markdown)
    write_json(out / "report.json", report.data)


def _add_reproduce(sub: Any) -> None:
    p = sub.add_parser(
        "reproduce",
        help="the main job: claims, bounds, dwell times, LMI certificates and both scenarios "
        "of the paper, as report.md, report.json and PNG figures",
    )
    p.add_argument("--out", default="mapof-report", metavar="DIR",
                   help="output directory (default mapof-report/)")
    p.add_argument("--quick", action="store_true",
                   help="coarser LMI certificates (4 segments) for CI; same sections")


def _cmd_reproduce(args: argparse.Namespace) -> int:
    import time

    from .report import build_report

    t0 = time.perf_counter()
    report = build_report(quick=args.quick, progress=_progress)
    out = Path(args.out)
    _progress(f"writing {out}/report.md, report.json and {len(report.figures)} figures")
    _write_report(report, out)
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


def _read_scenario(path: str) -> Any:
    from .errors import ParameterError
    from .params import Scenario

    try:
        raw = json.loads(Path(path).read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ParameterError(f"cannot read scenario file {path!r}: {exc}") from None
    if not isinstance(raw, dict) or not {"start", "target"} <= set(raw):
        raise ParameterError(
            f"scenario file {path!r} must be a JSON object with 'start', 'target' and "
            "optionally 'obstacles', 'start_velocity', 'name'"
        )
    return Scenario(
        start=raw["start"], target=raw["target"], obstacles=raw.get("obstacles", []),
        start_velocity=raw.get("start_velocity", (0.0, 0.0)), name=raw.get("name", "user"),
    )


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
    p.add_argument("--scenario", metavar="FILE.json", default=None,
                   help="scenario to simulate: {\"start\", \"target\", \"obstacles\"} "
                   "(default the paper's Scenario 1)")
    p.add_argument("--out", default="mapof-analysis", metavar="DIR")
    p.add_argument("--quick", action="store_true", help="coarser LMI certificates")


def _cmd_analyze(args: argparse.Namespace) -> int:
    from . import paper
    from .params import DwellTimes, Gains, Geometry
    from .report import build_report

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
    scenario = None if args.scenario is None else _read_scenario(args.scenario)
    report = build_report(gains, geometry, paper_comparison=False, scenario=scenario,
                          dwell=dwell, quick=args.quick, progress=_progress)
    out = Path(args.out)
    _write_report(report, out)
    print(f"report: {out / 'report.md'}")
    return 0


# --------------------------------------------------------------------------- main
_COMMANDS: dict[str, tuple[Callable[[Any], None], Callable[[argparse.Namespace], int]]] = {
    "modes": (_add_modes, _cmd_modes),
    "bounds": (_add_bounds, _cmd_bounds),
    "check-paper": (_add_check_paper, _cmd_check_paper),
    "certify": (_add_certify, _cmd_certify),
    "validate": (_add_validate, _cmd_validate),
    "simulate": (_add_simulate, _cmd_simulate),
    "reproduce": (_add_reproduce, _cmd_reproduce),
    "analyze": (_add_analyze, _cmd_analyze),
}


def build_parser() -> argparse.ArgumentParser:
    """The argparse parser with every registered subcommand."""
    parser = argparse.ArgumentParser(
        prog="mapof-hybrid",
        description="MAPOF collision avoidance: model, analysis, certificates, simulation.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for add, _ in _COMMANDS.values():
        add(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``mapof-hybrid``; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    _, run = _COMMANDS[args.command]
    try:
        return run(args)
    except MapofError as exc:
        print(f"mapof-hybrid {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
