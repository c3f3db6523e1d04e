"""p03: A_1..A_3 Hurwitz and A_4 a saddle for all positive gains; Eq. (21)-(23) rates.

Claims (Section III-E, IV-B): A_1, A_2, A_3 Hurwitz; A_4 has one positive and one
negative eigenvalue; A_1..A_3 "have 2 distinct eigenvalues for any choice of gains";
alpha_4 of Eq. (23) is the rate of Eq. (22).

Method: trace/determinant of the symbolic 2x2 blocks (the 4x4 forms have the same
eigenvalues, each twice); eigenvalues in closed form.

Verdicts: Hurwitz / saddle reproduced for every positive gain. "Distinct
eigenvalues for any gains" is false (k_d^2 = 4 k_eta gives a Jordan block).
Eq. (23)'s max |Re| is k_d/2 + sqrt(k_d^2/4 + k_zeta), the stable eigenvalue's
magnitude, which exceeds the growth rate -k_d/2 + sqrt(k_d^2/4 + k_zeta) by k_d.
"""

from __future__ import annotations

import sympy as sp

from mapof_hybrid.model.params import Mode
from mapof_hybrid.model.symbolic import k_d, k_eta, k_zeta, symbolic_blocks, symbolic_mode_matrices

s = sp.Symbol("s")


def test_stable_blocks_hurwitz_for_all_positive_gains():
    for m in (Mode.ATTRACTION, Mode.AVOID_1, Mode.AVOID_2):
        B = symbolic_blocks()[m]
        # 2x2: Hurwitz <=> trace < 0 and det > 0
        assert (B.trace() < 0) is sp.true
        assert (B.det() > 0) is sp.true


def test_A4_is_a_saddle_for_all_positive_gains():
    B = symbolic_blocks()[Mode.REPULSION]
    assert (B.det() < 0) is sp.true  # product of the (real) eigenvalues is -k_zeta
    lp = -k_d / 2 + sp.sqrt(k_d**2 / 4 + k_zeta)
    lm = -k_d / 2 - sp.sqrt(k_d**2 / 4 + k_zeta)
    assert sp.expand(B.charpoly(s).as_expr() - (s - lp) * (s - lm)) == 0
    # lp = k_zeta / (sqrt(k_d^2/4 + k_zeta) + k_d/2): a positive over a positive
    q = k_zeta / (sp.sqrt(k_d**2 / 4 + k_zeta) + k_d / 2)
    assert sp.simplify(lp - q) == 0 and q.is_positive is True
    assert lm.is_negative is True


def test_kronecker_form_has_each_eigenvalue_twice():
    A = symbolic_mode_matrices()[Mode.ATTRACTION]
    B = symbolic_blocks()[Mode.ATTRACTION]
    assert sp.expand(A.charpoly(s).as_expr() - B.charpoly(s).as_expr() ** 2) == 0


def test_distinct_eigenvalues_claim_fails_at_critical_damping():
    B = symbolic_blocks()[Mode.ATTRACTION].subs({k_eta: 4, k_d: 4})
    assert sp.discriminant(B.charpoly(s).as_expr(), s) == 0
    assert B.is_diagonalizable() is False  # Jordan block: a t e^{-2t} term


def test_eq23_is_stable_eigenvalue_not_growth_rate():
    lp = -k_d / 2 + sp.sqrt(k_d**2 / 4 + k_zeta)
    lm = -k_d / 2 - sp.sqrt(k_d**2 / 4 + k_zeta)
    # lp > 0 (previous test) and lm < 0, so |lp| = lp, |lm| = -lm, and
    assert sp.simplify(-lm - lp) == k_d  # -lm exceeds lp by k_d > 0:
    # max(|lp|, |lm|) of Eq. (23) is -lm, the stable eigenvalue's magnitude,
    # while the growth rate of e^{A_4 t} is lp.
    assert (-lm).is_positive is True and k_d.is_positive is True
