"""numba kernels of the batch simulator: closed-form arcs, certified crossing search, clearance.

The same mathematics as :mod:`mapof_hybrid.sim.flow`, in scalar code compiled by numba
(``cache=True``), so that :func:`mapof_hybrid.sim.batch.simulate_batch` can run many
scenarios without the Python overhead of the reference. Each function mirrors one of
``flow.py``:

``_cs``, ``_growth``
    :meth:`ModeFlow.cs_scalar`, :meth:`ModeFlow.growth` (``e^{-d t} C(t)``, ``e^{-d t} S(t)``
    and their bounds over a step).
``make_arc``, ``arc_state``, ``fill_table``
    :class:`Arc` (the rows ``Y``, ``Z`` of the derivatives at ``t0``), :meth:`Arc.state`
    and the line projections of ``flow._Scan``.
``first_crossing``
    :func:`flow.first_crossing` with the same grid (``h0``, chunks of 32 steps, the
    non-finite check per chunk), the same classification (``_classify``: sign flip,
    monotone step ``|g'| > M h``, chord bound ``M h^2 / 8``), subdivision in eight and
    Brent (a port of scipy's ``brentq.c``, ``xtol`` 1e-13, ``rtol`` 1e-15). Where the
    reference would decide a graze by fiat (a step below ``h_min`` with no sign change,
    or Brent without convergence), this kernel returns ``UNCERTAIN`` and the caller hands
    the run to the reference simulator.
``arc_clearance``
    The minimum of ``||xi(t) - zeta||`` on an arc: the zeros of ``(xi - zeta) . xi'`` by
    the same certified bracketing (a step that cannot contain a zero has its minimum at
    an end), Brent on each certified zero, intervals farther than the best distance so
    far dropped with the speed bound.

Arc layout (a float64 vector): ``t0, s, k_d, d, D, q_x, q_y``, then ``Y`` (5 x 2,
``e, xi', xi'', xi''', xi''''`` at ``t0``) and ``Z = d Y + Y'`` (5 x 2). Event table
``TB`` (K x ``TB_COLS``): ``w_p, c_x, c_y, n_x, n_y, w_v, k, is_line`` and the per-arc
projections of :func:`fill_table`. Arrays are packed so that the hot loop passes few of
them (numba reference-counts every array argument).

Not imported by ``import mapof_hybrid`` (numba loads only inside ``simulate_batch``).

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (13), (14), (16), (17), (19).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

_SERIES = 1e-6
_INFL = 1.0 + 1e-9

#: first_crossing status codes
NONE, FOUND, UNCERTAIN, NONFINITE = 0, 1, 2, 3

ARC_LEN = 27
#: columns of the event table: ``w_p, c_x, c_y, n_x, n_y, w_v, k, is_line`` (0-7) from
#: the problem, then per arc (:func:`fill_table`) ``n . Y``, ``n . Z``, ``n . q - k``,
#: ``|q - c|``, ``|n|``
TB_COLS = 21


@njit(cache=True, inline='always')
def _cs(D: float, d: float, t: float) -> tuple[float, float]:
    u = D * t * t
    damp = math.exp(-d * t)
    if abs(u) < _SERIES:
        return damp * (1.0 + u / 2.0 + u * u / 24.0), damp * t * (1.0 + u / 6.0 + u * u / 120.0)
    if D > 0:
        b = math.sqrt(D)
        if b * t >= 1.0:
            e1 = math.exp((b - d) * t)
            e2 = math.exp(-(b + d) * t)
            return 0.5 * (e1 + e2), (e1 - e2) / (2.0 * b)
        return damp * math.cosh(b * t), damp * math.sinh(b * t) / b
    w = math.sqrt(-D)
    return damp * math.cos(w * t), damp * math.sin(w * t) / w


@njit(cache=True, inline='always')
def _growth(D: float, d: float, h: float) -> tuple[float, float]:
    if D > 0:
        b = math.sqrt(D)
        g = max(1.0, math.exp((b - d) * h))
        return g, g * min(h, 0.5 / b)
    if D < 0:
        return 1.0, min(h, 1.0 / math.sqrt(-D))
    return 1.0, h


@njit(cache=True)
def make_arc(s: float, k_d: float, qx: float, qy: float, t0: float, x: float, y: float,
             vx: float, vy: float) -> np.ndarray:
    """The arc of the mode ``xi'' = -s (xi - q) - k_d xi'`` from ``(x, y, vx, vy)`` at ``t0``."""
    A = np.empty(ARC_LEN)
    d = 0.5 * k_d
    A[0], A[1], A[2], A[3], A[4], A[5], A[6] = t0, s, k_d, d, 0.25 * k_d**2 - s, qx, qy
    der = np.empty((6, 2))
    der[0, 0], der[0, 1] = x - qx, y - qy
    der[1, 0], der[1, 1] = vx, vy
    for m in range(2, 6):
        for i in range(2):
            der[m, i] = (-s) * der[m - 2, i] - k_d * der[m - 1, i]
    for m in range(5):
        for i in range(2):
            A[7 + 2 * m + i] = der[m, i]
            A[17 + 2 * m + i] = d * der[m, i] + der[m + 1, i]
    return A


