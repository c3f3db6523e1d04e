"""Bounds ||e^{A t}||_2 <= e^{a + c t}: the exact (tight) constant and classical ones.

For a square matrix ``A`` and a rate ``c`` the *transient constant* is

    a(A, c) = sup_{t >= 0} ( ln ||e^{A t}||_2 - c t ),

the smallest ``a`` with ``||e^{A t}||_2 <= e^{a + c t}`` for all ``t >= 0``. The
paper's Eq. (20) ``||e^{A_i t}|| <= e^{a_i - alpha_i t}`` is ``c = -alpha_i``; its
Eq. (22) ``||e^{A_4 t}|| <= e^{a_4 + alpha_4 t}`` is ``c = +alpha_4``.

Exact closed form for a real 2x2 matrix (every block of Eq. 17). Write
``A = tau I + N`` with ``tau = tr(A)/2`` and ``N`` traceless, ``N^2 = delta I``
(``delta = tau^2 - det A``). Then ``e^{A t} = e^{tau t} (phi_0(t) I + phi_1(t) N)``
with ``phi_1 = sinh(w t)/w`` (``delta = w^2 > 0``), ``t`` (``delta = 0``) or
``sin(w t)/w`` (``delta = -w^2 < 0``), and, because ``det e^{A t} = e^{2 tau t}``,

    ln ||e^{A t}||_2 = tau t + asinh(beta |phi_1(t)|),
    beta^2 = ((A_11 - A_22)/2)^2 + ((A_12 + A_21)/2)^2   (>= max(delta, 0)).

The supremum of ``f(t) = (tau - c) t + asinh(beta |phi_1(t)|)`` has one interior
critical point at most (squared first-order condition is linear in ``phi_1^2``),
so it is found in closed form; ``proofs/p04_expm_closed_form.py`` derives this
and ``tests/bounds/test_expbounds.py`` checks it against mpmath at 50 digits.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (20)-(24). Classical bounds: eigenvector
condition number (e.g. Van Loan, "The sensitivity of the matrix exponential",
SIAM J. Numer. Anal. 14, 1977), logarithmic norm (Dahlquist, Soderlind), and the
quadratic Lyapunov bound ``||e^{A t}|| <= sqrt(cond P) e^{c t}`` for
``A'P + PA - 2cP <= 0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import CertificateError, ParameterError
from ..model.params import Gains, Mode

__all__ = [
    "ModeConstants",
    "TransientBound",
    "eigenvector_bound",
    "kronecker_factor",
    "ln_norm_expm",
    "lognorm_bound",
    "lyapunov_bound",
    "mode_constants",
    "paper_rates",
    "spectral_abscissa",
    "transient_bound",
    "transient_constant",
    "CONSTANT_LABELS",
]

#: Relative tolerance under which ``c`` is taken equal to the spectral abscissa and
#: ``delta`` equal to zero: floating-point rates computed by two formulas (the
#: paper's Eq. 21 and ``numpy.linalg.eigvals``) differ by a few ulps, and the exact
#: answer jumps from finite to ``+inf`` there.
_REL_TOL = 64 * np.finfo(float).eps


@dataclass(frozen=True)
class TransientBound:
    """A bound ``||e^{A t}||_2 <= e^{a + c t}`` for all ``t >= 0``.

    Attributes
    ----------
    a : float
        The constant (``math.inf`` if no finite constant exists for this ``c``).
    c : float
        The rate (``c < 0`` decay, ``c > 0`` growth), 1/s.
    method : str
        How ``a`` was obtained: ``"exact"`` (closed-form supremum), ``"eigvec"``,
        ``"lognorm"``, ``"lyapunov"`` or ``"numeric"``.
    t_star : float or None
        Where the supremum is attained (``math.inf``: approached as t -> inf;
        ``None`` when the method gives no such point).
    note : str
        One sentence on the case or the scaling used.
    """

    a: float
    c: float
    method: str
    t_star: float | None = None
    note: str = ""


def _as_square(A: ArrayLike) -> NDArray[np.float64]:
    if isinstance(A, str | bytes):
        raise ParameterError(f"A must be a real square matrix, got the string {A!r:.80}")
    try:
        arr = np.asarray(A)
    except (TypeError, ValueError):  # ragged nested lists
        raise ParameterError(f"A must be a real square matrix (rows of one length), got "
                             f"{A!r:.80}") from None
    if arr.dtype.kind not in "iufc":
        raise ParameterError(f"A must be a real square matrix, got {arr.dtype.kind!r}-kind "
                             f"entries: {A!r:.80}")
    if arr.ndim != 2 or arr.shape[0] != arr.shape[1] or arr.shape[0] == 0:
        raise ParameterError(f"A must be a non-empty square matrix, got shape {arr.shape}")
    if np.iscomplexobj(arr):
        if np.any(arr.imag != 0):
            raise ParameterError("A must be real, got a matrix with non-zero imaginary part")
        arr = arr.real
    try:
        out = np.asarray(arr, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"A must be a real matrix, got dtype {arr.dtype}") from None
    if not np.all(np.isfinite(out)):
        raise ParameterError(f"A must be finite, got {out.tolist()!r}")
    return out


def _rate(c: float) -> float:
    if isinstance(c, str | bytes | bool):
        raise ParameterError(f"rate c must be a real number (1/s), got {c!r}")
    try:
        v = float(c)
    except (TypeError, ValueError):
        raise ParameterError(f"rate c must be a real number, got {c!r}") from None
    if not math.isfinite(v):
        raise ParameterError(f"rate c must be finite, got {v!r}")
    return v


def spectral_abscissa(A: ArrayLike) -> float:
    """``max Re(lambda)`` over the eigenvalues of ``A`` (1/s)."""
    A_ = _as_square(A)
    if A_.shape == (2, 2):
        tau, delta, _ = _tau_delta_beta(A_)
        return tau + (math.sqrt(delta) if delta > 0 else 0.0)
    return float(np.max(np.linalg.eigvals(A_).real))


def kronecker_factor(A: ArrayLike) -> tuple[NDArray[np.float64], int] | None:
    """``(B, m)`` if ``A == B (x) I_m`` or ``A == I_m (x) B`` exactly, with B 2x2.

    Both forms have ``||e^{A t}|| = ||e^{B t}||`` (the Kronecker product of the
    exponential with the identity is unitarily similar to a block diagonal with
    copies of ``e^{B t}``), so every constant of ``A`` equals that of ``B``.
    """
    A_ = _as_square(A)
    n = A_.shape[0]
    if n % 2 or n < 4:
        return None
    m = n // 2
    B = A_[::m, ::m].copy()
    if np.array_equal(np.kron(B, np.eye(m)), A_):
        return B, m
    B2 = A_[:2, :2].copy()
    if np.array_equal(np.kron(np.eye(m), B2), A_):
        return B2, m
    return None


def _tau_delta_beta(B: NDArray[np.float64]) -> tuple[float, float, float]:
    p = 0.5 * (B[0, 0] - B[1, 1])
    q, r = float(B[0, 1]), float(B[1, 0])
    tau = 0.5 * float(B[0, 0] + B[1, 1])
    delta = p * p + q * r
    scale = p * p + abs(q * r)
    if abs(delta) <= _REL_TOL * scale:
        delta = 0.0
    beta = math.hypot(p, 0.5 * (q + r))
    return tau, float(delta), float(beta)


def ln_norm_expm(A: ArrayLike, t: float) -> float:
    """``ln ||e^{A t}||_2`` (closed form for 2x2 and Kronecker forms, else scipy expm).

    Parameters
    ----------
    A : (n, n) array_like
    t : float
        Time, s.

    Returns
    -------
    float
        ``tau t + asinh(beta |phi_1(t)|)`` for 2x2 (module docstring).
    """
    A_ = _as_square(A)
    kf = kronecker_factor(A_)
    if kf is not None:
        A_ = kf[0]
    t = float(t)
    if A_.shape == (2, 2):
        tau, delta, beta = _tau_delta_beta(A_)
        if delta > 0:
            w = math.sqrt(delta)
            phi1 = math.sinh(w * t) / w
        elif delta < 0:
            w = math.sqrt(-delta)
            phi1 = math.sin(w * t) / w
        else:
            phi1 = t
        return tau * t + math.asinh(beta * abs(phi1))
    from scipy.linalg import expm

    return float(math.log(np.linalg.norm(expm(A_ * t), 2)))


def _det_2x2(B: NDArray[np.float64]) -> float:
    """``det B`` rounded once from its exact value (rational arithmetic on the floats)."""
    from fractions import Fraction

    b = [Fraction(float(x)) for x in B.ravel()]
    return float(b[0] * b[3] - b[1] * b[2])


def _exact_2x2(B: NDArray[np.float64], c: float) -> TransientBound:
    tau, delta, beta = _tau_delta_beta(B)
    d = c - tau  # f(t) = -d t + asinh(beta |phi_1(t)|)
    if delta > 0:
        w = math.sqrt(delta)
        # lam = tau + w cancels when tau < 0 and w ~ -tau (issue 21: [[-3e16, -1e16],
        # [-3e16, -1e16]] has lam = 0 but tau + w = 4 or 0 by rounding, and then d = w
        # divided by zero); lam * (tau - w) = det B, computed exactly from the entries
        lam = tau + w if tau >= 0.0 else _det_2x2(B) / (tau - w)
        tol = _REL_TOL * max(1.0, abs(lam), abs(c))
        if c < lam - tol:
            return TransientBound(math.inf, c, "exact", None,
                                  "c below the spectral abscissa (real eigenvalues)")
        if c <= lam + tol:
            # d = w: f increases monotonically to ln(beta / w) (beta >= w).
            return TransientBound(math.log(beta / w), c, "exact", math.inf,
                                  "c = spectral abscissa, distinct real eigenvalues: "
                                  "sup = ln(beta/w), approached as t -> inf")
        if beta <= d:
            return TransientBound(0.0, c, "exact", 0.0, "f decreasing: sup at t = 0")
        # d^2 - w^2 = (d - w)(d + w) = (c - lam)(d + w): no cancellation
        s = w * w * (beta * beta - d * d) / (beta * beta * ((c - lam) * (d + w)))
        t_star = math.asinh(math.sqrt(s)) / w
        a = -d * t_star + math.asinh(beta * math.sqrt(s) / w)
        return TransientBound(a, c, "exact", t_star,
                              "distinct real eigenvalues: one interior critical point")
    if delta < 0:
        w = math.sqrt(-delta)
        tol = _REL_TOL * max(1.0, abs(tau), abs(c))
        if c < tau - tol:
            return TransientBound(math.inf, c, "exact", None,
                                  "c below the spectral abscissa (complex eigenvalues)")
        if c <= tau + tol:
            return TransientBound(math.asinh(beta / w), c, "exact", math.pi / (2 * w),
                                  "c = spectral abscissa, complex eigenvalues: periodic, "
                                  "sup = asinh(beta/w)")
        if beta <= d:
            return TransientBound(0.0, c, "exact", 0.0, "f decreasing: sup at t = 0")
        s = w * w * (beta * beta - d * d) / (beta * beta * (w * w + d * d))
        t_star = math.asin(math.sqrt(s)) / w
        a = -d * t_star + math.asinh(beta * math.sqrt(s) / w)
        return TransientBound(a, c, "exact", t_star,
                              "complex eigenvalues: critical point in the first quarter "
                              "period; later periods are lower by d*pi/w each")
    # delta == 0: repeated eigenvalue tau.
    tol = _REL_TOL * max(1.0, abs(tau), abs(c))
    if beta == 0.0:  # A = tau I
        if c < tau - tol:
            return TransientBound(math.inf, c, "exact", None, "A = tau I and c < tau")
        return TransientBound(0.0, c, "exact", 0.0, "A = tau I: ||e^{At}|| = e^{tau t}")
    if c <= tau + tol:
        return TransientBound(math.inf, c, "exact", None,
                              "Jordan block and c <= its eigenvalue: t e^{tau t} growth")
    if beta <= d:
        return TransientBound(0.0, c, "exact", 0.0, "f decreasing: sup at t = 0")
    t_star = math.sqrt(beta * beta - d * d) / (beta * d)
    a = math.log((beta + math.sqrt(beta * beta - d * d)) / d) - math.sqrt(
        1.0 - (d / beta) ** 2
    )
    return TransientBound(a, c, "exact", t_star, "Jordan block: one interior critical point")


def _numeric(A: NDArray[np.float64], c: float) -> TransientBound:
    """Grid plus bounded refinement for general matrices, only for c > abscissa."""
    from scipy.linalg import expm
    from scipy.optimize import minimize_scalar

    alpha = float(np.max(np.linalg.eigvals(A).real))
    if c < alpha - _REL_TOL * max(1.0, abs(alpha)):
        return TransientBound(math.inf, c, "exact", None, "c below the spectral abscissa")
    eb = eigenvector_bound(A)
    if not c > alpha + 1e-9 * max(1.0, abs(alpha)) or not math.isfinite(eb.a):
        raise ParameterError(
            f"transient_constant for a general {A.shape[0]}x{A.shape[0]} matrix needs "
            f"c > spectral abscissa {alpha!r} and a diagonalizable A (got c={c!r}); "
            "exact answers are available for 2x2 and B (x) I_m"
        )
    # For t > T, eb.a + (alpha - c) t < 0 <= f(0): the sup lies in [0, T].
    T = max(eb.a / (c - alpha), 1e-12) * 1.05
    ts = np.linspace(0.0, T, 801)

    def f(t: float) -> float:
        return float(math.log(np.linalg.norm(expm(A * t), 2)) - c * t)

    vals = np.array([f(t) for t in ts])
    i = int(np.argmax(vals))
    lo, hi = ts[max(i - 1, 0)], ts[min(i + 1, len(ts) - 1)]
    if hi > lo:
        res = minimize_scalar(lambda t: -f(t), bounds=(lo, hi), method="bounded",
                              options={"xatol": 1e-12 * max(1.0, T)})
        if -res.fun > vals[i]:
            return TransientBound(float(-res.fun), c, "numeric", float(res.x),
                                  "grid on [0, T] + bounded refinement (not a proof)")
    return TransientBound(float(vals[i]), c, "numeric", float(ts[i]),
                          "grid on [0, T] + bounded refinement (not a proof)")


def transient_bound(A: ArrayLike, c: float) -> TransientBound:
    """The smallest ``a`` with ``||e^{A t}||_2 <= e^{a + c t}`` for all ``t >= 0``.

    Parameters
    ----------
    A : (n, n) array_like
        Real square matrix. Exact for n = 1, n = 2 and ``B (x) I_m`` /
        ``I_m (x) B`` with B 2x2 (the matrices of Eq. 17); a numerical search
        (``method="numeric"``) otherwise.
    c : float
        Rate, 1/s: ``-alpha_i`` for Eq. (20), ``+alpha_4`` for Eq. (22).

    Returns
    -------
    TransientBound
        ``a = +inf`` if ``c`` is below the spectral abscissa, or equal to it
        with a Jordan block.

    Raises
    ------
    ParameterError
        Non-square, empty, ragged, complex, non-numeric or non-finite ``A``;
        non-finite or non-numeric ``c`` (strings and booleans included).

    Notes
    -----
    See the module docstring for the closed form. References: Eq. (20)-(22).

    Examples
    --------
    >>> import numpy as np
    >>> A = np.array([[0.0, 1.0], [-2.0, -3.0]])  # eigenvalues -1, -2
    >>> round(transient_constant(A, -1.0), 6)  # ln(beta / w) = ln sqrt(10)
    1.151293
    """
    A_ = _as_square(A)
    c_ = _rate(c)
    kf = kronecker_factor(A_)
    if kf is not None:
        A_ = kf[0]
    if A_.shape == (1, 1):
        lam = float(A_[0, 0])
        if c_ < lam - _REL_TOL * max(1.0, abs(lam)):
            return TransientBound(math.inf, c_, "exact", None, "1x1: c below the eigenvalue")
        return TransientBound(0.0, c_, "exact", 0.0, "1x1: e^{(lam - c) t} <= 1")
    if A_.shape == (2, 2):
        # a(A, c) = a(A / s, c / s) and t*(A, c) = t*(A / s, c / s) / s: far from 1 the
        # closed form works on the matrix scaled by a power of two (exact), since its
        # squares and products of four entries over- or underflow (entries near 1e86)
        big = max(float(np.max(np.abs(A_))), abs(c_))
        if big > 2.0**60 or 0.0 < big < 2.0**-20:
            # 2^(e - 1) <= big < 2^e: a power of two that is a finite float up to 1e308
            s = math.ldexp(1.0, math.frexp(big)[1] - 1)
            tb = _exact_2x2(A_ / s, c_ / s)
            t_star = None if tb.t_star is None else tb.t_star / s
            return TransientBound(tb.a, c_, tb.method, t_star,
                                  tb.note + f" (computed on A / {s:.3g})")
        return _exact_2x2(A_, c_)
    return _numeric(A_, c_)


def transient_constant(A: ArrayLike, c: float, *, require_finite: bool = False) -> float:
    """``sup_{t>=0} (ln ||e^{A t}||_2 - c t)``; see :func:`transient_bound`.

    Parameters
    ----------
    A : (n, n) array_like
    c : float
    require_finite : bool, default False
        Raise instead of returning ``+inf``.

    Raises
    ------
    ParameterError
        As :func:`transient_bound`, and if ``require_finite`` and no finite
        constant exists for this rate.
    """
    tb = transient_bound(A, c)
    if require_finite and not math.isfinite(tb.a):
        raise ParameterError(
            f"no finite a with ||e^(A t)|| <= e^(a + c t) for c={tb.c!r}: c must exceed "
            f"the spectral abscissa {spectral_abscissa(A)!r} (or equal it without a "
            "Jordan block)"
        )
    return tb.a


# --------------------------------------------------------------------- classical bounds
def eigenvector_bound(A: ArrayLike) -> TransientBound:
    """``a = ln cond_2(V)`` at rate ``c = spectral abscissa``, ``A = V diag(lambda) V^-1``.

    Scaling: the columns of ``V`` have unit 2-norm (``numpy.linalg.eig``); that
    is the usual textbook choice, not the optimal diagonal scaling. ``a = inf``
    for a defective (Jordan) matrix.
    """
    A_ = _as_square(A)
    lam, V = np.linalg.eig(A_)
    alpha = float(np.max(lam.real))
    cond = float(np.linalg.cond(V))
    if not math.isfinite(cond) or cond > 1.0 / (1e3 * np.finfo(float).eps):
        return TransientBound(math.inf, alpha, "eigvec", None,
                              "eigenvector matrix singular: A is defective")
    return TransientBound(math.log(cond), alpha, "eigvec", None,
                          "ln cond_2(V), eigenvector columns of unit 2-norm")


def lognorm_bound(A: ArrayLike) -> TransientBound:
    """``a = 0`` at rate ``c = mu_2(A) = lambda_max((A + A')/2)`` (logarithmic norm)."""
    A_ = _as_square(A)
    mu = float(np.max(np.linalg.eigvalsh(0.5 * (A_ + A_.T))))
    return TransientBound(0.0, mu, "lognorm", 0.0, "||e^{At}|| <= e^{mu_2(A) t}")


def lyapunov_bound(A: ArrayLike, c: float) -> TransientBound:
    """``a = (1/2) ln cond(P)`` minimised over ``P > 0`` with ``A'P + PA - 2 c P <= 0``.

    Solved as an SDP with cvxpy + Clarabel (imported lazily): ``I <= P <= g I``,
    minimise ``g``. The answer is re-verified without the solver (eigenvalues of
    the LMI at the returned P, relative tolerance 1e-7), otherwise
    :class:`CertificateError`. For ``A'P + PA + 2 alpha P <= 0`` (the paper's
    sign) pass ``c = -alpha``.

    Raises
    ------
    CertificateError
        Solver failure, infeasibility (e.g. ``c`` below the spectral abscissa),
        or a returned P that fails re-verification.
    """
    A_ = _as_square(A)
    c_ = _rate(c)
    kf = kronecker_factor(A_)
    if kf is not None:
        A_ = kf[0]
    n = A_.shape[0]
    if n == 2:  # the paper's blocks: Clarabel directly, without importing cvxpy (~1 s)
        status, Pv = _lyapunov_sdp_2x2(A_, c_)
        return _checked_lyapunov(A_, c_, Pv, status)
    import cvxpy as cp

    P = cp.Variable((n, n), symmetric=True)
    g = cp.Variable()
    lmi = A_.T @ P + P @ A_ - 2.0 * c_ * P
    cons = [P >> np.eye(n), g * np.eye(n) - P >> 0, -(lmi + lmi.T) / 2 >> 0]
    prob = cp.Problem(cp.Minimize(g), cons)
    import warnings

    try:
        with warnings.catch_warnings():
            # "Solution may be inaccurate" at a rate on the spectral abscissa: the
            # re-verification below decides.
            warnings.simplefilter("ignore", UserWarning)
            prob.solve(solver=cp.CLARABEL)
    except cp.error.SolverError as exc:  # pragma: no cover - solver breakdown
        raise CertificateError(f"Lyapunov SDP failed: {exc}", status="error") from exc
    if prob.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or P.value is None:
        raise CertificateError(
            f"Lyapunov SDP for c={c_!r} not solved (status {prob.status})",
            status=str(prob.status),
        )
    return _checked_lyapunov(A_, c_, P.value, str(prob.status))


def _lyapunov_sdp_2x2(A: NDArray[np.float64], c: float) -> tuple[str, NDArray[np.float64]]:
    """:func:`lyapunov_bound`'s SDP for 2x2 ``A`` on Clarabel's API, ``[[a, b], [b, d]] >= 0``
    as ``(a + d, a - d, 2 b)`` in the second-order cone; variables ``(p11, p12, p22, g)``;
    cones ``S0 + sum_v x_v S_v >= 0`` for ``P - I``, ``g I - P``, ``-(A'P + PA - 2cP)``."""
    import clarabel
    import scipy.sparse as sp

    W = np.array([[[1.0, 0], [0, 1]], [[1.0, 0], [0, -1]], [[0, 1.0], [1, 0]]])
    basis = [np.array(B, float) for B in ([[1, 0], [0, 0]], [[0, 1], [1, 0]], [[0, 0], [0, 1]])]
    eye, zero = np.eye(2), np.zeros((2, 2))
    cones = [(-eye, basis + [zero]), (zero, [-B for B in basis] + [eye]),
             (zero, [-(A.T @ B + B @ A - 2.0 * c * B) for B in basis] + [zero])]
    Am = -np.vstack([np.stack([np.einsum("rij,ij->r", W, M) for M in Sv], axis=1)
                     for _, Sv in cones])
    b = np.concatenate([np.einsum("rij,ij->r", W, S0) for S0, _ in cones])
    (settings := clarabel.DefaultSettings()).verbose = False
    try:
        sol = clarabel.DefaultSolver(sp.csc_matrix((4, 4)), np.array([0, 0, 0, 1.0]), sp.csc_matrix(
            Am), b, [clarabel.SecondOrderConeT(3)] * 3, settings).solve()
    except Exception as exc:  # noqa: BLE001 - any solver fault is reported, never raw
        raise CertificateError(f"Lyapunov SDP failed: {exc}", status="error") from None
    status = {"Solved": "optimal", "AlmostSolved": "optimal_inaccurate"}.get(str(sol.status), "")
    if status not in ("optimal", "optimal_inaccurate"):
        raise CertificateError(f"Lyapunov SDP for c={c!r} not solved (status {sol.status})",
                               status=str(sol.status))
    return status, np.array([[sol.x[0], sol.x[1]], [sol.x[1], sol.x[2]]], dtype=float)


def _checked_lyapunov(A_: NDArray[np.float64], c_: float, P: Any, status: str) -> TransientBound:
    """Re-verify a solver's ``P`` without the solver and build the bound."""
    if P is None or not np.all(np.isfinite(P)):
        raise CertificateError(f"Lyapunov SDP for c={c_!r}: no finite P", status=status)
    Pv = 0.5 * (P + P.T)
    ev = np.linalg.eigvalsh(Pv)
    L = A_.T @ Pv + Pv @ A_ - 2.0 * c_ * Pv
    worst = float(np.max(np.linalg.eigvalsh(0.5 * (L + L.T))))
    if ev[0] <= 0 or worst > 1e-7 * float(ev[-1]):
        raise CertificateError(
            f"Lyapunov P fails re-verification: min eig P = {ev[0]!r}, "
            f"max eig(A'P + PA - 2cP) = {worst!r}",
            status=status,
            condition="A'P + PA - 2cP <= 0",
        )
    return TransientBound(0.5 * math.log(float(ev[-1] / ev[0])), c_, "lyapunov", None,
                          f"(1/2) ln cond(P), SDP residual {worst:.1e}")


# --------------------------------------------------------------------- the paper's rates
def paper_rates(gains: Gains) -> dict[Mode, float]:
    """alpha_1..alpha_4 as printed in Eq. (21) and (23).

    ``alpha_1 = min |Re(-k_d/2 +- sqrt(k_d^2 - 4 k_eta)/2)|``, same with ``k_g`` for
    ``alpha_2 = alpha_3``, and ``alpha_4 = max |Re(-k_d/2 +- sqrt(k_d^2 + 4 k_zeta)/2)|``.
    For A_4 (one positive, one negative eigenvalue) that max is the magnitude of
    the *stable* eigenvalue, ``k_d/2 + sqrt(k_d^2/4 + k_zeta)``, not the growth
    rate ``-k_d/2 + sqrt(k_d^2/4 + k_zeta)``.
    """
    def roots(k: float, sign: float) -> tuple[complex, complex]:
        disc = complex(gains.k_d**2 + sign * 4.0 * k)
        sq = disc**0.5
        return (-gains.k_d / 2 + sq / 2, -gains.k_d / 2 - sq / 2)

    a1 = min(abs(z.real) for z in roots(gains.k_eta, -1.0))
    a2 = min(abs(z.real) for z in roots(gains.k_g, -1.0))
    a4 = max(abs(z.real) for z in roots(gains.k_zeta, +1.0))
    return {Mode.ATTRACTION: a1, Mode.AVOID_1: a2, Mode.AVOID_2: a2, Mode.REPULSION: a4}


@dataclass(frozen=True)
class ModeConstants:
    """Per-mode bounds and the aggregated constants of Eq. (24) under one reading.

    Attributes
    ----------
    label, method : str
    bounds : dict of Mode -> TransientBound
        ``||e^{A_p t}|| <= e^{a_p + c_p t}`` (``c_p < 0`` for p = 1..3).
    alpha_minus, alpha_plus, a : float
        ``alpha^-``, ``alpha^+``, ``a = max_p a_p`` of Eq. (24).
    """

    label: str
    method: str
    bounds: dict[Mode, TransientBound] = field(hash=False)
    alpha_minus: float
    alpha_plus: float
    a: float


#: Labels understood by :func:`mode_constants`, with what they mean.
CONSTANT_LABELS: dict[str, str] = {
    "paper": "rates as printed (Eq. 21, 23: alpha_4 = max|Re|, the stable eigenvalue of "
    "A_4); a_i = exact constant of each mode at its own rate alpha_i (Eq. 20, 22); "
    "a = max a_i (Eq. 24)",
    "tight": "alpha^- = min spectral-abscissa magnitude of A_1..A_3, alpha^+ = growth rate "
    "of A_4 (its positive eigenvalue); every stable mode bounded at the shared rate "
    "-alpha^- (what the proof uses); a = max exact constant",
    "eigvec": "a_i = ln cond_2(V_i), unit-norm eigenvectors, at the spectral abscissa",
    "lognorm": "a_i = 0 at rate mu_2(A_i) (log-norm); alpha^- = -max mu_2 over modes 1..3",
    "lyapunov": "a_i = (1/2) ln cond(P_i), P_i from the SDP at the tight shared rates",
}


def mode_constants(gains: Gains, label: str = "tight") -> ModeConstants:
    """The constants (a_p, alpha^-, alpha^+, a) of Eq. (20)-(24) under one reading.

    Parameters
    ----------
    gains : Gains
    label : {"paper", "tight", "eigvec", "lognorm", "lyapunov"}
        See :data:`CONSTANT_LABELS`.

    Returns
    -------
    ModeConstants

    Raises
    ------
    ParameterError
        Unknown label.
    CertificateError
        ``"lyapunov"`` when an SDP fails re-verification.
    """
    from ..model.modes import block_matrix

    if label not in CONSTANT_LABELS:
        raise ParameterError(
            f"label must be one of {sorted(CONSTANT_LABELS)}, got {label!r}"
        )
    B = {m: block_matrix(gains, m) for m in Mode}
    stable = [Mode.ATTRACTION, Mode.AVOID_1, Mode.AVOID_2]
    growth = spectral_abscissa(B[Mode.REPULSION])
    alpha_min = min(-spectral_abscissa(B[m]) for m in stable)
    bounds: dict[Mode, TransientBound]
    if label == "paper":
        r = paper_rates(gains)
        bounds = {m: transient_bound(B[m], -r[m]) for m in stable}
        bounds[Mode.REPULSION] = transient_bound(B[Mode.REPULSION], r[Mode.REPULSION])
        am, ap = min(r[m] for m in stable), r[Mode.REPULSION]
    elif label == "tight":
        bounds = {m: transient_bound(B[m], -alpha_min) for m in stable}
        bounds[Mode.REPULSION] = transient_bound(B[Mode.REPULSION], growth)
        am, ap = alpha_min, growth
    elif label == "eigvec":
        bounds = {m: eigenvector_bound(B[m]) for m in Mode}
        am = min(-bounds[m].c for m in stable)
        ap = bounds[Mode.REPULSION].c
    elif label == "lognorm":
        bounds = {m: lognorm_bound(B[m]) for m in Mode}
        am = min(-bounds[m].c for m in stable)
        ap = bounds[Mode.REPULSION].c
    else:
        bounds = {m: lyapunov_bound(B[m], -alpha_min) for m in stable}
        bounds[Mode.REPULSION] = lyapunov_bound(B[Mode.REPULSION], growth)
        am, ap = alpha_min, growth
    a = max(b.a for b in bounds.values())
    return ModeConstants(label, CONSTANT_LABELS[label], bounds, am, ap, a)
