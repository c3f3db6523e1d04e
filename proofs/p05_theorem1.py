"""p05: the algebra of the proof of Theorem 1 (Eq. 27-28, 29-36).

Equations (README numbering): (30) the expansion of z(t_k); (31)-(32) the second
term's bound and its simplification; (33) its geometric sum; (34)-(35) the first
term; (36) the final bound.

Claims: the expansion Eq. (30) follows from the jumps of Eq. (29); with T_D1, T_D2 of
Eq. (27)-(28), the exponents of Eq. (31)/(34) are at most ``-(k-i) rho / 2`` (Eq. 32-33)
/ ``-k rho / 2`` (Eq. 35); the geometric sum of Eq. (33); the bound Eq. (36); and the
conclusion "the origin is a stable equilibrium".

Method: exact sympy with symbolic a, alpha^-, alpha^+, T_t, rho > 0 and symbolic
k, m.

Verdicts:
* Eq. (30): reproduced (non-commutative symbols, k = 4).
* Eq. (31)->(32), (34)->(35): with equality in Eq. (27)-(28) the exponent is exactly
  ``-(k - m) rho``, and ``m <= k/2`` gives ``<= -k rho / 2``: reproduced.
  (It needs each unstable activation to last at most T_t: see p07, which shows
  that this is not guaranteed.)
* Eq. (33) sum: reproduced exactly.
* Eq. (36) -> "origin stable": not reproduced. The delta term does not vanish as
  ``||z(t_0)|| -> 0`` (its limit over k is ``(1 + 1/(e^{rho/2} - 1)) delta > 0``),
  so Eq. (36) shows boundedness of ``z`` at switching instants, not stability.
"""

from __future__ import annotations

import sympy as sp

a, am, ap, Tt, rho, delta = sp.symbols("a alpha_m alpha_p T_t rho delta", positive=True)
k, m, i, j = sp.symbols("k m i j", integer=True, positive=True)
TD1 = (a + rho) / am  # Eq. (27) with equality
TD2 = (2 * a + ap * Tt + rho) / am  # Eq. (28) with equality


def test_eq34_eq35_exponent():
    expo = (k - 2 * m) * (a - am * TD1) + m * (a - am * TD2) + m * (a + ap * Tt)
    assert sp.simplify(expo - (-(k - m) * rho)) == 0
    # m <= k/2  =>  -(k - m) rho <= -k rho / 2 : difference = (k/2 - m) rho >= 0
    assert sp.simplify((-k * rho / 2) - (-(k - m) * rho) - (k / 2 - m) * rho) == 0


def test_eq31_eq32_per_group_exponents_are_minus_rho():
    assert sp.simplify(a - am * TD1 + rho) == 0  # one stable -> stable interval
    # one unstable activation + the T_D2 interval after it
    assert sp.simplify((a + ap * Tt) + (a - am * TD2) + rho) == 0


def test_eq33_geometric_sum():
    # sum_{i=1}^{n} e^{-(n+1-i) rho/2} = sum_{j=1}^{n} x^j with x = e^{-rho/2}, n = k-1.
    # Induction on n: the printed P(n) has P(1) = x and P(n+1) - P(n) = x^{n+1}.
    n = sp.Symbol("n", integer=True, positive=True)

    def P(nn: sp.Expr) -> sp.Expr:
        return (sp.exp(-nn * rho / 2) - 1) / (1 - sp.exp(rho / 2))  # Eq. (33), k-1 = n

    x = sp.exp(-rho / 2)
    assert sp.simplify(P(1) - x) == 0
    assert sp.simplify(P(n + 1) - P(n) - x ** (n + 1)) == 0
    for nn in range(1, 6):  # and directly, term by term
        direct = sum(sp.exp(-(nn + 1 - ii) * rho / 2) for ii in range(1, nn + 1))
        assert sp.simplify(direct - P(nn)) == 0


def test_eq30_expansion_from_the_jumps():
    # z(t_{l+1}) = E_l z(t_l) + delta_{l+1} (Eq. 29, E_l = e^{A_sigma(t_l)(t_{l+1}-t_l)}),
    # non-commuting E_l; compare with the printed closed form for k = 4.
    K = 4
    E = sp.symbols(f"E0:{K}", commutative=False)
    d = sp.symbols(f"d1:{K + 1}", commutative=False)  # delta_1..delta_k
    z0 = sp.Symbol("z0", commutative=False)
    z = z0
    for ell in range(K):
        z = E[ell] * z + d[ell]
    prod_all = sp.Mul(*[E[K - ii] for ii in range(1, K + 1)])  # prod_{i=1}^{k} E_{k-i}
    terms = [sp.Mul(*[E[K - jj + ii] for jj in range(ii + 1, K + 1)]) * d[ii - 1]
             for ii in range(1, K)]  # prod_{j=i+1}^{k} E_{k-j+i}, times delta_i
    printed = prod_all * z0 + sp.Add(*terms) + d[K - 1]
    assert sp.expand(z - printed) == 0


def test_eq36_is_boundedness_not_stability():
    n = sp.Symbol("n", integer=True, positive=True)
    factor = (sp.exp(-n * rho / 2) - 1) / (1 - sp.exp(rho / 2)) + 1
    lim = sp.limit(factor, n, sp.oo)
    assert sp.simplify(lim - (1 + 1 / (sp.exp(rho / 2) - 1))) == 0
    # e^{rho/2} - 1 = sum_{n>=1} (rho/2)^n / n! > 0 for rho > 0, so the limit exceeds 1
    assert sp.series(sp.exp(rho / 2) - 1, rho, 0, 3).removeO() == rho / 2 + rho**2 / 8
    assert (sp.exp(rho / 2) - 1).subs(rho, sp.Rational(1, 10)).is_positive is True
    assert sp.simplify(lim - 1 - 1 / (sp.exp(rho / 2) - 1)) == 0
    # bound at z(t_0) = 0 for any k >= 2: factor * delta > 0, independent of the state
    assert sp.simplify(factor.subs(n, 1) - 1 - sp.exp(-rho / 2)) == 0  # k = 2: (1 + x) delta
