"""Command line interface ``mapof-hybrid``: the only place that prints or writes files.

Each subcommand is a pair ``_add_<name>(subparsers)`` / ``_cmd_<name>(args) -> int`` in
one of the modules of this package, which lists its pairs in a ``COMMANDS`` dict;
:data:`COMMAND_MODULES` names those modules in the order of ``--help``. Errors of the
:class:`~mapof_hybrid.errors.MapofError` family become a one-line message on stderr and
exit code 2. Heavy libraries are imported inside the ``_cmd_*`` functions, so
``mapof-hybrid --help`` stays fast.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Callable, Sequence
from typing import Any

from .. import __version__
from ..errors import MapofError
from ._common import ArgumentParser, UsageError

__all__ = ["COMMAND_MODULES", "build_parser", "main"]

#: Modules of this package that define subcommands (each has a ``COMMANDS`` dict).
COMMAND_MODULES: tuple[str, ...] = (
    "model_cmds",
    "certify_cmds",
    "sim_cmds",
    "paper_cmds",
    "study_cmds",
    "narrative_cmds",
    "safety_cmds",
    "baselines_cmds",
    "design_cmds",
)

Command = tuple[Callable[[Any], None], Callable[[argparse.Namespace], int]]


def commands() -> dict[str, Command]:
    """Every registered subcommand, name -> (add_parser, run)."""
    out: dict[str, Command] = {}
    for name in COMMAND_MODULES:
        mod = importlib.import_module(f"{__name__}.{name}")
        for cmd, pair in mod.COMMANDS.items():
            if cmd in out:
                raise RuntimeError(f"subcommand {cmd!r} is defined twice (second in {name})")
            out[cmd] = pair
    return out


def build_parser() -> argparse.ArgumentParser:
    """The argparse parser with every registered subcommand."""
    parser = ArgumentParser(
        prog="mapof-hybrid",
        description="MAPOF collision avoidance: model, analysis, certificates, simulation.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for add, _ in commands().values():
        add(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``mapof-hybrid``; returns the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except UsageError as exc:  # one line, not argparse's usage block
        print(exc, file=sys.stderr)
        return 2
    if args.command is None:
        parser.print_help()
        return 2
    _, run = commands()[args.command]
    try:
        return run(args)
    except MapofError as exc:
        print(f"mapof-hybrid {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
