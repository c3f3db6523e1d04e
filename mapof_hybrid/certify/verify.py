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
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from fractions import Fraction
from typing import TYPE_CHECKING, Any

from ..errors import CertificateError, MapofError, ParameterError
from .arith import (
    FMat,
    FractionBackend,
    _endpoints,
    _gc_jump,
    _iv,
    backend,
    expm_enclosure,
    is_positive_definite,
    to_fractions,
)
from .claims import check_against, check_claim, check_structure, claim_text, finite, rational
from .switching_graph import ClockAutomaton, Edge, Location, SwitchingGraph

if TYPE_CHECKING:
    from ..model.params import Gains

__all__ = [
    "DwellCertificate",
    "VerificationReport",
    "expm_enclosure",
    "is_positive_definite",
    "to_fractions",
    "verify_witness",
]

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
    rules : str
        The claim's rules name (:mod:`~mapof_hybrid.certify.claims`): ``"dwell"``,
        ``"dwell_mode_dependent"``, ``"unstable_dwell"``, ``"corollary1"``,
        ``"theorem1"``, ``"eq11"`` or ``"fixed"``, with ``"+graph"`` for a custom graph.
    graph : SwitchingGraph or None
        The switching graph the rules run on.
    params : dict
        The rules' other parameters (``T_D1``, ``T_t``, ``T_min``, ``T_m``, ...).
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
    rules: str = "dwell"
    graph: SwitchingGraph | None = None
    params: dict[str, Any] = field(default_factory=dict)

    # ..................................................................... checking
    def _inequalities(
        self, bk: Any, A: Mapping[int, FMat], P: Mapping[str, tuple[FMat, ...]],
        bps: Mapping[str, tuple[Fraction, ...]],
    ) -> list[tuple[str, str, Any]]:
        """Every inequality as ``(label, kind, data)`` in back end ``bk``'s matrices:
        kind ``"pd"`` (> 0), ``"nd"`` (< 0) or ``"jump"`` (``(A, T, P_dst, P_src)``,
        ``exp(A'T) P_dst exp(AT) - P_src < 0``)."""
        Am = {k: bk.mat(M) for k, M in A.items()}
        Pm = {k: [bk.mat(M) for M in v] for k, v in P.items()}
        one = Fraction(1)
        out: list[tuple[str, str, Any]] = []
        for loc in self.automaton.locations:
            Al, Ps, bp = Am[loc.mode], Pm[loc.name], bps[loc.name]
            for k, Pk in enumerate(Ps):
                out.append((f"P_{loc.name}(tau_{k}) > 0", "pd", Pk))
            for k in range(len(bp) - 1):
                ih = one / (bp[k + 1] - bp[k])
                D = bk.lin([ih, -ih], [Ps[k + 1], Ps[k]])
                for end in (k, k + 1):
                    out.append((f"flow {loc.name} segment {k} at tau_{end}", "nd",
                                bk.lin([one, one], [bk.lyap(Al, Ps[end]), D])))
            if loc.tail:
                out.append((f"flow {loc.name} tau >= H", "nd", bk.lyap(Al, Ps[-1])))
        for e in self.automaton.edges:
            src = self.automaton.location(e.src)
            P_dst0 = Pm[e.dst][0]
            if self.method == "expm":
                out.append((f"jump {e.src}->{e.dst}", "jump",
                            (Am[src.mode], src.horizon, P_dst0, Pm[e.src][0])))
                continue
            for k, tk in enumerate(bps[e.src]):
                if tk >= e.after:
                    out.append((f"jump {e.src}->{e.dst} from tau_{k}", "nd",
                                bk.lin([one, -one], [P_dst0, Pm[e.src][k]])))
        return out

    def conditions(self) -> list[tuple[str, str, Any]]:
        """Every inequality as ``(label, kind, matrix)`` in exact rationals; kind ``"pd"``
        (matrix > 0), ``"nd"`` (exact matrix < 0) or ``"nd_iv"`` (mpmath interval
        matrix, all < 0). The certificate's structure is checked first."""
        A, P, bps = check_structure(self)
        out = []
        for label, kind, M in self._inequalities(FractionBackend(), A, P, bps):
            if kind == "jump":
                Ai, T, Pd, Ps = M
                out.append((label, "nd_iv", _gc_jump(expm_enclosure(Ai, T), Pd, Ps)))
            else:
                out.append((label, kind, M))
        return out

    @property
    def claim(self) -> str:
        """What a verified certificate proves, in one sentence."""
        return claim_text(self)

    def verify(
        self, *, against: Gains | None = None, arithmetic: str = "flint"
    ) -> VerificationReport:
        """Check the claim, then every inequality exactly (rationals) or rigorously
        (intervals).

        In order: the certificate is well formed and of bounded size, its automaton is
        exactly the one its rules, graph, parameters and ``value`` imply
        (:mod:`~mapof_hybrid.certify.claims`), with ``against`` its modes are the
        paper's for those gains, then every matrix inequality holds.

        Parameters
        ----------
        against : Gains, optional
            Also require the stored modes to be exactly ``block_matrix(gains, m)``
            (2x2) or ``mode_matrices(gains)`` (4x4) as rationals of the floats.
        arithmetic : {"flint", "fractions"}
            python-flint (fmpq, Arb; default) or the reference Fraction / mpmath route.

        Raises
        ------
        CertificateError
            With ``condition`` naming the first check that fails.
        """
        bk = backend(arithmetic)
        A, P, bps = check_structure(self)
        check_claim(self)
        if against is not None:
            check_against(self, A, against)
        _check_witness(self, A)
        n = 0
        for label, kind, M in self._inequalities(bk, A, P, bps):
            if kind == "pd":
                ok = bk.pd(M)
            elif kind == "nd":
                ok = bk.nd(M)
            else:
                ok = bk.jump_nd(*M)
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
        """JSON-ready dictionary; matrices and times as ``"p/q"`` strings (exact)."""

        def fm(M: FMat) -> list[list[str]]:
            return [[str(v) for v in r] for r in M]

        return {
            "format": FORMAT,
            "method": self.method,
            "quantity": self.quantity,
            "value": self.value,
            "rules": self.rules,
            "graph": None if self.graph is None else {
                "modes": list(self.graph.modes),
                "edges": [list(e) for e in sorted(self.graph.edges)],
            },
            "params": {k: str(v) if isinstance(v, Fraction) else v
                       for k, v in self.params.items()},
            "claim": self.claim,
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
        """Inverse of :meth:`to_dict`; every number is parsed with a size bound first.

        Raises
        ------
        CertificateError
            ``condition="format"`` for missing keys or wrong types, ``"number"`` for a
            number that is not finite or too large, ``"automaton"`` for invalid rules.
        """
        try:
            return _from_dict(cls, d)
        except MapofError as exc:
            if isinstance(exc, CertificateError):
                raise
            raise CertificateError(f"malformed certificate: {exc}",
                                   condition="automaton") from None
        except (KeyError, TypeError, ValueError, ZeroDivisionError, AttributeError,
                IndexError, RecursionError, OverflowError) as exc:
            raise CertificateError(
                f"malformed certificate: {exc!r}", condition="format"
            ) from None

    @classmethod
    def from_json(cls, text: str) -> DwellCertificate:
        """Load a certificate written by :meth:`to_json`."""
        try:
            d = json.loads(text)
        except (json.JSONDecodeError, ValueError, RecursionError) as exc:
            raise CertificateError(f"not JSON: {exc}", condition="format") from None
        return cls.from_dict(d)


FORMAT = "mapof_hybrid.DwellCertificate/2"


def _check_witness(c: DwellCertificate, A: Mapping[int, FMat]) -> None:
    """A lower (upper) bound comes with its destabilising signal: the bound is one of the
    signal's dwells, and a signal marked ``rigorous`` is re-proved divergent
    (``condition="witness"``)."""
    bound = c.lower_bound if c.upper_bound is None else c.upper_bound
    w = c.witness
    if w is None:
        if bound not in (None, 0.0):
            raise CertificateError(f"certificate rejected (witness): the bound {bound} s "
                                   "comes without its destabilising signal",
                                   condition="witness")
        return
    try:
        locs, dwells, rig = list(w["locations"]), list(w["dwells"]), w.get("rigorous", False)
        if not 1 <= len(locs) == len(dwells) <= 16 or not all(isinstance(x, str) for x in locs):
            raise ValueError("locations and dwells must be equal-length lists (1 to 16)")
        ts = [finite(t, "witness dwell", bound=1e6) for t in dwells]
        modes = [c.automaton.location(x).mode for x in locs]
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise CertificateError(f"certificate rejected (witness): malformed signal: {exc}",
                               condition="witness") from None
    if bound is None or float(bound) not in ts:
        raise CertificateError(f"certificate rejected (witness): the bound {bound} is not a "
                               f"dwell of the signal {ts}", condition="witness")
    if rig is True and not verify_witness(A, modes, ts):
        raise CertificateError("certificate rejected (witness): the signal marked rigorous "
                               "is not proved divergent", condition="witness")


def _witness_arb(bk: Any, mats: Mapping[int, FMat], modes: Sequence[int],
                 times: Sequence[Fraction]) -> bool:
    """:func:`verify_witness` with Arb balls (comparisons of balls are certain-only)."""
    fl = bk.fl
    with fl.ctx.workprec(120):
        M = fl.arb_mat([[1, 0], [0, 1]])
        for m, tq in zip(modes, times, strict=True):
            E = (fl.arb_mat(bk.mat(mats[m])) * fl.arb(fl.fmpq(tq.numerator, tq.denominator)))
            M = E.exp() * M
        s, d = M[0, 0] + M[1, 1], M.det()
        if abs(s) / 2 > 1 or (abs(d) > 1):
            return True
        disc = s * s - 4 * d
        return bool(disc >= 0 and (abs(s) + disc.sqrt()) / 2 > 1)


def _need(d: Any, key: str, kind: type | tuple[type, ...], where: str = "certificate") -> Any:
    if not isinstance(d, Mapping) or key not in d:
        raise CertificateError(f"malformed certificate: {where} lacks {key!r}",
                               condition="format")
    v = d[key]
    if not isinstance(v, kind):
        raise CertificateError(
            f"malformed certificate: {where}[{key!r}] must be {kind}, got {type(v).__name__}",
            condition="format",
        )
    return v


def _opt_float(d: Mapping[str, Any], key: str) -> float | None:
    v = d.get(key)
    return None if v is None else finite(v, key)


def _from_dict(cls: type[DwellCertificate], d: Mapping[str, Any]) -> DwellCertificate:
    if not isinstance(d, Mapping):
        raise CertificateError("malformed certificate: not a JSON object", condition="format")
    fmt = d.get("format", FORMAT)
    if fmt == "mapof_hybrid.DwellCertificate/1":
        raise CertificateError(
            f"certificate format {fmt!r} (mapof_hybrid 0.1) is no longer accepted: it does "
            f"not state the rules, graph and parameters it proves; this version reads "
            f"{FORMAT!r} (recompute with mapof-hybrid certify --json FILE)",
            condition="format")
    if fmt != FORMAT:
        raise CertificateError(f"unknown certificate format {fmt!r}; this version reads "
                               f"{FORMAT!r}", condition="format")
    aut = _need(d, "automaton", Mapping)
    locs = _need(aut, "locations", list, "automaton")
    edges = _need(aut, "edges", list, "automaton")
    if len(locs) > 64 or len(edges) > 64 * 64:
        raise CertificateError("certificate too large: more than 64 locations",
                               condition="automaton")
    automaton = ClockAutomaton(
        tuple(
            Location(_need(x, "name", str, "location"), _need(x, "mode", int, "location"),
                     rational(_need(x, "horizon", (str, int, float), "location"), "horizon"),
                     bool(_need(x, "tail", bool, "location")))
            for x in locs
        ),
        tuple(Edge(_need(e, "src", str, "edge"), _need(e, "dst", str, "edge"),
                   rational(_need(e, "after", (str, int, float), "edge"), "guard"))
              for e in edges),
        str(aut.get("description", "")),
    )
    g = d.get("graph")
    graph = None
    if g is not None:
        modes = _need(g, "modes", list, "graph")
        ge = _need(g, "edges", list, "graph")
        if len(modes) > 64 or len(ge) > 64 * 64 or any(
            not isinstance(e, list) or len(e) != 2 for e in ge
        ):
            raise CertificateError("malformed certificate: graph", condition="format")
        graph = SwitchingGraph(tuple(int(m) for m in modes),
                               frozenset((int(i), int(j)) for i, j in ge))
    params_raw = d.get("params", {})
    if not isinstance(params_raw, Mapping):
        raise CertificateError("malformed certificate: params", condition="format")
    params = {str(k): v if isinstance(v, int) and not isinstance(v, bool)
              else rational(v, f"params[{k}]") for k, v in params_raw.items()}
    A_raw = _need(d, "A", Mapping)
    P_raw = _need(d, "P", Mapping)
    bp_raw = _need(d, "breakpoints", Mapping)
    if len(A_raw) > 64 or len(P_raw) > 64 or len(bp_raw) > 64:
        raise CertificateError("certificate too large", condition="format")
    from .claims import matrix

    def mats(v: Any, k: str) -> tuple[FMat, ...]:
        if not isinstance(v, list) or len(v) > 1025:
            raise CertificateError(f"malformed certificate: P[{k!r}] must be a list of "
                                   "matrices", condition="shape")
        return tuple(matrix(M, f"P_{k}") for M in v)

    def times(v: Any, k: str) -> tuple[Fraction, ...]:
        if not isinstance(v, list) or len(v) > 1025:
            raise CertificateError(f"malformed certificate: breakpoints[{k!r}] must be a list",
                                   condition="breakpoints")
        return tuple(rational(t, f"breakpoint of {k}") for t in v)

    witness = d.get("witness")
    if witness is not None and not isinstance(witness, dict):
        raise CertificateError("malformed certificate: witness", condition="format")
    return cls(
        method=_need(d, "method", str),
        automaton=automaton,
        A={int(k): matrix(v, f"A_{k}") for k, v in A_raw.items()},
        P={str(k): mats(v, str(k)) for k, v in P_raw.items()},
        breakpoints={str(k): times(v, str(k)) for k, v in bp_raw.items()},
        value=finite(_need(d, "value", (int, float)), "value"),
        quantity=str(d.get("quantity", "minimum dwell time")),
        lower_bound=_opt_float(d, "lower_bound"),
        upper_bound=_opt_float(d, "upper_bound"),
        witness=witness,
        solver_status=str(d.get("solver_status", "unknown")),
        margin=finite(d.get("margin", 0.0), "margin"),
        notes=str(d.get("notes", "")),
        rules=str(d.get("rules", "dwell")),
        graph=graph,
        params=params,
    )


def verify_witness(
    A: Mapping[int, Any], modes: Sequence[int], dwells: Sequence[float], *,
    arithmetic: str = "flint",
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
        ``arithmetic="flint"`` (default) uses Arb balls (``arb_mat.exp``),
        ``"fractions"`` the mpmath ``iv`` enclosure; both are rigorous.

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
    times = []
    for t in dwells:
        tq = Fraction(float(t))
        if tq < 0:
            raise ParameterError(f"dwell {t!r} must be >= 0 s")
        times.append(tq)
    bk = backend(arithmetic)
    if bk.name == "flint":
        return _witness_arb(bk, mats, modes, times)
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
