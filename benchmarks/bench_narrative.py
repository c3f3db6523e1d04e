"""Narrative study (``mapof-hybrid narrative-study``): time of the full grid, and what
sharing runs between partitions that realise the same goals and cone saves against
the loop a user would write (one simulation per partition).

Run: ``PYTHONPATH=. python benchmarks/bench_narrative.py``. Prints wall and CPU times
and the load; the ratio is measured in one process, one after the other.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from typing import TypeVar

from mapof_hybrid.studies.narrative import narrative_grid, narrative_study, simulate_case

T = TypeVar("T")


def _timed(fn: Callable[[], T]) -> tuple[T, float, float]:
    w, c = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - w, time.process_time() - c


def main() -> None:
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    grid = narrative_grid()
    study, w, c = _timed(lambda: narrative_study(grid))
    print(f"full grid: {len(grid)} partitions, {study.simulations} runs, {w:.1f} s wall, "
          f"{c:.1f} s CPU, {len(study.matching)} matching")
    sub = grid[::4]
    naive, wn, cn = _timed(lambda: [simulate_case(p) for p in sub])
    shared, ws, cs = _timed(lambda: narrative_study(sub))
    same = all(a.t_zone1 == b.t_zone1 and a.min_clearance == b.min_clearance
               for a, b in zip(naive, shared.cases, strict=True))
    print(f"every 4th partition ({len(sub)}): one run each {cn:.1f} s CPU ({wn:.1f} s wall); "
          f"shared ({shared.simulations} runs) {cs:.1f} s CPU ({ws:.1f} s wall); "
          f"ratio {cn / cs:.2f}x CPU; identical results: {same}")


if __name__ == "__main__":
    main()
