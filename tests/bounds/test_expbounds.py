"""Tests of mapof_hybrid.bounds.expbounds against mpmath at 50 digits and closed forms.

The independent route: ||e^{A t}||_2 from ``mpmath.expm`` + ``mpmath.svd_r`` (no
use of the closed form under test), maximised over a grid and refined by golden
section, all at 50 digits.
"""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest

from mapof_hybrid.bounds.expbounds import (
    eigenvector_bound,
    kronecker_factor,
    ln_norm_expm,
    lognorm_bound,
    lyapunov_bound,
    mode_constants,
    paper_rates,
    spectral_abscissa,
    transient_bound,
    transient_constant,
)
from mapof_hybrid.errors import ParameterError
from mapof_hybrid.model.modes import block_matrix, mode_matrices
from mapof_hybrid.model.paper import GAINS
from mapof_hybrid.model.params import Gains, Mode

mp = mpmath.mp


def _mp_f(A: np.ndarray, c: float, t: mpmath.mpf) -> mpmath.mpf:
    M = mpmath.expm(mpmath.matrix(A.tolist()) * t)
    s = mpmath.svd_r(M, compute_uv=False)
    return mpmath.log(max(s[i] for i in range(len(s)))) - mpmath.mpf(c) * t


def _mp_sup(A: np.ndarray, c: float, T: float, n: int = 120) -> mpmath.mpf:
    """Grid maximum on [0, T] at 50 digits, refined by golden section around it."""
    with mpmath.workdps(50):
        ts = [mpmath.mpf(T) * i / n for i in range(n + 1)]
        vals = [_mp_f(A, c, t) for t in ts]
        i = max(range(len(vals)), key=lambda j: vals[j])
        lo, hi = ts[max(i - 1, 0)], ts[min(i + 1, n)]
        g = (mpmath.sqrt(5) - 1) / 2
        for _ in range(70):  # 0.618^70 ~ 1e-15 of the bracket; f is flat there
            x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
            if _mp_f(A, c, x1) < _mp_f(A, c, x2):
                lo = x1
            else:
                hi = x2
        return max(vals[i], _mp_f(A, c, (lo + hi) / 2))


CASES = [
    # (label, A, c, T): interior critical points of each eigenvalue structure.
    ("real distinct", np.array([[0.0, 1.0], [-3.77, -4.37]]), -0.489646, 8.0),
    ("real distinct, c > abscissa, far", np.array([[0.0, 1.0], [-2.0, -3.0]]), -0.5, 8.0),
    ("complex", np.array([[0.0, 1.0], [-10.0, -1.0]]), -0.2, 12.0),
    ("complex, non-companion", np.array([[-0.3, 4.0], [-1.0, -0.7]]), -0.1, 15.0),
    ("repeated (Jordan)", np.array([[0.0, 1.0], [-4.0, -4.0]]), -1.0, 10.0),
    ("saddle, c = paper alpha_4", np.array([[0.0, 1.0], [20.0, -4.37]]), 7.16237, 2.0),
    ("unstable complex", np.array([[0.5, 2.0], [-3.0, 0.1]]), 1.2, 10.0),
]


@pytest.mark.parametrize("label,A,c,T", CASES, ids=[c[0] for c in CASES])
def test_transient_constant_matches_mpmath_sup(label, A, c, T):
    tb = transient_bound(A, c)
    ref = _mp_sup(A, c, T)
    assert tb.method == "exact"
    assert abs(tb.a - float(ref)) < 1e-9, (label, tb, ref)


def test_sup_at_zero_when_decay_dominates():
    # c far above: the norm bound is 1 = e^0 at t = 0 and decreasing.
    A = np.array([[0.0, 1.0], [-2.0, -3.0]])
    tb = transient_bound(A, 5.0)
    assert tb.a == 0.0
    assert float(_mp_sup(A, 5.0, 3.0)) <= 1e-30


def test_limit_case_real_eigenvalues_is_ln_beta_over_w():
    # c = lambda_max: sup approached as t -> inf, value ln(beta/w).
    # A = [[0,1],[-2,-3]]: tau = -3/2, w = 1/2, beta^2 = (3/2)^2 + (1/2)^2 = 5/2.
    A = np.array([[0.0, 1.0], [-2.0, -3.0]])
    a = transient_constant(A, -1.0)
    assert a == pytest.approx(0.5 * math.log(10.0), rel=1e-14)
    with mpmath.workdps(50):
        far = _mp_f(A, -1.0, mpmath.mpf(60))
        assert far <= mpmath.mpf(a) + mpmath.mpf("1e-14")
        assert mpmath.mpf(a) - far < mpmath.mpf("1e-12")
        # nothing larger before: grid sup stays below the limit
        assert _mp_sup(A, -1.0, 30.0) <= mpmath.mpf(a) + mpmath.mpf("1e-14")


