"""The ``safety`` command group: ``safety limits``, ``safety certify`` (more via SUBCOMMANDS).

Each sub-command is a pair ``(_add_x(subparsers), _cmd_x(args) -> int)`` in
:data:`SUBCOMMANDS`; adding one is one line there.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..errors import MapofError
from ._common import add_gain_arguments, gains_from_args, read_scenario, write_json
from ._progress import add_quiet_argument, progress_bar
from .safety_falsify import _add_falsify, _cmd_falsify

__all__ = ["COMMANDS", "SUBCOMMANDS"]


def _add_limits(sub: Any) -> None:
    p = sub.add_parser(
        "limits",
        help="closed-form limits of the mode-4 passage: critical entry speed, stable-manifold "
        "speed, mode-1 peak speed ratio, largest safe head-on start distance",
    )
    add_gain_arguments(p)
    p.add_argument("--radius", type=float, default=0.05, metavar="R",
                   help="required clearance, m (default 0.05: Section V's mu)")
    p.add_argument("--json", metavar="FILE", help="write the four limits as JSON")


def _cmd_limits(args: argparse.Namespace) -> int:
    from ..model import paper
    from ..safety.limits import safety_limits

    gains = gains_from_args(args)
    lim = safety_limits(gains, paper.GEOMETRY, args.radius)
    print(f"mode-4 passage limits: k_eta={gains.k_eta:g} k_zeta={gains.k_zeta:g} "
          f"k_d={gains.k_d:g} k_g={gains.k_g:g}, r_m={paper.GEOMETRY.r_m:g} m, "
          f"r_d={paper.GEOMETRY.r_d:g} m, clearance R={args.radius:g} m")
    print(f"  critical radial entry speed for R   {lim.critical_entry_speed:10.4f} m/s")
    print(f"  stable-manifold speed (clearance 0) {lim.stable_manifold_speed:10.4f} m/s")
    print(f"  mode-1 peak speed / distance        {lim.mode1_peak_speed_ratio:10.4f} 1/s")
    print(f"  head-on safe start distance         {lim.head_on_safe_distance:10.4f} m")
    if args.json:
        write_json(args.json, lim.as_dict())
        print(f"JSON written to {args.json}")
    return 0


def _add_certify(sub: Any) -> None:
    p = sub.add_parser(
        "certify",
        help="prove (or refute with a counterexample) that every start of a box keeps "
        "clearance above the radius: exact runs of sub-box centres plus an exact tube",
    )
    p.add_argument("--scenario", required=True, metavar="FILE.json",
                   help="target and obstacles (its start is ignored)")
    p.add_argument("--start-box", required=True, nargs=4, type=float,
                   metavar=("XMIN", "XMAX", "YMIN", "YMAX"))
    p.add_argument("--velocity-box", nargs=4, type=float, default=None,
                   metavar=("VXMIN", "VXMAX", "VYMIN", "VYMAX"))
    p.add_argument("--radius", type=float, default=0.05, metavar="R",
                   help="collision radius, m (default 0.05: Section V's mu)")
    p.add_argument("--reading", choices=["literal", "corrected", "minimal"], default="corrected")
    p.add_argument("--rules", choices=["theorem", "corollary"], default="corollary")
    p.add_argument("--horizon", type=float, default=60.0, metavar="SECONDS")
    p.add_argument("--max-boxes", type=int, default=2000, help="budget of sub-boxes (2000)")
    p.add_argument("--max-depth", type=int, default=12, help="largest number of halvings (12)")
    add_gain_arguments(p)
    p.add_argument("--json", metavar="FILE", help="write the verdict as JSON")
    p.add_argument("--plot", metavar="FILE.png", help="sub-boxes and the centre's run")
    add_quiet_argument(p)


def _cmd_certify(args: argparse.Namespace) -> int:
    from ..model import paper
    from ..safety.certify import certify_start_set

    sc = read_scenario(args.scenario)
    gains = gains_from_args(args)
    with progress_bar(args, None, "safety certify", unit="box") as advance:
        cert = certify_start_set(
            sc, gains, paper.GEOMETRY, paper.DWELL, args.start_box, args.velocity_box,
            radius=args.radius, reading=args.reading, rules=args.rules, horizon=args.horizon,
            max_depth=args.max_depth, max_boxes=args.max_boxes, progress=advance,
        )
    lb = cert.clearance_lower_bound
    print(f"safety certify {args.scenario}: start box {args.start_box}"
          + (f", velocity box {args.velocity_box}" if args.velocity_box else "")
          + f", radius {cert.radius:g} m")
    print(f"  verdict {cert.verdict}: {cert.boxes} boxes, clearance lower bound "
          f"{'-' if lb is None else f'{lb:.4f} m'}, smallest simulated clearance "
          f"{cert.sampled_min:.4f} m, claim up to "
          f"{'the end of every run' if math.isinf(cert.t_claim) else f'{cert.t_claim:g} s'}")
    if cert.reason:
        print(f"  note: {cert.reason}")
    if cert.counterexample is not None:
        ce = cert.counterexample
        print(f"  counterexample: start {ce.start} velocity {ce.start_velocity}")
    if args.json:
        write_json(args.json, cert.as_dict())
        print(f"JSON written to {args.json}")
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from ..report.safety import plot_certificate

        fig = plot_certificate(cert, sc, gains)
        Path(args.plot).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(args.plot, dpi=120)
        plt.close(fig)
        print(f"figure written to {args.plot}")
    return 0


Pair = tuple[Callable[[Any], None], Callable[[argparse.Namespace], int]]

#: ``mapof-hybrid safety <name>``: name -> (add_parser, run). One line per sub-command.
SUBCOMMANDS: dict[str, Pair] = {
    "limits": (_add_limits, _cmd_limits),
    "certify": (_add_certify, _cmd_certify),
    "falsify": (_add_falsify, _cmd_falsify),
}


def _add_safety(sub: Any) -> None:
    p = sub.add_parser("safety", help="collision avoidance: closed-form limits, certification, "
                       "falsification")
    ss = p.add_subparsers(dest="safety_command", metavar="SUBCOMMAND")
    for add, _ in SUBCOMMANDS.values():
        add(ss)


def _cmd_safety(args: argparse.Namespace) -> int:
    name = getattr(args, "safety_command", None)
    if name is None:
        raise MapofError(f"safety needs a sub-command: {', '.join(SUBCOMMANDS)}")
    return SUBCOMMANDS[name][1](args)


COMMANDS = {"safety": (_add_safety, _cmd_safety)}