@njit(cache=True)
def arc_state(A: np.ndarray, t: float) -> tuple[float, float, float, float]:
    """Position and velocity on the arc at time ``t``."""
    C, S = _cs(A[4], A[3], t - A[0])
    return (C * A[7] + S * A[17] + A[5], C * A[8] + S * A[18] + A[6],
            C * A[9] + S * A[19], C * A[10] + S * A[20])


@njit(cache=True)
def fill_table(A: np.ndarray, TB: np.ndarray) -> None:
    """Per-arc columns of the event table: ``n . Y``, ``n . Z`` (8-12, 13-17), ``n . q - k``
    (18), ``|q - c|`` (19), ``|n|`` (20)."""
    for k in range(TB.shape[0]):
        nx, ny = TB[k, 3], TB[k, 4]
        for m in range(5):
            TB[k, 8 + m] = A[7 + 2 * m] * nx + A[8 + 2 * m] * ny
            TB[k, 13 + m] = A[17 + 2 * m] * nx + A[18 + 2 * m] * ny
        TB[k, 18] = (nx * A[5] + ny * A[6]) - TB[k, 6]
        TB[k, 19] = math.hypot(A[5] - TB[k, 1], A[6] - TB[k, 2])
        TB[k, 20] = 0.0 if nx == 0.0 and ny == 0.0 else math.hypot(nx, ny)


@njit(cache=True, inline='always')
def _norm(x: float, y: float) -> float:
    """``sqrt(x^2 + y^2)``: within an ulp of ``hypot`` (the bounds are inflated by 1e-9)
    and about twice as fast; an overflow gives ``inf``, an unusable bound, never a wrong
    one."""
    return math.sqrt(x * x + y * y)


@njit(cache=True, inline='always')
def _point(A: np.ndarray, t: float, h: float) -> tuple[float, float, float, float, float,
                                                         float, float, float, float, float]:
    """At ``t``: position ``x, y``, velocity, acceleration, and the bounds ``E, V, A, J``
    on the norms of ``e``, ``xi'``, ``xi''``, ``xi'''`` over ``[t, t + h]``
    (:meth:`Arc.bounds`)."""
    d, D = A[3], A[4]
    C, S = _cs(D, d, t - A[0])
    gC, gS = _growth(D, d, h)
    e0x, e0y = C * A[7] + S * A[17], C * A[8] + S * A[18]
    v0x, v0y = C * A[9] + S * A[19], C * A[10] + S * A[20]
    a0x, a0y = C * A[11] + S * A[21], C * A[12] + S * A[22]
    j0x, j0y = C * A[13] + S * A[23], C * A[14] + S * A[24]
    s0x, s0y = C * A[15] + S * A[25], C * A[16] + S * A[26]
    E = gC * _norm(e0x, e0y) + gS * _norm(d * e0x + v0x, d * e0y + v0y)
    V = gC * _norm(v0x, v0y) + gS * _norm(d * v0x + a0x, d * v0y + a0y)
    Ab = gC * _norm(a0x, a0y) + gS * _norm(d * a0x + j0x, d * a0y + j0y)
    J = gC * _norm(j0x, j0y) + gS * _norm(d * j0x + s0x, d * j0y + s0y)
    return e0x + A[5], e0y + A[6], v0x, v0y, a0x, a0y, E, V, Ab, J


@njit(cache=True, inline='always')
def _bounds(A: np.ndarray, t: float, h: float) -> tuple[float, float, float, float]:
    """``E, V, A, J`` of :func:`_point` over ``[t, t + h]``."""
    _, _, _, _, _, _, E, V, Ab, J = _point(A, t, h)
    return E, V, Ab, J


