"""``mapof-hybrid safety certify``: map a region of starts into safe / unsafe / mixed / unknown.

The pair ``(_add_certify, _cmd_certify)`` is registered in the ``safety`` command group
(:mod:`mapof_hybrid.cli.safety_cmds`). The region comes from ``--scenario FILE
--start-box ...`` (target and obstacles from the file), ``--preset scenario2`` or
``--space FILE`` (the falsifier's search spaces, :mod:`mapof_hybrid.safety.space`, with
a fixed target and fixed obstacles); ``--start-box`` / ``--velocity-box`` narrow a
preset's or a space's start region.
"""

from __future__ import annotations

import argparse
import math
import re
from collections import Counter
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
    read_scenario,
    save_figure,
    write_json,
)
from ._progress import add_quiet_argument, progress_bar
from ._runtime import add_executor_arguments, executor_kwargs

__all__ = ["_add_certify", "_cmd_certify"]

#: argparse reads "-1e6" as an option flag unless it looks like a negative number: the
#: default pattern knows no exponent (issue 21, item 7).
_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$",
                              re.IGNORECASE)


def _add_certify(sub: Any) -> None:
    p = sub.add_parser(
        "certify",
        help="map a region of starts: every leaf proved safe, proved unsafe, mixed (a "
        "concrete violating and a concrete safe run) or unknown",
        description="Certify collision avoidance over a region of starts (docs/safety.md, "
        "'Region maps'): adaptive splitting, a leaf method per box (set-based or the exact "
        "tube), exact runs for counterexamples.",
    )
    p._negative_number_matcher = _NEGATIVE_NUMBER
    src = p.add_mutually_exclusive_group()
    src.add_argument("--scenario", metavar="FILE.json", type=input_file,
                     help="target and obstacles (its start is ignored); needs --start-box")
    src.add_argument("--preset", choices=["scenario2"], default=None,
                     help="scenario2: Section V-B's start region x in [-7, -3], y in [-7, 9] "
                     "at rest, Scenario 2's target and obstacles")
    src.add_argument("--space", metavar="FILE.json", type=input_file,
                     help="a search space file (docs/safety.md) with a fixed target and "
                     "fixed obstacles: its start and start_velocity boxes are the region")
    p.add_argument("--start-box", nargs=4, type=float, default=None,
                   metavar=("XMIN", "XMAX", "YMIN", "YMAX"),
                   help="start positions, m (with --preset/--space: replaces their region)")
    p.add_argument("--velocity-box", nargs=4, type=float, default=None,
                   metavar=("VXMIN", "VXMAX", "VYMIN", "VYMAX"),
                   help="start velocities, m/s (default: the scenario's, or the space's)")
    p.add_argument("--radius", type=float, default=0.05, metavar="R",
                   help="collision radius, m (default 0.05: Section V's mu)")
    p.add_argument("--method", choices=["set", "tube"], default="set",
                   help="leaf method: set (set-based, mapof_hybrid.reach; default) or tube "
                   "(exact run of the box centre plus an exact tube)")
    p.add_argument("--reading", choices=["literal", "corrected", "minimal"], default="corrected")
    p.add_argument("--rules", choices=["theorem", "corollary", "prompt"], default="corollary",
                   help="dwell rules; 'prompt' is the remedy of docs/safety.md")
    p.add_argument("--T-D1", dest="T_D1", type=float, default=None, metavar="SECONDS",
                   help="dwell time T_D1 of Eq. (11), s (default: the paper's 1.6)")
    p.add_argument("--T-D2", dest="T_D2", type=float, default=None, metavar="SECONDS",
                   help="dwell time T_D2 of Eq. (11), s (default: the paper's 6.25)")
    p.add_argument("--horizon", type=float, default=60.0, metavar="SECONDS")
    p.add_argument("--max-boxes", type=positive_int, default=2000, metavar="N",
                   help="budget of boxes for the leaf method (2000)")
    p.add_argument("--min-width", type=float, default=1e-3, metavar="W",
                   help="no split along a side narrower than W, m or m/s (1e-3)")
    p.add_argument("--max-depth", type=positive_int, default=None, metavar="N",
                   help="no split after N halvings (default: no limit but --min-width)")
    p.add_argument("--samples", type=nonnegative_int, default=4, metavar="N",
                   help="random exact runs per undecided leaf, besides its centre and "
                   "corners (4)")
    add_gain_arguments(p)
    add_executor_arguments(p, out_help="resumable store of the boxes decided: a rerun with "
                           "the same file skips them (nothing is lost on a kill)")
    p.add_argument("--json", metavar="FILE", type=output_file,
                   help="write the map as JSON (verdict, clearance_lower_bound, "
                   "counterexample, boxes, t_claim, area_fractions, leaves)")
    p.add_argument("--plot", metavar="FILE.png", type=figure_file,
                   help="the map: safe leaves shaded by clearance, unsafe, mixed, unknown")
    add_quiet_argument(p)


