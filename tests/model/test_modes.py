"""Switched affine modes (Eq. 16-19) checked against the forces (Eq. 8, 12), not copied.

The closed loop xi'' = F_p(xi) - k_d xi' is evaluated with mapof_hybrid.model.forces at
random states and compared with A_p x + b_p in the error coordinates of Eq. (14).
"""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from mapof_hybrid import Gains, Mode, ParameterError, paper
from mapof_hybrid.model.forces import control
from mapof_hybrid.model.modes import (
    closed_loop_modes,
    equilibrium,
    is_hurwitz,
    mode_matrices,
    mode_offsets,
    position_from_state,
    state_from_position,
    to_statespace,
)

pos = st.floats(0.1, 50.0)


@given(pos, pos, pos, pos, st.integers(0, 2**32 - 1))
def test_affine_modes_equal_closed_loop(k_eta, k_zeta, k_d, k_g, seed):
    gains = Gains(k_eta, k_zeta, k_d, k_g)
    rng = np.random.default_rng(seed)
    eta, zeta, g1, g2, xi, v = rng.normal(scale=10, size=(6, 2))
    x = state_from_position(xi, v, eta)
    modes = closed_loop_modes(gains, eta, zeta, g1, g2)
    for m, am in modes.items():
        acc = control(int(m), xi, v, gains, eta, zeta, g1, g2)
        # x' = [-(xi'), -(xi'')]
        expected = np.concatenate([-v, -acc])
        np.testing.assert_allclose(am.A @ x + am.b, expected, rtol=1e-10, atol=1e-8)


def test_kronecker_structure_and_hurwitz_paper_gains():
    A = mode_matrices(paper.GAINS)
    np.testing.assert_array_equal(
        A[Mode.ATTRACTION],
        np.kron(np.array([[0, 1], [-3.77, -4.37]]), np.eye(2)),
    )
    assert [is_hurwitz(A[m]) for m in Mode] == [True, True, True, False]
    # A_4: one positive, one negative eigenvalue (saddle): k_d^2 + 4 k_zeta > k_d^2
    ev = np.linalg.eigvals(A[Mode.REPULSION]).real
    lam = (-4.37 + np.sqrt(4.37**2 + 80.0)) / 2
    assert np.max(ev) == pytest.approx(lam)


def test_equilibria_are_target_goals_obstacle():
    eta, zeta = np.array([18.0, -1.0]), np.array([6.0, 0.0])
    g1, g2 = np.array([6.4, 4.5]), np.array([5.6, -4.5])
    modes = closed_loop_modes(paper.GAINS, eta, zeta, g1, g2)
    for m, target in [(1, eta), (2, g1), (3, g2), (4, zeta)]:
        xi, v = position_from_state(modes[Mode(m)].x_eq, eta)
        np.testing.assert_allclose(xi, target, atol=1e-12)
        np.testing.assert_allclose(v, 0.0, atol=1e-12)


def test_statespace_step_is_mode_flow():
    control = pytest.importorskip("control")
    eta, zeta = np.array([10.0, 0.0]), np.array([0.0, 0.0])
    b = mode_offsets(paper.GAINS, eta, zeta, [0, 4.5], [0, -4.5])[Mode.AVOID_1]
    A = mode_matrices(paper.GAINS)[Mode.AVOID_1]
    sys = to_statespace(A, b)
    assert isinstance(sys, control.StateSpace)
    resp = control.step_response(sys, T=np.linspace(0, 40, 200))
    final = np.asarray(resp.outputs)[:, 0, -1]
    np.testing.assert_allclose(final, equilibrium(A, b), atol=1e-3)


def test_bad_input():
    with pytest.raises(ParameterError, match="singular"):
        equilibrium(np.zeros((2, 2)), np.zeros(2))
    with pytest.raises(ParameterError, match="square"):
        equilibrium(np.zeros((2, 3)), np.zeros(2))
    with pytest.raises(ParameterError, match="eta"):
        mode_offsets(paper.GAINS, [np.nan, 0], [0, 0], [0, 0], [0, 0])