@njit(cache=True, inline='always')
def _line_vals(A: np.ndarray, TB: np.ndarray, k: int, C: float, S: float, gC: float,
               gS: float) -> tuple[float, float, float, float, float]:
    """Line ``k``: ``g``, ``g'``, ``M`` of ``_Scan.eval`` and ``|P2|, |d P2 + P3|``."""
    P0 = C * TB[k, 8] + S * TB[k, 13]
    P1 = C * TB[k, 9] + S * TB[k, 14]
    P2 = C * TB[k, 10] + S * TB[k, 15]
    P3 = C * TB[k, 11] + S * TB[k, 16]
    a2, a3 = abs(P2), abs(A[3] * P2 + P3)
    return TB[k, 18] + P0, P1, (gC * a2 + gS * a3) * _INFL, a2, a3


@njit(cache=True, inline='always')
def _quad_vals(TB: np.ndarray, k: int, x: float, y: float, vv: float, vx: float, vy: float,
               va: float) -> tuple[float, float]:
    """Circle or target quadric ``k``: ``g``, ``g'`` (``EventFunctions.values``)."""
    wp, wv, nx, ny = TB[k, 0], TB[k, 5], TB[k, 3], TB[k, 4]
    dx, dy = x - TB[k, 1], y - TB[k, 2]
    g = wp * (dx * dx + dy * dy) + (x * nx + y * ny) + wv * vv - TB[k, 6]
    dg = (2.0 * wp * (dx * vx + dy * vy) + (vx * nx + vy * ny) + 2.0 * wv * va)
    return g, dg


@njit(cache=True, inline='always')
def _quad_M(TB: np.ndarray, k: int, E: float, V: float, Ab: float, J: float) -> float:
    """``EventFunctions.curvature_bound`` for quadric ``k``."""
    Mk = (2.0 * abs(TB[k, 0]) * ((V * V) + (TB[k, 19] + E) * Ab) + TB[k, 20] * Ab
          + 2.0 * abs(TB[k, 5]) * ((Ab * Ab) + (V * J)))
    return Mk * _INFL + 1e-300


@njit(cache=True)
def _eval1(A: np.ndarray, TB: np.ndarray, t: float, h: float, k: int
           ) -> tuple[float, float, float]:
    """``g_k``, ``g_k'`` at ``t`` and ``M >= |g_k''|`` on ``[t, t + h]`` (``_Scan.eval``)."""
    d, D = A[3], A[4]
    C, S = _cs(D, d, t - A[0])
    if TB[k, 7] != 0.0:
        gC, gS = _growth(D, d, h)
        g, dg, M, _, _ = _line_vals(A, TB, k, C, S, gC, gS)
        return g, dg, M
    x, y, vx, vy, ax, ay, E, V, Ab, J = _point(A, t, h)
    g, dg = _quad_vals(TB, k, x, y, vx * vx + vy * vy, vx, vy, vx * ax + vy * ay)
    return g, dg, _quad_M(TB, k, E, V, Ab, J)


@njit(cache=True, inline='always')
def _gk(A: np.ndarray, TB: np.ndarray, k: int, t: float) -> float:
    """``g_k(t)`` as the reference's Brent callback computes it (``_Scan.scalar``)."""
    C, S = _cs(A[4], A[3], t - A[0])
    if TB[k, 7] != 0.0:
        return TB[k, 18] + C * TB[k, 8] + S * TB[k, 13]
    qx, qy = A[5] - TB[k, 1], A[6] - TB[k, 2]
    px = qx + C * A[7] + S * A[17]
    py = qy + C * A[8] + S * A[18]
    ux = C * A[9] + S * A[19]
    uy = C * A[10] + S * A[20]
    return TB[k, 0] * (px * px + py * py) + TB[k, 5] * (ux * ux + uy * uy) - TB[k, 6]


@njit(cache=True, inline='always')
def _fz(A: np.ndarray, zx: float, zy: float, t: float) -> float:
    """``(xi - zeta) . xi'`` at ``t`` (half the derivative of the squared distance)."""
    C, S = _cs(A[4], A[3], t - A[0])
    px = (A[5] - zx) + C * A[7] + S * A[17]
    py = (A[6] - zy) + C * A[8] + S * A[18]
    return px * (C * A[9] + S * A[19]) + py * (C * A[10] + S * A[20])


