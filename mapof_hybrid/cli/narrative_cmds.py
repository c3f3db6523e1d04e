"""Subcommand ``narrative-study``: Scenario 1's narrative against the open quantities."""

from __future__ import annotations

import argparse
from typing import Any

from ._common import figure_file, output_file, write_json
from ._progress import add_quiet_argument, progress_bar, step_printer


def _add_narrative_study(sub: Any) -> None:
    p = sub.add_parser(
        "narrative-study",
        help="which readings of the partition (goal distance/reference, cone points, "
        "conventions) reproduce Scenario 1's 0.33 / 1.71 / 1.93 s (Section V-A)",
    )
    p.add_argument("--json", metavar="FILE", type=output_file,
                   help="write every case and the matching ones")
    p.add_argument("--plot", metavar="FILE.png", type=figure_file,
                   help="t_zone1 against goal distance per cone; matching trajectories")
    p.add_argument("--claims", action="store_true",
                   help="also rerun the partition-dependent claims of check-paper under each "
                   "distinct matching reading and list the statuses that change")
    add_quiet_argument(p)


def _fmt(t: float | None) -> str:
    return "-" if t is None else f"{t:.3f}"


def _cmd_narrative_study(args: argparse.Namespace) -> int:
    from ..model import paper
    from ..studies.narrative import (
        MATCH_TOL,
        claim_changes,
        narrative_grid,
        narrative_study,
        run_key,
    )

    grid = narrative_grid()
    with progress_bar(args, len(grid), "narrative-study", unit="case") as advance:
        study = narrative_study(grid, progress=advance)
    nar = paper.SCENARIO_1_NARRATIVE
    print(f"Scenario 1 under {len(study.cases)} partitions ({study.simulations} distinct "
          f"runs); printed t_avoid/t_zone1/t_attract = {nar['t_avoid']}/{nar['t_zone1']}/"
          f"{nar['t_attract']} s, match: all within {MATCH_TOL} s and no entry into the "
          f"security disk")
    groups: dict[tuple[Any, ...], list[Any]] = {}
    for c in study.matching:
        groups.setdefault(run_key(c), []).append(c)
    distinct = [cs[0] for cs in groups.values()]
    print(f"matching: {len(study.matching)} cases, {len(groups)} distinct runs")
    for cs in groups.values():
        c = cs[0]
        print(f"  {_fmt(c.t_avoid)} / {_fmt(c.t_zone1)} / {_fmt(c.t_attract)} s, clearance "
              f"{c.min_clearance:.3f} m, goals {c.partition.goal_radius(study.geometry):g} m "
              f"from the centre; {len(cs)} partitions:")
        for q in cs:
            print(f"    {q.partition.value}")
    if not study.matching:
        print("closest (largest deviation of the three times):")
        for c in study.closest():
            disk = " (enters the disk)" if c.enters_security_disk else ""
            print(f"  {c.partition.value}: {_fmt(c.t_avoid)} / {_fmt(c.t_zone1)} / "
                  f"{_fmt(c.t_attract)} s, deviation {c.deviation:.3f} s, clearance "
                  f"{c.min_clearance:.3f} m{disk}")
    payload = study.as_dict()
    if args.claims:
        say = step_printer(args)
        payload["claim_changes"] = {}
        for c in distinct:
            say(f"claims under {c.partition.value}")
            rows = claim_changes(c.partition)
            payload["claim_changes"][c.partition.value] = rows
            changed = [f"{r['claim_id']}: {r['status_default']} -> {r['status_under']}"
                       for r in rows if r["changed"]]
            print(f"claims under {c.partition.value}: {'; '.join(changed) or 'no change'}")
    if args.json:
        write_json(args.json, payload)
        print(f"JSON written to {args.json}")
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from ..report.narrative_plots import plot_narrative_study

        fig = plot_narrative_study(study)
        fig.savefig(args.plot, dpi=110)
        plt.close(fig)
        print(f"figure written to {args.plot}")
    return 0


COMMANDS = {"narrative-study": (_add_narrative_study, _cmd_narrative_study)}
