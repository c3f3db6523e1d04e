"""Resumable JSONL result store: one header line, then one line per finished task.

A study's results are appended to a JSON-lines file as they arrive::

    {"mapof_hybrid_study": 1, "fingerprint": "<sha256>", "tasks": 40, "fn": "pkg.mod.fn"}
    {"key": "k_eta=3.77 k_zeta=20", "result": {...}}
    ...

The header's fingerprint hashes the task function's name and the full task list, so a
rerun with the same file resumes exactly that study, and a file that belongs to another
study (other grid, other parameters, other function) is refused with an error instead of
being silently mixed. Each batch of lines is flushed and ``fsync``-ed before the study
moves on, so a kill (even SIGKILL) loses at most the tasks still running; the only
damage a kill can do to the file is a last line without its newline, which
:meth:`ResultStore.open` detects and cuts off. While a study writes to the file it holds
an exclusive ``flock`` on it (POSIX), so two runs cannot interleave their lines.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import IO, Any, TypeVar

import numpy as np

from ..errors import MapofError

__all__ = ["FORMAT_VERSION", "JsonlStore", "ResultStore", "study_fingerprint", "to_json_value"]

_S = TypeVar("_S", bound="JsonlStore")

#: Version of the line format, written in the header.
FORMAT_VERSION = 1


def _default(obj: Any) -> Any:
    """``json.dumps`` fallback for numpy scalars and arrays."""
    if isinstance(obj, np.integer | np.bool_):
        return obj.item()
    if isinstance(obj, np.floating):
        return float(obj)
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"{type(obj).__name__} is not JSON-serialisable")


def _dumps(obj: Any, **kw: Any) -> str:
    return json.dumps(obj, default=_default, allow_nan=True, **kw)


def to_json_value(obj: Any, what: str = "value") -> Any:
    """``obj`` after a JSON round trip (tuples become lists, numpy scalars floats/ints).

    Results are always returned in this form, whether they were just computed or read
    back from a store, so a resumed study returns exactly what an uninterrupted one does.
    ``inf`` and ``nan`` survive (Python's JSON extension).

    Raises
    ------
    MapofError
        ``obj`` is not JSON-serialisable (``what`` names it in the message).
    """
    try:
        return json.loads(_dumps(obj))
    except (TypeError, ValueError) as exc:
        raise MapofError(f"{what} is not JSON-serialisable: {exc}") from None


def fn_name(fn: Callable[..., Any]) -> str:
    """``module.qualname`` of a task function."""
    return f"{getattr(fn, '__module__', '?')}.{getattr(fn, '__qualname__', repr(fn))}"


def study_fingerprint(fn: Callable[..., Any], tasks: Sequence[dict[str, Any]]) -> str:
    """SHA-256 of the task function's name and the task list (order and content).

    Raises
    ------
    MapofError
        A task is not JSON-serialisable.
    """
    try:
        text = _dumps({"fn": fn_name(fn), "tasks": list(tasks)}, sort_keys=True,
                      separators=(",", ":"))
    except (TypeError, ValueError) as exc:
        raise MapofError(f"tasks must be JSON-serialisable dicts: {exc}") from None
    return hashlib.sha256(text.encode()).hexdigest()


class JsonlStore:
    """An append-only JSONL file: a header line, then ``{"key", "result"}`` lines; held
    with an exclusive lock while open (use as a context manager).

    The common part of :class:`ResultStore` (a study's fixed task list) and the region
    map's store (``safety.region_store``: keys found as the map is refined). A subclass
    names its header's tag (:attr:`TAG`) and what it holds (:attr:`WHAT`, for the
    messages), writes its header, describes a header of another problem (the fingerprint
    in the header, :attr:`fingerprint`, is compared here) and checks each record.
    """

    #: The header's first key (the file's kind).
    TAG = "mapof_hybrid_jsonl"
    #: What the file holds, for messages ("study", "region map").
    WHAT = "store"

    def __init__(self, path: str | Path, fingerprint: str) -> None:
        self.path = Path(path)
        self.fingerprint = fingerprint
        self._fh: IO[bytes] | None = None

    # ------------------------------------------------------------------ subclass hooks
    def _header(self) -> dict[str, Any]:
        """The header line (``TAG`` first, with ``"fingerprint"``)."""
        raise NotImplementedError

    def _other(self, head: dict[str, Any]) -> str:
        """What ``head``'s file holds and how it differs from this one, for the message."""
        raise NotImplementedError

    def _check_record(self, line_no: int, key: str, done: dict[str, Any]) -> None:
        """Raise :class:`MapofError` if ``key`` may not be stored (``done``: so far)."""

    # ------------------------------------------------------------------ reading
    def _not_ours(self) -> MapofError:
        return MapofError(f"{self.path} is not a mapof_hybrid {self.WHAT} file (its first "
                          "line is not its header); choose another --out file")

    def _parse(self, data: bytes) -> tuple[dict[str, Any], int]:
        """Stored results and the byte length of the intact part of ``data``."""
        end = data.rfind(b"\n") + 1  # a kill can only tear the last line
        lines = data[:end].split(b"\n")[:-1]
        if not lines:
            return {}, 0
        try:
            head = json.loads(lines[0])
        except ValueError:
            head = None
        if not isinstance(head, dict) or self.TAG not in head:
            raise self._not_ours()
        if head.get("fingerprint") != self.fingerprint:
            raise MapofError(f"{self.path} holds {self._other(head)}; use another --out file, "
                             "or delete it to start over")
        done: dict[str, Any] = {}
        for i, line in enumerate(lines[1:], start=2):
            try:
                rec = json.loads(line)
                key, result = rec["key"], rec["result"]
            except (ValueError, KeyError, TypeError):
                raise MapofError(f"{self.path}, line {i}: not a result record "
                                 f"({line[:60]!r}...); the file is damaged") from None
            self._check_record(i, key, done)
            done[key] = result
        return done, end

    def open(self) -> dict[str, Any]:
        """Lock the file, drop a torn last line, return the results already stored.

        Returns
        -------
        dict
            key -> result for every record already in the file.

        Raises
        ------
        MapofError
            The file belongs to another study or map, is damaged, or another run holds it.
        """
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fh = open(self.path, "a+b")  # noqa: SIM115 - held open until close()
        try:
            lock_file(fh, self.path, self.WHAT)
            fh.seek(0)
            data = fh.read()
            done, end = self._parse(data)
            if end == 0 and data and not data.startswith(b'{"' + self.TAG.encode() + b'"'):
                raise self._not_ours()
            if end < len(data):  # torn last line of a killed run, or a torn header
                fh.truncate(end)
            if end == 0:
                fh.truncate(0)
                fh.write((_dumps(self._header()) + "\n").encode())
                sync_file(fh)
        except BaseException:
            fh.close()
            raise
        self._fh = fh
        return done

    # ------------------------------------------------------------------ writing
    def write(self, records: Sequence[tuple[str, Any]]) -> None:
        """Append ``(key, result)`` records, one line each, then flush and fsync once."""
        if self._fh is None:
            raise MapofError(f"{type(self).__name__}.write before open()")
        if not records:
            return
        text = "".join(_dumps({"key": k, "result": r}) + "\n" for k, r in records)
        self._fh.seek(0, os.SEEK_END)
        self._fh.write(text.encode())
        sync_file(self._fh)

    def close(self) -> None:
        """Release the lock and close the file (idempotent)."""
        if self._fh is not None:
            self._fh.close()
            self._fh = None

    def __enter__(self: _S) -> _S:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class ResultStore(JsonlStore):
    """Append-only JSONL store of one study (see the module docstring for the format).

    Parameters
    ----------
    path : str or Path
        The ``.jsonl`` file; created (with its parent folders) if missing.
    fingerprint : str
        :func:`study_fingerprint` of the study.
    keys : iterable of str
        The study's task keys (a stored key outside them is an error).
    fn : str
        Name of the task function, for the header and the error messages.
    """

    TAG = "mapof_hybrid_study"
    WHAT = "study"

    def __init__(self, path: str | Path, fingerprint: str, keys: Iterable[str],
                 fn: str = "?") -> None:
        super().__init__(path, fingerprint)
        self.keys = frozenset(keys)
        self.fn = fn

    def _header(self) -> dict[str, Any]:
        return {self.TAG: FORMAT_VERSION, "fingerprint": self.fingerprint,
                "tasks": len(self.keys), "fn": self.fn}

    def _other(self, head: dict[str, Any]) -> str:
        return (f"the results of a different study (function {head.get('fn')}, "
                f"{head.get('tasks')} tasks, fingerprint "
                f"{str(head.get('fingerprint'))[:12]}...) than this one ({self.fn}, "
                f"{len(self.keys)} tasks, {self.fingerprint[:12]}...): other tasks or "
                "parameters")

    def _check_record(self, line_no: int, key: str, done: dict[str, Any]) -> None:
        if key not in self.keys:
            raise MapofError(f"{self.path}, line {line_no}: key {key!r} is not a task of "
                             "this study")
        if key in done:
            raise MapofError(f"{self.path}, line {line_no}: key {key!r} stored twice; the "
                             "file was written by two runs at once")


def sync_file(fh: IO[bytes]) -> None:
    """Flush ``fh`` and fsync it: what was written survives a kill or a power cut."""
    fh.flush()
    os.fsync(fh.fileno())


def lock_file(fh: IO[bytes], path: Path, what: str = "study") -> None:
    """Exclusive non-blocking lock on an open store (POSIX; elsewhere no lock).

    Raises
    ------
    MapofError
        Another running ``what`` holds ``path``.
    """
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX: no lock
        return
    try:
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        raise MapofError(f"{path} is in use by another running {what}; wait for it or use "
                         "another --out file") from None
