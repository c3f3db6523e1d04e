"""Tests of mapof_hybrid.model.symbolic against sympy's matrix exponential and numeric modes."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from scipy.linalg import expm

from mapof_hybrid import paper
from mapof_hybrid.errors import ParameterError
from mapof_hybrid.model.modes import block_matrix
from mapof_hybrid.model.params import Mode
from mapof_hybrid.model.symbolic import (
    expm_companion,
    gain_values,
    k_d,
    k_eta,
    point,
    symbolic_blocks,
    symbolic_equilibria,
    symbolic_mode_matrices,
)

t = sp.Symbol("t", positive=True)


@pytest.mark.parametrize(
    "B,case",
    [
        (sp.Matrix([[0, 1], [-2, -3]]), "real"),
        (sp.Matrix([[0, 1], [-10, -1]]), "complex"),
        (sp.Matrix([[0, 1], [-4, -4]]), "repeated"),
        (sp.Matrix([[0, 1], [20, -sp.Rational(437, 100)]]), "real"),
    ],
)
def test_expm_companion_equals_sympy_exp(B, case):
    ours = expm_companion(B, t, case)
    ref = (B * t).exp()
    for tv in (sp.Rational(1, 3), sp.Integer(2)):
        diff = (ours - ref).subs(t, tv).evalf(40)
        assert max(abs(v) for v in diff) < 1e-30


def test_expm_companion_symbolic_solves_ode():
    # d/dt e^{Bt} = B e^{Bt}, e^{B 0} = I, for the symbolic mode-1 block (real case)
    B = symbolic_blocks()[Mode.ATTRACTION]
    E = expm_companion(B, t, "real")
    assert sp.simplify(E.diff(t) - B * E) == sp.zeros(2, 2)
    assert sp.simplify(E.subs(t, 0)) == sp.eye(2)


def test_blocks_match_numeric_modes():
    sub = gain_values(paper.GAINS)
    assert sub[k_eta] == sp.Rational(377, 100) and sub[k_d] == sp.Rational(437, 100)
    for m, B in symbolic_blocks().items():
        assert np.array_equal(np.array(B.subs(sub).tolist(), dtype=float),
                              block_matrix(paper.GAINS, m))
    A4 = symbolic_mode_matrices()[Mode.REPULSION].subs(sub)
    num = np.array(A4.tolist(), dtype=float)
    assert np.allclose(expm(num * 0.3), np.kron(expm(block_matrix(paper.GAINS, 4) * 0.3),
                                                np.eye(2)))


def test_equilibria_have_zero_velocity():
    eta, zeta, g1, g2 = point("eta"), point("zeta"), point("g1"), point("g2")
    eq = symbolic_equilibria(eta, zeta, g1, g2)
    assert eq[Mode.ATTRACTION] == sp.zeros(4, 1)
    assert sp.simplify(eq[Mode.AVOID_1] - sp.Matrix.vstack(eta - g1, sp.zeros(2, 1))) == \
        sp.zeros(4, 1)
    assert sp.simplify(eq[Mode.REPULSION] - sp.Matrix.vstack(eta - zeta, sp.zeros(2, 1))) == \
        sp.zeros(4, 1)


def test_bad_case_raises():
    with pytest.raises(ParameterError, match="case"):
        expm_companion(sp.eye(2), t, "nope")
    with pytest.raises(ParameterError, match="2x2"):
        expm_companion(sp.eye(3), t, "real")
