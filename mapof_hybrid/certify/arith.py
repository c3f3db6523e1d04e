"""Exact rational and rigorous interval arithmetic for certificate checking.

Two interchangeable back ends decide the matrix inequalities of a
:class:`~mapof_hybrid.certify.verify.DwellCertificate`:

* ``"fractions"`` (the reference): :class:`fractions.Fraction` matrices, an exact
  ``LDL^T`` test, and :mod:`mpmath` ``iv`` enclosures of ``exp(A T)`` (Taylor
  polynomial with a remainder bound, scaling and squaring, 120 bits);
* ``"flint"`` (default; python-flint): ``fmpq_mat`` exact rationals and Arb balls
  (``arb_mat.exp``, rigorous error bounds, 120 bits). The same decisions about
  100x faster per enclosure.

Both decide the same question exactly (an interval test may only say "not proved"
when the enclosure is too wide, never "proved" wrongly). Imports neither cvxpy nor a
solver.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from fractions import Fraction
from typing import Any

from ..errors import ParameterError

__all__ = [
    "FMat",
    "expm_enclosure",
    "is_positive_definite",
    "to_fractions",
]

FMat = tuple[tuple[Fraction, ...], ...]

#: Working precision (bits) of every interval enclosure.
PREC = 120


# --------------------------------------------------------------------------- exact algebra
def to_fractions(M: Any, name: str = "matrix", *, symmetric: bool = False) -> FMat:
    """A square matrix as exact rationals (floats are converted exactly).

    Accepts nested sequences of float, int, Fraction or ``"p/q"`` strings. With
    ``symmetric=True`` the upper triangle is mirrored, so the result is exactly
    symmetric (how solver output is rounded).

    Raises
    ------
    ParameterError
        Not square, or a non-finite entry.
    """
    rows = [list(r) for r in M]
    n = len(rows)
    if n == 0 or any(len(r) != n for r in rows):
        raise ParameterError(f"{name} must be a non-empty square matrix, got {rows!r}")
    out = []
    for r in rows:
        row = []
        for v in r:
            if isinstance(v, Fraction):
                row.append(v)
            elif isinstance(v, str):
                row.append(Fraction(v))
            else:
                f = float(v)
                if not math.isfinite(f):
                    raise ParameterError(f"{name} must be finite, got entry {v!r}")
                row.append(Fraction(f))
        out.append(tuple(row))
    return _sym_upper(tuple(out)) if symmetric else tuple(out)


def _mul(A: FMat, B: FMat) -> FMat:
    n = len(A)
    return tuple(
        tuple(sum((A[i][k] * B[k][j] for k in range(n)), Fraction(0)) for j in range(n))
        for i in range(n)
    )


def _T(A: FMat) -> FMat:
    return tuple(zip(*A, strict=True))


def _add(*Ms: FMat, coef: Sequence[Fraction] | None = None) -> FMat:
    c = [Fraction(1)] * len(Ms) if coef is None else list(coef)
    n = len(Ms[0])
    return tuple(
        tuple(sum((ck * M[i][j] for ck, M in zip(c, Ms, strict=True)), Fraction(0))
              for j in range(n))
        for i in range(n)
    )


def _lyap(A: FMat, P: FMat) -> FMat:
    """A'P + P A, exactly."""
    AP = _mul(_T(A), P)
    return _add(AP, _T(AP))


def is_positive_definite(M: FMat) -> bool:
    """Exact test of ``M = M' > 0`` by ``LDL^T`` without pivoting (Sylvester).

    Returns False for a non-symmetric matrix.

    Examples
    --------
    >>> from fractions import Fraction as F
    >>> is_positive_definite(((F(2), F(1)), (F(1), F(1))))
    True
    >>> is_positive_definite(((F(1), F(2)), (F(2), F(1))))
    False
    """
    n = len(M)
    if any(M[i][j] != M[j][i] for i in range(n) for j in range(i)):
        return False
    return _ldl_pd([list(r) for r in M])


def _ldl_pd(a: list[list[Any]]) -> bool:
    """``LDL^T`` without pivoting on a symmetric ``a`` (overwritten): every pivot > 0.
    Exact on Fractions and on flint's fmpq alike."""
    n = len(a)
    for k in range(n):
        if a[k][k] <= 0:
            return False
        for i in range(k + 1, n):
            f = a[i][k] / a[k][k]
            for j in range(k + 1, n):
                a[i][j] -= f * a[k][j]
    return True


def _neg(M: FMat) -> FMat:
    return tuple(tuple(-v for v in r) for r in M)