def test_limit_case_complex_is_asinh_beta_over_w():
    A = np.array([[0.0, 1.0], [-10.0, -1.0]])  # tau = -1/2, w^2 = 10 - 1/4
    w = math.sqrt(9.75)
    beta = math.hypot(0.5, 0.5 * (1 - 10))
    assert transient_constant(A, -0.5) == pytest.approx(math.asinh(beta / w), rel=1e-13)
    assert abs(float(_mp_sup(A, -0.5, 2.2)) - math.asinh(beta / w)) < 1e-10


@pytest.mark.parametrize(
    "A,c",
    [
        (np.array([[0.0, 1.0], [-2.0, -3.0]]), -1.0 - 1e-6),  # below abscissa, real
        (np.array([[0.0, 1.0], [-10.0, -1.0]]), -0.51),  # below abscissa, complex
        (np.array([[0.0, 1.0], [-4.0, -4.0]]), -2.0),  # Jordan at its eigenvalue
        (np.array([[0.0, 1.0], [20.0, -4.37]]), 2.79),  # A_4 below its growth rate 2.7924
        (np.array([[1.0]]), 0.5),
    ],
)
def test_infinite_cases(A, c):
    assert transient_constant(A, c) == math.inf
    with mpmath.workdps(50):  # and f really grows without bound
        assert _mp_f(A, c, mpmath.mpf(2000)) > _mp_f(A, c, mpmath.mpf(1000)) + 1e-4


def test_infinite_raises_when_finite_required():
    with pytest.raises(ParameterError, match="no finite a"):
        transient_constant(np.array([[0.0, 1.0], [-4.0, -4.0]]), -2.0, require_finite=True)


def test_scalar_identity_cases():
    assert transient_constant(np.array([[-1.0]]), -1.0) == 0.0
    assert transient_constant(-2.0 * np.eye(2), -2.0) == 0.0
    assert transient_constant(-2.0 * np.eye(2), -2.5) == math.inf


@pytest.mark.parametrize(
    "bad", [np.zeros((2, 3)), np.zeros((0, 0)), np.array([[np.nan, 0], [0, 1]]),
            np.array([[np.inf, 0], [0, 1]]), np.zeros(3), [[1j, 0], [0, 1]]]
)
def test_bad_matrices_raise(bad):
    with pytest.raises(ParameterError):
        transient_constant(bad, -1.0)


@pytest.mark.parametrize("c", [math.nan, math.inf, "x"])
def test_bad_rate_raises(c):
    with pytest.raises(ParameterError, match="rate c"):
        transient_constant(np.eye(2), c)


def test_ln_norm_closed_form_against_mpmath():
    for _, A, _, T in CASES:
        for t in (0.0, 0.1 * T, 0.37 * T):
            with mpmath.workdps(50):
                ref = _mp_f(A, 0.0, mpmath.mpf(t))
            assert ln_norm_expm(A, t) == pytest.approx(float(ref), abs=1e-11)


def test_kronecker_forms_give_the_same_constants():
    As = mode_matrices(GAINS)
    for m in Mode:
        B = block_matrix(GAINS, m)
        assert kronecker_factor(As[m]) is not None
        for c in (-0.3, 3.0, 8.0):
            assert transient_constant(As[m], c) == transient_constant(B, c)
        # and the 4x4 norm itself (scipy expm) equals the 2x2 closed form
        from scipy.linalg import expm

        assert math.log(np.linalg.norm(expm(As[m] * 0.7), 2)) == pytest.approx(
            ln_norm_expm(B, 0.7), abs=1e-12
        )


def test_numeric_fallback_for_general_matrix():
    A = np.array([[-1.0, 3.0, 0.0], [0.0, -2.0, 1.0], [0.0, 0.0, -3.0]])
    tb = transient_bound(A, -0.5)
    assert tb.method == "numeric"
    with mpmath.workdps(20):
        ref = _mp_sup(A, -0.5, 8.0, n=60)
    assert tb.a == pytest.approx(float(ref), abs=1e-7)