@njit(cache=True)
def _brent(A: np.ndarray, TB: np.ndarray, k: int, zx: float, zy: float, xa: float, xb: float,
           xtol: float, rtol: float) -> tuple[float, bool]:
    """scipy's ``brentq.c`` on ``g_k`` (``k >= 0``) or on ``_fz`` (``k < 0``); (root, converged)."""
    xpre, xcur = xa, xb
    xblk, fblk, spre, scur = 0.0, 0.0, 0.0, 0.0
    if k >= 0:
        fpre, fcur = _gk(A, TB, k, xpre), _gk(A, TB, k, xcur)
    else:
        fpre, fcur = _fz(A, zx, zy, xpre), _fz(A, zx, zy, xcur)
    if fpre == 0.0:
        return xpre, True
    if fcur == 0.0:
        return xcur, True
    if (fpre < 0.0) == (fcur < 0.0):
        return xcur, False
    for _ in range(100):
        if fpre != 0.0 and fcur != 0.0 and ((fpre < 0.0) != (fcur < 0.0)):
            xblk, fblk = xpre, fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = (xtol + rtol * abs(xcur)) / 2.0
        sbis = (xblk - xcur) / 2.0
        if fcur == 0.0 or abs(sbis) < delta:
            return xcur, True
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2.0 * abs(stry) < min(abs(spre), 3.0 * abs(sbis) - delta):
                spre, scur = scur, stry
            else:
                spre, scur = sbis, sbis
        else:
            spre, scur = sbis, sbis
        xpre, fpre = xcur, fcur
        if abs(scur) > delta:
            xcur += scur
        else:
            xcur += delta if sbis > 0 else -delta
        fcur = _gk(A, TB, k, xcur) if k >= 0 else _fz(A, zx, zy, xcur)
    return xcur, False


@njit(cache=True, inline='always')
def _classify(g0: float, g1: float, dg0: float, M: float, h: float) -> tuple[bool, bool, bool]:
    """``flow._classify`` for one step and function: (flip, clean, unresolved)."""
    flip = (g0 >= 0.0) != (g1 >= 0.0)
    hM = M * h
    mono = abs(dg0) > hM
    excluded = mono or (min(abs(g0), abs(g1)) >= hM * h / 8.0)
    return flip, flip and mono, (not mono) and (flip or not excluded)


@njit(cache=True)
def _first_root(A: np.ndarray, TB: np.ndarray, ST: np.ndarray, k: int, a: float, b: float,
                clean: bool, h_min: float, xtol: float) -> tuple[int, float]:
    """``flow._first_root`` without recursion: (FOUND, t), (NONE, 0) or (UNCERTAIN, 0).

    ``ST`` (7 x 128) is scratch: the interval stack (rows 0-2) and the nine points of a
    subdivision with ``g, g', M`` (rows 3-6)."""
    cap = ST.shape[1]
    ST[0, 0], ST[1, 0], ST[2, 0] = a, b, 1.0 if clean else 0.0
    top = 1
    while top > 0:
        top -= 1
        a, b, cl = ST[0, top], ST[1, top], ST[2, top] != 0.0
        if cl or b - a <= h_min:
            ga, gb = _gk(A, TB, k, a), _gk(A, TB, k, b)
            if (ga >= 0.0) == (gb >= 0.0):
                return UNCERTAIN, 0.0  # the reference decides this graze by fiat
            r, ok = _brent(A, TB, k, 0.0, 0.0, a, b, xtol, 1e-15)
            if not ok:
                return UNCERTAIN, 0.0
            return FOUND, r
        step = (b - a) / 8.0
        for i in range(8):
            ST[3, i] = i * step + a
        ST[3, 8] = b
        for i in range(9):
            ST[4, i], ST[5, i], ST[6, i] = _eval1(
                A, TB, ST[3, i], ST[3, i + 1] - ST[3, i] if i < 8 else 0.0, k)
        if top + 8 > cap:
            return UNCERTAIN, 0.0
        for i in range(7, -1, -1):  # pushed in reverse: the earliest step is popped first
            fl, cli, un = _classify(ST[4, i], ST[4, i + 1], ST[5, i], ST[6, i],
                                    ST[3, i + 1] - ST[3, i])
            if fl or un:
                ST[0, top], ST[1, top], ST[2, top] = ST[3, i], ST[3, i + 1], 1.0 if cli else 0.0
                top += 1
    return NONE, 0.0


@njit(cache=True, inline='always')
def _screen(g: float, dg: float, MH: float, H: float, kk: float) -> bool:
    """No zero on ``[t, t + H]``: ``|g| > |g'| H + M_H H^2 / 2`` (Taylor), with margin."""
    return abs(g) > (abs(dg) * H + MH * H * H / 2.0) * _INFL + 1e-12 * (1.0 + abs(kk))


