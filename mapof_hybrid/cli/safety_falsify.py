"""``mapof-hybrid safety falsify``: search for starts that violate the minimum distance,
or any STL requirement (``--spec FORMULA``, ``--requirement NAME``: docs/requirements.md).

The pair ``(_add_falsify, _cmd_falsify)`` is registered in the ``safety`` command group
(:mod:`mapof_hybrid.cli.safety_cmds`). ``_add_falsify`` receives the group's
subparsers.
"""

from __future__ import annotations

import argparse
import json
from typing import Any

from ..errors import MapofError
from ._common import (
    add_gain_arguments,
    figure_file,
    gains_from_args,
    input_file,
    nonnegative_int,
    output_file,
    positive_int,
    save_figure,
    write_json,
    write_text,
)
from ._progress import add_quiet_argument, progress_bar

__all__ = ["_add_falsify", "_cmd_falsify"]


def _add_falsify(sub: Any) -> None:
    p = sub.add_parser(
        "falsify",
        help="search starts / layouts for runs closer than the radius to an obstacle "
        "(Section V: mu = 5 cm)",
        description="Falsify the minimum-distance claim of Section V: minimize the exact "
        "clearance minus the radius over a search space with a seeded optimizer.",
    )
    src = p.add_mutually_exclusive_group()
    src.add_argument("--preset", default=None,
                     help="named search space: scenario2 (default), scenario2-layouts")
    src.add_argument("--space", metavar="FILE.json", type=input_file,
                     help="search space file (schema: docs/safety.md)")
    req = p.add_mutually_exclusive_group()
    req.add_argument("--spec", metavar="FORMULA", default=None,
                     help="minimise the robustness of this STL formula, e.g. "
                     "\"G (dist_obstacle >= 0.05)\" (grammar: docs/requirements.md)")
    req.add_argument("--requirement", metavar="NAME", default=None,
                     help="a named requirement: clearance, reach, mode4_time, dwell_T_D1, "
                     "dwell_T_D2, scenario1_narrative")
    p.add_argument("--optimizer", choices=["random", "de", "cmaes"], default="random")
    p.add_argument("--backend", choices=["auto", "reference"], default="auto",
                   help="auto: the batch simulator when available; reference: the loop "
                   "over simulate (for comparison)")
    p.add_argument("--budget", type=positive_int, default=200, metavar="N",
                   help="number of simulations (200)")
    p.add_argument("--seed", type=nonnegative_int, default=0, metavar="S")
    p.add_argument("--radius", type=float, default=0.05, metavar="R",
                   help="collision radius, m (mu = 0.05 m, Section V)")
    p.add_argument("--reading", choices=["literal", "corrected", "minimal"], default="corrected")
    p.add_argument("--rules", choices=["theorem", "corollary", "prompt"], default="corollary",
                   help="dwell rules; 'prompt' is the remedy of docs/safety.md")
    p.add_argument("--horizon", type=float, default=60.0, metavar="SECONDS")
    add_gain_arguments(p)
    p.add_argument("--workers", type=positive_int, default=1, metavar="N",
                   help="simulations in parallel (local processes)")
    p.add_argument("--json", metavar="FILE", type=output_file, help="write the result as JSON")
    p.add_argument("--save", metavar="FILE.json", type=output_file,
                   help="write the worst scenario as a scenario file (simulate --scenario)")
    p.add_argument("--plot", metavar="FILE.png", type=figure_file,
                   help="robustness against simulations, worst run, clearance over time")
    add_quiet_argument(p)


def _cmd_falsify(args: argparse.Namespace) -> int:
    from ..model import paper
    from ..safety.evaluate import SimSettings, scenario_record
    from ..safety.falsify import falsify
    from ..safety.mechanism import explain
    from ..safety.space import load_space, preset_space

    space = load_space(args.space) if args.space else preset_space(args.preset or "scenario2")
    settings = SimSettings(gains=gains_from_args(args), geometry=paper.GEOMETRY,
                           dwell=paper.DWELL, reading=args.reading, rules=args.rules,
                           horizon=args.horizon)
    with progress_bar(args, args.budget, f"falsify ({args.optimizer})") as advance:
        res = falsify(space, optimizer=args.optimizer, budget=args.budget, seed=args.seed,
                      radius=args.radius, settings=settings, workers=args.workers,
                      progress=advance, backend=args.backend, spec=args.spec,
                      requirement=args.requirement)
    if not res.best:
        raise MapofError(f"no feasible sample in {res.rejected} proposals: "
                         f"{res.rejection_example}")
    best = res.best[0]
    mechs = [explain(c.scenario, settings, res.radius) for c in res.best]
    fv = "none" if res.first_violation is None else str(res.first_violation)
    nviol = sum(h < 0 for h in res.history)
    print(f"safety falsify: space {space.name!r} ({space.dim} free coordinates), optimizer "
          f"{res.optimizer}, seed {res.seed}, rules {settings.rules.value}")
    print(f"  simulations {res.evaluations}/{res.budget}, rejected (infeasible) "
          f"{res.rejected}, violating {nviol}, first violation at simulation {fv}")
    if res.objective.text is None:
        print(f"  best clearance {best.clearance:.6g} m (radius {res.radius:g} m, robustness "
              f"{best.robustness:+.6g} m) at simulation {best.evaluation}: start "
              f"{best.scenario.start}")
    else:
        name = f"requirement {res.objective.name}: " if res.objective.name else ""
        exact = "exact" if best.outcome.spec_exact else "approximated (see --json)"
        verdict = ("violated" if best.robustness < 0
                   else f"no violation found within budget {res.budget}")
        print(f"  {name}{res.objective.text}")
        print(f"  best robustness {best.robustness:+.10g} ({exact}; {verdict}) at simulation "
              f"{best.evaluation}: start {best.scenario.start}; clearance "
              f"{best.clearance:.6g} m")
    for c, m in zip(res.best, mechs, strict=True):
        print(f"  [{c.evaluation}] start ({c.scenario.start[0]:.4f}, "
              f"{c.scenario.start[1]:.4f}): {m.explanation}")
    if args.save:
        # json writes floats with repr: the file replays to the identical scenario
        write_text(args.save, json.dumps(scenario_record(best.scenario), indent=2) + "\n")
        print(f"scenario written to {args.save}")
    if args.json:
        d = res.as_dict()
        d["mechanism"] = mechs[0].as_dict()
        for rec, m in zip(d["counterexamples"], mechs, strict=True):
            rec["mechanism"] = m.as_dict()
        write_json(args.json, d)
        print(f"JSON written to {args.json}")
    if args.plot:
        _plot(res, settings.simulate(best.scenario), args.plot)
        print(f"figure written to {args.plot}")
    return 0


def _plot(res: Any, tr: Any, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..report.safety_plots import (
        plot_clearance,
        plot_robustness_history,
        plot_worst_trajectory,
    )

    fig, (a1, a2, a3) = plt.subplots(3, 1, figsize=(8, 11), height_ratios=[1, 1.6, 1])
    plot_robustness_history(res, a1)
    plot_worst_trajectory(tr, a2, res.radius)
    plot_clearance(tr, a3, res.radius)
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
