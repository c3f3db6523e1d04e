"""Dwell-time certificates and their re-verification without the solver.

A :class:`DwellCertificate` stores the rules it certifies (a
:class:`~mapof_hybrid.certify.switching_graph.ClockAutomaton`), the mode matrices and the
Lyapunov matrices, all as exact rationals. :meth:`DwellCertificate.verify`
re-checks every matrix inequality in exact rational arithmetic
(:func:`fractions.Fraction`, an ``LDL^T`` factorisation); where a matrix
exponential enters (method ``"expm"``) it is enclosed rigorously with interval
arithmetic (:mod:`mpmath`'s ``iv``: a Taylor polynomial with a bound on the
remainder, then squaring). Nothing here imports cvxpy, so a certificate saved as
JSON can be checked in a process that never loads the solver.

Conditions checked (``P_l(tau)`` piecewise linear on the breakpoints
``0 = tau_0 < ... < tau_K = H_l`` of location ``l``, constant after ``H_l`` if
the location has a tail):

method ``"pwl"`` (Allerhand & Shaked 2011; clock-dependent, Briat 2015)
    ``P_l(tau_k) > 0``; on every segment, at both ends,
    ``A'P + P A + (P_l(tau_{k+1}) - P_l(tau_k)) / (tau_{k+1} - tau_k) < 0``;
    with a tail ``A'P_l(H) + P_l(H) A < 0``; for every edge ``l -> m`` with guard
    ``tau >= c`` and every breakpoint ``tau_k >= c``: ``P_m(0) - P_l(tau_k) < 0``.
method ``"expm"`` (Geromel & Colaneri 2006)
    ``P_l > 0``, ``A_l'P_l + P_l A_l < 0`` and, for every edge ``l -> m``,
    ``exp(A_l' T_l) P_m exp(A_l T_l) - P_l < 0`` with ``T_l = H_l``.

What a verified certificate proves: ``V(x, l, tau) = x' P_l(tau) x`` decreases
strictly along every flow and does not increase at any switch the rules allow,
so the origin of the *linear* switched system ``x' = A_sigma x`` is globally
exponentially stable for every switching signal that obeys the rules. The
affine terms of Eq. (16) are handled separately (:mod:`mapof_hybrid.certify.lmi`).

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (11), (16)-(17), (29). Geromel & Colaneri,
"Stability and stabilization of continuous-time switched linear systems", SIAM J.
Control Optim. 45 (2006). Allerhand & Shaked, "Robust stability and stabilization
of linear switched systems with dwell time", IEEE TAC 56 (2011). Briat, "Convex
conditions for robust stabilization of uncertain switched systems with guaranteed
minimum and mode-dependent dwell-time", Syst. Control Lett. 78 (2015).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from fractions import Fraction
from typing import Any

from ..errors import CertificateError, ParameterError
from .switching_graph import ClockAutomaton, Edge, Location

__all__ = [
    "DwellCertificate",
    "VerificationReport",
    "expm_enclosure",
    "is_positive_definite",
    "to_fractions",
    "verify_witness",
]

FMat = tuple[tuple[Fraction, ...], ...]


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
    a = [list(r) for r in M]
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


# --------------------------------------------------------------------------- certificate
@dataclass(frozen=True)
class VerificationReport:
    """Outcome of :meth:`DwellCertificate.verify` (only built when every check passed).

    Attributes
    ----------
    n_conditions : int
        Matrix inequalities checked exactly.
    method : str
    exact : bool
        True when every check was in rational arithmetic; False when interval
        enclosures of matrix exponentials were used (still rigorous).
    """

    n_conditions: int
    method: str
    exact: bool


@dataclass(frozen=True)
class DwellCertificate:
    """Multiple-Lyapunov certificate for a switched linear system under dwell rules.

    Attributes
    ----------
    method : {"expm", "pwl"}
    automaton : ClockAutomaton
        The switching rules certified.
    A : dict of int -> matrix
        Mode matrices, exact rationals.
    P : dict of str -> tuple of matrices
        For each location, ``P_l`` at each breakpoint (one matrix for ``"expm"``).
    breakpoints : dict of str -> tuple of Fraction
    value : float
        The dwell parameter certified (s): minimum dwell, maximum unstable dwell,
        or ``T_D2``, as ``quantity`` says.
    quantity : str
    lower_bound, upper_bound : float or None
        From destabilising periodic signals (:mod:`mapof_hybrid.certify.switching_graph`):
        the true critical value lies in ``[lower_bound, value]`` (minimum dwell) or
        ``[value, upper_bound]`` (maximum dwell).
    witness : dict or None
        The destabilising signal behind the bound.
    solver_status : str
    margin : float
        The solver's margin ``t`` (every strict LMI ``<= -t I`` with ``I <= P``).
    notes : str
    """

    method: str
    automaton: ClockAutomaton
    A: dict[int, FMat]
    P: dict[str, tuple[FMat, ...]]
    breakpoints: dict[str, tuple[Fraction, ...]]
    value: float
    quantity: str = "minimum dwell time"
    lower_bound: float | None = None
    upper_bound: float | None = None
    witness: dict[str, Any] | None = None
    solver_status: str = "optimal"
    margin: float = 0.0
    notes: str = field(default="")

    # ..................................................................... checking
    def conditions(self) -> list[tuple[str, str, Any]]:
        """Every inequality as ``(label, kind, matrix)``; kind ``"pd"`` (matrix > 0),
        ``"nd"`` (exact matrix < 0) or ``"nd_iv"`` (interval matrix, all < 0)."""
        if self.method not in ("pwl", "expm"):
            raise CertificateError(f"unknown method {self.method!r}", condition="method")
        out: list[tuple[str, str, Any]] = []
        for loc in self.automaton.locations:
            A = self.A[loc.mode]
            Ps = self.P[loc.name]
            bp = self.breakpoints[loc.name]
            if len(Ps) != len(bp):
                raise CertificateError(
                    f"{loc.name}: {len(Ps)} matrices for {len(bp)} breakpoints",
                    condition=f"shape {loc.name}",
                )
            for k, Pk in enumerate(Ps):
                out.append((f"P_{loc.name}(tau_{k}) > 0", "pd", Pk))
            for k in range(len(bp) - 1):
                h = bp[k + 1] - bp[k]
                D = _add(Ps[k + 1], Ps[k], coef=[1 / h, -1 / h])
                for end in (k, k + 1):
                    out.append(
                        (
                            f"flow {loc.name} segment {k} at tau_{end}",
                            "nd",
                            _add(_lyap(A, Ps[end]), D),
                        )
                    )
            if loc.tail:
                out.append((f"flow {loc.name} tau >= H", "nd", _lyap(A, Ps[-1])))
        for e in self.automaton.edges:
            src = self.automaton.location(e.src)
            P_dst0 = self.P[e.dst][0]
            if self.method == "expm":
                E = expm_enclosure(self.A[src.mode], src.horizon)
                M_iv = _gc_jump(E, P_dst0, self.P[e.src][0])
                out.append((f"jump {e.src}->{e.dst}", "nd_iv", M_iv))
                continue
            for k, tk in enumerate(self.breakpoints[e.src]):
                if tk >= e.after:
                    out.append(
                        (
                            f"jump {e.src}->{e.dst} from tau_{k}",
                            "nd",
                            _add(P_dst0, self.P[e.src][k], coef=[Fraction(1), Fraction(-1)]),
                        )
                    )
        return out

    def verify(self) -> VerificationReport:
        """Re-check every inequality exactly (rationals) or rigorously (intervals).

        Raises
        ------
        CertificateError
            With ``condition`` naming the first inequality that fails.
        """
        n = 0
        for label, kind, M in self.conditions():
            ok = (
                is_positive_definite(M)
                if kind == "pd"
                else is_positive_definite(_neg(M))
                if kind == "nd"
                else _negdef_interval(M)
            )
            if not ok:
                raise CertificateError(
                    f"certificate does not verify: {label} fails",
                    status=self.solver_status,
                    condition=label,
                )
            n += 1
        return VerificationReport(n, self.method, self.method == "pwl")

    # ..................................................................... transforms
    def kron(self, m: int) -> DwellCertificate:
        """The certificate for ``A (x) I_m`` with ``P (x) I_m``.

        ``(A (x) I)'(P (x) I) + (P (x) I)(A (x) I) = (A'P + P A) (x) I``,
        ``exp((A (x) I) t) = exp(A t) (x) I`` and ``M (x) I`` has the eigenvalues of
        ``M``: every inequality carries over, so a certificate for the 2x2 blocks of
        Eq. (17) is one for the 4x4 modes.
        """
        if m < 1:
            raise ParameterError(f"m must be >= 1, got {m}")

        def kr(M: FMat) -> FMat:
            n = len(M)
            return tuple(
                tuple(M[i // m][j // m] if i % m == j % m else Fraction(0) for j in range(n * m))
                for i in range(n * m)
            )

        return replace(
            self,
            A={k: kr(v) for k, v in self.A.items()},
            P={k: tuple(kr(M) for M in v) for k, v in self.P.items()},
            notes=(self.notes + f" lifted with (x) I_{m}").strip(),
        )

    # ..................................................................... JSON
    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary; matrices as ``"p/q"`` strings (exact)."""

        def fm(M: FMat) -> list[list[str]]:
            return [[str(v) for v in r] for r in M]

        return {
            "format": "mapof_hybrid.DwellCertificate/1",
            "method": self.method,
            "quantity": self.quantity,
            "value": self.value,
            "lower_bound": self.lower_bound,
            "upper_bound": self.upper_bound,
            "witness": self.witness,
            "solver_status": self.solver_status,
            "margin": self.margin,
            "notes": self.notes,
            "automaton": {
                "description": self.automaton.description,
                "locations": [
                    {"name": x.name, "mode": x.mode, "horizon": str(x.horizon), "tail": x.tail}
                    for x in self.automaton.locations
                ],
                "edges": [
                    {"src": e.src, "dst": e.dst, "after": str(e.after)}
                    for e in self.automaton.edges
                ],
            },
            "A": {str(k): fm(v) for k, v in self.A.items()},
            "P": {k: [fm(M) for M in v] for k, v in self.P.items()},
            "breakpoints": {k: [str(t) for t in v] for k, v in self.breakpoints.items()},
        }

    def to_json(self) -> str:
        """The certificate as a JSON string (see :meth:`from_json`)."""
        return json.dumps(self.to_dict(), indent=1)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> DwellCertificate:
        """Inverse of :meth:`to_dict`.

        Raises
        ------
        CertificateError
            Missing keys or a malformed entry.
        """
        try:
            aut = d["automaton"]
            automaton = ClockAutomaton(
                tuple(
                    Location(x["name"], int(x["mode"]), Fraction(x["horizon"]), bool(x["tail"]))
                    for x in aut["locations"]
                ),
                tuple(Edge(e["src"], e["dst"], Fraction(e["after"])) for e in aut["edges"]),
                aut.get("description", ""),
            )
            return cls(
                method=d["method"],
                automaton=automaton,
                A={int(k): to_fractions(v, f"A_{k}") for k, v in d["A"].items()},
                P={k: tuple(to_fractions(M, f"P_{k}") for M in v) for k, v in d["P"].items()},
                breakpoints={
                    k: tuple(Fraction(t) for t in v) for k, v in d["breakpoints"].items()
                },
                value=float(d["value"]),
                quantity=d.get("quantity", "minimum dwell time"),
                lower_bound=d.get("lower_bound"),
                upper_bound=d.get("upper_bound"),
                witness=d.get("witness"),
                solver_status=d.get("solver_status", "unknown"),
                margin=float(d.get("margin", 0.0)),
                notes=d.get("notes", ""),
            )
        except (KeyError, TypeError, ValueError, ZeroDivisionError) as exc:
            raise CertificateError(
                f"malformed certificate: {exc!r}", condition="format"
            ) from None

    @classmethod
    def from_json(cls, text: str) -> DwellCertificate:
        """Load a certificate written by :meth:`to_json`."""
        try:
            d = json.loads(text)
        except json.JSONDecodeError as exc:
            raise CertificateError(f"not JSON: {exc}", condition="format") from None
        return cls.from_dict(d)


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


