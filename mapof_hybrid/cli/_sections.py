"""A progress bar over the sections of a report (``reproduce``, ``analyze``) on stderr.

:func:`mapof_hybrid.report.build.build_report` calls ``progress(step)`` with lines such
as ``"certificates: LMI dwell times ..."``; the text before the colon names the section.
:func:`section_progress` turns those calls into a tqdm bar that advances when a new
section starts, and still prints each step as a ``[mapof-hybrid] step`` line above the
bar. ``--quiet`` silences both.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager

from ._progress import progress_bar

__all__ = ["section_progress"]


def _write(line: str) -> None:
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is a dependency
        print(line, file=sys.stderr, flush=True)
        return
    tqdm.write(line, file=sys.stderr)


@contextmanager
def section_progress(args: argparse.Namespace, sections: Sequence[str],
                     desc: str) -> Iterator[Callable[[str], None]]:
    """A ``progress(step: str)`` callback drawing a bar of ``len(sections)`` sections."""
    if getattr(args, "quiet", False):
        yield lambda step: None
        return
    with progress_bar(args, len(sections), desc, unit="section") as advance:
        seen: list[str] = []

        def say(step: str) -> None:
            head = step.split(":", 1)[0].strip()
            if head in sections and head not in seen:
                if seen:
                    advance(1)  # the previous section is done
                seen.append(head)
            _write(f"[mapof-hybrid] {step}")

        yield say
        if seen:
            advance(1)
