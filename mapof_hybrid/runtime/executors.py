"""One way to run a list of tasks: in process, on a local process pool, or on dask.distributed.

:func:`run_tasks` takes a picklable top-level function ``fn(task: dict) -> dict`` and a
list of JSON-able task dicts, each with a unique ``"key"``, and returns the results in
task order. The same call runs

* in this process (``workers=1``, the default: no pickling, easiest to debug);
* on a local process pool (``workers=N``; :class:`concurrent.futures.ProcessPoolExecutor`
  with the ``spawn`` start method, safe with threads and on every OS; a worker exits on
  its own when its parent dies, even by ``kill -9``);
* on a dask.distributed cluster: an existing one (``scheduler="tcp://host:8786"``; its
  workers must be able to import ``fn``'s module) or a :class:`~distributed.LocalCluster`
  of ``workers`` processes (``dask=True``). dask is imported only there (the optional
  extra ``mapof_hybrid[distributed]``).

Tasks are sent in chunks of ``chunk`` tasks (one round trip each) so that cheap tasks
do not drown in scheduling overhead. With ``out=FILE.jsonl`` every finished task is
appended to a :class:`~mapof_hybrid.runtime.store.ResultStore` as it arrives, and a rerun
with the same file resumes: the tasks stored are not run again, the others are. A result
never depends on the backend, the number of workers or the order of completion as long
as ``fn`` is a function of its task alone (draw random numbers from a seed in the task:
:func:`~mapof_hybrid.runtime.seeds.task_seeds`).
"""

from __future__ import annotations

import os
import pickle
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from ..errors import MapofError, ParameterError
from .store import ResultStore, fn_name, study_fingerprint, to_json_value

__all__ = ["WorkerPool", "progress_lines", "run_tasks"]

Task = dict[str, Any]
Pairs = list[tuple[str, Any]]

#: Environment of worker processes: one BLAS/OpenMP thread each, so that N workers do
#: not oversubscribe N cores (dask's nanny sets the same, ``pre-spawn-environ``).
_WORKER_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def _run_chunk(fn: Callable[[Task], Any], tasks: Sequence[Task]) -> Pairs:
    """Run ``fn`` on each task of a chunk (top level, so spawned workers can unpickle it)."""
    out: Pairs = []
    for t in tasks:
        r = fn(t)
        if not isinstance(r, dict):
            raise MapofError(f"task {t['key']!r}: {fn_name(fn)} returned "
                             f"{type(r).__name__}, not a dict")
        out.append((t["key"], to_json_value(r, f"result of task {t['key']!r}")))
    return out


@contextmanager
def _worker_env() -> Iterator[None]:
    """Set :data:`_WORKER_ENV` (where unset) while workers are spawned, then restore."""
    old = {k: os.environ.get(k) for k in _WORKER_ENV}
    for k, v in _WORKER_ENV.items():
        os.environ.setdefault(k, v)
    try:
        yield
    finally:
        for k, prev in old.items():
            if prev is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = prev


#: Exit status of a pool worker whose parent died (EX_SOFTWARE).
_ORPHAN_EXIT = 70

#: Seconds between two looks at ``os.getppid()`` where no parent sentinel exists.
_PARENT_POLL = 0.5


def _exit_when_orphaned(parent_pid: int) -> None:
    """Pool worker initializer: a daemon thread ends this worker when its parent dies.

    A worker blocked on the pool's call queue never sees its parent go (issue 21:
    ``kill -9`` of ``sweep --workers 2`` left both workers alive and idle; every worker
    holds both ends of the queue's pipe, so no EOF arrives). The thread waits on
    :func:`multiprocessing.parent_process`'s sentinel (a pipe whose other end only the
    parent holds, ready when the parent exits, on POSIX and Windows); without one it
    polls ``os.getppid()``, which changes when the parent dies (POSIX re-parenting).
    ``os._exit`` then ends the worker at once (nothing of its state is worth saving: the
    results it had not returned are lost with the parent anyway).
    """
    import multiprocessing
    import threading
    import time

    parent = multiprocessing.parent_process()
    sentinel = getattr(parent, "sentinel", None)

    def watch() -> None:
        if sentinel is not None:
            from multiprocessing.connection import wait

            wait([sentinel])
        else:
            while os.getppid() == parent_pid:
                time.sleep(_PARENT_POLL)
        os._exit(_ORPHAN_EXIT)

    threading.Thread(target=watch, name="mapof-parent-watchdog", daemon=True).start()


def _in_process(fn: Callable[[Task], Any], chunks: list[list[Task]]) -> Iterator[Pairs]:
    for c in chunks:
        yield _run_chunk(fn, c)


