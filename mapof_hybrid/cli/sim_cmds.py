"""Subcommands that simulate: ``simulate`` and ``validate``."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..errors import MapofError
from ._common import (
    add_gain_arguments,
    figure_file,
    fmt_num,
    gains_from_args,
    input_file,
    make_output_dir,
    nonnegative_int,
    output_dir,
    output_file,
    positive_int,
    read_scenario,
    save_figure,
    write_json,
)
from ._progress import add_quiet_argument, progress_bar
from ._runtime import add_executor_arguments, executor_kwargs


def _add_simulate(sub: Any) -> None:
    p = sub.add_parser(
        "simulate", help="exact hybrid simulation of the paper's scenarios (Section V)"
    )
    p.add_argument("scenario", nargs="?", choices=["scenario1", "scenario2"], default=None)
    p.add_argument("--scenario", dest="scenario_file", metavar="FILE.json", default=None,
                   type=input_file,
                   help="replay a scenario file instead (start, start_velocity, target, "
                   "obstacles; e.g. a counterexample of `safety certify`)")
    p.add_argument("--reading", choices=["literal", "corrected", "minimal"], default="corrected")
    p.add_argument("--rules", choices=["theorem", "corollary", "prompt"], default="corollary",
                   help="dwell rules of Eq. (11); prompt: the remedy (docs/safety.md)")
    p.add_argument("--method", choices=["exact", "solve_ivp"], default="exact")
    p.add_argument("--horizon", type=float, default=60.0, metavar="SECONDS")
    add_gain_arguments(p)
    p.add_argument("--json", metavar="FILE", type=output_file,
                   help="write events and facts as JSON")
    p.add_argument("--plot", metavar="FILE.png", type=figure_file,
                   help="trajectory and mode figure (Fig. 4-7)")


def _cmd_simulate(args: argparse.Namespace) -> int:
    from ..model import paper
    from ..sim.scenarios import run_scenario1, run_scenario2

    gains = gains_from_args(args)
    kw = {"reading": args.reading, "rules": args.rules, "method": args.method,
          "horizon": args.horizon}
    if (args.scenario is None) == (args.scenario_file is None):
        raise MapofError("simulate needs one of scenario1, scenario2 or --scenario FILE.json")
    if args.scenario_file is not None:
        from ..sim.exact import simulate

        sc = read_scenario(args.scenario_file)
        runs: tuple[Any, ...] = (simulate(sc, gains, paper.GEOMETRY, paper.DWELL, **kw),)
        args.scenario = "scenario1"  # one run: the single-run JSON record and figure
        label = args.scenario_file
    else:
        runs = ((run_scenario1(gains, **kw),) if args.scenario == "scenario1"
                else tuple(run_scenario2(gains, **kw)))
        label = args.scenario
    print(f"{label}: reading={args.reading} rules={args.rules} method={args.method} "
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

        from ..report.plotting import plot_modes, plot_trajectories

        pick = max(range(len(runs)), key=lambda i: runs[i].switches)
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 8), height_ratios=[2.2, 1])
        plot_trajectories(runs, a1, highlight=pick if len(runs) > 1 else None)
        plot_modes(runs[pick], a2)
        fig.tight_layout()
        save_figure(fig, args.plot, dpi=120)
        print(f"figure written to {args.plot}")
    return 0


def _add_validate(sub: Any) -> None:
    p = sub.add_parser(
        "validate",
        help="hold Theorem 1 / Corollary 1 (Eq. 36, 41), the LMI certificates and the "
        "mode-4 passage predictions against simulated trajectories",
    )
    p.add_argument("which", choices=["scenario1", "scenario2", "random"])
    p.add_argument("--runs", type=positive_int, default=200, help="random: number of runs (200)")
    p.add_argument("--seed", type=nonnegative_int, default=0, help="random: seed (0)")
    p.add_argument("--gain-sets", type=positive_int, default=3,
                   help="random: size of the gain pool, set 0 = the paper's (3)")
    p.add_argument("--horizon", type=float, default=None,
                   help="simulated time per run, s (60 for the scenarios, 40 random)")
    p.add_argument("--no-certificates", action="store_true",
                   help="skip the LMI certificates (no cvxpy)")
    p.add_argument("--json", metavar="FILE", type=output_file,
                   help="write checks, summary and tables as JSON")
    p.add_argument("--plot", metavar="FILE.png", type=figure_file,
                   help="||z(t_k)|| against the bounds over k, and V(x(t)) over t")
    p.add_argument("--out-dir", metavar="DIR", default=None, type=output_dir,
                   help="where each violating run is saved as a scenario JSON "
                   "(default: FILE_violations/ beside --json)")
    p.add_argument("--chunk-runs", type=positive_int, default=100, metavar="N",
                   help="random: runs per task (100); each task draws from its own seed "
                   "(SeedSequence.spawn), so N is part of the campaign, the workers are not")
    add_executor_arguments(p, out_help="random: append each finished chunk of runs to this "
                           "JSONL file; rerunning with the same file resumes")
    add_quiet_argument(p)


def _print_summary(summary: dict[str, Any]) -> None:
    hdr = f"{'check':32s}{'checks':>7s}{'fail':>6s}{'fail|prem':>10s}{'worst margin':>14s}  run"
    print(hdr)
    for cid, d in summary.items():
        print(f"{cid:32s}{d['checks']:7d}{d['violations']:6d}"
              f"{d['violations_premises_hold']:10d}{fmt_num(d['worst_margin'], 14)}"
              f"  {d['worst_run']}")
    print("fail|prem: failures with every premise of the result holding on the run")


def _save_violations(args: argparse.Namespace, violations: Any) -> None:
    out_dir = args.out_dir
    if out_dir is None and args.json:
        out_dir = str(Path(args.json).with_suffix("")) + "_violations"
    if violations:
        if out_dir is None:
            print(f"{len(violations)} runs with violations (pass --json or --out-dir "
                  "to save them)")
        else:
            make_output_dir(out_dir)
            for i, v in enumerate(violations):
                write_json(Path(out_dir) / f"violation_{i:04d}.json", v)
            print(f"{len(violations)} runs with violations saved in {out_dir}/")


def _validate_random(args: argparse.Namespace) -> int:
    """``validate random``: chunks of runs as tasks on the executor (resumable with --out)."""
    from ..validate.campaign_tasks import report_of_record, run_campaign

    kw = executor_kwargs(args)
    horizon = 40.0 if args.horizon is None else args.horizon
    certs = not args.no_certificates
    with progress_bar(args, args.runs, "validate random") as advance:
        rep = run_campaign(args.runs, args.seed, n_gain_sets=args.gain_sets, horizon=horizon,
                           use_certificates=certs, chunk_runs=args.chunk_runs,
                           progress=advance, **kw)
    print(f"validate random: {rep.validated} runs, {rep.checks} checks "
          f"(seed {args.seed}, {args.chunk_runs} runs per task)")
    _print_summary(rep.summary)
    for n in rep.notes:
        print(f"note: {n}")
    _save_violations(args, rep.violations)
    if args.json:
        write_json(args.json, {"which": "random", "seed": args.seed, "runs": rep.runs,
                               "validated": rep.validated, "n_checks": rep.checks,
                               "chunk_runs": args.chunk_runs, "summary": rep.summary,
                               "failed_checks": list(rep.failed_checks),
                               "violations": list(rep.violations), "notes": list(rep.notes)})
    if args.plot:
        from ..report.plotting import plot_validation

        # the first run with a failing prediction, re-run from its record
        if rep.violations:
            again = report_of_record(rep.violations[0], use_certificates=certs,
                                     horizon=horizon)
            if again.reports:
                fig = plot_validation(again.reports[0])
                save_figure(fig, args.plot, dpi=120)
                print(f"figure ({again.reports[0].name}) written to {args.plot}")
        else:
            print("no violating run to plot (--plot draws the first violating run)")
    return 0


def _cmd_validate(args: argparse.Namespace) -> int:
    from ..validate.campaigns import scenario_reports
    from ..validate.checks import switch_records

    if args.which == "random":
        return _validate_random(args)
    certs = not args.no_certificates
    rep = scenario_reports(args.which, horizon=60.0 if args.horizon is None
                           else args.horizon, use_certificates=certs)
    print(f"validate {args.which}: {len(rep.reports)} runs, {len(rep.checks)} checks")
    _print_summary(rep.summary)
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
    _save_violations(args, rep.violations)
    if args.json:
        runs = [
            {"name": r.name, "modes": [int(m) for m in r.run.modes],
             "times": r.run.times, "instants": switch_records(r.run), "table": r.table(),
             "eq30_residuals": r.eq30} for r in rep.reports]
        write_json(args.json, {"which": args.which, "seed": args.seed,
                               "checks": [c.as_dict() for c in rep.checks],
                               "summary": rep.summary, "runs": runs,
                               "violations": list(rep.violations), "notes": list(rep.notes)})
    if args.plot:
        from ..report.plotting import plot_validation
        from ..validate.campaigns import PREMISE_IDS

        # the first run with a failing prediction, else the first run
        pick = next((r for r in rep.reports
                     if any(not c.holds and c.id not in PREMISE_IDS for c in r.checks)),
                    rep.reports[0] if rep.reports else None)
        if pick is not None:
            fig = plot_validation(pick)
            save_figure(fig, args.plot, dpi=120)
            print(f"figure ({pick.name}) written to {args.plot}")
    return 0


COMMANDS = {
    "simulate": (_add_simulate, _cmd_simulate),
    "validate": (_add_validate, _cmd_validate),
}
