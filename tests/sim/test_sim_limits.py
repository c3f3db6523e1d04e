"""Long horizons and extreme options of ``simulate`` (issue 15, items 3 and 4)."""

from __future__ import annotations

import tracemalloc

from mapof_hybrid.model import paper
from mapof_hybrid.sim.exact import simulate


def _events(tr):  # type: ignore[no-untyped-def]
    return [(e.t, int(e.from_mode), int(e.to_mode)) for e in tr.events]


def test_long_horizon_costs_only_the_time_used() -> None:
    # the run ends at 8.6 s; a 1e12 s horizon used to allocate the whole search grid
    # up front (MemoryError from 1e9 s on)
    ref = simulate(paper.SCENARIO_1, paper.GAINS, paper.GEOMETRY, paper.DWELL, horizon=60.0)
    tracemalloc.start()
    try:
        long = simulate(paper.SCENARIO_1, paper.GAINS, paper.GEOMETRY, paper.DWELL,
                        horizon=1e12)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 50e6
    # the scan grid is anchored at its start, so the events do not depend on the horizon
    assert _events(long) == _events(ref)
    assert (long.termination, long.t_end) == (ref.termination, ref.t_end)
