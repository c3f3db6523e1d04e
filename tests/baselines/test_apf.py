"""APF (Khatib 1986): the control is minus the gradient of the stated potential, the
matched parameters follow their rule, and the head-on layout stalls at the closed-form
equilibrium (the quartic of apf_head_on_equilibrium)."""

import numpy as np
import pytest

from mapof_hybrid.baselines import Apf, apf_control, apf_head_on_equilibrium, simulate_zoh
from mapof_hybrid.errors import ParameterError
from mapof_hybrid.model import paper
from mapof_hybrid.model.params import Scenario

P = Apf.matched(paper.GAINS, paper.GEOMETRY)


def _potential(x, eta, zetas, p):
    u = 0.5 * p.k_eta * np.sum((eta - x) ** 2)
    for z in zetas:
        d = np.hypot(*(x - z))
        if d < p.d_0:
            u += 0.5 * p.k_rep * (1 / d - 1 / p.d_0) ** 2
    return u


def test_control_is_minus_gradient_of_the_potential():
    rng = np.random.default_rng(1)
    eta, zetas = np.array([20.0, 1.0]), np.array([[6.0, 0.0], [12.0, 3.0]])
    for _ in range(20):
        x = rng.uniform(-2, 18, size=2)
        if np.min(np.hypot(*(x - zetas).T)) < 1.0:
            continue
        h = 1e-6
        grad = np.array([(_potential(x + h * e, eta, zetas, P) - _potential(x - h * e, eta,
                                                                            zetas, P)) / (2 * h)
                         for e in np.eye(2)])
        v = rng.normal(size=2)
        u = apf_control(x, v, eta, zetas, P)
        np.testing.assert_allclose(u, -grad - P.k_d * v, rtol=1e-6, atol=1e-5)


def test_matched_rule_repulsion_equals_f4_at_r_m():
    # rule: |repulsion| at d = r_m equals k_zeta r_m (Eq. 8); attraction cancelled (eta = xi)
    x = np.array([paper.GEOMETRY.r_m, 0.0])
    u = apf_control(x, [0, 0], x, [[0.0, 0.0]], P)
    assert u[0] == pytest.approx(paper.GAINS.k_zeta * paper.GEOMETRY.r_m, rel=1e-12)
    assert P.d_0 == paper.GEOMETRY.r_d and P.k_eta == paper.GAINS.k_eta


def test_head_on_equilibrium_is_a_root_of_the_force_balance():
    D = 20.0
    d = apf_head_on_equilibrium(P, D)
    # attraction k_eta (D + d) against the repulsion magnitude: residual of the balance
    rep = P.k_rep * (1 / d - 1 / P.d_0) / d**2
    assert P.k_eta * (D + d) == pytest.approx(rep, rel=1e-10)
    assert 0 < d < paper.GEOMETRY.r_m  # stalls inside the security disk


def test_head_on_layout_deadlocks_at_the_equilibrium():
    sc = Scenario(start=(0.0, 0.0), target=(30.0, 0.0), obstacles=((10.0, 0.0),))
    run = simulate_zoh(sc, P, rate=100.0, horizon=30.0)
    m = run.metrics()
    assert run.termination == "deadlock" and m.deadlock and not m.reached
    d_star = apf_head_on_equilibrium(P, 20.0)
    assert np.hypot(*(run.xi[-1] - [10.0, 0.0])) == pytest.approx(d_star, abs=5e-3)
    assert m.switches == 0


def test_bad_input():
    with pytest.raises(ParameterError, match="k_rep"):
        Apf(k_eta=1.0, k_d=1.0, k_rep=-1.0, d_0=2.0)
    with pytest.raises(ParameterError, match="on an obstacle"):
        apf_control([1.0, 1.0], [0, 0], [5, 5], [[1.0, 1.0]], P)
    with pytest.raises(ParameterError, match="D"):
        apf_head_on_equilibrium(P, 0.0)
