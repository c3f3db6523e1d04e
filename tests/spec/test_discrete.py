"""Discrete-time robustness on hand-made sampled traces (values computed by hand)."""

import math

import numpy as np
import pytest

from mapof_hybrid.errors import ParameterError
from mapof_hybrid.spec import SampledTrace, sampled_robustness, trace_from_arrays

T = np.arange(6.0)  # 0..5 s
X = np.array([0.0, 1.0, 3.0, 2.0, 5.0, 4.0])


def _tr(mode=(1, 1, 2, 2, 1, 4)):
    xi = np.column_stack([X, np.zeros(6)])
    return trace_from_arrays(T, xi, np.ones((6, 2)), obstacles=[[10.0, 0.0]],
                             target=[5.0, 0.0], discrete={"mode": list(mode)})


@pytest.mark.parametrize("text, expect", [
    ("x >= 0.5", -0.5),
    ("G (x >= -1)", 1.0),                  # min x = 0
    ("G[1, 3] (x >= 0.5)", 0.5),           # min(1, 3, 2) - 0.5
    ("F[1, 3] (x >= 0.5)", 2.5),           # max(1, 3, 2) - 0.5
    ("F[4.5, 10] (x <= 1)", -3.0),         # sample 5 only: 1 - 4
    ("G[6, 7] (x >= 100)", math.inf),      # empty window: vacuous
    ("F[6, 7] (x >= 100)", -math.inf),
    ("G (mode == 4 -> x >= 4.5)", -0.5),   # only sample 5 is in mode 4
    ("(mode <= 2) U[0, 5] (x >= 4.5)", 0.5),   # x(4) = 5 while modes 1, 2 held
    ("(x >= 0.5) U[0, 5] (x >= 4.5)", -0.5),   # lhs fails at t = 0 (0 - 0.5)
    ("G (dist_obstacle >= 5)", 0.0),       # min over samples 10 - 5
    ("F (dist_target <= 0)", 0.0),
    ("not G (x <= 4)", 1.0),
])
def test_values_by_hand(text, expect):
    assert sampled_robustness(text, _tr()) == pytest.approx(expect)


def test_robustness_at_a_later_sample():
    assert sampled_robustness("G[0, 1] (x >= 0)", _tr(), t=2.0) == pytest.approx(2.0)


def test_bad_input():
    with pytest.raises(ParameterError, match="not a sample time"):
        sampled_robustness("x > 0", _tr(), t=0.5)
    with pytest.raises(ParameterError, match="no signal 'zone'"):
        sampled_robustness("zone == 1", _tr())
    with pytest.raises(ParameterError, match="strictly"):
        SampledTrace(np.array([0.0, 0.0]), {}, {})
    with pytest.raises(ParameterError, match="shape"):
        trace_from_arrays(T, np.zeros((5, 2)), np.zeros((6, 2)))


def test_a_zoh_baseline_run_in_discrete_time():
    # sampled-data runs get the discrete semantics: the clearance requirement is the
    # smallest sampled distance minus mu (computed here straight from the run's arrays)
    from mapof_hybrid import paper
    from mapof_hybrid.baselines.apf import Apf
    from mapof_hybrid.baselines.zoh import simulate_zoh

    run = simulate_zoh(paper.SCENARIO_1, Apf.matched(paper.GAINS, paper.GEOMETRY), rate=50.0,
                       horizon=10.0)
    tr = trace_from_arrays(run.t, run.xi, run.v, obstacles=paper.SCENARIO_1.obstacles,
                           target=paper.SCENARIO_1.target)
    d = np.hypot(*(run.xi - np.asarray(paper.SCENARIO_1.obstacles[0])).T)
    assert sampled_robustness("G (dist_obstacle >= 0.05)", tr) == pytest.approx(d.min() - 0.05)
    speed = np.hypot(*run.v.T)
    assert sampled_robustness("F[0, 2] (speed >= 1)", tr) == pytest.approx(
        speed[run.t <= 2 + 1e-12].max() - 1.0)
