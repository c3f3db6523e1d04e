"""numba kernel of the batch simulator: partition, supervisor and the run loop, per scenario.

One compiled loop over the scenarios of a batch, each run the same hybrid system as
:func:`mapof_hybrid.sim.exact.simulate` (see its module docstring), statement by statement:

* problem data as ``exact._problem`` builds them: per obstacle the circles ``r_m``,
  ``r_d`` and the five wedge lines of :func:`mapof_hybrid.model.geometry.boundaries`
  (none in the literal reading unless ``r_m < ||eta - zeta|| < r_d``), the bisectors of
  obstacles closer than ``2 r_d``, the target quadric last; the tangent points
  (:func:`~mapof_hybrid.model.geometry.tangent_points`) and virtual goals
  (:func:`~mapof_hybrid.model.geometry.virtual_goals`) of all three readings;
* the zone (:func:`~mapof_hybrid.model.geometry.zones_multi`: nearest obstacle within
  ``r_d``, Eq. 10 tested 4, 3, 2, 1 with the two ``Gamma`` cones of Eq. 9);
* the dwell supervisor (:func:`~mapof_hybrid.model.supervisor.step`, Eq. 11, rules
  THEOREM / COROLLARY, the ``1e-12`` relative dwell tolerance);
* the loop of ``exact._run``: time events at dwell expiries, the zone the flow enters
  at the start, after a crossing and after each switch read at
  :func:`mapof_hybrid.sim.flow.leaving_time` (``t + peek``, or later if the state
  leaves the boundary too slowly), cascades of switches at one instant, Zeno and
  switch limits, zone records at one instant replacing each other.

A run this kernel cannot decide exactly as the reference would (a graze, a start on a
boundary, parallel cone rays, a non-finite state, an expiry that does not switch, too
many crossings, a leaving-time distance within 1 % of its threshold) stops with status
``FALLBACK`` and the caller reruns it with the
reference. Tests: ``tests/sim/test_batch.py`` (agreement with the reference).

Caching: numba stores each compiled function beside its source (``cache=True``) and
checks only that file's time stamp. ``run_batch`` here inlines the kernels of
:mod:`~mapof_hybrid.sim._batch_flow`; after editing that file alone, delete
``mapof_hybrid/sim/__pycache__/_batch_*.nb*`` so that this module is recompiled too.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (2)-(11), (13), (16)-(19).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._batch_flow import (
    FOUND,
    NONE,
    TB_COLS,
    UNCERTAIN,
    arc_clearance,
    arc_state,
    fill_table,
    first_crossing,
    make_arc,
)

#: run status codes (the Termination of the reference, or FALLBACK)
TARGET_AT_START, TARGET, HORIZON, ZENO, SWITCH_LIMIT, FALLBACK = 0, 1, 2, 3, 4, 5
#: reading codes
CORRECTED, LITERAL, MINIMAL = 0, 1, 2
#: rule codes
COROLLARY, THEOREM, PROMPT = 0, 1, 2

_TIME_TOL = 1e-12
_RES_ULPS = 1024.0  # flow.RESOLUTION_ULPS
_EPS = 2.220446049250313e-16
_TWO_PI = 2.0 * math.pi
EV_COLS = 9  # t, from, to, zone, obstacle, x, y, vx, vy
#: why a run fell back to the reference
WHY = ("", "cones of Eq. (9) degenerate", "start on a boundary", "crossing not certified",
       "non-finite event function", "dwell expiry did not switch", "too many crossings",
       "non-finite state", "leaving time within rounding of its threshold")


@njit(cache=True)
def _line(ax: float, ay: float, bx: float, by: float) -> tuple[float, float, float]:
    tx, ty = bx - ax, by - ay
    h = math.hypot(tx, ty)
    nx, ny = -ty / h, tx / h
    return nx, ny, nx * ax + ny * ay


@njit(cache=True)
def _obstacle(zx: float, zy: float, ex: float, ey: float, r_m: float, goal_offset: float,
              reading: int) -> np.ndarray:
    """``pc1, pc2, g1, g2`` (8 floats) of Eq. (2)-(8) for one obstacle and reading."""
    dx, dy = ex - zx, ey - zy
    d = math.hypot(dx, dy)
    out = np.empty(8)
    if reading != CORRECTED:
        raw = math.copysign(math.pi / 2, dy) if dx == 0.0 else math.atan(dy / dx)
        mu = raw % _TWO_PI
        th = math.atan(r_m / d)
        c, s = math.cos(-mu), math.sin(-mu)
        v0, v1 = r_m * math.cos(th), r_m * math.sin(th)
        out[0], out[1] = v0 * c + v1 * s + zx, v0 * (-s) + v1 * c + zy
        out[2], out[3] = v0 * c + (-v1) * s + zx, v0 * (-s) + (-v1) * c + zy
        c1, s1 = math.cos(mu + math.pi / 2), math.sin(mu + math.pi / 2)
        c2, s2 = math.cos(mu - math.pi / 2), math.sin(mu - math.pi / 2)
        p1x, p1y = r_m * c1 + 0.0 * s1 + zx, r_m * (-s1) + 0.0 * c1 + zy
        p2x, p2y = r_m * c2 + 0.0 * s2 + zx, r_m * (-s2) + 0.0 * c2 + zy
        ax, ay, bx, by = p1x, p1y, p2x, p2y  # g1 from p1, g2 from p2
    else:
        mu = math.atan2(dy, dx) % _TWO_PI
        beta = math.pi / 2 - math.asin(r_m / d)
        c, s = math.cos(mu), math.sin(mu)
        w0, w1 = r_m * math.cos(beta), r_m * math.sin(beta)
        out[0], out[1] = c * w0 + (-s) * w1 + zx, s * w0 + c * w1 + zy
        out[2], out[3] = c * w0 + (-s) * (-w1) + zx, s * w0 + c * (-w1) + zy
        c1, s1 = math.cos(mu + math.pi / 2), math.sin(mu + math.pi / 2)
        c2, s2 = math.cos(mu - math.pi / 2), math.sin(mu - math.pi / 2)
        p1x, p1y = c1 * r_m + (-s1) * 0.0 + zx, s1 * r_m + c1 * 0.0 + zy
        p2x, p2y = c2 * r_m + (-s2) * 0.0 + zx, s2 * r_m + c2 * 0.0 + zy
        ax, ay, bx, by = p2x, p2y, p1x, p1y  # corrected: g1 beside p2, g2 beside p1
    sc = goal_offset / r_m
    out[4], out[5] = zx + sc * (ax - zx), zy + sc * (ay - zy)
    out[6], out[7] = zx + sc * (bx - zx), zy + sc * (by - zy)
    return out


@njit(cache=True)
def _gamma_ok(ux: float, uy: float, vx: float, vy: float) -> bool:
    det = ux * vy - uy * vx
    scale = math.hypot(ux, uy) * math.hypot(vx, vy)
    return not (scale == 0.0 or abs(det) <= 1e-14 * scale)


@njit(cache=True)
def _gamma(wx: float, wy: float, ux: float, uy: float, vx: float, vy: float) -> bool:
    det = ux * vy - uy * vx
    return (wx * vy - wy * vx) / det >= 0.0 and (ux * wy - uy * wx) / det >= 0.0


@njit(cache=True)
def _zone(x: float, y: float, zs: np.ndarray, geo: np.ndarray, ex: float, ey: float,
          lit_near: np.ndarray, reading: int, r_m: float, r_d: float) -> tuple[int, int]:
    """``zones_multi`` at one position: (zone, active obstacle)."""
    act, bd = -1, math.inf
    for j in range(zs.shape[0]):
        dj = math.hypot(x - zs[j, 0], y - zs[j, 1])
        if dj < bd:
            act, bd = j, dj
    if act < 0 or bd >= r_d:
        return 1, -1
    zx, zy = zs[act, 0], zs[act, 1]
    near = lit_near[act] if reading == LITERAL else (bd >= r_m and bd < r_d)
    out = 1
    if near:
        bx, by = -(ex - zx), -(ey - zy)
        in3 = (_gamma(x - ex, y - ey, geo[act, 0] - ex, geo[act, 1] - ey, zx - ex, zy - ey)
               and _gamma(x - zx, y - zy, bx, by, geo[act, 0] - zx, geo[act, 1] - zy))
        in2 = (_gamma(x - ex, y - ey, geo[act, 2] - ex, geo[act, 3] - ey, zx - ex, zy - ey)
               and _gamma(x - zx, y - zy, bx, by, geo[act, 2] - zx, geo[act, 3] - zy))
        if in2:
            out = 2
        if in3:
            out = 3
    if bd < r_m:
        out = 4
    return out, act


@njit(cache=True)
def _setup(zs: np.ndarray, ex: float, ey: float, r_m: float, r_d: float, goal_offset: float,
           reading: int, tol_pos: float, tol_vel: float
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, bool]:
    """Event table (as ``exact._problem``), the obstacle of each row (-1: bisector or
    target), per-obstacle geometry, literal flags, ok."""
    Mo = zs.shape[0]
    geo = np.empty((Mo, 8))
    lit = np.zeros(Mo, dtype=np.bool_)
    rows = np.zeros((7 * Mo + Mo * Mo + 1, TB_COLS))
    owner = np.full(7 * Mo + Mo * Mo + 1, -1, dtype=np.int64)
    K = 0
    ok = True
    for j in range(Mo):
        zx, zy = zs[j, 0], zs[j, 1]
        geo[j] = _obstacle(zx, zy, ex, ey, r_m, goal_offset, reading)
        d_te = math.hypot(ex - zx, ey - zy)
        lit[j] = r_m < d_te < r_d
        for r in (r_m, r_d):
            rows[K, 0], rows[K, 1], rows[K, 2], rows[K, 6] = 1.0, zx, zy, r * r
            owner[K] = j
            K += 1
        if reading != LITERAL or lit[j]:
            pts = ((ex, ey, zx, zy), (ex, ey, geo[j, 0], geo[j, 1]),
                   (zx, zy, geo[j, 0], geo[j, 1]), (ex, ey, geo[j, 2], geo[j, 3]),
                   (zx, zy, geo[j, 2], geo[j, 3]))
            for ax, ay, bx, by in pts:
                nx, ny, c = _line(ax, ay, bx, by)
                rows[K, 3], rows[K, 4], rows[K, 6], rows[K, 7] = nx, ny, c, 1.0
                owner[K] = j
                K += 1
        for p in range(2):  # the cones of Eq. (9) must be wedges (else GeometryError)
            px, py = geo[j, 2 * p], geo[j, 2 * p + 1]
            if not (_gamma_ok(px - ex, py - ey, zx - ex, zy - ey)
                    and _gamma_ok(-(ex - zx), -(ey - zy), px - zx, py - zy)):
                ok = False
    for i in range(Mo):
        for j in range(i + 1, Mo):
            dzx, dzy = zs[j, 0] - zs[i, 0], zs[j, 1] - zs[i, 1]
            dist = math.hypot(dzx, dzy)
            if 0 < dist < 2 * r_d:
                nx, ny = dzx / dist, dzy / dist
                rows[K, 3], rows[K, 4], rows[K, 7] = nx, ny, 1.0
                rows[K, 6] = (nx * (zs[i, 0] + zs[j, 0]) + ny * (zs[i, 1] + zs[j, 1])) / 2
                K += 1
    rows[K, 0], rows[K, 1], rows[K, 2] = 1.0 / tol_pos**2, ex, ey
    rows[K, 5], rows[K, 6] = 1.0 / tol_vel**2, 1.0
    K += 1
    return rows[:K].copy(), owner[:K].copy(), geo, lit, ok


@njit(cache=True)
def _flow(mode: int, obs: int, gains: np.ndarray, ex: float, ey: float, zs: np.ndarray,
          geo: np.ndarray) -> tuple[float, float, float]:
    """``s, q_x, q_y`` of the mode's flow (Eq. 13, 19); gains ``k_eta, k_zeta, k_d, k_g``.

    ``q = eta - x_p*`` with ``x_p* = -A_p^{-1} b_p`` evaluated as LAPACK's solve does for
    this pattern (``b_p / A_p[2, 0]``), so that ``q`` is bitwise the reference's
    (:func:`mapof_hybrid.sim.flow.flow_from_affine`).
    """
    if mode == 1:
        return gains[0], ex, ey
    if mode == 4:
        bx, by = gains[1] * (zs[obs, 0] - ex), gains[1] * (zs[obs, 1] - ey)
        return -gains[1], ex - (-(bx / gains[1])), ey - (-(by / gains[1]))
    gx, gy = (geo[obs, 4], geo[obs, 5]) if mode == 2 else (geo[obs, 6], geo[obs, 7])
    bx, by = (-gains[3]) * (gx - ex), (-gains[3]) * (gy - ey)
    return gains[3], ex - (-(bx / (-gains[3]))), ey - (-(by / (-gains[3])))


@njit(cache=True)
def _earliest(mode: int, t_sw: float, from_rep: bool, tgt: int, T1: float, T2: float,
              rules: int) -> float:
    if mode == 4:
        req = 0.0
    elif rules == PROMPT and mode == 1:
        req = 0.0
    elif tgt == 4:
        req = T1 if rules == THEOREM else 0.0
    else:
        req = T2 if from_rep else T1
    return t_sw + req


@njit(cache=True)
def _allows(mode: int, t_sw: float, from_rep: bool, tgt: int, t: float, T1: float, T2: float,
            rules: int) -> bool:
    """Whether ``supervisor.step`` switches to ``tgt`` at ``t``."""
    if tgt == mode:
        return False
    return not (t < _earliest(mode, t_sw, from_rep, tgt, T1, T2, rules)
                - _TIME_TOL * max(1.0, abs(t)))


@njit(cache=True)
def _grow(buf: np.ndarray, n: int) -> np.ndarray:
    if n < buf.shape[0]:
        return buf
    new = np.empty((2 * buf.shape[0], buf.shape[1]))
    new[: buf.shape[0]] = buf
    return new


@njit(cache=True)
def _record(buf: np.ndarray, n: int, n0: int, t: float, zone: int, act: int
            ) -> tuple[np.ndarray, int]:
    """``exact._Book.zone``: a record at the same instant replaces the previous one; a
    record is kept only if the zone or the active obstacle changed."""
    if n > n0 and buf[n - 1, 0] == t:
        n -= 1
    if n == n0 or buf[n - 1, 1] != zone or buf[n - 1, 2] != act:
        buf = _grow(buf, n)
        buf[n, 0], buf[n, 1], buf[n, 2] = t, zone, act
        n += 1
    return buf, n


@njit(cache=True)
def _leave(A: np.ndarray, ev: np.ndarray, t: float, peek: float, scale: float) -> float:
    """``flow.leaving_time(arc, funcs, t, peek, scale=scale)`` (``h_max = 1e-3``): when to
    read the zone the arc enters at ``t``; -1 if a distance lies within 1 % of the
    threshold ``delta`` (rounding could decide it differently from the reference)."""
    h_max = 1e-3
    x0, y0, _, _ = arc_state(A, t)
    delta = _RES_ULPS * _EPS * max(scale, max(abs(x0), abs(y0)))
    K = ev.shape[0]
    on = np.zeros(K, dtype=np.bool_)
    any_on = False
    for k in range(K):
        if ev[k, 5] != 0.0:
            continue  # the target test is not a zone boundary
        d0 = _bdist(ev, k, x0, y0)
        if abs(d0 - delta) <= 1e-2 * delta:
            return -1.0
        if d0 < delta:
            on[k], any_on = True, True
    tp = t + peek
    if tp > t:
        if not any_on:
            return tp
        x1, y1, _, _ = arc_state(A, tp)
        off = True
        for k in range(K):
            if on[k]:
                d1 = _bdist(ev, k, x1, y1)
                if abs(d1 - delta) <= 1e-2 * delta:
                    return -1.0
                if d1 < delta:
                    off = False
        if off:
            return tp  # the usual case: resolved at once
    n_grid = max(1, math.ceil(math.log2(max(h_max / peek, 1.0)))) + 1
    hm = max(h_max, peek)
    first = 0
    for k in range(K):
        if not on[k]:
            continue
        idx = 0
        for i in range(n_grid):
            ti = t + min(peek * 2.0**i, hm)
            xi, yi, _, _ = arc_state(A, ti)
            di = _bdist(ev, k, xi, yi)
            if abs(di - delta) <= 1e-2 * delta:
                return -1.0
            if di >= delta:
                idx = i
                break
        first = max(first, idx)
    for i in range(n_grid):  # never return t itself
        if t + min(peek * 2.0**i, hm) > t:
            first = max(first, i)
            break
    out = t + min(peek * 2.0**first, hm)
    return out if out > t else np.nextafter(t, math.inf)


@njit(cache=True)
def _bdist(ev: np.ndarray, k: int, x: float, y: float) -> float:
    """First-order distance ``|g| / |grad g|`` to zone boundary ``k`` (``leaving_time``)."""
    dx, dy = x - ev[k, 1], y - ev[k, 2]
    g = ev[k, 0] * (dx * dx + dy * dy) + (x * ev[k, 3] + y * ev[k, 4]) - ev[k, 6]
    gx, gy = 2.0 * ev[k, 0] * dx + ev[k, 3], 2.0 * ev[k, 0] * dy + ev[k, 4]
    gn = math.hypot(gx, gy)
    return math.inf if gn == 0.0 else abs(g) / gn


@njit(cache=True)
def run_batch(xi0: np.ndarray, v0: np.ndarray, eta: np.ndarray, obs_off: np.ndarray,
              zetas: np.ndarray, gains: np.ndarray, dwell: np.ndarray, r_m: float, r_d: float,
              goal_offset: float, reading: int, rules: int, horizon: float, tol_pos: float,
              tol_vel: float, dwell_from_start: bool, zeno_switches: int, zeno_window: float,
              max_switches: int, peek: float, max_crossings: int, record_zones: bool,
              h0: float, h_min: float, xtol: float):  # noqa: ANN201 (a tuple of arrays)
    """All runs of a batch. Returns per run ``status, why, t_end, crossings, mode0, obs0`` and
    the flat event (``EV_COLS`` per row), zone-change (t, zone, obstacle) and clearance
    (distance, time per obstacle) tables with their offsets."""
    N = xi0.shape[0]
    status = np.zeros(N, dtype=np.int64)
    why = np.zeros(N, dtype=np.int64)
    t_end = np.zeros(N)
    ncross = np.zeros(N, dtype=np.int64)
    init = np.zeros((N, 2), dtype=np.int64)
    ev_off = np.zeros(N + 1, dtype=np.int64)
    zc_off = np.zeros(N + 1, dtype=np.int64)
    evbuf = np.empty((max(16, 4 * N), EV_COLS))
    zcbuf = np.empty((max(16, 8 * N if record_zones else 16), 3))
    clear = np.full((zetas.shape[0], 2), np.inf)
    ne, nz = 0, 0
    for r in range(N):
        zs = zetas[obs_off[r]:obs_off[r + 1]]
        ex, ey = eta[r, 0], eta[r, 1]
        g4 = gains[r]
        T1, T2 = dwell[r, 0], dwell[r, 1]
        ev, owner, geo, lit, ok = _setup(zs, ex, ey, r_m, r_d, goal_offset, reading, tol_pos,
                                         tol_vel)
        K = ev.shape[0]
        W = np.zeros((10, K))
        ST = np.zeros((7, 128))
        e0 = ne
        st, t, crossings = FALLBACK, 0.0, 0
        w = 0 if ok else 1
        x, y, vx, vy = xi0[r, 0], xi0[r, 1], v0[r, 0], v0[r, 1]
        # a start on (or within rounding of) a boundary where it can decide the zone
        # (a circle, or a line within the detection disk of its obstacle, or a
        # bisector within a detection disk): the reference decides
        dmin = math.inf
        for j in range(zs.shape[0]):
            dmin = min(dmin, math.hypot(x - zs[j, 0], y - zs[j, 1]))
        for k in range(K - 1):
            gk = ev[k, 0] * ((x - ev[k, 1]) ** 2 + (y - ev[k, 2]) ** 2) + ev[k, 3] * x \
                + ev[k, 4] * y - ev[k, 6]
            if ev[k, 7] != 0.0:
                o = owner[k]
                dk = dmin if o < 0 else math.hypot(x - zs[o, 0], y - zs[o, 1])
                if dk > r_d + 1e-6:
                    continue
            if ok and abs(gk) <= 1e-9 * max(1.0, abs(ev[k, 6])):
                ok, w = False, 2
        best = np.full((zs.shape[0], 2), np.inf)
        scale = max(1.0, max(abs(ex), abs(ey)))
        for j in range(zs.shape[0]):
            scale = max(scale, max(abs(zs[j, 0]), abs(zs[j, 1])) + r_d)
        nz0 = nz
        if ok:
            zone, act = _zone(x, y, zs, geo, ex, ey, lit, reading, r_m, r_d)
            if record_zones:
                zcbuf, nz = _record(zcbuf, nz, nz0, 0.0, zone, act)
            mode, t_sw, from_rep = zone, (0.0 if dwell_from_start else -math.inf), False
            obs = act if mode != 1 else -1
            init[r, 0], init[r, 1] = mode, obs
            s, qx, qy = _flow(mode, obs, g4, ex, ey, zs, geo)
            A = make_arc(s, g4[2], qx, qy, 0.0, x, y, vx, vy)
            fill_table(A, ev)
            gt = ev[K - 1, 0] * ((x - ex) ** 2 + (y - ey) ** 2) \
                + ev[K - 1, 5] * (vx * vx + vy * vy) - 1.0
            t = 0.0
            scan_from = _leave(A, ev, t, peek, scale)
            if gt < 0.0:
                st = TARGET_AT_START
            elif scan_from < 0.0:
                w = 8
            else:  # the zone the flow enters from the start (exact._run)
                px, py, _, _ = arc_state(A, scan_from)
                zone, act = _zone(px, py, zs, geo, ex, ey, lit, reading, r_m, r_d)
                if record_zones:
                    zcbuf, nz = _record(zcbuf, nz, nz0, t, zone, act)
                sw = _allows(mode, t_sw, from_rep, zone, t, T1, T2, rules)
                while True:
                    if sw:
                        if t > 0.0:
                            x, y, vx, vy = arc_state(A, t)
                        if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(vx)
                                and math.isfinite(vy)):
                            w = 7
                            break
                        reason = -1
                        while _allows(mode, t_sw, from_rep, zone, t, T1, T2, rules):
                            old = mode
                            from_rep = mode == 4
                            mode, t_sw = zone, t
                            evbuf = _grow(evbuf, ne)
                            row = evbuf[ne]
                            row[0], row[1], row[2], row[3], row[4] = t, old, mode, zone, act
                            row[5], row[6], row[7], row[8] = x, y, vx, vy
                            ne += 1
                            n = ne - e0
                            for j in range(zs.shape[0]):  # close the arc: clearance on it
                                best[j, 0], best[j, 1] = arc_clearance(
                                    A, zs[j, 0], zs[j, 1], A[0], t, best[j, 0], best[j, 1],
                                    h0, h_min, 1e-13)
                            obs = act if mode != 1 else -1
                            s, qx, qy = _flow(mode, obs, g4, ex, ey, zs, geo)
                            A = make_arc(s, g4[2], qx, qy, t, x, y, vx, vy)
                            fill_table(A, ev)
                            if n >= max_switches:
                                reason = SWITCH_LIMIT
                            elif (n >= zeno_switches
                                  and t - evbuf[ne - zeno_switches, 0] < zeno_window):
                                reason = ZENO
                            if reason >= 0:
                                break
                            scan_from = _leave(A, ev, t, peek, scale)
                            if scan_from < 0.0:
                                w = 8
                                break
                            px, py, _, _ = arc_state(A, scan_from)
                            zone, act = _zone(px, py, zs, geo, ex, ey, lit, reading, r_m, r_d)
                            if record_zones:
                                zcbuf, nz = _record(zcbuf, nz, nz0, t, zone, act)
                        if reason >= 0:
                            st = reason
                            break
                        if w != 0:
                            break
                    t_limit, timed = horizon, False
                    if zone != mode:
                        te = _earliest(mode, t_sw, from_rep, zone, T1, T2, rules)
                        if te < horizon:
                            t_limit, timed = max(te, scan_from), True
                    cs, tc, kc = first_crossing(A, ev, W, ST, scan_from, t_limit, h0, h_min,
                                                xtol)
                    if cs != NONE and cs != FOUND:
                        w = 3 if cs == UNCERTAIN else 4
                        break  # uncertain or non-finite: the reference decides
                    if cs == NONE:
                        t = t_limit
                        if not timed:
                            st = HORIZON
                            break
                        sw = _allows(mode, t_sw, from_rep, zone, t, T1, T2, rules)
                        if not sw:
                            w = 5
                            break  # SimulationError in the reference
                        continue
                    t = tc
                    if kc == K - 1:
                        st = TARGET
                        break
                    crossings += 1
                    if crossings > max_crossings:
                        w = 6
                        break
                    scan_from = _leave(A, ev, t, peek, scale)
                    if scan_from < 0.0:
                        w = 8
                        break
                    px, py, _, _ = arc_state(A, scan_from)
                    zone, act = _zone(px, py, zs, geo, ex, ey, lit, reading, r_m, r_d)
                    if record_zones:
                        zcbuf, nz = _record(zcbuf, nz, nz0, t, zone, act)
                    sw = _allows(mode, t_sw, from_rep, zone, t, T1, T2, rules)
            if st != FALLBACK:
                for j in range(zs.shape[0]):
                    best[j, 0], best[j, 1] = arc_clearance(
                        A, zs[j, 0], zs[j, 1], A[0], t, best[j, 0], best[j, 1], h0, h_min,
                        1e-13)
        if st == FALLBACK:
            ne = e0
            nz = zc_off[r]
        status[r], t_end[r], ncross[r], why[r] = st, t, crossings, w
        ev_off[r + 1], zc_off[r + 1] = ne, nz
        clear[obs_off[r]:obs_off[r + 1]] = best
    return (status, why, t_end, ncross, init, ev_off, evbuf[:ne].copy(), zc_off, zcbuf[:nz].copy(),
            clear)
