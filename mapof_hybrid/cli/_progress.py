"""Progress bars on stderr for long subcommands (tqdm), silenced by ``--quiet``.

The library never draws: a long computation takes a ``progress`` callback
(``Callable[[int], None]``, "this many more units done", or ``Callable[[str], None]``
for named steps), and the command line passes one made here. Bars go to stderr only,
so ``--json`` output and stdout tables stay clean; with ``--quiet`` (or when tqdm is
not installed) nothing is drawn.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

__all__ = ["add_quiet_argument", "progress_bar", "step_printer"]


def add_quiet_argument(p: argparse.ArgumentParser) -> None:
    """``--quiet``: no progress bar or step lines on stderr."""
    p.add_argument("--quiet", action="store_true", help="no progress output on stderr")


def _noop(n: int = 1) -> None:
    return None


def _quiet(args: argparse.Namespace) -> bool:
    return bool(getattr(args, "quiet", False))


@contextmanager
def progress_bar(
    args: argparse.Namespace, total: int | None, desc: str, unit: str = "run"
) -> Iterator[Callable[[int], None]]:
    """A tqdm bar on stderr as an ``advance(n)`` callback; a no-op with ``--quiet``."""
    if _quiet(args):
        yield _noop
        return
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is a dependency
        yield _noop
        return
    bar: Any = tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, dynamic_ncols=True,
                    leave=False, mininterval=0.25)
    def advance(n: int = 1) -> None:
        bar.update(n)

    try:
        yield advance
    finally:
        bar.close()


def step_printer(args: argparse.Namespace) -> Callable[[str], None]:
    """A ``progress(step: str)`` callback: one ``[mapof-hybrid] step`` line on stderr."""
    if _quiet(args):
        return lambda step: None

    def say(step: str) -> None:
        print(f"[mapof-hybrid] {step}", file=sys.stderr, flush=True)

    return say
