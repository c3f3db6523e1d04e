"""LMI dwell-time certificates (cvxpy + Clarabel), each re-verified without the solver.

Three questions about the linear part ``x' = A_sigma x`` of Eq. (16), whose modes
have different equilibria (Eq. 19) and hence jumps ``delta_k`` in the shifted
coordinates of Eq. (29):

* :func:`min_dwell_time` - smallest dwell among Hurwitz modes that a multiple
  Lyapunov function certifies: ``method="expm"`` (Geromel & Colaneri 2006:
  ``exp(A_i'T) P_j exp(A_i T) < P_i``) or ``method="pwl"`` (Allerhand & Shaked
  2011: ``P_i(tau)`` piecewise linear on ``[0, T]`` with ``segments`` pieces; it
  approaches the ``expm`` value as ``segments`` grows).
* :func:`max_unstable_dwell` - largest time in unstable modes given the stable
  modes' minimum dwell (clock-dependent Lyapunov functions, Briat 2015,
  Xiang & Xiao 2014).
* :func:`min_recovery_dwell` - smallest ``T_D2`` for the MAPOF rules after a
  visit of at most ``T_t`` to mode 4 (Theorem 1 / Corollary 1 of the paper).

Every answer is a :class:`~mapof_hybrid.certify.verify.DwellCertificate` that has
passed :meth:`~mapof_hybrid.certify.verify.DwellCertificate.verify` (exact rational
or interval arithmetic); bisection steps whose solution does not verify count
as infeasible. Each comes with the bracket from destabilising periodic signals
(:func:`mapof_hybrid.certify.switching_graph.critical_dwell`).

Solver set-up: feasibility with margin, ``maximise t <= 1`` subject to
``I <= P <= gamma I`` and every strict inequality ``<= -t I``; accepted when the
solver reports optimal and ``t >= 1e-9`` and the rounded ``P`` verifies. Two routes
(:data:`ROUTES`): ``"fast"`` (default) assembles the conic program for Clarabel's own
API, each 2x2 LMI as a second-order cone (:mod:`~mapof_hybrid.certify.conic`), and
verifies with python-flint; ``"reference"`` is the parametrised cvxpy model
(:mod:`~mapof_hybrid.certify.cvx_model`) verified with Fraction / mpmath. Both return
only certificates that passed :meth:`DwellCertificate.verify`, including the check that
the certificate's claim (rules, graph, value) is what its inequalities prove.

The affine part (ultimate bound, basin of the target) is in
:mod:`mapof_hybrid.certify.affine`.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (11), (16)-(19), (26)-(29), (37).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace
from fractions import Fraction
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import CertificateError, ParameterError
from ..model.params import Gains
from .certifier import (
    ROUTES,
    T_MIN_MARGIN,
    _Certifier,
    _graph_claim,
    _matrices,
    _positive_time,
    _require_hurwitz,
)
from .switching_graph import (
    MAPOF_AUTOMATON_RULES,
    ClockAutomaton,
    SwitchingGraph,
    critical_dwell,
    dwell_automaton,
    mapof_automaton,
    mapof_graph,
    unstable_dwell_automaton,
)
from .verify import DwellCertificate, verify_witness

__all__ = [
    "ROUTES",
    "T_MIN_MARGIN",
    "certify",
    "max_unstable_dwell",
    "min_dwell_time",
    "min_recovery_dwell",
    "recovery_certificate",
]

Array = NDArray[np.float64]

def certify(
    As: Sequence[ArrayLike] | Mapping[int, ArrayLike],
    automaton: ClockAutomaton,
    *,
    method: str = "pwl",
    segments: int = 8,
    gamma: float = 1e3,
    route: str = "fast",
) -> DwellCertificate:
    """Certify stability of ``x' = A_sigma x`` under fixed rules ``automaton``.

    Parameters
    ----------
    As : sequence (modes 1..m) or mapping mode -> (n, n) array_like
        Must contain every mode the automaton's locations name.
    automaton : ClockAutomaton
        The rules, e.g. :func:`~mapof_hybrid.certify.switching_graph.mapof_automaton`.
    method : {"pwl", "expm"}
        ``"expm"`` only for automata whose locations all have a tail (stable modes).
    segments : int
        Pieces of the piecewise-linear ``P(tau)`` per location (``"pwl"``).
    gamma : float
        Normalisation ``I <= P <= gamma I``.
    route : {"fast", "reference"}
        Solver route (:data:`ROUTES`); same answers up to solver round-off.

    Returns
    -------
    DwellCertificate
        Verified (``value`` is 0: the rules are given, nothing was optimised).

    Raises
    ------
    CertificateError
        Infeasible, solver failure, or the answer does not verify (``status`` and
        ``condition`` say which).
    """
    if not isinstance(automaton, ClockAutomaton):
        raise ParameterError(f"automaton must be a ClockAutomaton, got {automaton!r}")
    cert = _Certifier(_matrices(As, "As"), method, segments, gamma, route)
    cert.single = True
    missing = {loc.mode for loc in automaton.locations} - set(cert.As)
    if missing:
        raise ParameterError(f"As lacks the modes {sorted(missing)} the automaton names")
    out = cert(automaton, 0.0, "fixed rules")
    if out is None:
        assert cert.last_failure is not None  # internal invariant, not an input check
        raise cert.last_failure
    return out


def _bisect(
    check: Callable[[float], DwellCertificate | None],
    lo: float,
    hi: float,
    tol: float,
    *,
    smallest: bool,
    probe: bool = False,
    known: DwellCertificate | None = None,
) -> DwellCertificate | None:
    """Bisection on a dwell parameter; every accepted point is a verified certificate.

    ``smallest=True``: the least ``T`` in ``[lo, hi]`` that certifies (``check(hi)``
    must hold, else None); ``smallest=False``: the largest (``check(lo)`` must hold).
    The result is the certificate at the last accepted point, within ``tol`` of the
    boundary between accepted and rejected points. ``probe`` (``smallest`` only): try
    ``lo + tol`` first and stop there if it certifies (the answer is then within
    ``tol`` of ``lo``: one step instead of ~log2((hi - lo) / tol) when, e.g., a common
    Lyapunov function exists); otherwise the bisection runs unchanged. ``known``: the
    certificate at ``hi`` (``smallest``), already computed.
    """
    if probe and smallest and lo + tol < hi:
        first = check(lo + tol)
        if first is not None:
            return first
    good = known if known is not None else check(hi if smallest else lo)
    if good is None:
        return None
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        c = check(mid)
        if c is not None:
            good = c
        if (c is not None) == smallest:
            hi = mid
        else:
            lo = mid
    return good


def _witness_dict(
    w: Any, A: Mapping[int, Array], make: Callable[[float], ClockAutomaton], theta: float
) -> dict[str, Any] | None:
    """The witness as a dict, with ``rigorous`` True when interval arithmetic proves
    ``rho > 1`` (:func:`~mapof_hybrid.certify.verify.verify_witness`, 2x2 modes)."""
    if w is None:
        return None
    aut = make(theta)
    modes = [aut.location(n).mode for n in w.locations]
    return {
        "locations": list(w.locations),
        "dwells": list(w.dwells),
        "spectral_radius": w.spectral_radius,
        "rigorous": verify_witness(A, modes, w.dwells),
    }


# --------------------------------------------------------------------------- item 1, 2, 4
def min_dwell_time(
    As: Sequence[ArrayLike] | Mapping[int, ArrayLike],
    *,
    graph: SwitchingGraph | None = None,
    tol: float = 1e-4,
    method: str = "expm",
    segments: int = 8,
    T_max: float = 20.0,
    mode_dependent: bool = False,
    lower_bound: bool = True,
    gamma: float = 1e3,
    route: str = "fast",
    progress: Callable[[str], None] | None = None,
) -> DwellCertificate:
    """Smallest certifiable minimum dwell time among Hurwitz modes, with its bracket.

    Parameters
    ----------
    As : sequence (modes 1..m) or mapping mode -> (n, n) array_like
    graph : SwitchingGraph, optional
        Allowed switches; default every switch between distinct modes, which for
        modes {1, 2, 3} is the MAPOF graph of Eq. (11) without mode 4.
    tol : float
        Bisection tolerance (s).
    method : {"expm", "pwl"}
    segments : int
        Pieces of the piecewise-linear ``P(tau)`` (``"pwl"`` only).
    T_max : float
        Search range ``(0, T_max]`` (s).
    mode_dependent : bool
        After the common value, lower each mode's dwell in turn (coordinate
        bisection); the certificate's automaton then carries one ``T_i`` per mode
        and ``value`` is their maximum.
    lower_bound : bool
        Also search destabilising periodic signals for the bracket.
    route : {"fast", "reference"}
        Solver route (:data:`ROUTES`). ``"fast"`` also tries ``tol`` first.
    progress : callable, optional
        Called with a one-line description after every bisection step.

    Returns
    -------
    DwellCertificate
        Verified; ``value`` the certified dwell ``T`` (s), ``lower_bound`` the
        largest dwell of a destabilising signal found (0 if none was found), so the
        true minimum dwell time lies in ``[lower_bound, value]``.

    Raises
    ------
    ParameterError
        Non-square, mismatched, non-finite or non-Hurwitz matrices; bad options.
    CertificateError
        No certificate up to ``T_max``, or a solver failure.
    """
    A = _matrices(As, "As")
    _require_hurwitz(A, "As")
    tol = _positive_time("tol", tol)
    T_max = _positive_time("T_max", T_max)
    if graph is not None and not isinstance(graph, SwitchingGraph):
        raise ParameterError(f"graph must be a SwitchingGraph, got {graph!r}")
    g = SwitchingGraph.complete(sorted(A)) if graph is None else graph
    if set(g.modes) != set(A):
        raise ParameterError(f"graph modes {g.modes} do not match the matrices' {sorted(A)}")
    run = _Certifier(A, method, segments, gamma, route, progress)
    q = "minimum dwell time"
    claim = _graph_claim(g, SwitchingGraph.complete(sorted(A)), "dwell")
    cert = _bisect(lambda T: run(dwell_automaton(g, T), T, q, claim), 0.0, T_max, tol,
                   smallest=True, probe=route == "fast")
    if cert is None:
        raise CertificateError(
            f"no {method} certificate for a dwell time up to T_max = {T_max:g} s "
            f"(the pair may have no finite minimum dwell time in this range)",
            status=run.last_failure.status if run.last_failure else None,
            condition=run.last_failure.condition if run.last_failure else None,
        )
    if mode_dependent:
        Ts = {m: cert.value for m in g.modes}
        for m in g.modes:

            def check(T: float, m: int = m) -> DwellCertificate | None:
                trial: dict[int, float | Fraction] = {**Ts, m: T}
                md = {**claim, "rules": claim["rules"].replace("dwell", "dwell_mode_dependent"),
                      "params": {f"T_{k}": Fraction(float(v)) for k, v in trial.items()}}
                return run(dwell_automaton(g, trial), float(max(trial.values())), q, md)

            c = _bisect(check, 0.0, Ts[m], tol, smallest=True)
            if c is not None:
                cert = c
                Ts[m] = float(c.automaton.location(str(m)).horizon)
        cert = replace(cert, notes=cert.notes + f"; mode-dependent dwell {Ts}")
    elif lower_bound:
        def make_g(T: float) -> ClockAutomaton:
            return dwell_automaton(g, T)

        if progress is not None:
            progress("lower bound: searching destabilising periodic signals")
        lb, wit = critical_dwell(make_g, A, kind="min", theta_ref=cert.value)
        cert = replace(cert, lower_bound=0.0 if lb is None else lb,
                       witness=_witness_dict(wit, A, make_g, cert.value))
        if lb is not None and lb > cert.value:
            raise CertificateError(
                f"inconsistent bracket: destabilising signal with dwell {lb:.6g} s above the "
                f"certified {cert.value:.6g} s",
                condition="bracket",
            )
    return cert


# --------------------------------------------------------------------------- item 3
def max_unstable_dwell(
    stable: Sequence[ArrayLike],
    unstable: Sequence[ArrayLike],
    *,
    T_min: float,
    segments: int = 8,
    tol: float = 1e-3,
    T_max: float = 20.0,
    lower_bound: bool = True,
    gamma: float = 1e3,
    route: str = "fast",
    progress: Callable[[str], None] | None = None,
) -> DwellCertificate:
    """Largest certifiable maximum dwell in unstable modes, stable modes dwelling ``T_min``.

    Rules (:func:`~mapof_hybrid.certify.switching_graph.unstable_dwell_automaton`): a stable
    mode is kept at least ``T_min`` before any switch; an unstable mode is left at
    any time up to ``T_u`` (the value certified), to a stable mode. Clock-dependent
    piecewise-linear ``P(tau)``; on an unstable mode the jump condition holds at every
    vertex because it may be left at any time.

    Returns
    -------
    DwellCertificate
        ``value = T_u`` (s); ``upper_bound`` the smallest unstable dwell of a
        destabilising signal found, so the true largest admissible ``T_u`` lies in
        ``[value, upper_bound]`` (``upper_bound`` None if none found).

    Raises
    ------
    ParameterError
        Stable matrices not Hurwitz, unstable ones Hurwitz, shapes, ``T_min <= 0``.
    CertificateError
        Not even a vanishing unstable dwell can be certified, or solver failure.
    """
    S = _matrices(stable, "stable")
    U = _matrices(unstable, "unstable")
    _require_hurwitz(S, "stable")
    n_s = len(S)
    if next(iter(S.values())).shape != next(iter(U.values())).shape:
        raise ParameterError("stable and unstable matrices must have the same shape")
    for k, A in U.items():
        if float(np.max(np.linalg.eigvals(A).real)) < 0.0:
            raise ParameterError(f"unstable[{k}] is Hurwitz; pass it among the stable modes")
    T_min = _positive_time("T_min", T_min)
    tol = _positive_time("tol", tol)
    allA = {k + 1: S[s] for k, s in enumerate(sorted(S))}
    allA.update({n_s + k + 1: U[u] for k, u in enumerate(sorted(U))})
    run = _Certifier(allA, "pwl", segments, gamma, route, progress)
    q = "maximum unstable dwell"
    claim = {"rules": "unstable_dwell", "params": {
        "n_stable": n_s, "n_unstable": len(U), "T_min": Fraction(T_min)}}

    def make(Tu: float) -> ClockAutomaton:
        return unstable_dwell_automaton(n_s, len(U), T_min=T_min, T_u=Tu)

    cert = _bisect(lambda T: run(make(T), T, q, claim), tol, T_max, tol, smallest=False)
    if cert is None:
        raise CertificateError(
            f"no certificate even for an unstable dwell of {tol:g} s with T_min = {T_min:g} s",
            status=run.last_failure.status if run.last_failure else None,
            condition=run.last_failure.condition if run.last_failure else None,
        )
    if lower_bound:
        ub, wit = critical_dwell(make, allA, kind="max", theta_ref=cert.value)
        cert = replace(cert, upper_bound=ub, witness=_witness_dict(wit, allA, make, cert.value))
        if ub is not None and ub < cert.value:
            raise CertificateError(
                f"inconsistent bracket: destabilising signal with unstable dwell {ub:.6g} s "
                f"below the certified {cert.value:.6g} s",
                condition="bracket",
            )
    return cert


def min_recovery_dwell(
    gains: Gains,
    *,
    T_D1: float,
    T_t: float,
    segments: int = 8,
    rules: str = "corollary1",
    tol: float = 1e-3,
    T_max: float = 60.0,
    graph: SwitchingGraph | None = None,
    full: bool = False,
    lower_bound: bool = True,
    gamma: float = 1e3,
    route: str = "fast",
    progress: Callable[[str], None] | None = None,
) -> DwellCertificate:
    """Smallest ``T_D2`` certifiable for the MAPOF rules, mode 4 lasting at most ``T_t``.

    Parameters
    ----------
    gains : Gains
    T_D1 : float
        Dwell between stable modes (s), Eq. (27).
    T_t : float
        Maximum time in mode 4 (s), Eq. (26).
    rules : {"corollary1", "theorem1", "eq11", "prompt", "prompt_eq11"}
        See :func:`~mapof_hybrid.certify.switching_graph.mapof_automaton`.
    full : bool
        Use the 4x4 modes of Eq. (17) instead of the 2x2 blocks (same answer, see
        :meth:`DwellCertificate.kron`; slower).
    route : {"fast", "reference"}
        Solver route (:data:`ROUTES`).
    progress : callable, optional
        Called with a one-line description after every bisection step.

    Returns
    -------
    DwellCertificate
        ``value = T_D2`` (s), the whole rule set (``T_D1``, ``T_t``, ``T_D2``)
        certified; ``lower_bound`` from destabilising signals: the true smallest
        ``T_D2`` for these rules lies in ``[lower_bound, value]``.
    """
    from ..model.modes import block_matrix, mode_matrices

    T_D1 = _positive_time("T_D1", T_D1)
    T_t = _positive_time("T_t", T_t)
    tol = _positive_time("tol", tol)
    A = {int(m): M for m, M in mode_matrices(gains).items()} if full else {
        m: block_matrix(gains, m) for m in (1, 2, 3, 4)
    }
    if rules not in MAPOF_AUTOMATON_RULES:
        raise ParameterError(
            f"rules must be one of {', '.join(map(repr, MAPOF_AUTOMATON_RULES))}, "
            f"got {rules!r}"
        )
    if graph is not None and not isinstance(graph, SwitchingGraph):
        raise ParameterError(f"graph must be a SwitchingGraph, got {graph!r}")
    run = _Certifier(A, "pwl", segments, gamma, route, progress)
    q = "T_D2"
    claim = {**_graph_claim(mapof_graph() if graph is None else graph, mapof_graph(), rules),
             "params": {"T_D1": Fraction(T_D1), "T_t": Fraction(T_t)}}

    def make(T: float) -> ClockAutomaton:
        return mapof_automaton(T_D1=T_D1, T_D2=max(T, T_D1), T_t=T_t, rules=rules, graph=graph)

    def check(T: float) -> DwellCertificate | None:
        return run(make(T), max(T, T_D1), q, claim)

    early: tuple[float | None, Any] | None = None
    cert = None
    if route == "fast" and lower_bound:
        # bracket from the lower bound: no T_D2 below a rigorously divergent signal's
        # dwell can be certified, so search [lb, lb + d 2^k] geometrically, then bisect
        if progress is not None:
            progress("lower bound: searching destabilising periodic signals")
        early = critical_dwell(make, A, kind="min", theta_ref=T_D1, max_len=3)
        lb0, wit0 = early
        w0 = _witness_dict(wit0, A, make, T_D1)
        if lb0 is not None and T_D1 < lb0 < T_max and w0 is not None and w0["rigorous"]:
            lo, d = lb0, 0.25 * lb0
            while cert is None and lo < T_max:
                hi = min(lo + d, T_max)
                cert = check(hi)
                if cert is None:
                    lo, d = hi, 2.0 * d
            if cert is not None:
                cert = _bisect(check, lo, hi, tol, smallest=True, known=cert)
    if cert is None:
        cert = _bisect(check, T_D1, T_max, tol, smallest=True)
    if cert is None:
        why = ""
        lb, wit = critical_dwell(make, A, kind="min", theta_ref=T_D1, max_len=2)
        if lb == math.inf and wit is not None:
            seq = ", ".join(f"{n} {t:.3g} s" for n, t in zip(wit.locations, wit.dwells,
                                                              strict=True))
            why = f"; the rules allow the divergent cycle {seq} whatever T_D2"
        raise CertificateError(
            f"no certificate for T_D2 up to {T_max:g} s with T_D1 = {T_D1:g} s, "
            f"T_t = {T_t:g} s ({rules}){why}",
            status=run.last_failure.status if run.last_failure else None,
            condition=run.last_failure.condition if run.last_failure else None,
        )
    if lower_bound:
        if early is None:
            if progress is not None:
                progress("lower bound: searching destabilising periodic signals")
            early = critical_dwell(make, A, kind="min", theta_ref=cert.value, max_len=3)
        lb, wit = early
        cert = replace(cert, lower_bound=0.0 if lb is None else lb,
                       witness=_witness_dict(wit, A, make, cert.value))
    return cert


def recovery_certificate(
    gains: Gains,
    *,
    T_D1: float,
    T_D2: float,
    T_t: float,
    rules: str = "corollary1",
    segments: int = 16,
    gamma: float = 1e3,
    route: str = "fast",
) -> DwellCertificate:
    """Certify the MAPOF rules at *given* dwell times (no search).

    The claim is that of :func:`min_recovery_dwell` (rules name, the graph of Eq. 11,
    ``T_D1``, ``T_t``, ``value = T_D2``), so the certificate verifies ``against=gains``
    and names the rules it holds for; a design (``mapof_hybrid.studies.design``) ships
    it for its own dwell times.

    Parameters
    ----------
    gains : Gains
    T_D1, T_D2, T_t : float
        Dwell times (s), ``T_D2 >= T_D1``; ``T_t`` the maximum time in mode 4 (Eq. 26).
    rules : str
        One of :data:`~mapof_hybrid.certify.switching_graph.MAPOF_AUTOMATON_RULES`.
    segments, gamma, route
        As in :func:`min_recovery_dwell`.

    Returns
    -------
    DwellCertificate
        Verified, on the 2x2 blocks of Eq. (17).

    Raises
    ------
    CertificateError
        No certificate at these dwell times (infeasible, or the answer did not verify).
    ParameterError
        Bad times or rules.
    """
    from ..model.modes import block_matrix

    T_D1 = _positive_time("T_D1", T_D1)
    T_D2 = _positive_time("T_D2", T_D2)
    T_t = _positive_time("T_t", T_t)
    if rules not in MAPOF_AUTOMATON_RULES:
        raise ParameterError(
            f"rules must be one of {', '.join(map(repr, MAPOF_AUTOMATON_RULES))}, "
            f"got {rules!r}"
        )
    A = {m: block_matrix(gains, m) for m in (1, 2, 3, 4)}
    run = _Certifier(A, "pwl", segments, gamma, route)
    run.single = True
    claim = {**_graph_claim(mapof_graph(), mapof_graph(), rules),
             "params": {"T_D1": Fraction(T_D1), "T_t": Fraction(T_t)}}
    aut = mapof_automaton(T_D1=T_D1, T_D2=T_D2, T_t=T_t, rules=rules)
    out = run(aut, T_D2, "T_D2", claim)
    if out is None:
        assert run.last_failure is not None  # internal invariant, not an input check
        raise CertificateError(
            f"no certificate for the {rules} rules at T_D1 = {T_D1:g} s, T_D2 = {T_D2:g} s, "
            f"T_t = {T_t:g} s: {run.last_failure}",
            status=run.last_failure.status, condition=run.last_failure.condition,
        )
    return out