def _region(args: argparse.Namespace) -> tuple[Any, tuple[float, ...], tuple[float, ...], str]:
    """Scenario (target, obstacles), region corners and a name from the options."""
    from ..safety.space import load_space, preset_space

    if args.scenario is not None:
        if args.start_box is None:
            raise MapofError("--scenario needs --start-box XMIN XMAX YMIN YMAX")
        sc = read_scenario(args.scenario)
        v = sc.start_velocity
        vb = args.velocity_box or [v[0], v[0], v[1], v[1]]
        pb, name = args.start_box, str(args.scenario)
    elif args.preset is not None or args.space is not None:
        sp = preset_space(args.preset) if args.preset else load_space(args.space)
        if any(any(b.free) for b in (sp.target, *sp.obstacles)) or (
                sp.n_obstacles[0] != len(sp.obstacles)):  # type: ignore[index]
            raise MapofError(f"search space {sp.name!r} varies the target or the obstacles; "
                             "safety certify needs them fixed (points)")
        sc = sp.decode([0.5] * sp.dim, name=sp.name)
        pb = args.start_box or [*sp.start.x, *sp.start.y]
        vb = args.velocity_box or [*sp.start_velocity.x, *sp.start_velocity.y]
        name = f"preset {sp.name}" if args.preset else f"space {sp.name}"
    else:
        raise MapofError("give the region: --scenario FILE --start-box XMIN XMAX YMIN YMAX, "
                         "--preset scenario2 or --space FILE")
    for label, b in (("--start-box", pb), ("--velocity-box", vb)):
        if not all(math.isfinite(x) for x in b) or b[0] > b[1] or b[2] > b[3]:
            raise MapofError(f"{label.lstrip('-').replace('-', '_')} {list(b)}: needs finite "
                             "values with min <= max on each axis")
    lo = (pb[0], pb[2], vb[0], vb[2])
    hi = (pb[1], pb[3], vb[1], vb[3])
    return sc, lo, hi, name


def _cmd_certify(args: argparse.Namespace) -> int:
    from ..model import paper
    from ..model.params import DwellTimes
    from ..safety.region import certify_region

    sc, lo, hi, name = _region(args)
    gains = gains_from_args(args)
    dwell = DwellTimes(T_D1=paper.DWELL.T_D1 if args.T_D1 is None else args.T_D1,
                       T_D2=paper.DWELL.T_D2 if args.T_D2 is None else args.T_D2)
    ex = executor_kwargs(args)
    store = ex.pop("out")
    with progress_bar(args, None, "safety certify", unit="box") as advance:
        rmap = certify_region(
            sc, gains, paper.GEOMETRY, dwell, lo, hi, rules=args.rules, radius=args.radius,
            horizon=args.horizon, method=args.method, max_boxes=args.max_boxes,
            min_width=args.min_width, max_depth=args.max_depth, executor=ex, store=store,
            progress=advance, reading=args.reading, samples=args.samples)
    lb = rmap.clearance_lower_bound
    fr = rmap.area_fractions
    print(f"safety certify {name}: region x [{lo[0]:g}, {hi[0]:g}] y [{lo[1]:g}, {hi[1]:g}] "
          f"vx [{lo[2]:g}, {hi[2]:g}] vy [{lo[3]:g}, {hi[3]:g}], radius {rmap.radius:g} m, "
          f"rules {rmap.rules}, method {rmap.method}")
    claim = ("the end of every run" if math.isinf(rmap.t_claim)
             else f"{rmap.t_claim:g} s (the horizon)" if rmap.verdict == "proved_until" else "-")
    print(f"  verdict {rmap.verdict}: {rmap.boxes} boxes, {len(rmap.leaves)} leaves, clearance "
          f"lower bound {'-' if lb is None else f'{lb:.4f} m'}, claim up to {claim}")
    print("  area: " + ", ".join(f"{k} {v:.2%}" for k, v in fr.items()))
    reasons = [lf.reason for lf in rmap.leaves if lf.label.value == "unknown" and lf.reason]
    why = Counter(re.sub(r"\d[\d.e+-]*", "#", t) for t in reasons)  # same text, other numbers
    if why:
        kind, n = why.most_common(1)[0]
        text = next(t for t in reasons if re.sub(r"\d[\d.e+-]*", "#", t) == kind)
        print(f"  most common reason of the unknown leaves ({n} of {len(reasons)}), e.g.: "
              f"{text}")
    if fr.get("unknown", 0.0) > 0.0 and rmap.boxes >= args.max_boxes - 1:
        print(f"  the budget of {args.max_boxes} boxes ran out with unknown leaves left: a "
              f"larger --max-boxes may decide more")
    if rmap.counterexample is not None:
        ce = rmap.counterexample
        print(f"  counterexample: start {ce.start} velocity {ce.start_velocity}, exact "
              f"clearance {rmap.sampled_min:.6g} m (replay: simulate --scenario)")
    if args.json:
        write_json(args.json, rmap.as_dict())
        print(f"JSON written to {args.json}")
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")

        from ..report.region_plots import plot_region_map

        save_figure(plot_region_map(rmap), args.plot, dpi=120, bbox_inches="tight")
        print(f"figure written to {args.plot}")
    return 0
