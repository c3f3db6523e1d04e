"""Sound clearance bound for every start of one box: exact centre run plus an exact tube.

Every mode is affine, ``x' = A_p x + b_p`` with ``A_p = B_p (x) I_2`` (Eq. 16, 17). Two
runs in the same mode differ by ``z = y - x`` with ``z' = A_p z``, so per axis the
(position, velocity) deviation is mapped by the 2x2 matrix
``Phi_p(tau) = [[C + d S, S], [-s S, C - d S]]`` (``C``, ``S`` the damped closed form of
:class:`mapof_hybrid.sim.flow.ModeFlow`), evaluated exactly, and
``||Phi_p(u)|| <= e^{mu_p u}`` with the logarithmic norm
``mu_p = (-k_d + sqrt(k_d^2 + (1 - s_p)^2)) / 2`` of ``B_p``. The tube tracks a bound
``rho`` on the position deviation and ``nu`` on the velocity deviation of every start of
the box from the centre's exact run (:func:`mapof_hybrid.sim.exact.simulate`).

Switching sequence. The zone (Eq. 10) is a function of the signs of the boundary
functions (circles ``r_m``, ``r_d``, wedge lines, bisectors: the event functions of the
simulator without the target test), so a start whose position is within ``rho`` of the
centre is in the centre's zone whenever every function has a margin: ``|n . xi - c| >
rho`` for a line, ``| ||xi - c|| - r | > rho`` for a circle. Between the windows below
this is checked on every step with the chord bound ``min(g(a), g(b)) - M h^2 / 8`` and
the curvature bound ``M`` of :meth:`EventFunctions.curvature_bound` (no sampling).

* At each crossing ``t_c`` of a function ``g_k`` by the centre a window
  ``[t_c - w, t_c + w]`` is certified: along the continuation of the centre's mode,
  ``g_k`` of every start has opposite signs at the ends (margins) and is monotone
  (``|g_k'|`` of the centre exceeds the bound on its deviation), so every start crosses
  at ``t_c + tau``, ``|tau| <= w``; after its crossing its slope is at least that margin
  ``g_1`` and ``|g_k''| <= M_y`` in any mode, so it cannot come back while
  ``2 w < 2 g_1 / M_y``; every other function keeps a margin. So every start sees the
  same zone sequence.
* A switch there (or a dwell expiry ``t_k + T_D``, which moves with the start's own
  switch at ``t_k``: same ``tau``) puts the start and the centre in different modes for
  ``|tau| <= w``: ``z' = A_{sigma_x} z + m`` with ``|m| <= Delta_f`` (the jump of the
  vector field, bounded on the window), so
  ``||z|| <= e^{mu_p w} e^{mu_q w} (||z_in|| + Delta_f w)`` over the window and
  ``rho <= rho_in + 2 w ||z||``.
* The supervisor takes the same decisions: every crossing window is apart from the
  possible dwell expiries ``t_k + T_D1``, ``t_k + T_D2`` of the last switch by more than
  the sum of the two windows.
* Which functions keep margins (docs/safety.md, "The window argument"). In a switch
  window (a zone crossing or a dwell expiry) *every* function but ``g_k`` keeps its
  margin on both halves: until the last start has switched, a late start is still in
  its old, unheld mode, and the zone and active obstacle it reads at its own switch
  depend on every function. A mode is held only as :func:`hold_after` says (the rules
  are read from ``tr.rules``: no hold in mode 4, none in mode 1 under PROMPT); a held
  mode needs only the ``r_m`` circles, from the last start's switch ``t_c + w`` to the
  first start's expiry ``t_c + T - w``.

Clearance: on every step (and window) the centre's squared distance to each obstacle
has the chord lower bound, and the distance of any start is at least that minus
``rho``. After the centre reaches the target (in mode 1, zone 1) the tail is bounded by
the mode-1 energy ``|xi'|^2/2 + k_eta |xi - eta|^2/2``, non-increasing in mode 1 (Eq. 13):
if the disk it confines the UAV to lies outside every detection disk, mode 1 is applied
forever and the clearance of the tail is ``min_j ||eta - zeta_j|| - R_E``.

When a condition fails the box is not certified (the caller splits it): the method is
conservative, never optimistic. Floating-point rounding of the centre run (about 1e-12 m)
is covered by the inflation of every bound (relative 1e-9, absolute 1e-9 m).

Units: m, s.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (10), (11), (13), (16), (17); Section V.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..errors import ParameterError
from ..model.params import DwellTimes
from ..model.supervisor import Rules
from ..sim.flow import Arc, ModeFlow
from ..sim.trajectory import HybridTrajectory, Termination
from .sequence import Event, boundary_functions, boundary_table, centre_events

__all__ = ["TubeResult", "boundary_functions", "hold_after", "log_norm", "tube_certificate"]

Array = NDArray[np.float64]

_REL = 1.0 + 1e-9
_ABS = 1e-9
_REFINE = 3  # times a failing step is split in eight before the box fails


@dataclass(frozen=True)
class TubeResult:
    """Outcome of the tube of one box.

    Attributes
    ----------
    certified : bool
        Every start of the box follows the centre's switching sequence with the tube's
        deviation bound up to ``t_claim``.
    lower_bound : float
        Lower bound on the clearance of every start of the box up to ``t_claim``, m
        (``-inf`` when not certified).
    t_claim : float
        Time up to which the bound holds, s (``inf``: the whole run, tail included).
    reason : str
        Why the certificate failed ("" if certified).
    """

    certified: bool
    lower_bound: float
    t_claim: float
    reason: str = ""


def log_norm(flow: ModeFlow) -> float:
    """Logarithmic 2-norm of ``B_p = [[0, 1], [-s, -k_d]]``: ``||e^{B_p u}|| <= e^{mu u}``."""
    return 0.5 * (-flow.k_d + math.hypot(flow.k_d, 1.0 - flow.s))


class _Ctx:
    """Fixed data of one tube: functions, obstacles, step sizes."""

    def __init__(self, tr: HybridTrajectory, h_max: float) -> None:
        self.tr = tr
        self.funcs, self.radius, self.circle, self.kind, self.owner = boundary_table(
            tr.scenario, tr.geometry, tr.reading)
        # index of the r_d circle of every obstacle
        self.rd = np.array([int(np.flatnonzero((self.kind == 1) & (self.owner[:, 0] == j))[0])
                            for j in range(len(tr.scenario.zetas))], dtype=np.int64)
        self.rm_only = self.kind == 0
        self.zetas = tr.scenario.zetas
        self.h_max = h_max

    def step(self, flow: ModeFlow) -> float:
        mu = max(log_norm(flow), 0.0)
        return self.h_max if mu == 0 else min(self.h_max, 0.004 / mu)

    def threshold(self, rho: Array, outside: NDArray[np.bool_]) -> Array:
        """Margin ``s g`` must exceed for every start within ``rho`` to share the sign."""
        r = self.radius[None, :]
        rr = rho[:, None] * _REL + _ABS
        circ = np.where(outside, 2 * r * rr + rr * rr,
                        np.where(rr < r, 2 * r * rr - rr * rr, np.inf))
        return np.where(self.circle[None, :], circ, rr)

    def evaluate(self, arc: Arc, t: Array) -> dict[str, Array]:
        """Functions, their slopes, curvature bounds and squared distances on a grid."""
        dv = arc.derivatives(t, 5)
        xi = dv[0] + arc.flow.q
        h = np.diff(t)
        n = np.hypot(dv[:4, :-1, 0], dv[:4, :-1, 1])
        zz = arc.flow.d * dv[:4, :-1] + dv[1:5, :-1]
        gC, gS = arc.flow.growth(h)
        E, V, A, J = gC * n + gS * np.hypot(zz[..., 0], zz[..., 1])
        g, dg = self.funcs.values(xi, dv[1], dv[2])
        M = self.funcs.curvature_bound(arc.flow.q, E, V, A, J)
        off = xi[:, None, :] - self.zetas[None, :, :]
        d2 = np.einsum("nji,nji->nj", off, off)
        qz = np.hypot(*(arc.flow.q[None, :] - self.zetas).T)
        M2 = 2.0 * ((V * V)[:, None] + (qz[None, :] + E[:, None]) * A[:, None]) * _REL
        d2_lb = np.minimum(d2[:-1], d2[1:]) - M2 * (h * h / 8.0)[:, None]
        dist_lb = np.sqrt(np.maximum(d2_lb, 0.0))
        return {"t": t, "g": g, "dg": dg, "M": M, "h": h, "dist_lb": dist_lb, "V": V,
                "E": E, "A": A, "xi": xi, "v": dv[1]}

    def margins_ok(
        self, ev: dict[str, Array], rho: Array, exempt: int, hold: bool = False
    ) -> Array:
        """Per step: every function that can change the applied mode keeps its sign.

        A function (but ``exempt``) must keep its sign for every start, except: the
        wedge lines of an obstacle where every start is outside its detection disk
        (then the obstacle is not active, Eq. 10), a bisector where every start is
        outside one of its two detection disks, and (``hold``: a stable mode held by
        its dwell time, Eq. 11) everything but the security circles ``r_m``.
        """
        g, M, h = ev["g"], ev["M"], ev["h"]
        pos = g[:-1] >= 0.0
        same = pos == (g[1:] >= 0.0)
        sg = np.where(pos, 1.0, -1.0)
        lb = np.minimum(sg * g[:-1], sg * g[1:]) - M * (h * h / 8.0)[:, None]
        ok = same & (lb > self.threshold(rho, pos))
        if len(self.rd):
            out_rd = ok[:, self.rd] & pos[:, self.rd]  # (N-1, J): certified outside r_d
            line = self.kind == 2
            ok[:, line] |= out_rd[:, self.owner[line, 0]]
            bis = self.kind == 3
            ok[:, bis] |= out_rd[:, self.owner[bis, 0]] | out_rd[:, self.owner[bis, 1]]
        if hold:
            ok[:, ~self.rm_only] = True
        if exempt >= 0:
            ok[:, exempt] = True
        return np.all(ok, axis=1)


def _propagate(flow: ModeFlow, tau: Array, rho0: float, nu0: float) -> tuple[Array, Array]:
    """Position and velocity deviation bounds at ``tau`` after ``(rho0, nu0)``."""
    C, S = flow.cs(tau)
    d, s = flow.d, flow.s
    pos = (np.abs(C + d * S) * rho0 + np.abs(S) * nu0) * _REL + _ABS
    vel = (np.abs(s * S) * rho0 + np.abs(C - d * S) * nu0) * _REL + _ABS
    return pos, vel


def _interval(
    ctx: _Ctx, arc: Arc, t_ref: float, rho0: float, nu0: float, lo: float, hi: float,
    hold_until: float = -math.inf,
) -> tuple[bool, float, float, float, str]:
    """Mode interval ``[lo, hi]`` of one arc, deviation propagated from ``t_ref``.

    Steps ending before ``hold_until`` are in a dwell hold (:meth:`_Ctx.margins_ok`).

    Returns ``(ok, distance lower bound, rho(hi), nu(hi), reason)``.
    """
    if hi <= lo:
        pos, vel = _propagate(arc.flow, np.array([max(hi - t_ref, 0.0)]), rho0, nu0)
        return True, math.inf, float(pos[0]), float(vel[0]), ""
    mu = max(log_norm(arc.flow), 0.0)
    n = max(1, math.ceil((hi - lo) / ctx.step(arc.flow) - 1e-9))
    best = math.inf

    def check(t: Array, depth: int) -> tuple[bool, str]:
        nonlocal best
        pos, vel = _propagate(arc.flow, t - t_ref, rho0, nu0)
        h = np.diff(t)
        rho = pos[:-1] + h * np.exp(mu * h) * np.hypot(pos[:-1], vel[:-1]) * _REL
        ev = ctx.evaluate(arc, t)
        ok = ctx.margins_ok(ev, rho, -1)
        if t[0] < hold_until:
            ok = np.where(t[1:] <= hold_until, ctx.margins_ok(ev, rho, -1, hold=True), ok)
        lb = np.min(ev["dist_lb"], axis=1) - rho
        best = min(best, float(np.min(lb[ok]))) if np.any(ok) else best
        for i in np.flatnonzero(np.logical_not(ok)):
            if depth >= _REFINE:
                k = _worst(ctx, ev, rho, int(i))
                return False, (f"a start may change zone near t = {t[i]:.4f} s "
                               f"({ctx.funcs.labels[k]})")
            good, why = check(np.linspace(t[i], t[i + 1], 9), depth + 1)
            if not good:
                return False, why
        return True, ""

    good, why = check(np.linspace(lo, hi, n + 1), 0)
    pos, vel = _propagate(arc.flow, np.array([hi - t_ref]), rho0, nu0)
    return good, best, float(pos[0]), float(vel[0]), why


def _worst(ctx: _Ctx, ev: dict[str, Array], rho: Array, i: int) -> int:
    g = ev["g"]
    pos = g[i] >= 0
    thr = ctx.threshold(rho[i:i + 1], pos[None, :])[0]
    return int(np.argmin(np.abs(g[i]) - thr))


def _jump(gains_flow: tuple[ModeFlow, ModeFlow], xi: Array, v: Array) -> tuple[float, float]:
    """``|f_p - f_q|`` at the centre state and its Lipschitz factor (velocity part)."""
    fp, fq = gains_flow
    D = -(fp.s - fq.s) * xi + fp.s * fp.q - fq.s * fq.q - (fp.k_d - fq.k_d) * v
    return float(np.hypot(*D)), abs(fp.s - fq.s) + abs(fp.k_d - fq.k_d)


def hold_after(rules: Rules | str, dwell: DwellTimes, before: int, after: int) -> float | None:
    """How long the mode entered by a switch ``before -> after`` is held (Eq. 11).

    A held mode ignores every zone change but an entry into a security disk (zone 4,
    immediate under COROLLARY and PROMPT; THEOREM delays it too, so checking the
    ``r_m`` circles during a hold is conservative there). ``None``: the mode is left as
    soon as the zone changes, so every boundary function matters.

    Parameters
    ----------
    rules : Rules or str
        THEOREM, COROLLARY or PROMPT (:mod:`mapof_hybrid.model.supervisor`).
    dwell : DwellTimes
    before, after : int
        Modes 1..4 before and after the switch.

    Returns
    -------
    float or None
        ``T_D2`` for a stable mode entered from mode 4, ``T_D1`` for one entered from a
        stable mode; ``None`` for mode 4 (left at once under every rule set) and, under
        PROMPT, for mode 1 (left at once into avoidance).

    Examples
    --------
    >>> from mapof_hybrid.model.params import DwellTimes
    >>> hold_after("corollary", DwellTimes(1.6, 6.25), 3, 1)
    1.6
    >>> hold_after("prompt", DwellTimes(1.6, 6.25), 3, 1) is None
    True
    >>> hold_after("theorem", DwellTimes(1.6, 6.25), 4, 2)
    6.25
    """
    r = _rules(rules)
    if after == 4 or (r is Rules.PROMPT and after == 1):
        return None
    return dwell.T_D2 if before == 4 else dwell.T_D1


def _rules(rules: Rules | str) -> Rules:
    try:
        return Rules(rules)
    except ValueError:
        raise ParameterError(
            f"rules must be one of {', '.join(repr(r.value) for r in Rules)}, got {rules!r}"
        ) from None


def tube_certificate(
    tr: HybridTrajectory, rho0: float, nu0: float, *, h_max: float = 0.004,
    rules: Rules | str | None = None,
) -> TubeResult:
    """Certify every start within ``(rho0, nu0)`` of ``tr``'s start (module docstring).

    Parameters
    ----------
    tr : HybridTrajectory
        The centre's exact run (``method="exact"``, ``dwell_from_start=False``).
    rho0, nu0 : float
        Bounds on ``||xi_0 - xi_0^c||`` (m) and ``||xi_0' - xi_0'^c||`` (m/s) of the box.
    h_max : float
        Largest tube step, s.
    rules : Rules or str, optional
        The switching rules the starts obey. They decide which modes are held
        (:func:`hold_after`) and are read from ``tr.rules`` (the rules the centre was
        simulated with); if given, they must agree with it.

    Returns
    -------
    TubeResult

    Raises
    ------
    ParameterError
        If ``tr`` records no rules, or ``rules`` disagrees with ``tr.rules``, or a
        deviation bound is negative or not finite.
    """
    recorded = getattr(tr, "rules", None)
    if recorded is None:
        raise ParameterError("the centre run records no switching rules (THEOREM, COROLLARY, "
                             "PROMPT): the tube cannot know which modes are held")
    rules_tr = _rules(recorded)
    if rules is not None and _rules(rules) is not rules_tr:
        raise ParameterError(f"rules {Rules(rules).value!r} disagree with the centre run's "
                             f"{rules_tr.value!r}: simulate the centre under the same rules")
    rules = rules_tr
    for name, val in (("rho0", rho0), ("nu0", nu0)):
        if not (math.isfinite(val) and val >= 0):
            raise ParameterError(f"{name} must be finite and >= 0, got {val!r}")
    if tr.termination not in (Termination.TARGET_REACHED, Termination.HORIZON):
        return TubeResult(False, -math.inf, 0.0, f"centre run ended by {tr.termination.value}")
    ctx = _Ctx(tr, h_max)
    events, why = centre_events(tr, ctx.funcs)
    if why:
        return TubeResult(False, -math.inf, 0.0, why)
    segs = [s for s in tr.segments if s.t1 > s.t0]
    if not segs:
        # the centre starts within the target tolerance: only the tail argument is left
        return _tail_only(ctx, tr, rho0 * _REL + _ABS, nu0 * _REL + _ABS)
    a, rho, nu = 0.0, rho0 * _REL + _ABS, nu0 * _REL + _ABS
    t_ref, rho_ref, nu_ref = 0.0, rho, nu
    cur = 0
    lb = math.inf
    windows: dict[int, float] = {}  # half-width of the window of each event
    last_switch: tuple[float, float] | None = None
    hold_until = -math.inf  # a stable mode held by its dwell (Eq. 11) until then
    for ie, e in enumerate(events):
        arc_b = segs[e.before].evaluator
        arc_a = segs[e.after].evaluator
        assert isinstance(arc_b, Arc) and isinstance(arc_a, Arc)  # noqa: S101
        if e.before != cur:
            return TubeResult(False, -math.inf, 0.0, f"segment bookkeeping at t = {e.t:.6f}")
        if not e.switch and _skippable(ctx, e, arc_b, hold_until):
            continue  # the margins decide whether this crossing matters (sound either way)
        if e.k < 0:
            cands = [windows[e.source]]
        else:
            pos, _ = _propagate(arc_b.flow, np.array([e.t - t_ref]), rho_ref, nu_ref)
            slope = abs(float(ctx.evaluate(arc_b, np.array([e.t, e.t]))["dg"][0, e.k]))
            thr = float(ctx.threshold(pos, np.array([[True] * len(ctx.funcs)]))[0, e.k])
            w0 = 1.2 * thr / max(slope, 1e-300)
            cands = [w0 * 1.5**j for j in range(10)]
        if e.switch:
            # every start switches within the window, each at its own time: until the
            # last one has, a start may still be in the old mode (late) or already in
            # the new one (early), and the zone and active obstacle it reads at its own
            # switch depend on every boundary function: full margins on both halves
            T = hold_after(rules, tr.dwell, int(segs[e.before].mode), int(segs[e.after].mode))
            new_hold = -math.inf if T is None else e.t + T
            hold_b = hold_a = False
        else:
            # no start changes mode: both halves are held iff the hold outlasts them
            new_hold = hold_until
            hold_b = hold_a = e.t + 2 * cands[0] <= hold_until
        res = None
        why = ""
        for w in cands:
            if e.t - w < a:
                why = f"windows overlap near t = {e.t:.4f} s"
                break
            res, why = _window(ctx, e, w, arc_b, arc_a, t_ref, rho_ref, nu_ref, last_switch,
                               hold_b and e.t + w <= hold_until,
                               hold_a and e.t + w <= hold_until)
            if res is not None:
                break
        if res is None:
            return TubeResult(False, -math.inf, 0.0, why)
        w, rho_w, eps_w, lb_w = res
        ok, lb_i, _, _, why = _interval(ctx, arc_b, t_ref, rho_ref, nu_ref, a, e.t - w,
                                        hold_until)
        if not ok:
            return TubeResult(False, -math.inf, 0.0, why)
        lb = min(lb, lb_i, lb_w)
        windows[ie] = w
        if e.switch:
            last_switch = (e.t, w)
            hold_until = new_hold - w  # the start's own expiry is within w of the centre's
        a = e.t + w
        t_ref, rho_ref, nu_ref = a, rho_w, eps_w
        cur = e.after
        if a > segs[cur].t1 and cur + 1 < len(segs):
            return TubeResult(False, -math.inf, 0.0, f"window past a switch at t = {e.t:.4f} s")
    if a > tr.t_end:
        return TubeResult(False, -math.inf, 0.0, "last window past the end of the run")
    arc = segs[cur].evaluator
    assert isinstance(arc, Arc)  # noqa: S101
    ok, lb_i, rho_e, nu_e, why = _interval(ctx, arc, t_ref, rho_ref, nu_ref, a, tr.t_end,
                                           hold_until)
    if not ok:
        return TubeResult(False, -math.inf, 0.0, why)
    lb = min(lb, lb_i)
    if tr.termination is Termination.HORIZON:
        return TubeResult(True, lb, tr.t_end)
    # tail after the target: mode-1 energy (Eq. 13) confines the UAV near eta
    if int(segs[cur].mode) != 1:
        return TubeResult(False, -math.inf, 0.0, "the run ends outside mode 1")
    xi, v = arc.state(tr.t_end)
    return _tail(ctx, lb, xi[0], v[0], rho_e, nu_e)


def _tail(ctx: _Ctx, lb: float, xi: Array, v: Array, rho_e: float, nu_e: float) -> TubeResult:
    """Every start in mode 1 within ``(rho_e, nu_e)`` of ``(xi, v)``: the rest of its run.

    The mode-1 energy ``|xi'|^2/2 + k_eta |xi - eta|^2/2`` does not grow in mode 1
    (Eq. 13), so the start stays in the disk of radius ``R_E = sqrt(2 E / k_eta)``
    around ``eta``; if that disk misses every detection disk the zone stays 1 and mode 1
    is applied forever (under every rule set).
    """
    tr = ctx.tr
    eta = tr.scenario.eta
    k_eta = tr.gains.k_eta
    E1 = 0.5 * (float(np.hypot(*v)) + nu_e) ** 2 + 0.5 * k_eta * (
        float(np.hypot(*(xi - eta))) + rho_e) ** 2
    R_E = math.sqrt(2.0 * E1 / k_eta) * _REL + _ABS
    d_eta = np.hypot(*(ctx.zetas - eta).T)
    if len(d_eta) and float(np.min(d_eta)) - R_E <= tr.geometry.r_d:
        return TubeResult(False, -math.inf, 0.0,
                          f"tail not confined: the mode-1 energy disk ({R_E:.3g} m) "
                          "reaches a detection disk")
    tail = float(np.min(d_eta)) - R_E if len(d_eta) else math.inf
    return TubeResult(True, min(lb, tail), math.inf)


def _tail_only(ctx: _Ctx, tr: HybridTrajectory, rho: float, nu: float) -> TubeResult:
    """The centre starts within the target tolerance (a run of length 0)."""
    if tr.termination is not Termination.TARGET_REACHED or not tr.segments or int(
            tr.segments[0].mode) != 1:
        return TubeResult(False, -math.inf, 0.0, "a run of length 0 that is not a target stop "
                          "in mode 1")
    return _tail(ctx, math.inf, tr.scenario.xi0, tr.scenario.v0, rho, nu)


def _window(
    ctx: _Ctx, e: Event, w: float, arc_b: Arc, arc_a: Arc, t_ref: float,
    rho_ref: float, nu_ref: float, last_switch: tuple[float, float] | None,
    hold_b: bool = False, hold_a: bool = False,
) -> tuple[tuple[float, float, float, float] | None, str]:
    """Certify the window ``[t - w, t + w]`` of one event; ``(w, rho, eps, lb)`` or None.

    ``hold_b``, ``hold_a``: the halves before and after ``t`` are in a dwell hold.
    """
    t = e.t
    pos, vel = _propagate(arc_b.flow, np.array([t - w - t_ref]), rho_ref, nu_ref)
    rho_in, eps_in = float(pos[0]), float(math.hypot(pos[0], vel[0]))
    G = math.exp(max(log_norm(arc_b.flow), 0.0) * w) * math.exp(
        max(log_norm(arc_a.flow), 0.0) * w) * _REL
    nb = max(1, math.ceil(w / ctx.step(arc_b.flow)))
    na = max(1, math.ceil(w / ctx.step(arc_a.flow)))
    evb = ctx.evaluate(arc_b, np.linspace(t - w, t, nb + 1))
    eva = ctx.evaluate(arc_a, np.linspace(t, t + w, na + 1))
    V = max(float(evb["V"].max()), float(eva["V"].max()))
    A = max(float(evb["A"].max()), float(eva["A"].max()))
    if e.switch and arc_b.flow is not arc_a.flow:
        D0, c1 = _jump((arc_b.flow, arc_a.flow), evb["xi"][-1], evb["v"][-1])
        D0 += abs(arc_b.flow.s - arc_a.flow.s) * V * w + abs(
            arc_b.flow.k_d - arc_a.flow.k_d) * A * w
        den = 1.0 - G * w * c1
        if den <= 0.1:
            return None, f"window at t = {t:.4f} s too wide for the switch"
        eps = G * (eps_in + w * D0) / den * _REL + _ABS
    else:
        eps = G * eps_in * _REL + _ABS
    rho = (rho_in + 2.0 * w * eps) * _REL + _ABS
    rb = np.full(nb, rho)
    ra = np.full(na, rho)
    if not (np.all(ctx.margins_ok(evb, rb, e.k, hold_b))
            and np.all(ctx.margins_ok(eva, ra, e.k, hold_a))):
        return None, f"another boundary is near the event at t = {t:.4f} s"
    if e.k >= 0:
        why, g1 = _bracket(ctx, e, w, arc_b, t_ref, rho_ref, nu_ref)
        if why:
            return None, why
        # after its own crossing at t + tau the start has |g_k'| >= g1 (the bracket's
        # slope, before any mode change) and |g_k''| <= M_y in any mode, so g_k keeps
        # the new sign for 2 g1 / M_y > 2 w: no way back before t + w
        k = e.k
        fl = (arc_b.flow, arc_a.flow)
        Xmax = [max(float(np.max(np.hypot(*(ev["xi"] - f.q).T))) for ev in (evb, eva))
                + V * w / min(nb, na) + rho for f in fl]
        Ay = max(abs(f.s) * X + f.k_d * (V + eps) for f, X in zip(fl, Xmax, strict=True))
        if ctx.circle[k]:
            Rc = max(float(np.max(np.hypot(*(ev["xi"] - ctx.funcs.c[k]).T)))
                     for ev in (evb, eva)) + V * w / min(nb, na) + rho
            My = 2.0 * ((V + eps) ** 2 + Rc * Ay)
        else:
            # a line obeys the mode's own equation: n . xi'' = -s (g + c - n . q) - k_d g'
            hw = w / min(nb, na)
            gmax = max(float(np.max(np.abs(ev["g"][:, k]))) for ev in (evb, eva)) + V * hw
            dgmax = max(float(np.max(np.abs(ev["dg"][:, k]))) for ev in (evb, eva)) + A * hw
            off = [abs(float(ctx.funcs.k[k] - ctx.funcs.n[k] @ f.q)) for f in fl]
            My = max(abs(f.s) * (gmax + rho + o) + f.k_d * (dgmax + eps)
                     for f, o in zip(fl, off, strict=True))
        if w * My * _REL >= g1:
            return None, f"crossing at t = {t:.4f} s: a start could cross back after the switch"
        if last_switch is not None:
            tk, wk = last_switch
            dw = ctx.tr.dwell
            for T in (dw.T_D1, dw.T_D2):
                if abs(t - (tk + T)) <= w + wk + 1e-9:
                    return None, f"crossing at t = {t:.4f} s next to a dwell expiry"
    lb = min(float(np.min(evb["dist_lb"])), float(np.min(eva["dist_lb"]))) - rho
    return (w, rho, eps, lb), ""


def _bracket(
    ctx: _Ctx, e: Event, w: float, arc: Arc, t_ref: float, rho_ref: float, nu_ref: float,
) -> tuple[str, float]:
    """Every start crosses ``g_k`` exactly once within ``w`` of the centre's crossing.

    Up to its own crossing a start follows the mode before the event, so its run is
    within the deviation propagated along the *continuation* of the centre's arc: if
    ``g_k`` of that continuation has the two signs at ``t -+ w`` with margins and a
    slope above the deviation of ``g_k'`` over the window, the start's first crossing
    is in ``[t - w, t + w]`` (and it is one crossing).
    """
    k, t = e.k, e.t
    n = max(2, math.ceil(2 * w / ctx.step(arc.flow)))
    grid = np.linspace(t - w, t + w, n + 1)
    ev = ctx.evaluate(arc, grid)
    pos, vel = _propagate(arc.flow, grid - t_ref, rho_ref, nu_ref)
    mu = max(log_norm(arc.flow), 0.0)
    h = ev["h"]
    eps = np.hypot(pos, vel)
    rho_sup = float(np.max(pos[:-1] + h * np.exp(mu * h) * eps[:-1])) * _REL
    eps_sup = float(np.max(eps[:-1] * np.exp(mu * h))) * _REL
    g = ev["g"][:, k]
    if (g[0] >= 0) == (g[-1] >= 0):
        return f"crossing at t = {t:.4f} s not bracketed by its window", 0.0
    for gv, r in ((g[0], pos[0]), (g[-1], pos[-1])):
        thr = float(ctx.threshold(np.array([r]), np.full((1, len(ctx.funcs)), gv >= 0))[0, k])
        if abs(gv) <= thr:
            return f"crossing at t = {t:.4f} s: window too narrow", 0.0
    d = ev["dg"][:, k]
    if not (np.all(d > 0) or np.all(d < 0)):
        return f"crossing at t = {t:.4f} s is not transversal over its window", 0.0
    ad = np.abs(d)
    slope = float(np.min(0.5 * (ad[:-1] + ad[1:]) - ev["M"][:, k] * h / 2))
    if ctx.circle[k]:
        V = float(ev["V"].max())
        Rc = float(np.max(np.hypot(*(ev["xi"] - ctx.funcs.c[k]).T))) + V * float(h.max())
        dprime = 2.0 * (rho_sup * (V + eps_sup) + Rc * eps_sup)
    else:
        dprime = eps_sup
    if slope <= dprime * _REL + _ABS:
        return f"crossing at t = {t:.4f} s: slope too small for the deviation", 0.0
    return "", slope - dprime * _REL - _ABS


def _skippable(ctx: _Ctx, e: Event, arc: Arc, hold_until: float) -> bool:
    """A crossing that changes no mode for the centre and likely none for the box.

    Only a heuristic choice of where to put windows: skipping is sound because the
    margins of the interval checks still cover the crossing (and fail if it matters).
    """
    kind = int(ctx.kind[e.k])
    if e.t < hold_until and kind != 0:
        return True
    if kind in (2, 3):
        xi, _ = arc.state(e.t)
        i, j = ctx.owner[e.k]
        di = float(np.hypot(*(xi[0] - ctx.zetas[i])))
        dj = float(np.hypot(*(xi[0] - ctx.zetas[j])))
        return max(di, dj) > ctx.tr.geometry.r_d + 0.5 if kind == 3 else (
            di > ctx.tr.geometry.r_d + 0.5)
    return False