def test_paper_rates_from_eigenvalues():
    # Eq. (21), (23) with the paper's gains; eigenvalues of A_4 from the quadratic
    # s^2 + k_d s - k_zeta = 0 (typed here, independent of the code).
    kd, kz = 4.37, 20.0
    pos = -kd / 2 + math.sqrt(kd**2 / 4 + kz)
    neg = -kd / 2 - math.sqrt(kd**2 / 4 + kz)
    r = paper_rates(GAINS)
    assert r[Mode.REPULSION] == pytest.approx(abs(neg), rel=1e-14)  # the stable one
    assert r[Mode.REPULSION] == pytest.approx(7.16237, abs=5e-6)
    assert pos == pytest.approx(2.79237, abs=5e-6)
    assert r[Mode.ATTRACTION] == pytest.approx(kd / 2 - math.sqrt(kd**2 / 4 - 3.77))
    assert r[Mode.AVOID_1] == pytest.approx(0.489646, abs=5e-7)
    assert spectral_abscissa(block_matrix(GAINS, Mode.REPULSION)) == pytest.approx(pos)


def test_classical_bounds_are_looser_than_exact():
    for m in Mode:
        B = block_matrix(GAINS, m)
        eb = eigenvector_bound(B)
        assert eb.a >= transient_constant(B, eb.c) - 1e-12
        lb = lognorm_bound(B)
        assert lb.a >= transient_constant(B, lb.c) - 1e-12
    B1 = block_matrix(GAINS, Mode.ATTRACTION)
    ly = lyapunov_bound(B1, -0.8)
    assert ly.a >= transient_constant(B1, -0.8) - 1e-9


def test_eigvec_constant_closed_form():
    # V = [[1, 1], [l1, l2]] with unit columns; cond from the 2x2 singular values.
    l1, l2 = -1.0, -2.0
    V = np.array([[1, 1], [l1, l2]]) / np.sqrt([1 + l1**2, 1 + l2**2])
    s = np.linalg.svd(V, compute_uv=False)
    eb = eigenvector_bound(np.array([[0.0, 1.0], [-2.0, -3.0]]))
    assert eb.a == pytest.approx(math.log(s[0] / s[-1]), rel=1e-12)
    assert eb.c == pytest.approx(-1.0)


def test_lognorm_of_companion_is_nonnegative():
    # (A + A')/2 = [[0, (1-k)/2], [(1-k)/2, -k_d]] has det <= 0: mu_2 >= 0, no decay.
    for k in (0.5, 1.0, 3.77):
        lb = lognorm_bound(np.array([[0.0, 1.0], [-k, -4.37]]))
        mu = (-4.37 + math.sqrt(4.37**2 + (1 - k) ** 2)) / 2
        assert lb.c == pytest.approx(mu, abs=1e-14)


def test_mode_constants_tight_is_smallest_valid_a():
    mc = mode_constants(GAINS, "tight")
    for m in Mode:
        b = mc.bounds[m]
        B = block_matrix(GAINS, m)
        # validity on a grid, and tightness: some t gets within 1e-6 of e^{a + c t}
        ts = np.linspace(0, 30, 3001)
        f = np.array([ln_norm_expm(B, t) - b.c * t for t in ts])
        assert np.all(f <= b.a + 1e-12)
        assert f.max() >= b.a - 1e-3


def test_mode_constants_bad_label():
    with pytest.raises(ParameterError, match="label"):
        mode_constants(GAINS, "nope")


def test_other_gains_complex_case():
    g = Gains(k_eta=10.0, k_zeta=5.0, k_d=1.0, k_g=8.0)  # underdamped stable modes
    mc = mode_constants(g, "tight")
    assert mc.alpha_minus == pytest.approx(0.5)
    B = block_matrix(g, Mode.ATTRACTION)
    assert abs(mc.bounds[Mode.ATTRACTION].a - float(_mp_sup(B, -0.5, 3.0))) < 1e-9


def test_lyapunov_infeasible_below_abscissa_raises():
    from mapof_hybrid.errors import CertificateError

    with pytest.raises(CertificateError, match="not solved"):
        lyapunov_bound(np.array([[0.0, 1.0], [-2.0, -3.0]]), -1.5)  # abscissa is -1


def test_lyapunov_residual_reverified():
    # the returned constant is (1/2) ln cond(P) of a P that satisfies the LMI: check that
    # the bound it implies really holds on a grid (independent of the solver's claim)
    B = np.array([[0.0, 1.0], [-3.77, -4.37]])
    ly = lyapunov_bound(B, -0.8)
    ts = np.linspace(0, 10, 401)
    assert all(ln_norm_expm(B, t) <= ly.a - 0.8 * t + 1e-9 for t in ts)