def _sym_upper(M: FMat) -> FMat:
    """The symmetric matrix with M's upper triangle (the certificate's convention)."""
    n = len(M)
    return tuple(tuple(M[min(i, j)][max(i, j)] for j in range(n)) for i in range(n))


# --------------------------------------------------------------------------- intervals
def _iv() -> Any:
    from mpmath import iv

    return iv


def _endpoints(x: Any) -> tuple[Fraction, Fraction]:
    """Exact endpoints of an mpmath interval (read from its raw binary representation:
    converting through ``mpf`` would round to the working precision)."""
    from mpmath.libmp import to_rational

    lo, hi = (to_rational(v) for v in x._mpi_)
    return Fraction(*lo), Fraction(*hi)


def _frac_iv(q: Fraction) -> Any:
    iv = _iv()
    return iv.mpf(q.numerator) / iv.mpf(q.denominator)


def expm_enclosure(A: FMat, T: Fraction, *, prec: int = 120) -> list[list[Any]]:
    """Interval matrix (mpmath ``iv``) that contains ``exp(A T)``.

    Scaling and squaring: ``B = A T / 2^s`` with ``||B||_inf <= 1/2``, the Taylor
    polynomial of degree ``N`` evaluated in interval arithmetic, plus every entry
    widened by the remainder bound ``||B||^(N+1) / (N+1)! / (1 - ||B|| / (N+2))``
    (which bounds ``||sum_{k>N} B^k / k!||_inf`` and hence every entry), then ``s``
    interval squarings. All roundings are outward, so the result is rigorous.
    """
    iv = _iv()
    old = iv.prec
    iv.prec = prec
    try:
        n = len(A)
        normA = max(sum(abs(v) for v in r) for r in A) * abs(T)
        s = 0
        while normA / (2**s) > Fraction(1, 2):
            s += 1
        scale = T / (2**s)
        B = [[_frac_iv(A[i][j] * scale) for j in range(n)] for i in range(n)]
        nb = normA / (2**s)
        N = 18
        term = [[iv.mpf(1 if i == j else 0) for j in range(n)] for i in range(n)]
        S = [row[:] for row in term]
        for k in range(1, N + 1):
            term = [
                [sum((term[i][m] * B[m][j] for m in range(n)), iv.mpf(0)) / k for j in range(n)]
                for i in range(n)
            ]
            S = [[S[i][j] + term[i][j] for j in range(n)] for i in range(n)]
        rem = nb ** (N + 1) / math.factorial(N + 1) / (1 - nb / (N + 2))
        r = _frac_iv(rem)
        S = [[S[i][j] + iv.mpf([-r.b, r.b]) for j in range(n)] for i in range(n)]
        for _ in range(s):
            S = [
                [sum((S[i][m] * S[m][j] for m in range(n)), iv.mpf(0)) for j in range(n)]
                for i in range(n)
            ]
        return S
    finally:
        iv.prec = old


def _negdef_interval(M: list[list[Any]]) -> bool:
    """True if every symmetric matrix in the interval matrix ``M`` is negative definite.

    Midpoint ``C`` and radius ``R`` (exact rationals from the interval endpoints),
    ``||Delta||_2 <= max row sum of R`` for symmetric ``|Delta| <= R``, then the exact
    test ``-(C + r I) > 0``. Uses the upper triangle (the matrix is symmetric).
    """
    n = len(M)
    C = [[Fraction(0)] * n for _ in range(n)]
    R = [[Fraction(0)] * n for _ in range(n)]
    for i in range(n):
        for j in range(i, n):
            a, b = _endpoints(M[i][j])
            C[i][j] = C[j][i] = (a + b) / 2
            R[i][j] = R[j][i] = (b - a) / 2
    r = max(sum(row) for row in R)
    shifted = tuple(tuple(-(C[i][j] + (r if i == j else 0)) for j in range(n)) for i in range(n))
    return is_positive_definite(shifted)


def _gc_jump(E: list[list[Any]], P_dst: FMat, P_src: FMat) -> list[list[Any]]:
    """Interval matrix ``E' P_dst E - P_src``."""
    iv = _iv()
    old = iv.prec
    iv.prec = 120
    try:
        n = len(E)
        Pd = [[_frac_iv(v) for v in r] for r in P_dst]
        PE = [[sum((Pd[i][k] * E[k][j] for k in range(n)), iv.mpf(0)) for j in range(n)]
              for i in range(n)]
        M = [[sum((E[k][i] * PE[k][j] for k in range(n)), iv.mpf(0)) - _frac_iv(P_src[i][j])
              for j in range(n)] for i in range(n)]
        return M
    finally:
        iv.prec = old




