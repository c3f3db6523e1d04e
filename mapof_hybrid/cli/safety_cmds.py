"""The ``safety`` command group: ``safety limits``, ``safety certify`` (more via SUBCOMMANDS).

Each sub-command is a pair ``(_add_x(subparsers), _cmd_x(args) -> int)`` in
:data:`SUBCOMMANDS`; adding one is one line there.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import Any

from ..errors import MapofError
from ._common import add_gain_arguments, gains_from_args, write_json
from .safety_certify import _add_certify, _cmd_certify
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
