"""Long horizons and extreme options of ``simulate`` (issue 15, items 3 and 4)."""

from __future__ import annotations

import re
import tracemalloc

import numpy as np
import pytest

from mapof_hybrid.errors import ParameterError
from mapof_hybrid.model import paper
from mapof_hybrid.sim.exact import OPTION_RANGES, Termination, simulate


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


@pytest.mark.parametrize(
    "option, value",
    [("tol_pos", 1e-200), ("tol_pos", 1e-160), ("tol_vel", 1e-200), ("tol_pos", 1e300),
     ("horizon", 1e13), ("horizon", 1e308), ("peek", 1e-300), ("peek", 1.0),
     ("rtol", 1e-300)],
)
def test_options_outside_their_range_are_named(option: str, value: float) -> None:
    # tol_pos=1e-200 used to pass validation and then divide by zero; 1e-160 ended with a
    # misleading "non-finite state"
    lo, hi, _, _ = OPTION_RANGES[option]
    rng = re.escape(f"supported range [{lo:g}, {hi:g}]")
    with pytest.raises(ParameterError, match=rf"{option} = .*{rng}"):
        simulate(paper.SCENARIO_1, paper.GAINS, paper.GEOMETRY, paper.DWELL,
                 **{option: value})


@pytest.mark.parametrize("value", ["0.05", True, 1j, None])
def test_options_must_be_real_numbers(value: object) -> None:
    with pytest.raises(ParameterError, match="tol_pos"):
        simulate(paper.SCENARIO_1, paper.GAINS, paper.GEOMETRY, paper.DWELL,
                 tol_pos=value)  # type: ignore[arg-type]


def test_smallest_supported_tolerances_still_reach_the_target() -> None:
    lo = OPTION_RANGES["tol_pos"][0]
    tr = simulate(paper.SCENARIO_1, paper.GAINS, paper.GEOMETRY, paper.DWELL,
                  tol_pos=lo, tol_vel=lo)
    assert tr.termination is Termination.TARGET_REACHED
    xi, v = tr.state(tr.t_end)
    # the event function implies both bounds (module docstring of sim.exact)
    assert np.hypot(*(xi[0] - paper.SCENARIO_1.eta)) < lo * (1 + 1e-6)
    assert np.hypot(*v[0]) < lo * (1 + 1e-6)
