"""CBF filters: the affine row is the ECBF condition (checked on the exact polynomial
h(t) of the double integrator), the closed form agrees with cvxpy + Clarabel, the
infeasible policy flags and returns the stated minimiser, and the continuous-time
filter keeps h >= 0 (the ECBF theorem)."""

import math

import numpy as np
import pytest

from mapof_hybrid.baselines import (
    Cbf,
    CbfQp,
    cbf_constraints,
    cbf_filter,
    project_halfplane,
    qp_solve_cvxpy,
    simulate_continuous,
    simulate_zoh,
)
from mapof_hybrid.errors import ParameterError
from mapof_hybrid.model import paper
from mapof_hybrid.model.params import Scenario

a1, a2, R = 1.3, 2.9, 3.0


def test_row_is_the_ecbf_condition_on_the_exact_flow():
    rng = np.random.default_rng(0)
    for _ in range(20):
        xi, v, u, z = rng.normal(0, 5, 2), rng.normal(0, 3, 2), rng.normal(0, 4, 2), rng.normal(
            0, 5, 2)
        # h(t) = ||xi + v t + u t^2/2 - zeta||^2 - r^2, a polynomial: derivatives at 0
        px = np.polynomial.Polynomial([xi[0] - z[0], v[0], u[0] / 2])
        py = np.polynomial.Polynomial([xi[1] - z[1], v[1], u[1] / 2])
        h = px**2 + py**2 - R**2
        lhs = h.deriv(2)(0) + (a1 + a2) * h.deriv(1)(0) + a1 * a2 * h(0)
        A, b = cbf_constraints(xi, v, [z], R, a1, a2)
        d = np.hypot(*(xi - z))
        assert A[0] @ u - b[0] == pytest.approx(lhs / (2 * d), rel=1e-9, abs=1e-9)


def test_sensing_radius_drops_far_obstacles():
    A, b = cbf_constraints([0, 0], [0, 0], [[1, 0], [10, 0]], R, a1, a2, sense=5.0)
    assert A.shape == (1, 2)


def test_single_constraint_is_the_halfplane_projection():
    rng = np.random.default_rng(2)
    for _ in range(20):
        un, a, b = rng.normal(size=2), rng.normal(size=2), rng.normal()
        u, act, flag = cbf_filter(un, a[None, :] / np.hypot(*a), [b / np.hypot(*a)])
        np.testing.assert_allclose(u, project_halfplane(un, a, b), atol=1e-12)
        assert not flag and (act == (0,)) == (a @ un < b)


def test_closed_form_agrees_with_cvxpy_qp():
    pytest.importorskip("cvxpy")
    rng = np.random.default_rng(3)
    checked = 0
    for _ in range(25):
        m = int(rng.integers(1, 4))
        A = rng.normal(size=(m, 2))
        A /= np.hypot(*A.T)[:, None]
        b = rng.normal(size=m)
        un = rng.normal(0, 3, size=2)
        u, _, flag = cbf_filter(un, A, b)
        if flag:
            continue
        uq, s = qp_solve_cvxpy(un, A, b)
        assert np.max(s) < 1e-6
        np.testing.assert_allclose(u, uq, atol=1e-5)
        checked += 1
    assert checked >= 18


def test_infeasible_closed_form_is_flagged_and_minimises_the_penalty():
    # rows u_x >= 2 and -u_x >= 1 have no common point; u_nom = 0, weight W:
    # minimise u^2 + W (2 - u)^2 + W (1 + u)^2 -> u = 2 W / (2 + 4 W)
    W = 1e6
    u, act, flag = cbf_filter([0.0, 0.0], [[1.0, 0.0], [-1.0, 0.0]], [2.0, 1.0], W=W)
    assert flag and act == (0, 1)
    assert u[0] == pytest.approx(2 * W / (2 + 4 * W), rel=1e-12)
    assert u[1] == 0.0