@njit(cache=True)
def _eval_screen(A: np.ndarray, TB: np.ndarray, W: np.ndarray, c: int, t: float, h: float,
                 H: float) -> None:
    """``g, g'`` (rows ``c``, ``2 + c`` of ``W``) at ``t`` for the functions with
    ``need`` (row 9); for those with ``left`` (row 8: the step ``[t, t + h]`` is still to be
    classified) also ``M`` (row ``4 + c``) and a screen: if ``|g| > |g'| H + M_H H^2 / 2``
    (``M_H >= |g''|`` over ``[t, t + H]``) the function has no zero in ``[t, t + H]``:
    ``skip`` (row 6) ``= t + H`` and ``left = 0``. The values ``g, g', M`` are those of
    :func:`_eval1` (so of the reference), bit for bit.
    """
    d, D = A[3], A[4]
    C, S = _cs(D, d, t - A[0])
    gC, gS = _growth(D, d, h)
    gCH, gSH = _growth(D, d, H)
    K = TB.shape[0]
    quad = False
    for k in range(K):
        if W[9, k] == 0.0:
            continue
        if TB[k, 7] != 0.0:
            g, dg, M, a2, a3 = _line_vals(A, TB, k, C, S, gC, gS)
            W[c, k], W[2 + c, k] = g, dg
            if W[8, k] != 0.0:
                W[4 + c, k] = M
                if _screen(g, dg, (gCH * a2 + gSH * a3) * _INFL, H, TB[k, 6]):
                    W[6, k], W[8, k] = t + H, 0.0
        else:
            quad = True
    if not quad:
        return
    x, y, vx, vy, ax, ay, E, V, Ab, J = _point(A, t, h)
    EH, VH, AH, JH = _bounds(A, t, H)
    vv = vx * vx + vy * vy
    va = vx * ax + vy * ay
    for k in range(K):
        if W[9, k] != 0.0 and TB[k, 7] == 0.0:
            g, dg = _quad_vals(TB, k, x, y, vv, vx, vy, va)
            W[c, k], W[2 + c, k] = g, dg
            if W[8, k] != 0.0:
                W[4 + c, k] = _quad_M(TB, k, E, V, Ab, J)
                if _screen(g, dg, _quad_M(TB, k, EH, VH, AH, JH), H, TB[k, 6]):
                    W[6, k], W[8, k] = t + H, 0.0


@njit(cache=True)
def first_crossing(A: np.ndarray, TB: np.ndarray, W: np.ndarray, ST: np.ndarray,
                   t_start: float, t_end: float, h0: float, h_min: float, xtol: float
                   ) -> tuple[int, float, int]:
    """Earliest sign change of any event function in ``(t_start, t_end]``: (status, t, k).

    The grid (``h0``), the classification of each step and the subdivision are the
    reference's, and so is every value they use. Two shortcuts, both certified: a
    function whose screen (:func:`_eval_screen`) shows no zero over the next ``16 h0``
    is not evaluated on the steps inside that window (the reference finds no sign change
    there either); and the reference's check that every value of a chunk of 32 steps is
    finite is replaced by finite state bounds over the chunk (otherwise NONFINITE, and
    the caller falls back). ``W`` (10 x K) and ``ST`` (7 x 128) are scratch.
    """
    if t_end <= t_start:
        return NONE, 0.0, -1
    K = TB.shape[0]
    n = max(1, math.ceil((t_end - t_start) / h0 - 1e-9))
    step = h0  # flow._grid: t_i = t_start + i h0 (i < n), t_n = t_end
    H = 16.0 * h0
    for k in range(K):
        W[6, k], W[7, k] = -math.inf, 0.0
    t_prev = t_start
    for j in range(n + 1):
        c = j & 1
        p = 1 - c
        t = t_end if j == n else j * step + t_start
        tn = t
        if j < n:
            tn = t_end if j + 1 == n else (j + 1) * step + t_start
        if j % 32 == 0 and j < n:
            tc = t_end if j + 32 >= n else (j + 32) * step + t_start
            E, V, Ab, J = _bounds(A, t, tc - t)
            if not math.isfinite(E * E + V * V + Ab * Ab + J * J):
                return NONFINITE, t, -1
        for k in range(K):
            lk = 1.0 if (j < n and W[6, k] < tn) else 0.0
            W[8, k] = lk
            W[9, k] = 1.0 if (lk != 0.0 or W[7, k] != 0.0) else 0.0
        _eval_screen(A, TB, W, c, t, tn - t, H)
        for k in range(K):
            if W[9, k] != 0.0 and not math.isfinite(W[c, k]):
                return NONFINITE, t, k
        if j > 0:
            h = t - t_prev
            best_t, best_k = math.inf, -1
            for k in range(K):
                if W[7, k] == 0.0:
                    continue
                fl, cl, un = _classify(W[p, k], W[c, k], W[2 + p, k], W[4 + p, k], h)
                if fl or un:
                    st, r = _first_root(A, TB, ST, k, t_prev, t, cl, h_min, xtol)
                    if st == UNCERTAIN:
                        return UNCERTAIN, t_prev, k
                    if st == FOUND and r < best_t:
                        best_t, best_k = r, k
            if best_k >= 0:
                return FOUND, best_t, best_k
        for k in range(K):
            W[7, k] = W[8, k]
        t_prev = t
    return NONE, 0.0, -1


