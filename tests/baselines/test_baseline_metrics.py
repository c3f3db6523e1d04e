"""Run metrics: the exact-simulator metrics against the trajectory's own facts, the
continuous (solve_ivp) runs against high-rate ZOH runs, registry and stall-test input."""

import numpy as np
import pytest

from mapof_hybrid.baselines import (
    Apf,
    StallTest,
    exact_metrics,
    make_controller,
    run_controller,
    simulate_continuous,
    simulate_zoh,
)
from mapof_hybrid.errors import ParameterError
from mapof_hybrid.model import paper
from mapof_hybrid.sim.exact import simulate


def test_exact_metrics_on_scenario_1():
    tr = simulate(paper.SCENARIO_1, paper.GAINS, paper.GEOMETRY, paper.DWELL)
    m = exact_metrics(tr)
    assert m.reached and m.time_to_target == tr.time_to_target
    assert m.switches == tr.switches == 2
    assert m.clearance == pytest.approx(tr.min_distance[0][0], abs=1e-9)
    straight = np.hypot(*(paper.SCENARIO_1.eta - paper.SCENARIO_1.xi0))
    assert straight < m.path_length < 1.5 * straight
    ts, xy = tr.sample(0.001)
    assert m.path_length == pytest.approx(np.sum(np.hypot(*np.diff(xy, axis=0).T)), rel=1e-4)
    assert not m.collision and not m.deadlock and m.control_tv > 0


def test_continuous_apf_agrees_with_fast_zoh():
    apf = Apf.matched(paper.GAINS, paper.GEOMETRY)
    mc = simulate_continuous(paper.SCENARIO_1, apf, horizon=20.0, rtol=1e-9, atol=1e-9)
    mz = simulate_zoh(paper.SCENARIO_1, apf, rate=1000.0, horizon=20.0).metrics()
    assert mc.reached and mz.reached
    assert mc.clearance == pytest.approx(mz.clearance, abs=5e-3)
    assert mc.time_to_target == pytest.approx(mz.time_to_target, abs=5e-3)
    assert mc.path_length == pytest.approx(mz.path_length, rel=1e-3)


def test_registry_and_inputs():
    with pytest.raises(ParameterError, match="unknown controller"):
        make_controller("pid", paper.GAINS, paper.GEOMETRY, paper.DWELL)
    with pytest.raises(ParameterError, match="mapof-zoh"):
        run_controller("mapof", paper.SCENARIO_1, paper.GAINS, paper.GEOMETRY, paper.DWELL,
                       noise=0.1, rng=np.random.default_rng(0))
    with pytest.raises(ParameterError, match="memory"):
        simulate_continuous(paper.SCENARIO_1,
                            make_controller("mapof-zoh", paper.GAINS, paper.GEOMETRY,
                                            paper.DWELL))
    with pytest.raises(ParameterError, match="window"):
        StallTest(window=0.0)
    assert not StallTest().stalled(np.zeros(0), np.zeros((0, 2)), 10.0)
    assert StallTest().stalled(np.zeros(3), np.zeros((3, 2)), 10.0)
    assert not StallTest().stalled(np.zeros(3), np.zeros((3, 2)), 0.5)  # at the target
