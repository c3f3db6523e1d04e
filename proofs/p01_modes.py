"""p01: the error dynamics of each mode, derived from the forces (Eq. 8, 12, 14 -> 16-18).

Claim (paper, Section III-E): with ``x_1 = eta - xi``, ``x_2 = -xi'`` (Eq. 14), the
closed loop ``xi'' = F_sigma(xi) - k_d xi'`` (Eq. 1, 8, 12) is ``x' = A_p x + b_p``
(Eq. 16) with ``A_p`` of Eq. (17) and ``b_p`` of Eq. (18).

Method: ``symbolic.derive_error_dynamics`` builds the right-hand side from the
forces typed from Eq. (8) and takes its Jacobian and its value at ``x = 0``; here
it is compared exactly (``simplify(derived - printed) == 0``) with Eq. (17)-(18)
typed from the paper, for symbolic positive gains and symbolic points. Then the
numeric matrices of :mod:`mapof_hybrid.model.modes` are compared with the exact ones at
the paper's gains (Section V) and rational points.

Verdict: reproduced (Eq. 17 and Eq. 18 follow from Eq. 8, 12, 14 exactly).
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from mapof_hybrid import paper
from mapof_hybrid.model.modes import mode_matrices, mode_offsets
from mapof_hybrid.model.params import Mode
from mapof_hybrid.model.symbolic import (
    derive_error_dynamics,
    gain_values,
    k_d,
    k_eta,
    k_g,
    k_zeta,
    point,
    symbolic_mode_matrices,
    symbolic_offsets,
)

ETA, ZETA, G1, G2 = point("eta"), point("zeta"), point("g1"), point("g2")


def _printed_eq17() -> dict[Mode, sp.Matrix]:
    """Eq. (17) typed from the paper, independently of symbolic.py."""
    I2 = sp.eye(2)
    return {
        Mode.ATTRACTION: sp.kronecker_product(sp.Matrix([[0, 1], [-k_eta, -k_d]]), I2),
        Mode.AVOID_1: sp.kronecker_product(sp.Matrix([[0, 1], [-k_g, -k_d]]), I2),
        Mode.AVOID_2: sp.kronecker_product(sp.Matrix([[0, 1], [-k_g, -k_d]]), I2),
        Mode.REPULSION: sp.kronecker_product(sp.Matrix([[0, 1], [k_zeta, -k_d]]), I2),
    }


def _printed_eq18() -> dict[Mode, sp.Matrix]:
    z = sp.zeros(2, 1)
    return {
        Mode.ATTRACTION: sp.zeros(4, 1),
        Mode.AVOID_1: sp.Matrix.vstack(z, -k_g * (G1 - ETA)),
        Mode.AVOID_2: sp.Matrix.vstack(z, -k_g * (G2 - ETA)),
        Mode.REPULSION: sp.Matrix.vstack(z, k_zeta * (ZETA - ETA)),
    }


def test_derived_A_equals_eq17():
    derived = derive_error_dynamics(ETA, ZETA, G1, G2)
    for m, A in _printed_eq17().items():
        assert sp.simplify(derived[m][0] - A) == sp.zeros(4, 4), m


def test_derived_b_equals_eq18():
    derived = derive_error_dynamics(ETA, ZETA, G1, G2)
    for m, b in _printed_eq18().items():
        assert sp.simplify(derived[m][1] - b) == sp.zeros(4, 1), m


def test_symbolic_module_equals_printed():
    for m, A in _printed_eq17().items():
        assert symbolic_mode_matrices()[m] == A
    for m, b in _printed_eq18().items():
        assert sp.simplify(symbolic_offsets(ETA, ZETA, G1, G2)[m] - b) == sp.zeros(4, 1)


def test_numeric_modes_match_at_paper_gains():
    vals = gain_values(paper.GAINS)
    pts = {"eta": (18, -1), "zeta": (6, 0), "g1": (6, -sp.Rational(9, 2)),
           "g2": (6, sp.Rational(9, 2))}
    sub = dict(vals)
    for name, (x, y) in pts.items():
        px, py = sp.symbols(f"{name}_x {name}_y", real=True)
        sub[px], sub[py] = sp.nsimplify(x), sp.nsimplify(y)
    As = mode_matrices(paper.GAINS)
    f = {k: np.array([float(v) for v in pts[k]]) for k in pts}
    bs = mode_offsets(paper.GAINS, f["eta"], f["zeta"], f["g1"], f["g2"])
    derived = derive_error_dynamics(ETA, ZETA, G1, G2)
    for m in Mode:
        A_exact = np.array(derived[m][0].subs(sub).tolist(), dtype=float)
        b_exact = np.array(derived[m][1].subs(sub).tolist(), dtype=float).ravel()
        assert np.array_equal(A_exact, As[m]), m  # same doubles: 377/100 -> 3.77
        assert np.allclose(b_exact, bs[m], rtol=4e-16, atol=0), m  # one rounding
