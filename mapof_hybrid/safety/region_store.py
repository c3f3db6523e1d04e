"""Resumable JSONL store of a region map: one header line, then one line per finished box.

::

    {"mapof_hybrid_region": 1, "fingerprint": "<sha256>", "method": "set"}
    {"key": "bound [x,y,vx,vy]-[x,y,vx,vy]", "result": {...}}
    ...

The keys are not known in advance (the driver splits adaptively), so this is not a
:class:`~mapof_hybrid.runtime.store.ResultStore`; the driver runs each round of boxes
with :func:`~mapof_hybrid.runtime.run_tasks` on a per-round partial file (a
``ResultStore``, so a kill within a round loses only the boxes still running) and moves
the round's results here when it ends. The fingerprint hashes the problem (scenario,
gains, rules, radius, method, region), not the budget: a rerun with a larger
``max_boxes`` reuses every box already decided. A box's result depends on its key
alone, so a rerun gives the same map as an uninterrupted run.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import IO, Any

from ..errors import MapofError
from ..runtime.store import lock_file, sync_file

__all__ = ["RegionStore", "fingerprint"]

FORMAT_VERSION = 1


def fingerprint(obj: Any) -> str:
    """SHA-256 of ``obj``'s canonical JSON."""
    text = json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()


class RegionStore:
    """Append-only store of one region map (module docstring); use as a context manager.

    Parameters
    ----------
    path : str or Path
    fp : str
        :func:`fingerprint` of the problem.
    method : str
        Leaf method, written in the header for the reader.
    """

    def __init__(self, path: str | Path, fp: str, method: str) -> None:
        self.path = Path(path)
        self.fp = fp
        self.method = method
        self._fh: IO[bytes] | None = None

    def open(self) -> dict[str, Any]:
        """Lock the file, drop a torn last line, return the stored results by key.

        Raises
        ------
        MapofError
            Another problem's file, a damaged file, or a file in use by another run.
        """
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fh = open(self.path, "a+b")  # noqa: SIM115 - held open until close()
        try:
            lock_file(fh, self.path, "region map")
            fh.seek(0)
            data = fh.read()
            end = data.rfind(b"\n") + 1
            lines = data[:end].split(b"\n")[:-1]
            done: dict[str, Any] = {}
            if lines:
                try:
                    head = json.loads(lines[0])
                except ValueError:
                    head = None
                if not isinstance(head, dict) or "mapof_hybrid_region" not in head:
                    raise MapofError(f"{self.path} is not a region-map file (its first line is "
                                     "not a region header); choose another --out file")
                if head.get("fingerprint") != self.fp:
                    raise MapofError(
                        f"{self.path} holds another region map (method {head.get('method')}, "
                        f"fingerprint {str(head.get('fingerprint'))[:12]}...) than this one "
                        f"({self.method}, {self.fp[:12]}...): other region, scenario, gains, "
                        "rules or method; use another --out file, or delete it to start over")
                for i, line in enumerate(lines[1:], start=2):
                    try:
                        rec = json.loads(line)
                        done[rec["key"]] = rec["result"]
                    except (ValueError, KeyError, TypeError):
                        raise MapofError(f"{self.path}, line {i}: not a box record "
                                         f"({line[:60]!r}...); the file is damaged") from None
            elif data:
                raise MapofError(f"{self.path} exists and is not a region-map file; choose "
                                 "another --out file")
            if end < len(data):
                fh.truncate(end)
            if not lines:
                fh.truncate(0)
                head = {"mapof_hybrid_region": FORMAT_VERSION, "fingerprint": self.fp,
                        "method": self.method}
                fh.write((json.dumps(head) + "\n").encode())
                sync_file(fh)
        except BaseException:
            fh.close()
            raise
        self._fh = fh
        return done

    def write(self, records: Sequence[tuple[str, Any]]) -> None:
        """Append ``(key, result)`` records, then flush and fsync once."""
        if self._fh is None:
            raise MapofError("RegionStore.write before open()")
        if records:
            text = "".join(json.dumps({"key": k, "result": r}, allow_nan=True) + "\n"
                           for k, r in records)
            self._fh.seek(0, os.SEEK_END)
            self._fh.write(text.encode())
            sync_file(self._fh)

    def close(self) -> None:
        """Release the lock and close the file (idempotent)."""
        if self._fh is not None:
            self._fh.close()
            self._fh = None

    def __enter__(self) -> RegionStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
