"""Resumable JSONL store of a region map: one header line, then one line per finished box.

::

    {"mapof_hybrid_region": 1, "fingerprint": "<sha256>", "method": "set"}
    {"key": "bound [x,y,vx,vy]-[x,y,vx,vy]", "result": {...}}
    ...

The keys are not known in advance (the driver splits adaptively), so this is a
:class:`~mapof_hybrid.runtime.store.JsonlStore` with an open key set, not a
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
from pathlib import Path
from typing import Any

from ..runtime.store import JsonlStore

__all__ = ["RegionStore", "fingerprint"]

FORMAT_VERSION = 1


def fingerprint(obj: Any) -> str:
    """SHA-256 of ``obj``'s canonical JSON."""
    text = json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()


class RegionStore(JsonlStore):
    """Append-only store of one region map (module docstring); use as a context manager.

    Parameters
    ----------
    path : str or Path
    fp : str
        :func:`fingerprint` of the problem.
    method : str
        Leaf method, written in the header for the reader.
    """

    TAG = "mapof_hybrid_region"
    WHAT = "region map"

    def __init__(self, path: str | Path, fp: str, method: str) -> None:
        super().__init__(path, fp)
        self.method = method

    def _header(self) -> dict[str, Any]:
        return {self.TAG: FORMAT_VERSION, "fingerprint": self.fingerprint,
                "method": self.method}

    def _other(self, head: dict[str, Any]) -> str:
        return (f"another region map (method {head.get('method')}, fingerprint "
                f"{str(head.get('fingerprint'))[:12]}...) than this one ({self.method}, "
                f"{self.fingerprint[:12]}...): other region, scenario, gains, rules or method")