def _executor(workers: int) -> Any:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    with _worker_env():
        return ProcessPoolExecutor(max_workers=workers,
                                   mp_context=multiprocessing.get_context("spawn"),
                                   initializer=_exit_when_orphaned, initargs=(os.getpid(),))


def _on(ex: Any, fn: Callable[[Task], Any], chunks: list[list[Task]]) -> Iterator[Pairs]:
    from concurrent.futures import as_completed

    futs = [ex.submit(_run_chunk, fn, c) for c in chunks]
    try:
        for f in as_completed(futs):
            yield f.result()
    finally:
        for f in futs:
            f.cancel()


def _pool(fn: Callable[[Task], Any], chunks: list[list[Task]], workers: int) -> Iterator[Pairs]:
    ex = _executor(min(workers, len(chunks)))
    try:
        yield from _on(ex, fn, chunks)
    finally:
        ex.shutdown(wait=True, cancel_futures=True)


class WorkerPool:
    """A local process pool kept across several :func:`run_tasks` calls.

    A study that runs many short rounds (the region certifier's best-first splitting)
    would otherwise spawn its workers, import the package and load the numba kernels
    again every round (about 2 s per round on 2 cores). The processes start at the first
    round that uses them; :meth:`close` (or leaving the ``with`` block) stops them.

    Examples
    --------
    >>> from mapof_hybrid.runtime import WorkerPool, run_tasks
    >>> with WorkerPool(2) as pool:
    ...     run_tasks(dict, [{"key": "a"}, {"key": "b"}], workers=2, pool=pool)
    [{'key': 'a'}, {'key': 'b'}]
    """

    def __init__(self, workers: int) -> None:
        if not isinstance(workers, int) or isinstance(workers, bool) or workers < 2:
            raise ParameterError(f"a WorkerPool needs workers >= 2, got {workers!r}")
        self.workers = workers
        self._ex: Any = None

    def executor(self) -> Any:
        if self._ex is None:
            self._ex = _executor(self.workers)
        return self._ex

    def close(self) -> None:
        if self._ex is not None:
            self._ex.shutdown(wait=True, cancel_futures=True)
            self._ex = None

    def __enter__(self) -> WorkerPool:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _dask(fn: Callable[[Task], Any], chunks: list[list[Task]], workers: int,
          scheduler: str | None, mode: str) -> Iterator[Pairs]:
    try:
        from distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise MapofError("dask.distributed is not installed: pip install "
                         "'mapof_hybrid[distributed]' (or run with --workers N on the "
                         "local process pool)") from None
    cluster: Any = None
    with _worker_env():
        try:
            if scheduler is not None:
                client = Client(scheduler)  # timeout: distributed.comm.timeouts.connect
            else:
                cluster = LocalCluster(n_workers=workers, threads_per_worker=1,
                                       processes=mode == "processes",
                                       dashboard_address=None)
                client = Client(cluster)
        except (OSError, TimeoutError) as exc:
            if cluster is not None:
                cluster.close()
            raise MapofError(f"cannot reach the dask scheduler {scheduler!r}: {exc}") from None
    try:
        futs = [client.submit(_run_chunk, fn, c, pure=False) for c in chunks]
        try:
            for f in as_completed(futs):
                yield f.result()
        finally:
            client.cancel(futs)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _check_tasks(tasks: Sequence[Task]) -> None:
    seen: set[str] = set()
    for i, t in enumerate(tasks):
        if not isinstance(t, dict) or not isinstance(t.get("key"), str):
            raise ParameterError(f"task {i} must be a dict with a str 'key', got {t!r:.80}")
        if t["key"] in seen:
            raise ParameterError(f"task key {t['key']!r} appears twice; keys must be unique")
        seen.add(t["key"])


def _dask_mode(dask: bool | str) -> str | None:
    if dask is False or dask is None:
        return None
    if dask is True or dask in ("local", "processes"):
        return "processes"
    if dask == "threads":
        return "threads"
    raise ParameterError(f"dask must be False, True, 'local', 'processes' or 'threads', "
                         f"got {dask!r}")