@njit(cache=True)
def _dist(A: np.ndarray, zx: float, zy: float, t: float) -> float:
    x, y, _, _ = arc_state(A, t)
    return math.hypot(x - zx, y - zy)


@njit(cache=True)
def _fz_step(A: np.ndarray, zx: float, zy: float, t: float, h: float
             ) -> tuple[float, float, float, float, float]:
    """At ``t``: distance, ``f = (xi - zeta) . xi'``, ``f'``, a bound on ``|f''|`` and on the
    speed over ``[t, t + h]`` (``f'' = 3 xi' . xi'' + (xi - zeta) . xi'''``)."""
    x, y, vx, vy, ax, ay, E, V, Ab, J = _point(A, t, h)
    ex, ey = x - zx, y - zy
    f = ex * vx + ey * vy
    df = vx * vx + vy * vy + ex * ax + ey * ay
    qz = math.hypot(A[5] - zx, A[6] - zy)
    M = (3.0 * V * Ab + (qz + E) * J) * _INFL + 1e-300
    return math.hypot(ex, ey), f, df, M, V


@njit(cache=True)
def arc_clearance(A: np.ndarray, zx: float, zy: float, ta: float, tb: float, best: float,
                  best_t: float, h0: float, h_min: float, xtol: float) -> tuple[float, float]:
    """``min(best, min_{ta <= t <= tb} ||xi(t) - zeta||)`` and its argmin time.

    Minima lie at ``ta``, ``tb`` or a zero of ``f = (xi - zeta) . xi'``. Intervals are
    taken from a stack, starting with ``[ta, tb]``: one that cannot come closer than the
    best distance so far (``|xi(a) - zeta| - V h``, ``V`` the speed bound over it) is
    dropped; one longer than ``h0`` is split in eight; on the others ``f`` is classified
    as in the crossing search: no zero (the distance is monotone, its ends are counted),
    a certified single zero (Brent, then the distance there), or split in eight down to
    ``h_min`` (the ends counted).
    """
    for tt in (ta, tb):
        dd = _dist(A, zx, zy, tt)
        if dd < best:
            best, best_t = dd, tt
    if tb <= ta:
        return best, best_t
    size = 8 * (int(math.log((tb - ta) / h_min) / math.log(8.0)) + 3)
    sa, sb = np.empty(size), np.empty(size)
    sa[0], sb[0] = ta, tb
    top = 1
    while top > 0:
        top -= 1
        a, b = sa[top], sb[top]
        h = b - a
        da, fa, dfa, M, V = _fz_step(A, zx, zy, a, h)
        if da < best:
            best, best_t = da, a
        if da - V * h >= best:
            continue  # the interval cannot come closer than the best so far
        split = h > h0
        if not split:
            fb = _fz(A, zx, zy, b)
            db = _dist(A, zx, zy, b)
            if db < best:
                best, best_t = db, b
            fl, cl, un = _classify(fa, fb, dfa, M, h)
            if cl:
                r, ok = _brent(A, np.empty((0, TB_COLS)), -1, zx, zy, a, b, xtol, 1e-15)
                dr = _dist(A, zx, zy, r)
                if dr < best:
                    best, best_t = dr, r
            split = un and h > h_min
        if split:
            s8 = h / 8.0
            for j in range(7, -1, -1):
                sa[top] = a + j * s8
                sb[top] = b if j == 7 else a + (j + 1) * s8
                top += 1
    return best, best_t
