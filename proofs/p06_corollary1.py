"""p06: the algebra of the proof of Corollary 1 (Eq. 37-41).

Claims: with T_D1 of Eq. (27) and T_D2 of Eq. (37), each stable-unstable-stable group
(T_D1 = 0 before mode 4) contributes ``e^{-rho}`` (Eq. 38); Eq. (39)'s last terms;
"v(k,i) + q(k,i) <= (k-i)/3" and the sum of Eq. (40); the constant c of Eq. (41).

Method: exact sympy with symbolic positive constants.

Verdicts:
* group exponent ``a + (a + alpha^+ T_t) + (a - alpha^- T_D2) = -rho``: reproduced.
* Eq. (39) last terms ``<= e^{-rho} delta``: reproduced (uses ``a >= 0``).
* Eq. (40) premise: wrong direction (counterexample v = k - i, q = 0); the needed
  ``v + q >= (k - i)/3`` holds for complete windows ``k - i = v + 3q``.
* Eq. (40) sum: reproduced exactly.
* Eq. (41): ``c = e^{-2 rho} + e^{-rho}`` is smaller than the ``2 e^{-rho}`` that Eq. (39)
  produces: Eq. (41) does not follow as written (its conclusion, boundedness, survives
  with c = 2 e^{-rho}); as for Theorem 1, the delta term shows boundedness, not stability.
"""

from __future__ import annotations

import sympy as sp

a, am, ap, Tt, rho = sp.symbols("a alpha_m alpha_p T_t rho", positive=True)
v, q, i = sp.symbols("v q i", integer=True, nonnegative=True)
TD1 = (a + rho) / am
TD2c = (3 * a + ap * Tt + rho) / am  # Eq. (37) with equality


def test_group_exponent_is_minus_rho():
    group = (a - am * 0) + (a + ap * Tt) + (a - am * TD2c)
    assert sp.simplify(group + rho) == 0


def test_eq39_last_terms():
    # last two intervals: unstable then T_D2-stable; and the T_D2 interval alone
    two = (a + ap * Tt) + (a - am * TD2c)
    one = a - am * TD2c
    assert sp.simplify(two - (-a - rho)) == 0  # <= -rho since a >= 0
    assert sp.simplify(one - (-2 * a - ap * Tt - rho)) == 0  # <= -rho


def test_eq40_premise_direction():
    n = 6
    v_, q_ = n, 0  # six stable-to-stable activations, no unstable group
    assert sp.Rational(v_ + q_) > sp.Rational(n, 3)  # the printed "<=" fails
    # complete windows k - i = v + 3q: v + q - (k - i)/3 = 2v/3 >= 0
    assert sp.simplify((v + q) - (v + 3 * q) / 3 - sp.Rational(2, 3) * v) == 0


def test_eq40_geometric_sum():
    # sum_{i=1}^{k-3} e^{-(k-i) rho/3}; induction on k: P(4) = e^{-rho},
    # P(k+1) - P(k) = e^{-k rho/3} (the new i = 1 term; the others shift by one).
    k = sp.Symbol("k", integer=True, positive=True)

    def P(kk: sp.Expr) -> sp.Expr:
        return (sp.exp(-rho / 3 * (kk - 1)) - sp.exp(-sp.Rational(2, 3) * rho)) / (
            1 - sp.exp(rho / 3))

    assert sp.simplify(P(4) - sp.exp(-rho)) == 0
    assert sp.simplify(P(k + 1) - P(k) - sp.exp(-k * rho / 3)) == 0
    for kk in range(4, 9):
        direct = sum(sp.exp(-(kk - ii) * rho / 3) for ii in range(1, kk - 2))
        assert sp.simplify(direct - P(kk)) == 0


def test_eq41_constant_does_not_follow_from_eq39():
    from_39 = 2 * sp.exp(-rho)
    printed_c = sp.exp(-2 * rho) + sp.exp(-rho)
    diff = sp.simplify(from_39 - printed_c)
    assert sp.simplify(diff - sp.exp(-rho) * (1 - sp.exp(-rho))) == 0
    assert diff.subs(rho, sp.Rational(1, 10)).is_positive is True
