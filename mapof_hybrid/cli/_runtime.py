"""Executor options shared by the campaign commands: ``--workers``, ``--scheduler``, ``--dask``,
``--out``; :func:`executor_kwargs` turns them into the keyword arguments of
:func:`mapof_hybrid.runtime.run_tasks`."""

from __future__ import annotations

import argparse
from typing import Any

from ..errors import MapofError
from ._common import output_file, positive_int

__all__ = ["add_executor_arguments", "executor_kwargs"]


def add_executor_arguments(p: argparse.ArgumentParser, *, out_help: str | None = None) -> None:
    """Add ``--workers N``, ``--scheduler ADDRESS``, ``--dask`` and ``--out FILE.jsonl``."""
    g = p.add_argument_group("executor")
    g.add_argument("--workers", type=positive_int, default=1, metavar="N",
                   help="worker processes (default 1: in this process); a local process "
                   "pool, or a dask LocalCluster with --dask")
    g.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run on a dask.distributed cluster, e.g. tcp://host:8786 (its "
                   "workers need mapof_hybrid installed); needs mapof_hybrid[distributed]")
    g.add_argument("--dask", action="store_true",
                   help="run --workers N on a dask.distributed LocalCluster instead of the "
                   "process pool")
    g.add_argument("--out", default=None, metavar="FILE.jsonl", dest="study_out", type=output_file,
                   help=out_help or "append each finished task to this JSONL file; "
                   "rerunning with the same file resumes where it stopped")


def executor_kwargs(args: argparse.Namespace) -> dict[str, Any]:
    """``workers``, ``scheduler``, ``dask`` and ``out`` for :func:`run_tasks` from ``args``.

    Raises
    ------
    MapofError
        ``--scheduler`` together with ``--dask`` (one cluster at a time).
    """
    if args.scheduler is not None and args.dask:
        raise MapofError("use either --scheduler ADDRESS (an existing cluster) or --dask "
                         "(a LocalCluster of --workers processes), not both")
    return {"workers": args.workers, "scheduler": args.scheduler, "dask": bool(args.dask),
            "out": args.study_out}
