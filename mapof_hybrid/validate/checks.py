"""Trajectory validation: every analytical result held against simulated runs.

A bound or a certificate that nobody holds against a trajectory is a hope. This
module takes a simulated run (:func:`mapof_hybrid.sim.exact.simulate`) or a run
built by hand (:func:`run_from_signal`) and checks, with numbers and margins:

1. **Theorem 1 / Corollary 1.** The shifted state of Eq. (29),
   ``z = x - x_{0,sigma}`` with ``x_{0,p} = -A_p^{-1} b_p`` the equilibrium of the
   *active* mode. Sign convention (the one Eq. 29 prints): at a switch
   ``z(t_k) = z(t_k^-) + delta_k``, ``delta_k = x_{0,sigma(t_k^-)} - x_{0,sigma(t_k)}``.
   The expansion Eq. (30) is checked as an identity (``eq30_identity``, exact
   algebra, relative residual <= 1e-9); then ``||z(t_k)||`` against the right-hand
   sides of Eq. (36) (Theorem 1) and Eq. (41) (Corollary 1) with the paper's
   ``delta = sup_k ||delta_k||`` over the run, and against the chain of the proofs
   before the dwell times are substituted (Eq. 31, 34: each stay bounded by
   ``e^{a - alpha^- s}`` or ``e^{a + alpha^+ s}``, ``proof_chain_bound``). The
   constants enter Eq. (36), (41) only through ``rho``: for each label of
   :func:`mapof_hybrid.bounds.dwell.dwell_report` we use the ``rho`` that the run's own
   dwell times guarantee, ``min(alpha^- T_D1 - a, alpha^- T_D2 - 2a - alpha^+ T_t)``
   (Eq. 27, 28 solved for rho; ``3a`` for Eq. 37), and label ``"rho=0.1"`` uses the
   rho of Section V. The premises are checked per instant (dwell achieved, time in
   mode 4 <= T_t, ``m(k,i) <= (k-i)/2``, the stable-unstable-stable grouping with
   ``k = v(k,0) + 3 q(k,0)``); a bound is evaluated and reported whether or not
   its premises hold, and each check says which.
2. **Lyapunov certificates** (:mod:`mapof_hybrid.certify.lmi`) along the *linear part*
   ``y' = A_sigma y``, ``y(0) = z(0)``, driven by the run's switching signal
   (the affine offsets are the jumps of item 1, a separate matter):
   ``V = y'P_l(tau)y`` must not increase along flows (fine grid) and, at switches
   the certificate's rules allow, must not jump up (``"pwl"``:
   ``V_after <= V_before``; ``"expm"``, Geromel-Colaneri: ``V_after`` <= ``V`` at
   the start of the stay just left).
3. **Safety**: each entry into a security disk against
   :func:`mapof_hybrid.bounds.dwell.mode4_passage` (exit time, minimum distance).

Assembling the checks on a run, the paper's scenarios and random campaigns are in
:mod:`mapof_hybrid.validate.campaigns`; the CLI (``mapof-hybrid validate``) writes
the files.

Units: m, s. References: Archila, Vande Wouwer, Schiffer, Eq. (11), (16)-(19),
(24)-(30), (36), (37), (41), Theorem 1, Corollary 1.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import ParameterError
from ..model.params import DwellTimes, Gains, Mode

__all__ = [
    "REL_TOL",
    "BoundRow",
    "Check",
    "LyapunovTrace",
    "SwitchedRun",
    "bound_rows",
    "corollary1_rhs",
    "eq30_residuals",
    "lyapunov_trace",
    "run_from_signal",
    "run_from_trajectory",
    "switch_records",
    "theorem1_rhs",
]

Array = NDArray[np.float64]

#: Relative tolerance of the exact identities (Eq. 30) and of V comparisons.
REL_TOL = 1e-9


@dataclass(frozen=True)
class Check:
    """One validation outcome (the JSON record of ``mapof-hybrid validate``).

    Attributes
    ----------
    id : str
        Kind of check (``theorem1_bound``, ``dwell_achieved``, ...).
    run : str
        Which run.
    holds : bool
    margin : float
        Positive when it holds (bound - actual, tolerance - error, ...).
    detail : str
    premises_hold : bool or None
        For bounds: whether the premises of the result hold on this run (None for
        checks without premises). A bound failing with ``premises_hold=True`` is a
        real finding.
    """

    id: str
    run: str
    holds: bool
    margin: float
    detail: str
    premises_hold: bool | None = None

    def as_dict(self) -> dict[str, Any]:
        """``{"id", "run", "holds", "margin", "detail", "premises_hold"}``."""
        m = self.margin if math.isfinite(self.margin) else str(self.margin)
        return {"id": self.id, "run": self.run, "holds": self.holds, "margin": m,
                "detail": self.detail, "premises_hold": self.premises_hold}


def _check(cid: str, run: str, margin: float, detail: str,
           premises: bool | None = None) -> Check:
    return Check(cid, run, bool(margin >= 0.0), float(margin), detail, premises)


# --------------------------------------------------------------------------- run data
@dataclass(frozen=True, eq=False)
class SwitchedRun:
    """What the proofs of Theorem 1 / Corollary 1 use from a run.

    Stay ``j`` (``j = 0..K``) runs in ``modes[j]`` on ``[times[j], times[j+1]]``;
    ``times[1..K]`` are the switching instants ``t_k``, ``times[K+1]`` the end of
    the run (the last stay is incomplete). ``x[j]`` is the state of Eq. (14) at
    ``times[j]`` (continuous at switches), ``x_eq[j]`` the equilibrium of stay j
    (Eq. 19, ``-A^{-1} b``), ``A`` the 4x4 matrices of Eq. (17).
    """

    name: str
    times: Array
    modes: tuple[Mode, ...]
    x: Array
    x_eq: Array
    A: Mapping[Mode, Array]
    dwell: DwellTimes
    rules: str = "corollary"
    obstacles: tuple[int, ...] = ()

    @property
    def K(self) -> int:
        """Number of switches."""
        return len(self.modes) - 1

    @property
    def stays(self) -> Array:
        return np.diff(self.times)

    def entered_from_4(self, j: int) -> bool:
        return j > 0 and self.modes[j - 1] is Mode.REPULSION


def _expm(A: Array, t: float) -> Array:
    from scipy.linalg import expm

    return np.asarray(expm(A * t))


def run_from_signal(
    gains: Gains, modes: Sequence[int], durations: Sequence[float], x0: ArrayLike,
    x_eq: Sequence[ArrayLike], *, dwell: DwellTimes, name: str = "signal",
    rules: str = "corollary",
) -> SwitchedRun:
    """A run of Eq. (16) driven by a given switching signal (exact flows, expm).

    Parameters
    ----------
    modes : sequence of int
        Mode of each stay.
    durations : sequence of float
        Length of each stay (s), > 0.
    x0 : (4,) array_like
        Initial state of Eq. (14).
    x_eq : sequence of (4,) array_like
        Equilibrium of each stay (the affine part of Eq. 16 is ``-A x_eq``).

    Raises
    ------
    ParameterError
        Lengths differ, a duration is not finite and > 0, or a mode is not 1..4.
    """
    from ..model.modes import mode_matrices

    ms = tuple(Mode(int(m)) if int(m) in (1, 2, 3, 4) else _bad_mode(m) for m in modes)
    d = np.asarray(durations, dtype=float)
    eq = np.asarray(x_eq, dtype=float).reshape(-1, 4)
    if not (len(ms) == len(d) == len(eq)) or len(ms) == 0:
        raise ParameterError(
            f"modes, durations and x_eq must have the same non-zero length, got "
            f"{len(ms)}, {len(d)}, {len(eq)}")
    if not np.all(np.isfinite(d) & (d > 0)):
        raise ParameterError(f"durations must be finite and > 0 s, got {d.tolist()!r}")
    A = mode_matrices(gains)
    xs = [np.asarray(x0, dtype=float).reshape(4)]
    for m, s, e in zip(ms, d, eq, strict=True):
        xs.append(e + _expm(A[m], float(s)) @ (xs[-1] - e))
    times = np.concatenate([[0.0], np.cumsum(d)])
    return SwitchedRun(name, times, ms, np.array(xs), eq, A, dwell, rules)


def _bad_mode(m: object) -> Mode:
    raise ParameterError(f"modes must be 1..4, got {m!r}")


def run_from_trajectory(tr: Any, name: str | None = None) -> SwitchedRun:
    """The :class:`SwitchedRun` of a :class:`~mapof_hybrid.sim.exact.HybridTrajectory`.

    The equilibrium of a stay in mode 2, 3, 4 uses the obstacle that mode was
    entered with (the simulator keeps it while the mode is held).
    """
    from ..model.geometry import virtual_goals
    from ..model.modes import closed_loop_modes, mode_matrices, state_from_position

    sc = tr.scenario
    eta, zetas = sc.eta, sc.zetas
    modes = (tr.initial_mode,) + tuple(e.to_mode for e in tr.events)
    obs = (tr.segments[0].obstacle,) + tuple(e.obstacle for e in tr.events)
    times = np.array([0.0] + [e.t for e in tr.events] + [tr.t_end])
    xi, v = tr.state(times)
    x = state_from_position(xi, v, eta)
    cache: dict[int, Any] = {}
    eqs = []
    for m, o in zip(modes, obs, strict=True):
        if m is Mode.ATTRACTION or o < 0:
            eqs.append(np.zeros(4))
            continue
        if o not in cache:
            g1, g2 = virtual_goals(zetas[o], eta, tr.geometry, tr.reading)
            cache[o] = closed_loop_modes(tr.gains, eta, zetas[o], g1, g2)
        eqs.append(cache[o][m].x_eq)
    return SwitchedRun(name or sc.name, times, modes, x, np.array(eqs),
                       mode_matrices(tr.gains), tr.dwell, tr.rules.value, obs)


# --------------------------------------------------------------------------- Eq. 29, 30
def _shifted(run: SwitchedRun) -> tuple[Array, Array]:
    """``z(t_k)`` (after the jump) for k = 0..K and ``delta_k`` for k = 1..K (row 0: 0)."""
    z = run.x[: run.K + 1] - run.x_eq
    delta = np.zeros_like(z)
    delta[1:] = run.x_eq[:-1] - run.x_eq[1:]
    return z, delta


def switch_records(run: SwitchedRun) -> list[dict[str, Any]]:
    """Per switching instant k = 1..K: ``z(t_k^-)``, ``z(t_k)``, ``delta_k`` (Eq. 29)
    and the counts of the proofs: ``m(k,0)`` (stays in mode 4 among stays 0..k-1,
    Theorem 1), ``v(k,0)``, ``q(k,0)`` (singles and stable-4-stable groups,
    Corollary 1) and whether ``k = v(k,0) + 3 q(k,0)``."""
    z, delta = _shifted(run)
    out = []
    for k in range(1, run.K + 1):
        v, q, ok = _groups(run.modes, 0, k)
        out.append({
            "k": k, "t": float(run.times[k]), "from": int(run.modes[k - 1]),
            "to": int(run.modes[k]), "z_minus": (z[k] - delta[k]).tolist(),
            "z": z[k].tolist(), "delta": delta[k].tolist(),
            "norm_z": float(np.linalg.norm(z[k])),
            "norm_delta": float(np.linalg.norm(delta[k])),
            "m_k0": sum(1 for j in range(k) if run.modes[j] is Mode.REPULSION),
            "v_k0": v, "q_k0": q, "k_equals_v_plus_3q": ok and v + 3 * q == k,
        })
    return out


def _transitions(run: SwitchedRun) -> list[Array]:
    """``e^{A_{sigma_j} s_j}`` for every complete stay j = 0..K-1."""
    s = run.stays
    return [_expm(run.A[run.modes[j]], float(s[j])) for j in range(run.K)]


def eq30_residuals(run: SwitchedRun) -> Array:
    """Relative residual of Eq. (30) at each switch k = 1..K (products written out)."""
    z, delta = _shifted(run)
    E = _transitions(run)
    out = []
    for k in range(1, run.K + 1):
        def phi(i: int, k: int = k) -> Array:
            P = np.eye(4)
            for j in range(i, k):
                P = E[j] @ P
            return P
        pred = phi(0) @ z[0] + sum((phi(i) @ delta[i] for i in range(1, k)),
                                   np.zeros(4)) + delta[k]
        scale = max(1.0, float(np.linalg.norm(z[k])), float(np.linalg.norm(z[0])))
        out.append(float(np.linalg.norm(pred - z[k])) / scale)
    return np.array(out)


# --------------------------------------------------------------------------- Eq. 36, 41
def theorem1_rhs(k: int, rho: float, z0: float, delta: float) -> float:
    """Right-hand side of Eq. (36).

    ``e^{-k rho/2} ||z(t_0)|| + ((e^{-(k-1) rho/2} - 1)/(1 - e^{rho/2}) + 1) delta``.

    Examples
    --------
    >>> round(theorem1_rhs(1, 0.1, 2.0, 3.0), 6)  # e^{-0.05} 2 + 3 (the sum is empty)
    4.902459
    """
    geo = (math.exp(-(k - 1) * rho / 2) - 1) / (1 - math.exp(rho / 2)) if rho != 0 else k - 1.0
    return math.exp(-k * rho / 2) * z0 + (geo + 1.0) * delta


def corollary1_rhs(k: int, rho: float, z0: float, delta: float, *,
                   closed_form: bool = True) -> float:
    """Right-hand side of Eq. (41), ``c = e^{-2 rho} + e^{-rho}`` as printed.

    ``closed_form=True`` uses the closed form of Eq. (40) as printed,
    ``(e^{-rho (k-1)/3} - e^{-2 rho/3}) / (1 - e^{rho/3})``; it equals the sum
    ``sum_{i=1}^{k-3} e^{-(k-i) rho/3}`` for ``k >= 3`` but is *negative* for
    ``k = 1, 2``, where the sum is empty. ``closed_form=False`` sums directly.

    Examples
    --------
    >>> round(corollary1_rhs(1, 0.1, 0.0, 1.0), 4)  # coefficient of delta below 1
    0.8208
    >>> round(corollary1_rhs(1, 0.1, 0.0, 1.0, closed_form=False), 4)  # c + 1
    2.7236
    """
    if not closed_form:
        geo = sum(math.exp(-(k - i) * rho / 3) for i in range(1, k - 2))
    elif rho != 0:
        geo = (math.exp(-rho * (k - 1) / 3) - math.exp(-2 * rho / 3)) / (1 - math.exp(rho / 3))
    else:
        geo = k - 3.0
    c = math.exp(-2 * rho) + math.exp(-rho)
    return math.exp(-k * rho / 3) * z0 + (geo + c + 1.0) * delta


@dataclass(frozen=True)
class BoundRow:
    """One switching instant of one bound (Eq. 36 or 41) under one label.

    ``premises`` lists the premises that fail on stays ``0..k-1`` (empty: all hold),
    each tagged ``[initial dwell]``, ``[dwell]``, ``[T_t]``, ``[m(k,i)]`` or ``[grouping]``.
    ``bound_sum``: Eq. (41) with the sum of Eq. (40) summed directly instead of its
    printed closed form (equal for ``k >= 3``); for Eq. (36) the bound itself.
    """

    result: str
    label: str
    k: int
    t: float
    norm_z: float
    bound: float
    chain_bound: float
    rho: float
    premises: tuple[str, ...]
    bound_sum: float = math.nan

    @property
    def margin(self) -> float:
        return self.bound - self.norm_z


def _groups(modes: Sequence[Mode], i: int, k: int) -> tuple[int, int, bool]:
    """Greedy stable-unstable-stable grouping of stays i..k-1: ``(v, q, complete)``."""
    v = q = 0
    j = i
    ok = True
    while j < k:
        if j + 2 <= k - 1 and modes[j + 1] is Mode.REPULSION \
                and modes[j] is not Mode.REPULSION and modes[j + 2] is not Mode.REPULSION:
            q, j = q + 1, j + 3
        elif modes[j] is Mode.REPULSION:
            ok, j = False, j + 1
        else:
            v, j = v + 1, j + 1
    return v, q, ok


def _premises(run: SwitchedRun, k: int, T_t: float, corollary: bool) -> list[str]:
    """Premises of Theorem 1 (or Corollary 1) that fail on stays 0..k-1."""
    s, ms, d = run.stays, run.modes, run.dwell
    bad: list[str] = []
    for j in range(k):
        if ms[j] is Mode.REPULSION:
            if s[j] > T_t * (1 + REL_TOL):
                bad.append(f"[T_t] stay {j} in mode 4 lasts {s[j]:.4g} s > T_t = {T_t:g} s")
            continue
        need = d.T_D2 if run.entered_from_4(j) else d.T_D1
        if corollary and j + 1 <= run.K and ms[j + 1] is Mode.REPULSION \
                and not run.entered_from_4(j):
            need = 0.0
        if s[j] < need * (1 - REL_TOL):
            tag = "[initial dwell]" if j == 0 else "[dwell]"
            bad.append(f"{tag} stay {j} (mode {int(ms[j])}) lasts {s[j]:.4g} s < {need:g} s")
    if corollary:
        v, q, ok = _groups(ms, 0, k)
        if not ok:
            bad.append(f"[grouping] stays 0..{k - 1} do not split into singles and "
                       f"stable-4-stable groups (k = v + 3q fails)")
    else:
        for i in range(k):
            m = sum(1 for j in range(i, k) if ms[j] is Mode.REPULSION)
            if m > (k - i) / 2:
                bad.append(f"[m(k,i)] m({k},{i}) = {m} > (k-i)/2")
                break
    return bad


def bound_rows(
    run: SwitchedRun, constants: Mapping[str, Any], *, T_t: float, rho_paper: float = 0.1,
) -> list[BoundRow]:
    """Eq. (36) and (41) at every instant where a stable mode is entered.

    Parameters
    ----------
    constants : mapping label -> DwellValues
        From :func:`mapof_hybrid.bounds.dwell.dwell_report` (``a``, ``alpha_minus``,
        ``alpha_plus``). Label ``"rho=0.1"`` is added with the paper's rho and the
        tight constants for the chain bound.
    T_t : float
        Maximum time in mode 4 the premises use (s).
    """
    z, delta = _shifted(run)
    nz = np.linalg.norm(z, axis=1)
    nd = np.linalg.norm(delta, axis=1)
    dsup = float(nd.max()) if run.K else 0.0
    s, ms, D = run.stays, run.modes, run.dwell
    labels = {f"rho={rho_paper:g}": constants.get("tight"), **constants}
    rows: list[BoundRow] = []
    for lab, c in labels.items():
        if c is None:
            continue
        a, am, ap = float(c.a), float(c.alpha_minus), float(c.alpha_plus)
        g = [a + (ap * s[j] if ms[j] is Mode.REPULSION else -am * s[j]) for j in range(run.K)]
        cum = np.concatenate([[0.0], np.cumsum(g)])  # chain exponent of stays i..k-1
        for res, cor in (("theorem1", False), ("corollary1", True)):
            if lab.startswith("rho="):
                rho = rho_paper
            else:
                rho = min(am * D.T_D1 - a, am * D.T_D2 - (3 if cor else 2) * a - ap * T_t)
            for k in range(1, run.K + 1):
                if ms[k] is Mode.REPULSION:
                    continue
                if cor and not _groups(ms, 0, k)[2]:
                    continue
                chain = math.exp(cum[k]) * nz[0] + sum(
                    math.exp(cum[k] - cum[i]) * nd[i] for i in range(1, k)) + nd[k]
                if cor:
                    rhs = corollary1_rhs(k, rho, float(nz[0]), dsup)
                    alt = corollary1_rhs(k, rho, float(nz[0]), dsup, closed_form=False)
                else:
                    rhs = alt = theorem1_rhs(k, rho, float(nz[0]), dsup)
                rows.append(BoundRow(res, lab, k, float(run.times[k]), float(nz[k]), rhs,
                                     float(chain), rho,
                                     tuple(_premises(run, k, T_t, cor)), alt))
    return rows


# --------------------------------------------------------------------------- certificates
@dataclass(frozen=True, eq=False)
class LyapunovTrace:
    """``V = y'P_l(tau)y`` along the linear part of a run, and what was checked.

    Attributes
    ----------
    name : str
        Certificate name.
    t, V : ndarray
        Grid times (s) and values (NaN where the certificate says nothing, e.g.
        in a mode it does not cover).
    flow_margin : float
        ``-max`` relative increase of V between grid points over certified stays.
    jump_margin : float
        ``min`` relative ``(V_ref - V_after)/V_ref`` over certified switches.
    n_flow, n_jump : int
        Stays and switches checked.
    uncovered : tuple of str
        Stays/switches outside the certificate's rules (not checked, listed).
    """

    name: str
    t: Array
    V: Array
    flow_margin: float
    jump_margin: float
    n_flow: int
    n_jump: int
    uncovered: tuple[str, ...]


#: Float copies of certificates' exact P matrices and breakpoints, per certificate object
#: (a campaign evaluates the same few certificates along thousands of runs).
_FLOATS: dict[int, tuple[Any, dict[str, tuple[Array, Array | None]]]] = {}


def _floats(cert: Any, name: str) -> tuple[Array, Array | None]:
    """``(P matrices, breakpoints)`` of location ``name`` of ``cert`` as float arrays."""
    entry = _FLOATS.get(id(cert))
    if entry is None or entry[0] is not cert:
        if len(_FLOATS) > 64:
            _FLOATS.clear()
        entry = (cert, {})
        _FLOATS[id(cert)] = entry
    data = entry[1]
    if name not in data:
        Ps = np.array([[[float(v) for v in r] for r in M] for M in cert.P[name]])
        bp = (None if cert.method == "expm"
              else np.array([float(b) for b in cert.breakpoints[name]]))
        data[name] = (Ps, bp)
    return data[name]


def _P_at(cert: Any, loc: Any, tau: Array) -> Array | None:
    """``P_l(tau)`` (n_tau, n, n) in floats; None where undefined (beyond a maximum)."""
    Ps, bp = _floats(cert, loc.name)
    if bp is None:
        return np.broadcast_to(Ps[0], (len(tau),) + Ps[0].shape)
    if not loc.tail and np.any(tau > bp[-1] * (1 + REL_TOL)):
        return None
    tc = np.clip(tau, 0.0, bp[-1])
    if len(bp) == 1:
        return np.broadcast_to(Ps[0], (len(tau),) + Ps[0].shape)
    idx = np.clip(np.searchsorted(bp, tc, side="right") - 1, 0, len(bp) - 2)
    w = ((tc - bp[idx]) / (bp[idx + 1] - bp[idx]))[:, None, None]
    return np.asarray((1 - w) * Ps[idx] + w * Ps[idx + 1])


def _V(P: Array, y: Array) -> Array:
    """``sum_c y_c' P y_c`` over the Kronecker components (n_tau, 2m) -> (n_tau,)."""
    n = P.shape[-1]
    m = y.shape[-1] // n
    Y = y.reshape(len(y), n, m)  # y[:, r*m + c] = component c of block row r
    return np.einsum("trc,trs,tsc->t", Y, P, Y)