def run_tasks(
    fn: Callable[[Task], dict[str, Any]],
    tasks: Sequence[Task],
    *,
    workers: int = 1,
    scheduler: str | None = None,
    out: str | Path | None = None,
    progress: Callable[[int], None] | None = None,
    chunk: int = 1,
    dask: bool | str = False,
    pool: WorkerPool | None = None,
) -> list[dict[str, Any]]:
    """Run ``fn(task)`` for every task and return the results in task order.

    Parameters
    ----------
    fn : callable
        ``fn(task) -> dict``, a top-level (picklable) function of its task alone,
        returning a JSON-serialisable dict (numpy scalars and arrays are converted).
    tasks : sequence of dict
        JSON-serialisable dicts, each with a unique ``str`` under ``"key"``.
    workers : int, default 1
        1: run in this process. N > 1: a local pool of N spawned processes, or with
        ``dask`` a dask ``LocalCluster`` of N single-threaded workers.
    scheduler : str, optional
        Address of a running dask.distributed scheduler (``"tcp://host:8786"``); its
        workers must be able to import ``fn``'s module. Overrides ``workers``.
    out : str or Path, optional
        JSONL result store (:class:`~mapof_hybrid.runtime.store.ResultStore`): results are
        appended as they finish; a rerun with the same file and the same study skips the
        tasks already stored (resume); a file of another study is refused.
    progress : callable, optional
        ``progress(n)``: ``n`` more tasks are done (once at the start for the tasks
        found in ``out``, then as chunks finish).
    chunk : int, default 1
        Tasks sent to a worker at a time (and written to ``out`` together).
    dask : bool or str, default False
        True / ``"local"`` / ``"processes"``: a dask ``LocalCluster`` of ``workers``
        processes; ``"threads"``: of threads (no speed-up for pure-Python tasks; fast to
        start). Needs the ``distributed`` extra.
    pool : WorkerPool, optional
        With ``workers > 1`` and no dask: run on these processes (kept for the next
        call) instead of a pool started and stopped for this one.

    Returns
    -------
    list of dict
        ``results[i]`` is ``fn(tasks[i])`` after a JSON round trip (tuples become
        lists), whether computed now or read from ``out``.

    Raises
    ------
    ParameterError
        Bad tasks (no key, duplicate keys), ``workers`` or ``chunk`` < 1, or ``fn`` not
        picklable for a pool or cluster.
    MapofError
        ``out`` belongs to another study or is damaged, dask is missing or its scheduler
        unreachable, a result is not JSON-serialisable. An exception raised by ``fn``
        propagates after every result finished before it has been stored.

    Examples
    --------
    >>> from mapof_hybrid.runtime import run_tasks
    >>> run_tasks(dict, [{"key": "a", "x": 1}, {"key": "b", "x": 2}])
    [{'key': 'a', 'x': 1}, {'key': 'b', 'x': 2}]
    """
    for name, v in (("workers", workers), ("chunk", chunk)):
        if not isinstance(v, int) or isinstance(v, bool) or v < 1:
            raise ParameterError(f"{name} must be an integer >= 1, got {v!r}")
    if scheduler is not None and not (isinstance(scheduler, str) and scheduler):
        raise ParameterError(f"scheduler must be an address such as 'tcp://host:8786', "
                             f"got {scheduler!r}")
    mode = _dask_mode(dask)
    tasks = list(tasks)
    _check_tasks(tasks)
    done: dict[str, Any] = {}
    store: ResultStore | None = None
    if out is not None:
        store = ResultStore(out, study_fingerprint(fn, tasks), (t["key"] for t in tasks),
                            fn_name(fn))
        done = store.open()
    try:
        if progress is not None and done:
            progress(len(done))
        todo = [t for t in tasks if t["key"] not in done]
        chunks = [todo[i:i + chunk] for i in range(0, len(todo), chunk)]
        remote = scheduler is not None or mode is not None or workers > 1
        if chunks and remote:
            try:
                pickle.dumps(fn)
            except (pickle.PicklingError, AttributeError, TypeError) as exc:
                raise ParameterError(f"{fn_name(fn)} cannot be sent to worker processes "
                                     f"(define it at module top level): {exc}") from None
        if not chunks:
            batches: Iterator[Pairs] = iter(())
        elif scheduler is not None or mode is not None:
            batches = _dask(fn, chunks, workers, scheduler, mode or "processes")
        elif workers > 1 and pool is not None:
            batches = _on(pool.executor(), fn, chunks)
        elif workers > 1 and len(chunks) > 1:
            batches = _pool(fn, chunks, workers)
        else:
            batches = _in_process(fn, chunks)
        try:
            for pairs in batches:
                if store is not None:
                    store.write(pairs)
                done.update(pairs)
                if progress is not None:
                    progress(len(pairs))
        finally:
            close = getattr(batches, "close", None)
            if close is not None:
                close()
    finally:
        if store is not None:
            store.close()
    return [done[t["key"]] for t in tasks]


def progress_lines(say: Callable[[str], None], line: Callable[[int], str],
                   every: int = 256) -> Callable[[int], None]:
    """A ``progress`` callback of :func:`run_tasks` or of ``safety.region.certify_region``
    (``n`` more tasks done) that says ``line(total)`` each time the total passes a
    multiple of ``every``: a long map prints a line every few hundred boxes, not one per
    box."""
    done = [0]

    def advance(n: int) -> None:
        before, done[0] = done[0], done[0] + int(n)
        if done[0] // every > before // every:
            say(line(done[0]))

    return advance