def test_qp_infeasible_with_the_box_is_flagged_never_silent():
    pytest.importorskip("cvxpy")
    # the row u_x >= 5 against the box |u| <= 1: slack 4, u_x at the bound
    u, s = qp_solve_cvxpy([0.0, 0.3], [[1.0, 0.0]], [5.0], u_max=1.0)
    assert u[0] == pytest.approx(1.0, abs=1e-6) and s[0] == pytest.approx(4.0, abs=1e-5)
    assert u[1] == pytest.approx(0.3, abs=1e-6)
    c = CbfQp(k_eta=1.0, k_d=1.0, r=1.0, a_1=10.0, a_2=10.0, u_max=1.0)
    # 1.01 m from the obstacle, towards it at 5 m/s: the row asks u_x >= 74 m/s^2
    _, _, flag, _ = c.step(None, 0.0, np.array([1.01, 0.0]), np.array([-5.0, 0.0]),
                           np.array([-10.0, 0.0]), np.array([[0.0, 0.0]]))
    assert flag


def test_qp_shortcut_is_exact():
    pytest.importorskip("cvxpy")
    sc = Scenario(start=(0.0, 0.0), target=(30.0, 1.0), obstacles=((12.0, 0.0),))
    c = CbfQp.matched(paper.GAINS, paper.GEOMETRY)
    from dataclasses import replace
    r1 = simulate_zoh(sc, c, horizon=1.5)
    r2 = simulate_zoh(sc, replace(c, shortcut=False), horizon=1.5)
    np.testing.assert_allclose(r1.u, r2.u, atol=1e-4)
    np.testing.assert_allclose(r1.xi, r2.xi, atol=1e-6)


def test_matched_rule():
    c = Cbf.matched(paper.GAINS, paper.GEOMETRY)
    assert c.a_1 + c.a_2 == pytest.approx(paper.GAINS.k_d, rel=1e-12)
    assert c.a_1 * c.a_2 == pytest.approx(paper.GAINS.k_eta, rel=1e-12)
    assert c.r == paper.GEOMETRY.r_m and c.sense == math.inf
    q = CbfQp.matched(paper.GAINS, paper.GEOMETRY)
    assert q.u_max == paper.GAINS.k_zeta * paper.GEOMETRY.r_m


def test_continuous_filter_keeps_h_nonnegative():
    # the ECBF theorem: h(0) >= 0 and h'(0) + a_1 h(0) >= 0 (start at rest) => h >= 0
    c = Cbf.matched(paper.GAINS, paper.GEOMETRY)
    m = simulate_continuous(paper.SCENARIO_1, c, horizon=20.0, rtol=1e-9, atol=1e-9)
    assert m.reached
    assert m.clearance >= c.r - 1e-6


def test_head_on_cbf_stalls_on_the_barrier():
    # head on, the filtered control can only vanish where h = 0 with zero velocity
    sc = Scenario(start=(0.0, 0.0), target=(30.0, 0.0), obstacles=((10.0, 0.0),))
    run = simulate_zoh(sc, Cbf.matched(paper.GAINS, paper.GEOMETRY), horizon=30.0)
    assert run.termination == "deadlock"
    assert np.hypot(*(run.xi[-1] - [10.0, 0.0])) == pytest.approx(paper.GEOMETRY.r_m, abs=5e-3)


def test_bad_input():
    with pytest.raises(ParameterError, match="a_1"):
        Cbf(k_eta=1.0, k_d=1.0, r=1.0, a_1=0.0, a_2=1.0)
    with pytest.raises(ParameterError, match="rows"):
        cbf_filter([0, 0], [[1, 0]], [1.0, 2.0])
    with pytest.raises(ParameterError, match="non-zero"):
        project_halfplane([0, 0], [0, 0], 1.0)
    with pytest.raises(ParameterError, match="on an obstacle"):
        cbf_constraints([1, 1], [0, 0], [[1, 1]], 1.0, 1.0, 1.0)
    from mapof_hybrid.model.params import Gains
    with pytest.raises(ParameterError, match="complex"):
        Cbf.matched(Gains(k_eta=10.0, k_zeta=1.0, k_d=1.0, k_g=1.0), paper.GEOMETRY)
