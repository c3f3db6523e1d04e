"""Forces and control (Eq. 8, 12), vectorised."""

import numpy as np
import pytest

from mapof_hybrid import ParameterError, paper
from mapof_hybrid.model.forces import control, force

K = paper.GAINS
ETA, ZETA = np.array([18.0, -1.0]), np.array([6.0, 0.0])
G1, G2 = np.array([1.0, 2.0]), np.array([3.0, -4.0])


@pytest.mark.parametrize(
    "mode, expected",
    [
        (1, lambda x: K.k_eta * (ETA - x)),
        (2, lambda x: K.k_g * (G1 - x)),
        (3, lambda x: K.k_g * (G2 - x)),
        (4, lambda x: -K.k_zeta * (ZETA - x)),
    ],
)
def test_each_force_is_eq8(mode, expected):
    x = np.array([0.5, -0.25])
    np.testing.assert_allclose(force(mode, x, K, ETA, ZETA, G1, G2), expected(x))


def test_vectorised_modes_and_positions():
    rng = np.random.default_rng(0)
    xs = rng.normal(size=(7, 2))
    modes = rng.integers(1, 5, size=7)
    out = force(modes, xs, K, ETA, ZETA, G1, G2)
    for i in range(7):
        np.testing.assert_allclose(out[i], force(int(modes[i]), xs[i], K, ETA, ZETA, G1, G2))


def test_control_adds_damping():
    x, v = np.array([1.0, 1.0]), np.array([2.0, -1.0])
    np.testing.assert_allclose(
        control(1, x, v, K, ETA, ZETA, G1, G2), K.k_eta * (ETA - x) - K.k_d * v
    )


def test_force_bad_mode():
    with pytest.raises(ParameterError, match="mode must be in 1..4"):
        force(5, [0, 0], K, ETA, ZETA, G1, G2)
    with pytest.raises(ParameterError, match="shape"):
        force(1, [0, 0, 0], K, ETA, ZETA, G1, G2)