# --------------------------------------------------------------------------- back ends
class FractionBackend:
    """The reference back end: tuples of :class:`~fractions.Fraction` and mpmath ``iv``."""

    name = "fractions"

    def mat(self, M: FMat) -> FMat:
        return M

    def lyap(self, A: FMat, P: FMat) -> FMat:
        return _lyap(A, P)

    def lin(self, coef: Sequence[Fraction], Ms: Sequence[FMat]) -> FMat:
        return _add(*Ms, coef=list(coef))

    def pd(self, M: FMat) -> bool:
        return is_positive_definite(M)

    def nd(self, M: FMat) -> bool:
        return is_positive_definite(_neg(M))

    def jump_nd(self, A: FMat, T: Fraction, P_dst: FMat, P_src: FMat) -> bool:
        """``exp(A'T) P_dst exp(A T) - P_src < 0`` for every matrix of the enclosure."""
        return _negdef_interval(_gc_jump(expm_enclosure(A, T), P_dst, P_src))


def _flint() -> Any:
    try:
        import flint
    except ImportError:  # pragma: no cover - python-flint is a dependency
        return None
    return flint


class FlintBackend:
    """python-flint: ``fmpq_mat`` exact rationals and Arb balls (``arb_mat.exp``)."""

    name = "flint"

    def __init__(self) -> None:
        fl = _flint()
        if fl is None:  # pragma: no cover - python-flint is a dependency
            raise ImportError("python-flint is not installed")
        self.fl = fl

    def mat(self, M: FMat) -> Any:
        fmpq = self.fl.fmpq
        n = len(M)
        return self.fl.fmpq_mat(n, n, [fmpq(v.numerator, v.denominator) for r in M for v in r])

    def lyap(self, A: Any, P: Any) -> Any:
        AP = A.transpose() * P
        return AP + AP.transpose()

    def lin(self, coef: Sequence[Fraction], Ms: Sequence[Any]) -> Any:
        fmpq = self.fl.fmpq
        out = None
        for c, M in zip(coef, Ms, strict=True):
            term = M * fmpq(c.numerator, c.denominator)
            out = term if out is None else out + term
        return out

    def pd(self, M: Any) -> bool:
        n = M.nrows()
        if M != M.transpose():
            return False
        return _ldl_pd([[M[i, j] for j in range(n)] for i in range(n)])

    def nd(self, M: Any) -> bool:
        return self.pd(-M)

    def _exact(self, x: Any) -> Any:
        """An arb's midpoint or radius (a dyadic number) as an exact fmpq."""
        m, e = x.man_exp()
        e = int(e)
        fmpq = self.fl.fmpq
        return fmpq(int(m)) * fmpq(2) ** e if e >= 0 else fmpq(int(m), 2 ** (-e))

    def jump_nd(self, A: Any, T: Fraction, P_dst: Any, P_src: Any) -> bool:
        """``exp(A'T) P_dst exp(A T) - P_src < 0`` on the Arb enclosure: midpoint ``C``,
        radius ``R`` as exact rationals, ``||Delta||_2 <= max row sum of R``, then the
        exact test ``-(C + r I) > 0`` (as the reference back end)."""
        fl = self.fl
        n = A.nrows()
        with fl.ctx.workprec(PREC):
            Aa = fl.arb_mat(A) * fl.arb(fl.fmpq(T.numerator, T.denominator))
            E = Aa.exp()
            M = E.transpose() * fl.arb_mat(P_dst) * E - fl.arb_mat(P_src)
            if any(not M[i, j].is_finite() for i in range(n) for j in range(n)):
                return False
            C = [[self._exact(M[i, j].mid()) for j in range(n)] for i in range(n)]
            R = [[self._exact(M[i, j].rad()) for j in range(n)] for i in range(n)]
        # the upper triangle, mirrored: the enclosure of a symmetric matrix
        for i in range(n):
            for j in range(i):
                C[i][j], R[i][j] = C[j][i], R[j][i]
        r = max(sum(row, fl.fmpq(0)) for row in R)
        return _ldl_pd([[-(C[i][j] + (r if i == j else 0)) for j in range(n)]
                             for i in range(n)])


def backend(name: str) -> FractionBackend | FlintBackend:
    """The arithmetic back end ``"flint"`` (default) or ``"fractions"`` (reference)."""
    if name == "flint":
        return FlintBackend() if _flint() is not None else FractionBackend()
    if name == "fractions":
        return FractionBackend()
    raise ParameterError(f"arithmetic must be 'flint' or 'fractions', got {name!r}")
