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
solver reports optimal and ``t >= 1e-9`` and the rounded ``P`` verifies. The
problem is parametrised (``cp.Parameter`` for ``1/h`` and for
``exp(A T)' (x) exp(A T)'``), built once per structure and re-solved.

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
from .switching_graph import (
    ClockAutomaton,
    SwitchingGraph,
    critical_dwell,
    dwell_automaton,
    mapof_automaton,
    unstable_dwell_automaton,
)
from .verify import DwellCertificate, to_fractions, verify_witness

__all__ = [
    "certify",
    "max_unstable_dwell",
    "min_dwell_time",
    "min_recovery_dwell",
]

Array = NDArray[np.float64]

#: Margin below which a solver answer is treated as infeasible.
T_MIN_MARGIN = 1e-9


# --------------------------------------------------------------------------- input checks
def _matrices(As: Sequence[ArrayLike] | Mapping[int, ArrayLike], name: str) -> dict[int, Array]:
    items = As.items() if isinstance(As, Mapping) else enumerate(As, start=1)
    out: dict[int, Array] = {}
    shape = None
    for k, A in items:
        a = np.asarray(A, dtype=float)
        if a.ndim != 2 or a.shape[0] != a.shape[1] or a.shape[0] == 0:
            raise ParameterError(f"{name}[{k}] must be a square matrix, got shape {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ParameterError(f"{name}[{k}] must be finite, got {a.tolist()!r}")
        if shape is not None and a.shape != shape:
            raise ParameterError(
                f"{name}: all matrices must have the same shape, got {shape} and {a.shape}"
            )
        shape = a.shape
        out[int(k)] = a
    if not out:
        raise ParameterError(f"{name} must contain at least one matrix")
    return out


def _require_hurwitz(As: Mapping[int, Array], name: str) -> None:
    for k, A in As.items():
        re = float(np.max(np.linalg.eigvals(A).real))
        if re >= 0.0:
            raise ParameterError(
                f"{name}[{k}] must be Hurwitz (all eigenvalues with Re < 0), "
                f"got max Re = {re:.6g}"
            )


def _positive_time(name: str, v: float) -> float:
    f = float(v)
    if not math.isfinite(f) or f <= 0.0:
        raise ParameterError(f"{name} must be a finite time > 0 s, got {v!r}")
    return f


# --------------------------------------------------------------------------- solver
def _cvxpy() -> Any:
    try:
        import cvxpy as cp
    except ImportError:  # pragma: no cover - cvxpy is a dependency
        raise CertificateError(
            "cvxpy is not installed: LMI certificates need cvxpy and clarabel "
            "(verification of saved certificates does not)",
            status="not installed",
        ) from None
    if "CLARABEL" not in cp.installed_solvers():
        raise CertificateError(
            "the Clarabel solver is not available to cvxpy (pip install clarabel)",
            status="not installed",
        )
    return cp


def _solve_problem(prob: Any) -> None:
    """One Clarabel solve (a seam for tests that inject solver failures)."""
    import warnings

    cp = _cvxpy()
    with warnings.catch_warnings():
        # "optimal_inaccurate" answers are re-verified, so the warning adds nothing
        warnings.simplefilter("ignore", UserWarning)
        prob.solve(solver=cp.CLARABEL)


class _Program:
    """Parametrised SDP for one automaton structure (see the module docstring)."""

    def __init__(
        self, aut: ClockAutomaton, As: Mapping[int, Array], method: str, segments: int,
        gamma: float,
    ) -> None:
        cp = _cvxpy()
        self.method, self.segments, self.As = method, segments, As
        n = next(iter(As.values())).shape[0]
        eye = np.eye(n)
        self.t = cp.Variable()
        self.P: dict[str, list[Any]] = {}
        self.inv_h: dict[str, list[Any]] = {}
        self.K: dict[str, Any] = {}
        cons: list[Any] = [self.t <= 1.0]

        def sym(M: Any) -> Any:
            return (M + M.T) / 2

        for loc in aut.locations:
            A = As[loc.mode]
            nb = 1 if method == "expm" else len(aut.breakpoints(loc.name, segments))
            Ps = [cp.Variable((n, n), symmetric=True) for _ in range(nb)]
            self.P[loc.name] = Ps
            for Pk in Ps:
                cons += [Pk >> eye, Pk << gamma * eye]
            ih = [cp.Parameter(nonneg=True) for _ in range(nb - 1)]
            self.inv_h[loc.name] = ih
            for k in range(nb - 1):
                D = ih[k] * (Ps[k + 1] - Ps[k])
                for end in (k, k + 1):
                    cons.append(sym(A.T @ Ps[end] + Ps[end] @ A + D) << -self.t * eye)
            if loc.tail:
                cons.append(sym(A.T @ Ps[-1] + Ps[-1] @ A) << -self.t * eye)
            if method == "expm":
                self.K[loc.name] = cp.Parameter((n * n, n * n))
        for e in aut.edges:
            Pd = self.P[e.dst][0]
            if method == "expm":
                # vec(E' P E) = (E' (x) E') vec(P), column-major vec
                X = cp.reshape(self.K[e.src] @ cp.vec(Pd, order="F"), (n, n), order="F")
                cons.append(sym(X) - self.P[e.src][0] << -self.t * eye)
                continue
            bp = aut.breakpoints(e.src, segments)
            for k, tk in enumerate(bp):
                if tk >= e.after:
                    cons.append(Pd - self.P[e.src][k] << -self.t * eye)
        self.prob = cp.Problem(cp.Maximize(self.t), cons)

    def solve(self, aut: ClockAutomaton) -> tuple[str, float, dict[str, list[Array]]]:
        from scipy.linalg import expm

        cp = _cvxpy()
        for loc in aut.locations:
            if self.method == "expm":
                E = expm(self.As[loc.mode] * float(loc.horizon))
                self.K[loc.name].value = np.kron(E.T, E.T)
            else:
                bp = aut.breakpoints(loc.name, self.segments)
                for k, p in enumerate(self.inv_h[loc.name]):
                    p.value = float(1 / (bp[k + 1] - bp[k]))
        try:
            _solve_problem(self.prob)
        except cp.error.SolverError as exc:
            raise CertificateError(
                f"solver failure: {exc}", status="solver_error", condition="solve"
            ) from None
        status = str(self.prob.status)
        t = float(self.t.value) if self.t.value is not None else -math.inf
        Ps = {k: [np.asarray(v.value) for v in vs] for k, vs in self.P.items()}
        return status, t, Ps


def _structure(aut: ClockAutomaton, method: str, segments: int) -> tuple[Any, ...]:
    if method == "expm":
        return tuple((e.src, e.dst) for e in aut.edges)
    key: list[tuple[Any, ...]] = []
    for loc in aut.locations:
        bp = aut.breakpoints(loc.name, segments)
        key.append((loc.name, len(bp)))
    for e in aut.edges:
        bp = aut.breakpoints(e.src, segments)
        key.append((e.src, e.dst, sum(1 for t in bp if t >= e.after)))
    return tuple(key)


class _Certifier:
    """Solve + round + verify, caching one parametrised program per structure."""

    def __init__(self, As: Mapping[int, Array], method: str, segments: int, gamma: float):
        if method not in ("expm", "pwl"):
            raise ParameterError(f"method must be 'expm' or 'pwl', got {method!r}")
        if int(segments) < 1:
            raise ParameterError(f"segments must be an integer >= 1, got {segments!r}")
        self.As, self.method, self.segments, self.gamma = As, method, int(segments), gamma
        self.cache: dict[tuple[Any, ...], _Program] = {}
        self.last_failure: CertificateError | None = None

    def __call__(self, aut: ClockAutomaton, value: float, quantity: str) -> DwellCertificate | None:
        if self.method == "expm" and any(not loc.tail for loc in aut.locations):
            raise ParameterError("method 'expm' handles stable modes only; use 'pwl'")
        key = _structure(aut, self.method, self.segments)
        if key not in self.cache:
            self.cache[key] = _Program(aut, self.As, self.method, self.segments, self.gamma)
        status, t, Ps = self.cache[key].solve(aut)
        if status not in ("optimal", "optimal_inaccurate") or not t >= T_MIN_MARGIN:
            self.last_failure = CertificateError(
                f"no certificate at {quantity} = {value:.6g} s: solver status {status}, "
                f"margin {t:.3g}",
                status=status,
                condition="feasibility",
            )
            return None
        bps = {
            loc.name: (aut.breakpoints(loc.name, self.segments) if self.method == "pwl"
                       else (Fraction(0),))
            for loc in aut.locations
        }
        cert = DwellCertificate(
            method=self.method,
            automaton=aut,
            A={k: to_fractions(A, f"A_{k}") for k, A in self.As.items()},
            P={k: tuple(to_fractions(M, f"P_{k}", symmetric=True) for M in v)
               for k, v in Ps.items()},
            breakpoints=bps,
            value=value,
            quantity=quantity,
            solver_status=status,
            margin=t,
            notes=f"{self.method}, segments={self.segments}, gamma={self.gamma:g}",
        )
        try:
            cert.verify()
        except CertificateError as exc:
            self.last_failure = exc
            return None
        return cert


def certify(
    As: Sequence[ArrayLike] | Mapping[int, ArrayLike],
    automaton: ClockAutomaton,
    *,
    method: str = "pwl",
    segments: int = 8,
    gamma: float = 1e3,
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
    cert = _Certifier(_matrices(As, "As"), method, segments, gamma)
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
) -> DwellCertificate | None:
    """Bisection on a dwell parameter; every accepted point is a verified certificate.

    ``smallest=True``: the least ``T`` in ``[lo, hi]`` that certifies (``check(hi)``
    must hold, else None); ``smallest=False``: the largest (``check(lo)`` must hold).
    The result is the certificate at the last accepted point, within ``tol`` of the
    boundary between accepted and rejected points.
    """
    good = check(hi if smallest else lo)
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
    g = SwitchingGraph.complete(sorted(A)) if graph is None else graph
    if set(g.modes) != set(A):
        raise ParameterError(f"graph modes {g.modes} do not match the matrices' {sorted(A)}")
    run = _Certifier(A, method, segments, gamma)
    q = "minimum dwell time"
    cert = _bisect(lambda T: run(dwell_automaton(g, T), T, q), 0.0, T_max, tol, smallest=True)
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
                return run(dwell_automaton(g, trial), float(max(trial.values())), q)

            c = _bisect(check, 0.0, Ts[m], tol, smallest=True)
            if c is not None:
                cert = c
                Ts[m] = float(c.automaton.location(str(m)).horizon)
        cert = replace(cert, notes=cert.notes + f"; mode-dependent dwell {Ts}")
    elif lower_bound:
        def make_g(T: float) -> ClockAutomaton:
            return dwell_automaton(g, T)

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
    run = _Certifier(allA, "pwl", segments, gamma)
    q = "maximum unstable dwell"

    def make(Tu: float) -> ClockAutomaton:
        return unstable_dwell_automaton(n_s, len(U), T_min=T_min, T_u=Tu)

    cert = _bisect(lambda T: run(make(T), T, q), tol, T_max, tol, smallest=False)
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
) -> DwellCertificate:
    """Smallest ``T_D2`` certifiable for the MAPOF rules, mode 4 lasting at most ``T_t``.

    Parameters
    ----------
    gains : Gains
    T_D1 : float
        Dwell between stable modes (s), Eq. (27).
    T_t : float
        Maximum time in mode 4 (s), Eq. (26).
    rules : {"corollary1", "theorem1"}
        See :func:`~mapof_hybrid.certify.switching_graph.mapof_automaton`.
    full : bool
        Use the 4x4 modes of Eq. (17) instead of the 2x2 blocks (same answer, see
        :meth:`DwellCertificate.kron`; slower).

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
    run = _Certifier(A, "pwl", segments, gamma)
    q = "T_D2"

    def make(T: float) -> ClockAutomaton:
        return mapof_automaton(T_D1=T_D1, T_D2=max(T, T_D1), T_t=T_t, rules=rules, graph=graph)

    cert = _bisect(lambda T: run(make(T), max(T, T_D1), q), T_D1, T_max, tol, smallest=True)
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
        lb, wit = critical_dwell(make, A, kind="min", theta_ref=cert.value, max_len=3)
        cert = replace(cert, lower_bound=0.0 if lb is None else lb,
                       witness=_witness_dict(wit, A, make, cert.value))
    return cert
