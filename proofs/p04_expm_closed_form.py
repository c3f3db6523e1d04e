"""p04: closed form of e^{B t} for the 2x2 blocks, of ||e^{B t}||_2, and of its supremum.

Claim (used by ``mapof_hybrid.bounds.expbounds``; the paper's Eq. 20-22 only assert that
constants exist): for ``B = tau I + N`` (N traceless, ``N^2 = delta I``),

* ``e^{B t} = e^{tau t} (phi_0 I + phi_1 N)`` in the real / complex / repeated cases;
* ``||e^{B t}||_F^2 = e^{2 tau t} (2 + kappa phi_1^2)`` and ``det e^{B t} = e^{2 tau t}``
  with ``kappa = 4 beta^2``, hence ``ln ||e^{B t}||_2 = tau t + asinh(beta |phi_1|)``;
* ``beta^2 >= delta`` (so ``ln(beta/w) >= 0`` in the limit case);
* the squared first-order condition of ``f = -d t + asinh(beta phi_1)`` is linear
  in ``s = phi_1^2 w^2`` (real: ``sinh^2``, complex: ``sin^2``) with the root used
  in the code.

Method: exact sympy identities on a generic 2x2 matrix and on the companion
blocks. Verdict: reproduced (the closed forms hold; numerical agreement with
mpmath at 50 digits is in tests/bounds/test_expbounds.py).
"""

from __future__ import annotations

import sympy as sp

from mapof_hybrid.model.params import Mode
from mapof_hybrid.model.symbolic import expm_companion, k_d, k_eta, symbolic_blocks

t = sp.Symbol("t", positive=True)
p, q, r, tau = sp.symbols("p q r tau", real=True)
B = sp.Matrix([[tau + p, q], [r, tau - p]])
N = B - tau * sp.eye(2)
delta = p**2 + q * r
beta2 = p**2 + (q + r) ** 2 / 4


def test_N_squared_is_delta_identity():
    assert sp.expand(N * N - delta * sp.eye(2)) == sp.zeros(2, 2)


def test_expm_solves_the_ode_in_each_case():
    blocks = symbolic_blocks()
    for case, Bm in (("real", blocks[Mode.ATTRACTION]),
                     ("complex", blocks[Mode.ATTRACTION]),
                     ("repeated", blocks[Mode.ATTRACTION].subs(k_eta, k_d**2 / 4))):
        E = expm_companion(Bm, t, case)
        assert sp.simplify(E.diff(t) - Bm * E) == sp.zeros(2, 2), case
        assert sp.simplify(E.subs(t, 0)) == sp.eye(2), case


def test_frobenius_and_determinant():
    phi0, phi1 = sp.symbols("phi0 phi1", real=True)
    M = phi0 * sp.eye(2) + phi1 * N  # e^{Bt} / e^{tau t}
    fro = sum(v**2 for v in M)
    # with phi0^2 - delta phi1^2 = 1 (cosh^2 - sinh^2, cos^2 + sin^2, 1 - 0):
    on_curve = {phi0**2: 1 + delta * phi1**2}
    assert sp.expand(sp.expand(fro).subs(on_curve) - (2 + 4 * beta2 * phi1**2)) == 0
    assert sp.expand(sp.expand(M.det()).subs(on_curve) - 1) == 0


def test_largest_singular_value_formula():
    # 2x2 with det 1 and ||M||_F^2 = S: sigma_max^2 = (S + sqrt(S^2 - 4)) / 2, and with
    # S = 2 + 4 y^2 this is (y + sqrt(1 + y^2))^2 = e^{2 asinh y}.
    y = sp.Symbol("y", positive=True)
    S = 2 + 4 * y**2
    sig2 = (S + sp.sqrt(S**2 - 4)) / 2
    assert sp.simplify(sig2 - (y + sp.sqrt(1 + y**2)) ** 2) == 0
    assert sp.simplify(sp.exp(sp.asinh(y)) - (y + sp.sqrt(1 + y**2))) == 0


def test_beta_squared_at_least_delta():
    assert sp.expand(beta2 - delta - (q - r) ** 2 / 4) == 0  # a square: >= 0


def test_critical_point_roots():
    b, d, w, s = sp.symbols("beta d w s", positive=True)
    # real case: f' = 0  <=>  beta cosh = d sqrt(1 + beta^2 sinh^2 / w^2); squared, s = sinh^2
    eq_real = b**2 * (1 + s) - d**2 * (1 + b**2 * s / w**2)
    s_real = w**2 * (b**2 - d**2) / (b**2 * (d**2 - w**2))
    assert sp.simplify(eq_real.subs(s, s_real)) == 0
    # complex case: s = sin^2, cos^2 = 1 - s
    eq_cplx = b**2 * (1 - s) - d**2 * (1 + b**2 * s / w**2)
    s_cplx = w**2 * (b**2 - d**2) / (b**2 * (w**2 + d**2))
    assert sp.simplify(eq_cplx.subs(s, s_cplx)) == 0
    # repeated case: f = -d t + asinh(beta t), f' = 0 at t = sqrt(beta^2 - d^2)/(beta d)
    tt = sp.sqrt(b**2 - d**2) / (b * d)
    f = -d * t + sp.asinh(b * t)
    assert sp.simplify(f.diff(t).subs(t, tt)) == 0


def test_limit_case_value():
    # c = lambda_max: f(t) = -w t + asinh(beta sinh(w t)/w) -> ln(beta / w)
    b, w = sp.symbols("beta w", positive=True)
    f = -w * t + sp.asinh(b * sp.sinh(w * t) / w)
    assert sp.simplify(sp.limit(f, t, sp.oo) - sp.log(b / w)) == 0