def verify_witness(
    A: Mapping[int, Any], modes: Sequence[int], dwells: Sequence[float]
) -> bool:
    """Rigorous check that a periodic signal diverges (2x2 modes): ``rho(M) > 1``.

    ``M = exp(A_K t_K) ... exp(A_1 t_1)`` is enclosed in interval arithmetic
    (:func:`expm_enclosure`, interval products). For a 2x2 matrix with trace ``s``
    and determinant ``d``, ``rho >= |s| / 2``, ``rho >= sqrt(|d|)``, and for real
    eigenvalues (``s^2 - 4 d >= 0``) ``rho = (|s| + sqrt(s^2 - 4 d)) / 2``; the lower
    ends of these enclosures are compared with 1.

    Returns
    -------
    bool
        True if the enclosure proves ``rho(M) > 1``; False if it cannot (which
        does not prove ``rho <= 1``). Matrices that are not 2x2 give False.

    Raises
    ------
    ParameterError
        Mismatched ``modes`` and ``dwells``, unknown mode, or a negative dwell.
    """
    if len(modes) != len(dwells) or not modes:
        raise ParameterError("modes and dwells must be non-empty and of equal length")
    mats = {}
    for m in modes:
        if m not in A:
            raise ParameterError(f"unknown mode {m} in the witness")
        mats[m] = A[m] if isinstance(A[m], tuple) else to_fractions(A[m], f"A_{m}")
    if any(len(M) != 2 for M in mats.values()):
        return False
    iv = _iv()
    old = iv.prec
    iv.prec = 120
    try:
        M = [[iv.mpf(1), iv.mpf(0)], [iv.mpf(0), iv.mpf(1)]]
        for m, t in zip(modes, dwells, strict=True):
            tq = Fraction(float(t))
            if tq < 0:
                raise ParameterError(f"dwell {t!r} must be >= 0 s")
            E = expm_enclosure(mats[m], tq)
            M = [[E[i][0] * M[0][j] + E[i][1] * M[1][j] for j in range(2)] for i in range(2)]
        s = M[0][0] + M[1][1]
        d = M[0][0] * M[1][1] - M[0][1] * M[1][0]
        lows = [abs(s).a / 2, iv.sqrt(abs(d)).a]
        disc = s * s - 4 * d
        if disc.a >= 0:
            lows.append(((abs(s) + iv.sqrt(disc)) / 2).a)
        return any(_endpoints(x)[0] > 1 for x in lows)
    finally:
        iv.prec = old
