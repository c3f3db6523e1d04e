"""One switch of a set of starts, each at its own switch time: guard crossings and expiries.

The state of every start ``u in [-1, 1]^m`` right after its ``k``-th switch, *at its own
switch time*, is enclosed as an affine form ``x_k(u) = c_k + X_k u + [-r_k, r_k]`` and
the switch time as ``t_k(u) = t_k + T_k . u + [-rt_k, rt_k]`` (:class:`Enclosure`).

Guard crossing (a zone boundary ``g(xi) = 0``, a line ``n . xi - k`` or a circle
``|xi - c|^2 - r^2``). With ``h(tau, u) = g(phi_p(tau, x_k(u)))`` and ``tau_c`` the
centre's crossing, the mean-value theorem in ``tau`` gives, for each start,

    tau(u) - tau_c = -h(tau_c, u) / sigma,     sigma = dh/dtau at some point of the window,

``h(tau_c, u)`` is affine in ``u`` for a line and affine plus a quadratic term bounded by
``(sum |g_i|)^2`` for a circle, and ``sigma`` ranges over an interval ``[s_lo, s_hi]``
not containing 0, bounded over a window that provably contains every root (interval
Newton: ``max |h(tau_c, .)| / min |sigma| <`` half the window). Then
``tau(u) = tau_c + T u + rho``, ``T = -grad_u h / sigma_c`` and ``|rho|`` bounded by the
constant, quadratic and ``1/sigma - 1/sigma_c`` terms (second order in the box size).
A window whose slope interval contains 0 (a grazing entry) is refused. The state at the
switch is ``phi_p(tau_c, x_k(u)) + (tau(u) - tau_c) fbar`` with ``fbar`` in the hull of the
vector field over the window: linear part ``Phi(tau_c) X_k + f_c T`` (the saltation
structure), remainder ``|rho| |f_c| + |tau - tau_c| max |f - f_c|``.

Dwell expiry (Eq. 11): the switch happens at the fixed elapsed time ``T_D`` after the
switch that started the clock, which is the phase start: ``x_{k+1} = phi_p(T_D, x_k)``
is an exact affine image, ``T_{k+1} = T_k``.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (10), (11), (16); Althoff and Krogh, HSCC 2012
(guard intersection by hyperplane maps); Kong, Payne, Zhu, Johnson, Proc. IEEE 2024
(saltation matrices).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from ..sim.flow import ModeFlow
from .affine import ABS, REL, CellSets, cell_sets, coefficients, map_state, point_sets
from .result import GrazingError

__all__ = ["Crossing", "Enclosure", "GuardRow", "cross", "expire", "linear_crossing",
           "cross_return", "curvature_range", "guard_forms", "root_near", "slope_range",
           "switch_state", "window_state"]

Array = NDArray[np.float64]

#: Early-side pad of a crossing window, s (:func:`cross`).
PAD = 1e-3
#: Sub-steps of a crossing window over which the guard's slope is bounded.
SUB = 16


@dataclass(frozen=True)
class Enclosure:
    """Every start's state at its own switch time, and that time (module docstring).

    Attributes
    ----------
    c : (4,) ndarray
        Centre state ``(x, y, vx, vy)`` (the box centre's exact run).
    X : (4, m) ndarray
        Linear part in the factors: the start offset ``u`` first, then one factor per
        guard crossing so far (its root's remainder, shared by state and time).
    rad : (4,) ndarray
        Remainder half-widths.
    t : float
        Centre's switch time, s.
    T : (m,) ndarray
        Linear part of the switch time in the same factors.
    rt : float
        Remainder of the switch time, s.
    """

    c: Array
    X: Array
    rad: Array
    t: float
    T: Array
    rt: float

    @property
    def m(self) -> int:
        return int(self.X.shape[1])

    def generators(self) -> Array:
        """``[X, diag(rad)]``: the enclosure as a zonotope (4, m + 4)."""
        return np.hstack([self.X, np.diag(self.rad)])

    @property
    def t_span(self) -> float:
        """Half-width of the switch-time enclosure, s."""
        return float(np.abs(self.T).sum() + self.rt)


@dataclass(frozen=True)
class GuardRow:
    """A zone boundary ``w (|xi - c|^2 - r^2) + (1 - w)(n . xi - k)``, ``w in {0, 1}``."""

    circle: bool
    n: Array
    k: float
    c: Array
    r: float


@dataclass(frozen=True)
class Crossing:
    """Result of :func:`cross`: the next enclosure, the window, the slope sign."""

    enclosure: Enclosure
    tau_c: float
    tau_lo: float
    tau_hi: float
    slope_sign: int
    #: elapsed time up to which every start is still on the row's old side (a return:
    #: :func:`cross_return`; 0 otherwise)
    held: float = 0.0
    #: the normal speed at the row is not certified >= 0.05 m/s (a return leaving it
    #: slowly): the simulator may read the zone up to 1e-3 s after the crossing
    slow: bool = False


def _g_and_slope(row: GuardRow, p: Array, v: Array) -> tuple[float, float]:
    if row.circle:
        w = p - row.c
        return float(w @ w - row.r * row.r), float(2.0 * w @ v)
    return float(row.n @ p - row.k), float(row.n @ v)


def centre_root(flow: ModeFlow, c: Array, row: GuardRow, tau_est: float) -> float:
    """The centre's crossing time near ``tau_est`` (Newton on the closed form), s."""
    tau = max(tau_est, 0.0)
    e0, v0 = c[:2] - flow.q, c[2:]
    for _ in range(30):
        k = coefficients(flow, np.array([tau]), 2)[0]
        p = flow.q + k[0, 0] * e0 + k[0, 1] * v0
        v = k[1, 0] * e0 + k[1, 1] * v0
        g, s = _g_and_slope(row, p, v)
        if s == 0.0:
            break
        step = g / s
        tau -= step
        if not (math.isfinite(tau) and -1.0 < tau < 10.0 + 2.0 * tau_est):
            return -1.0  # diverged (no root near the estimate): root_near refuses it
        if abs(step) < 1e-15 * max(1.0, tau):
            break
    return tau


def root_near(flow: ModeFlow, enc: Enclosure, row: GuardRow, tau_est: float,
              tol: float | None) -> float | str:
    """The centre's root of ``row`` (:func:`centre_root`) if it lies after the phase start
    and within ``tol`` (default 1e-6 (1 + tau_est)) of ``tau_est``, else the reason."""
    tau_c = centre_root(flow, enc.c, row, tau_est)
    if tol is None:
        tol = 1e-6 + 1e-6 * tau_est
    if not (tau_c > 0.0 and abs(tau_c - tau_est) < tol):
        return f"centre crossing not found near tau = {tau_est:.6g} s"
    return tau_c


def _box(cen: Array, gen: Array, err: Array) -> tuple[Array, Array]:
    """Interval hull ``[lo, hi]`` (2,) of a single 2-D zonotope inflated by ``err``."""
    r = np.abs(gen).sum(-1) + err
    return cen - r, cen + r


def _imul(a: tuple[float, float], b: tuple[float, float]) -> tuple[float, float]:
    p = (a[0] * b[0], a[0] * b[1], a[1] * b[0], a[1] * b[1])
    return min(p), max(p)


def slope_range(row: GuardRow, cs: CellSets) -> tuple[float, float]:
    """Range of ``d g / dt`` over every start and every step of ``cs`` (sound): the
    slope's forms of :func:`guard_forms` over the whole factor box, so the correlation
    of position and velocity within the set is kept (a product of their interval hulls
    is far wider along a window the set moves through)."""
    f = guard_forms(row, cs.pos_c, cs.pos_g, cs.pos_err, cs.vel_c, cs.vel_g, cs.vel_err)
    s0, sl, s_lo, s_hi = f[4], f[5], f[6], f[7]
    lin = np.abs(sl).sum(-1)
    return float((s0 - lin + s_lo).min()), float((s0 + lin + s_hi).max())


def guard_forms(row: GuardRow, pc: Array, pg: Array, pe: Array, vc: Array, vg: Array,
           ve: Array) -> tuple[Array, ...]:
    """Per cell of a grid, the guard and its slope as linear forms of the cell's factors
    ``z`` plus bounded nonlinear terms: ``g = g0 + gl . z + [g_lo, g_hi]``,
    ``dg/dt = s0 + sl . z + [s_lo, s_hi]``, and an upper bound ``gn`` of ``|grad g|``.

    A line: exact forms plus the chord errors. A circle: ``|G z|^2`` in
    ``[0, (sum |g_i|)^2]``; the slope ``2 (xi - c) . xi'`` with position and velocity
    sharing their factors, the quadratic term bounded entrywise (its diagonal by sign).
    """
    if not row.circle:
        g0 = pc @ row.n - row.k
        gl = np.einsum("k,nkg->ng", row.n, pg)
        ge = float(np.hypot(*row.n)) * pe
        s0 = vc @ row.n
        sl = np.einsum("k,nkg->ng", row.n, vg)
        se = float(np.hypot(*row.n)) * ve
        gn = np.full(len(pc), float(np.hypot(*row.n)))
        return g0, gl, -ge, ge, s0, sl, -se, se, gn
    w = pc - row.c
    ext_p = np.hypot(pg[:, 0], pg[:, 1]).sum(-1)
    ext_v = np.hypot(vg[:, 0], vg[:, 1]).sum(-1)
    wn = np.hypot(w[:, 0], w[:, 1])
    g0 = (w * w).sum(-1) - row.r * row.r
    gl = 2.0 * np.einsum("nk,nkg->ng", w, pg)
    cross_p = 2.0 * (wn + ext_p) * pe + pe * pe
    g_lo, g_hi = -cross_p, ext_p * ext_p + cross_p
    s0 = 2.0 * (w * vc).sum(-1)
    sl = 2.0 * (np.einsum("nk,nkg->ng", vc, pg) + np.einsum("nk,nkg->ng", w, vg))
    M = np.einsum("nki,nkj->nij", pg, vg)
    Ms = 0.5 * (M + np.swapaxes(M, 1, 2))
    dg = np.einsum("nii->ni", Ms)
    off = np.abs(Ms).sum((1, 2)) - np.abs(dg).sum(-1)
    vn = np.hypot(vc[:, 0], vc[:, 1])
    e = (wn + ext_p) * ve + (vn + ext_v) * pe + pe * ve
    s_lo = 2.0 * (np.minimum(dg, 0.0).sum(-1) - off - e)
    s_hi = 2.0 * (np.maximum(dg, 0.0).sum(-1) + off + e)
    gn = 2.0 * (wn + ext_p + pe)
    return g0, gl, g_lo, g_hi, s0, sl, s_lo, s_hi, gn


def cross(flow: ModeFlow, enc: Enclosure, row: GuardRow, tau_est: float,
          tol: float | None = None) -> Crossing | str:
    """Carry ``enc`` through the first crossing of ``row`` near elapsed time ``tau_est``.

    Returns a :class:`Crossing`, or a reason (str) when the crossing cannot be enclosed
    (grazing: the slope interval over the window contains 0; a window reaching back to
    the phase start). ``tol``: how far the centre's root may lie from ``tau_est``
    (default 1e-6 (1 + tau_est) s; a branch proposed by another start's run is looser,
    and every check below still holds whichever root Newton finds).
    """
    m = enc.m
    G = enc.generators()
    tau_c = root_near(flow, enc, row, tau_est, tol)
    if isinstance(tau_c, str):
        return tau_c
    ps = point_sets(flow, np.array([tau_c]), enc.c, G, order=3)
    p, Gp = ps.cen[0, 0] + flow.q, ps.gen[0, 0]
    v = ps.cen[0, 1]
    if row.circle:
        w = p - row.c
        H0 = float(w @ w - row.r * row.r)
        Hlin = 2.0 * (w @ Gp)
        ext = float(np.hypot(Gp[0], Gp[1]).sum())
        Hq = ext * ext
        s_c = float(2.0 * w @ v)
        scale = float(w @ w + row.r * row.r)
    else:
        H0 = float(row.n @ p - row.k)
        Hlin = row.n @ Gp
        Hq = 0.0
        s_c = float(row.n @ v)
        scale = float(np.abs(row.n) @ np.abs(p) + abs(row.k))
    Hq = Hq + REL * scale + ABS * 1e-3
    Hmax = abs(H0) + float(np.abs(Hlin).sum()) + Hq
    if s_c == 0.0:
        return "grazing: zero slope at the centre's crossing"
    width = min(2.0 * Hmax / abs(s_c) + 1e-9, 0.999 * tau_c)
    ok = False
    for _ in range(6):
        lo, hi = tau_c - width, tau_c + width
        if lo <= 0.0 or width <= 0.0:
            return "crossing window reaches the phase start"
        cs = cell_sets(flow, point_sets(flow, np.array([lo, hi]), enc.c, G))
        plo, phi = _box(cs.pos_c[0] - row.c, cs.pos_g[0], cs.pos_err[0])
        sub = cell_sets(flow, point_sets(flow, np.linspace(lo, hi, SUB + 1), enc.c, G))
        sl, sh = slope_range(row, sub)
        sl, sh = sl - REL * abs(sl) - ABS * 1e-3, sh + REL * abs(sh) + ABS * 1e-3
        if sl <= 0.0 <= sh:
            return f"grazing: slope interval [{sl:.3g}, {sh:.3g}] of the guard contains 0"
        smin = min(abs(sl), abs(sh))
        # the simulator reads the zone 1e-9 s after a crossing and waits (up to 1e-3 s)
        # for a state that leaves a boundary slowly; demand a normal speed far above that
        gnorm = 1.0
        if row.circle:  # |grad g| = 2 |xi - c| <= 2 |corner of the window's box|
            gnorm = 2.0 * float(np.hypot(*np.maximum(np.abs(plo), np.abs(phi))))
        if smin < 0.05 * gnorm:
            return f"grazing: normal speed {smin / gnorm:.3g} m/s at the guard below 0.05 m/s"
        if Hmax / smin < width:
            ok = True
            break
        width = 1.5 * Hmax / smin + 1e-9
        if width >= tau_c:
            return "crossing window reaches the phase start"
    if not ok:
        return "crossing window did not converge"
    sgn = 1 if s_c > 0 else -1
    dev = max(abs(1.0 / sl - 1.0 / s_c), abs(1.0 / sh - 1.0 / s_c))
    rt = (abs(H0) + float(np.abs(Hlin[m:]).sum()) + Hq) / abs(s_c) + Hmax * dev
    rt = rt * (1.0 + REL) + 1e-13 * max(1.0, tau_c)
    return switch_state(flow, enc, row, tau_c, rt, cs, sgn)


def switch_state(flow: ModeFlow, enc: Enclosure, row: GuardRow | None, tau_c: float,
                 rt: float, cs: CellSets, sgn: int, T: Array | None = None) -> Crossing:
    """The :class:`Crossing` once every start's root is ``tau_c + T u`` within ``rt``.

    ``T`` is the first-order map (default: :func:`linear_crossing` of ``row``; ``row``
    None and ``T`` None: ``T = 0``, :func:`window_state`); ``cs`` (one cell) encloses
    every start over a window holding every root; ``sgn`` the sign of the slope there.
    """
    m = enc.m
    G = enc.generators()
    ps = point_sets(flow, np.array([tau_c]), enc.c, G, order=3)
    p, v, a = ps.cen[0, 0] + flow.q, ps.cen[0, 1], ps.cen[0, 2]
    # the state at the switch: phi(tau_c, x) + (tau - tau_c) fbar
    c1, XG, Phi = map_state(flow, tau_c, enc.c, G)
    f_c = np.concatenate([v, a])
    vb_lo, vb_hi = _box(cs.vel_c[0] - v, cs.vel_g[0], cs.vel_err[0])
    ab_lo, ab_hi = _box(cs.acc_c[0] - a, cs.acc_g[0], cs.acc_err[0])
    dfv = np.maximum(np.abs(vb_lo), np.abs(vb_hi))
    dfa = np.maximum(np.abs(ab_lo), np.abs(ab_hi))
    df = np.concatenate([dfv, dfa])
    if T is not None or row is None:
        T = np.zeros(m) if T is None else np.asarray(T, dtype=float)
        X1 = Phi @ enc.X + np.outer(f_c, T)
    else:
        grad = np.concatenate([2.0 * (p - row.c) if row.circle else row.n, np.zeros(2)])
        T, X1 = linear_crossing(Phi, enc.X, grad, f_c, grazing_tol=0.0)
    span = float(np.abs(T).sum() + rt)
    # the same term to second order: fbar - f_c = A (x(tau_c, u) - c1) + (fbar - f(x(tau_c,
    # u))), the first bounded by the rows of A XG (f is affine), the second by the
    # start's own travel: |tau - tau_c| / 2 max |A f| over the window (A f is the
    # acceleration and the jerk, jerk = -k_d acc - s vel)
    AXG = np.vstack([XG[2:], -flow.s * XG[:2] - flow.k_d * XG[2:]])
    vmax = float(np.hypot(*cs.vel_c[0]) + np.hypot(*cs.vel_g[0]).sum() + cs.vel_err[0])
    amax = float(np.hypot(*cs.acc_c[0]) + np.hypot(*cs.acc_g[0]).sum() + cs.acc_err[0])
    jmax = flow.k_d * amax + abs(flow.s) * vmax
    df2 = np.abs(AXG).sum(1) + 0.5 * span * np.array([amax, amax, jmax, jmax])
    rad1 = np.abs(XG[:, m:]).sum(1) + span * np.minimum(df, df2 * (1.0 + REL))
    # the root's remainder rho (|rho| <= rt) moves the state along f_c and the switch
    # time by the same rho: one new factor, a generator rt f_c of the state and rt of the
    # time (not a box rt |f_c|: at a shallow crossing f_c runs along the guard, and the
    # next crossing's linear map absorbs a shift along the flow)
    X1 = np.hstack([X1, (rt * f_c)[:, None]])
    rad1 = rad1 + REL * (np.abs(c1) + np.abs(X1).sum(1) + rad1) + 1e-12
    nxt = Enclosure(c1, X1, rad1, enc.t + tau_c, np.concatenate([enc.T + T, [rt]]), enc.rt)
    # the window holds every start's crossing; on its early side it is padded by
    # ``PAD`` s, so that the last time step before it (refined down to ~3e-4 s) ends a
    # step's travel off the guard even for the earliest crosser (without the pad, a box
    # a centimetre wide has no slack there and is never decided)
    wide = max(span, 1e-6)
    pad = min(PAD, 0.5 * max(tau_c - wide, 0.0))
    return Crossing(nxt, tau_c, tau_c - wide - pad, tau_c + wide, sgn)


def curvature_range(row: GuardRow, cs: CellSets) -> tuple[Array, Array]:
    """Range of ``d^2 g / dt^2`` over each step of ``cs`` (interval arithmetic):
    ``n . xi''`` for a line, ``2 (|xi'|^2 + (xi - c) . xi'')`` for a circle."""
    ar = np.abs(cs.acc_g).sum(-1) + cs.acc_err[:, None]
    if not row.circle:
        mid = cs.acc_c @ row.n
        rad = ar @ np.abs(row.n)
        lo, hi = mid - rad, mid + rad
    else:
        pr = np.abs(cs.pos_g).sum(-1) + cs.pos_err[:, None]
        vr = np.abs(cs.vel_g).sum(-1) + cs.vel_err[:, None]
        w = cs.pos_c - row.c
        cands = np.stack([(w - pr) * (cs.acc_c - ar), (w - pr) * (cs.acc_c + ar),
                          (w + pr) * (cs.acc_c - ar), (w + pr) * (cs.acc_c + ar)])
        v_lo = np.maximum(np.abs(cs.vel_c) - vr, 0.0)
        v_hi = np.abs(cs.vel_c) + vr
        lo = 2.0 * ((v_lo * v_lo).sum(-1) + cands.min(0).sum(-1))
        hi = 2.0 * ((v_hi * v_hi).sum(-1) + cands.max(0).sum(-1))
    return lo - REL * np.abs(lo) - 1e-12, hi + REL * np.abs(hi) + 1e-12


def _return_forms(flow: ModeFlow, enc: Enclosure, G: Array, row: GuardRow, tau: float
                  ) -> tuple[float, Array, float, float]:
    """``H(z) = g(phi(tau, x(z))) - g(x(z))`` as ``H0 + Hlin . z + [-Hq, Hq]`` over the
    factor box, and the centre's ``dH/dtau`` at ``tau``."""
    ps = point_sets(flow, np.array([tau]), enc.c, G, order=3)
    p1, G1 = ps.cen[0, 0] + flow.q, ps.gen[0, 0]
    v1 = ps.cen[0, 1]
    p0, G0 = enc.c[:2], G[:2]
    if row.circle:
        w1, w0 = p1 - row.c, p0 - row.c
        H0 = float(w1 @ w1 - w0 @ w0)
        Hlin = 2.0 * (w1 @ G1 - w0 @ G0)
        Hq = float(np.abs(G1.T @ G1 - G0.T @ G0).sum())
        scale = float(w1 @ w1 + w0 @ w0 + (np.abs(G1).sum() + np.abs(G0).sum()) ** 2)
        dH = float(2.0 * w1 @ v1)
    else:
        H0 = float(row.n @ (p1 - p0))
        Hlin = row.n @ (G1 - G0)
        Hq = 0.0
        scale = float(np.abs(row.n) @ (np.abs(p1) + np.abs(p0)))
        dH = float(row.n @ v1)
    return H0, Hlin, Hq + REL * scale + ABS * 1e-3, dH


def cross_return(flow: ModeFlow, enc: Enclosure, row: GuardRow, tau_est: float,
                 sgn: int, tol: float | None = None, eps_g: float = 1e-9) -> Crossing | str:
    """Carry ``enc`` through every start's *return* to the row it sits on at elapsed 0
    (the exit of a security disk right after its entry), to the side ``sgn``.

    Every start has ``g(x) = 0`` at elapsed 0 (within ``eps_g``: the simulator's root), so
    its return is the root of the divided difference ``q(tau) = (g(phi(tau, x)) - g(x)) /
    tau`` (``g``'s mean slope since the entry), whose slope ``dq/dtau`` lies in ``[A, B] /
    2`` when ``g'' in [A, B]`` along ``[0, tau]`` (:func:`curvature_range`). Inside a
    security disk the repulsion makes ``g`` strongly convex, so the return is a transversal
    root of ``q`` even where ``g`` leaves the row at a vanishing slope (a short visit):
    interval Newton as in :func:`cross`, on ``q`` instead of ``g``.
    """
    m = enc.m
    G = enc.generators()
    e0, v0 = enc.c[:2] - flow.q, enc.c[2:]
    g_c0 = _g_and_slope(row, enc.c[:2], enc.c[2:])[0]
    tau_c = max(tau_est, 1e-6)
    for _ in range(40):  # Newton on the centre's q
        k = coefficients(flow, np.array([tau_c]), 2)[0]
        p = flow.q + k[0, 0] * e0 + k[0, 1] * v0
        v = k[1, 0] * e0 + k[1, 1] * v0
        g, s = _g_and_slope(row, p, v)
        q, dq = (g - g_c0) / tau_c, (s * tau_c - (g - g_c0)) / (tau_c * tau_c)
        if dq == 0.0:
            break
        step = q / dq
        tau_c = max(tau_c - step, 0.5 * tau_c)
        if not (math.isfinite(tau_c) and tau_c < 10.0 + 2.0 * tau_est):
            return f"return: Newton diverged from tau = {tau_est:.6g} s"
        if abs(step) < 1e-15 * max(1.0, tau_c):
            break
    if tol is None:
        tol = 1e-6 + 1e-6 * tau_est
    if not (tau_c > 0.0 and abs(tau_c - tau_est) < max(tol, 1e-3 + 0.25 * tau_est)):
        return f"return: centre's return not found near tau = {tau_est:.6g} s"
    H0, Hlin, Hq, dH = _return_forms(flow, enc, G, row, tau_c)
    q0, qlin, qq = H0 / tau_c, Hlin / tau_c, Hq / tau_c
    s_c = (dH * tau_c - H0) / (tau_c * tau_c)
    if not s_c * sgn > 0.0:
        return "return: the centre's mean slope does not turn at the return"
    # the window [tau_c - width, tau_c + width]: q's slope bounded over [0, tau_c + width]
    # gives a root bound qmax / smin; accepted once that is inside the window
    width = 1.2 * (abs(q0) + float(np.abs(qlin).sum()) + qq) / abs(s_c) + 1e-9
    for _ in range(8):
        lo, hi = tau_c - width, tau_c + width
        if lo <= 0.0:
            return "return: window reaches the phase start"
        qmax = abs(q0) + float(np.abs(qlin).sum()) + qq + eps_g / lo
        cells = cell_sets(flow, point_sets(flow, np.linspace(0.0, hi, 2 * SUB + 1), enc.c, G))
        c_lo, c_hi = curvature_range(row, cells)
        A, B = 0.5 * float(c_lo.min()), 0.5 * float(c_hi.max())
        if A <= 0.0 <= B:
            return f"return: curvature [{2 * A:.3g}, {2 * B:.3g}] of the guard contains 0"
        smin = min(abs(A), abs(B))
        if qmax / smin < width:
            break
        width = 1.05 * qmax / smin + 1e-9
    else:
        return "return: window did not converge"
    if (A > 0) != (sgn > 0):
        return "return: the guard's curvature turns it the other way"
    dev = max(abs(1.0 / A - 1.0 / s_c), abs(1.0 / B - 1.0 / s_c))
    rt = (abs(q0) + float(np.abs(qlin[m:]).sum()) + qq + eps_g / lo) / abs(s_c) + qmax * dev
    rt = rt * (1.0 + REL) + 1e-13 * max(1.0, tau_c)
    cs = cell_sets(flow, point_sets(flow, np.array([lo, hi]), enc.c, G))
    T = -qlin[:m] / s_c
    res = switch_state(flow, enc, row, tau_c, rt, cs, sgn, T=T)
    sub = cell_sets(flow, point_sets(flow, np.linspace(lo, hi, SUB + 1), enc.c, G))
    sl, sh = slope_range(row, sub)
    plo, phi = _box(cs.pos_c[0] - row.c, cs.pos_g[0], cs.pos_err[0])
    gnorm = 2.0 * float(np.hypot(*np.maximum(np.abs(plo), np.abs(phi)))) if row.circle else 1.0
    slow = not (sgn * sl > 0.05 * gnorm * (1.0 + REL) and sgn * sh > 0)
    # q is monotone on (0, hi] with its one root at tau_c + T u within rt: g keeps its
    # old side before that, in particular up to tau_c - (sum |T| + rt) (and lo)
    return replace(res, held=max(lo, tau_c - float(np.abs(T).sum() + rt)), slow=slow)


def window_state(flow: ModeFlow, enc: Enclosure, tau_a: float, tau_b: float) -> Enclosure:
    """Every start's state at its own switch time, somewhere in ``[tau_a, tau_b]`` of
    elapsed time (a window switch, :mod:`mapof_hybrid.reach.graze`).

    No map of the switch time is assumed (at a tangency it has none): with
    ``tau_m, h`` the window's middle and half-width and ``theta in [-1, 1]`` a new factor,
    ``tau(u) = tau_m + h theta`` and ``x = phi(tau_m, x_k(u)) + h theta fbar``, ``fbar`` in
    the hull of the vector field over the window: the state's linear part ``Phi X_k``,
    the factor ``h f_c`` shared with the switch time, the rest a remainder
    ``h max |f - f_c|`` (:func:`switch_state` with ``T = 0``, ``rt = h``).
    """
    if not 0.0 <= tau_a < tau_b:
        raise ValueError(f"window [{tau_a}, {tau_b}] is not an interval of elapsed time >= 0")
    tau_m, h = 0.5 * (tau_a + tau_b), 0.5 * (tau_b - tau_a)
    cs = cell_sets(flow, point_sets(flow, np.array([tau_a, tau_b]), enc.c, enc.generators()))
    return switch_state(flow, enc, None, tau_m, h * (1.0 + 1e-12), cs, 0).enclosure


def linear_crossing(Phi: Array, X: Array, grad: Array, f: Array,
                    grazing_tol: float = 1e-9) -> tuple[Array, Array]:
    """First-order map of a guard crossing: ``T = -grad^T Phi X / (grad . f)``, ``X_+``.

    Parameters
    ----------
    Phi : (4, 4) ndarray
        ``e^{A_p tau_c}``: the flow's state derivative up to the crossing.
    X : (4, m) ndarray
        Derivative of the state at the phase start.
    grad : (4,) ndarray
        Gradient of the guard in ``(xi, xi')`` at the crossing.
    f : (4,) ndarray
        Vector field ``A_p x + b_p`` at the crossing.

    Raises
    ------
    GrazingError
        ``|grad . f| <= grazing_tol |grad| |f|``: the crossing is tangential and the
        switch time is not differentiable there (never differentiated through).
    """
    slope = float(grad @ f)
    if abs(slope) <= grazing_tol * float(np.linalg.norm(grad) * np.linalg.norm(f)):
        raise GrazingError(f"grazing event: guard slope {slope:.3g} is tangential "
                           f"(|grad g| = {np.linalg.norm(grad):.3g}, |f| = "
                           f"{np.linalg.norm(f):.3g})")
    PX = Phi @ X
    T = -(grad @ PX) / slope
    return T, PX + np.outer(f, T)


def expire(flow: ModeFlow, enc: Enclosure, T_D: float) -> Enclosure:
    """``enc`` carried through a dwell expiry at elapsed time ``T_D`` (exact affine image).

    The supervisor may switch up to ``1e-12 max(1, t)`` s early (its dwell tolerance):
    covered by a remainder ``1e-9 |f|``.
    """
    m = enc.m
    G = enc.generators()
    c1, XG, _ = map_state(flow, T_D, enc.c, G)
    ps = point_sets(flow, np.array([T_D]), enc.c, G, order=3)
    fmax = np.concatenate([ps.norm[0, 1:2].repeat(2), ps.norm[0, 2:3].repeat(2)])
    X1 = XG[:, :m]
    rad1 = np.abs(XG[:, m:]).sum(1) + 1e-9 * fmax
    rad1 = rad1 + REL * (np.abs(c1) + np.abs(X1).sum(1) + rad1) + 1e-12
    return Enclosure(c1, X1, rad1, enc.t + T_D, enc.T.copy(), enc.rt + 1e-9)
