"""Zero-order-hold runs: the exact ZOH clearance against dense sampling of the exact
piecewise-polynomial path, the target time on the quartic target test, path length,
noise reproducibility and input checks."""

import numpy as np
import pytest

from mapof_hybrid.baselines import Apf, Cbf, simulate_zoh, zoh_clearance
from mapof_hybrid.errors import ParameterError
from mapof_hybrid.model import paper

APF = Apf.matched(paper.GAINS, paper.GEOMETRY)


@pytest.fixture(scope="module")
def run():
    return simulate_zoh(paper.SCENARIO_2.with_start((-5.0, 2.0)), APF, rate=50.0)


def _dense(run, n=40):
    ts = np.concatenate([np.linspace(a, b, n, endpoint=False)
                         for a, b in zip(run.t[:-1], run.t[1:], strict=True)] + [[run.t_end]])
    return ts, np.array([run.state(t)[0] for t in ts])


def test_clearance_is_exact_against_dense_sampling(run):
    ts, xy = _dense(run)
    for (d, tm), z in zip(run.clearance(), paper.SCENARIO_2.zetas, strict=True):
        dense = np.hypot(*(xy - z).T)
        assert d <= dense.min() + 1e-12  # a true minimum is never above a sample
        assert d == pytest.approx(dense.min(), abs=1e-5)  # sampled at dt/40
        assert np.hypot(*(run.state(tm)[0] - z)) == pytest.approx(d, abs=1e-12)


def test_state_is_the_exact_double_integrator(run):
    k = 17
    tau = 0.3 / run.rate
    xi, v = run.state(run.t[k] + tau)
    np.testing.assert_allclose(xi, run.xi[k] + run.v[k] * tau + 0.5 * run.u[k] * tau**2)
    np.testing.assert_allclose(run.xi[k + 1], run.state(run.t[k + 1])[0], atol=1e-12)


def test_target_time_solves_the_target_test(run):
    assert run.termination == "target_reached"
    xi, v = run.state(run.time_to_target)
    g = np.sum((xi - paper.SCENARIO_2.eta) ** 2) / 0.05**2 + np.sum(v**2) / 0.05**2
    assert g == pytest.approx(1.0, abs=1e-7)


def test_path_length_against_dense_polyline(run):
    _, xy = _dense(run, 50)
    assert run.path_length() == pytest.approx(np.sum(np.hypot(*np.diff(xy, axis=0).T)),
                                              rel=1e-6)


def test_noise_is_reproducible_and_needs_an_rng():
    sc = paper.SCENARIO_1
    c = Cbf.matched(paper.GAINS, paper.GEOMETRY)
    a = simulate_zoh(sc, c, noise=0.1, rng=np.random.default_rng(5), horizon=3.0)
    b = simulate_zoh(sc, c, noise=0.1, rng=np.random.default_rng(5), horizon=3.0)
    np.testing.assert_array_equal(a.xi, b.xi)
    c0 = simulate_zoh(sc, c, horizon=3.0)
    assert np.max(np.abs(a.u - c0.u[: len(a.u)])) > 0.1  # the noise reaches the control
    with pytest.raises(ParameterError, match="rng"):
        simulate_zoh(sc, c, noise=0.1)


def test_bad_input():
    for kw, msg in (({"rate": 0.0}, "rate"), ({"horizon": -1.0}, "horizon"),
                    ({"noise": -0.1}, "noise")):
        with pytest.raises(ParameterError, match=msg):
            simulate_zoh(paper.SCENARIO_1, APF, **kw)
    r = simulate_zoh(paper.SCENARIO_1, APF, horizon=0.5)
    with pytest.raises(ParameterError, match="t must lie"):
        r.state(1.0)


def test_zoh_clearance_example_without_controls():
    d, t = zoh_clearance(np.array([0.0]), np.array([[3.0, 4.0]]), np.zeros((1, 2)),
                         np.zeros((0, 2)), [0.0, 0.0])
    assert (d, t) == (5.0, 0.0)
