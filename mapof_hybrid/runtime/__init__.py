"""Runtime: run many independent tasks in process, on a local pool or on dask.distributed.

An engine: campaigns, sweeps, falsification and controller comparisons are lists of
independent tasks (a batch of simulations, one certificate, one validation chunk), and
:func:`~mapof_hybrid.runtime.executors.run_tasks` runs any such list the same way on
one process, a local process pool or a dask.distributed cluster, returning the results
in task order. With ``out=FILE.jsonl`` results are appended to a resumable store
(:mod:`~mapof_hybrid.runtime.store`: a header line with the study's fingerprint, one
line per finished task, fsynced), so a killed study loses nothing and repeats nothing
when rerun; :func:`~mapof_hybrid.runtime.seeds.task_seeds` gives every task its own
seed so results do not depend on the number of workers or the order of completion.
dask is imported only when a dask backend is asked for.
"""

from __future__ import annotations

from .executors import WorkerPool, progress_lines, run_tasks
from .seeds import task_seeds
from .store import FORMAT_VERSION, ResultStore, study_fingerprint, to_json_value

__all__ = [
    "FORMAT_VERSION",
    "ResultStore",
    "WorkerPool",
    "progress_lines",
    "run_tasks",
    "study_fingerprint",
    "task_seeds",
    "to_json_value",
]