def _location(aut: Any, mode: Mode, from4: bool) -> Any | None:
    cands = [loc for loc in aut.locations if loc.mode == int(mode)]
    if not cands:
        return None
    star = [loc for loc in cands if loc.name.endswith("*")]
    plain = [loc for loc in cands if not loc.name.endswith("*")]
    if from4 and star:
        return star[0]
    return plain[0] if plain else cands[0]


def lyapunov_trace(
    cert: Any, name: str, blocks: Mapping[int, ArrayLike], modes: Sequence[int],
    durations: Sequence[float], y0: ArrayLike, *, grid: int = 40,
) -> LyapunovTrace:
    """Evaluate a certificate's ``V`` along ``y' = A_sigma y`` driven by a signal.

    Parameters
    ----------
    cert : DwellCertificate
    blocks : mapping mode -> (n, n)
        The matrices the certificate was computed for (2x2 blocks of Eq. 17 act
        on each Kronecker component of a 4-vector ``y``).
    modes, durations : sequences
        The switching signal: mode and length (s) of each stay; the last stay may
        be incomplete (no switch after it).
    y0 : (n m,) array_like
        Initial state of the linear part.
    grid : int
        Points per stay for the flow check (plus the ends).
    """
    from scipy.linalg import expm

    aut = cert.automaton
    y = np.asarray(y0, dtype=float)
    ts: list[Array] = []
    Vs: list[Array] = []
    flow_m, jump_m, nf, nj = math.inf, math.inf, 0, 0
    uncovered: list[str] = []
    t0 = 0.0
    V_entry = math.nan
    prev: tuple[Any, float, Array] | None = None  # (location, clock at exit, y at exit)
    for j, (mode, s) in enumerate(zip(modes, durations, strict=True)):
        m = Mode(int(mode))
        loc = _location(aut, m, j > 0 and int(modes[j - 1]) == 4)
        if prev is not None:
            ploc, pclock, _ = prev
            in_range = ploc.tail or pclock <= float(ploc.horizon) * (1 + REL_TOL)
            ok = loc is not None and in_range and any(
                e.dst == loc.name and pclock >= float(e.after) * (1 - REL_TOL) - 1e-12
                for e in aut.out_edges(ploc.name))
            if ok and loc is not None:
                V_after = float(_V(_P_at(cert, loc, np.zeros(1)), y[None])[0])  # type: ignore[arg-type]
                P_b = _P_at(cert, ploc, np.array([pclock]))
                V_before = float(_V(P_b, y[None])[0]) if P_b is not None else math.nan
                ref = V_entry if cert.method == "expm" else V_before
                if math.isfinite(ref) and ref > 0:
                    jump_m = min(jump_m, (ref - V_after) / ref)
                    nj += 1
            else:
                uncovered.append(f"switch {j} ({int(modes[j - 1])}->{int(m)} after "
                                 f"{pclock:.4g} s) not allowed by the certificate's rules")
        tau = np.linspace(0.0, float(s), grid + 1)
        B = np.asarray(blocks[int(m)], dtype=float)
        n = B.shape[0]
        Eh = expm(B * (float(s) / grid))  # uniform grid: y_{i+1} = e^{B h} y_i
        mcomp = y.size // n
        Yc = [y.reshape(n, mcomp)]
        for _ in range(grid):
            Yc.append(Eh @ Yc[-1])
        Y = np.array(Yc).reshape(len(tau), -1)
        P = None if loc is None else _P_at(cert, loc, tau)
        if P is None:
            Vg = np.full(len(tau), np.nan)
            uncovered.append(f"stay {j} (mode {int(m)}, {s:.4g} s) outside the "
                             f"certificate's rules")
            if loc is not None:  # check the certified part tau <= horizon
                keep = tau <= float(loc.horizon)
                Pk = _P_at(cert, loc, tau[keep])
                if Pk is not None and keep.sum() > 1:
                    Vg[keep] = _V(Pk, Y[keep])
        else:
            Vg = _V(P, Y)
        fin = np.isfinite(Vg)
        if fin.sum() > 1 and Vg[fin][0] > 0:
            flow_m = min(flow_m, -float(np.max(np.diff(Vg[fin]))) / float(Vg[fin][0]))
            nf += 1
        V_entry = float(Vg[0])
        ts.append(t0 + tau)
        Vs.append(Vg)
        y = Y[-1].reshape(-1)
        prev = (loc, float(s), y) if loc is not None else None
        t0 += float(s)
    return LyapunovTrace(name, np.concatenate(ts), np.concatenate(Vs), flow_m, jump_m, nf,
                         nj, tuple(uncovered))
