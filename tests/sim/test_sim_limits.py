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


def _shifted(L: float):  # type: ignore[no-untyped-def]
    from mapof_hybrid.model.params import Scenario

    return Scenario(start=(L - 5.0, 2.0), target=(L + 18.0, -1.0), obstacles=((L + 6.0, 0.0),))


def test_far_coordinates_give_the_same_run_or_a_named_error() -> None:
    ref = simulate(paper.SCENARIO_1, paper.GAINS, paper.GEOMETRY, paper.DWELL)
    # 1e9 m: positions resolved to 1.2e-7 m, still far below tol_pos = 0.05 m
    far = simulate(_shifted(1e9), paper.GAINS, paper.GEOMETRY, paper.DWELL)
    assert [int(e.to_mode) for e in far.events] == [int(e.to_mode) for e in ref.events]
    assert [e.t for e in far.events] == pytest.approx([e.t for e in ref.events], abs=1e-5)
    assert far.termination is Termination.TARGET_REACHED
    # 1e15 m: resolved to 0.125 m > tol_pos; this used to run to the horizon with other zones
    with pytest.raises(ParameterError, match="resolved only to"):
        simulate(_shifted(1e15), paper.GAINS, paper.GEOMETRY, paper.DWELL)
    # small tolerances need a small scene: 1e-9 m is fine at the paper's scale (above)
    with pytest.raises(ParameterError, match="larger tol_pos"):
        simulate(_shifted(1e6), paper.GAINS, paper.GEOMETRY, paper.DWELL, tol_pos=1e-9)
