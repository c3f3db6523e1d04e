"""A guard crossing certified start by start, near each start's own predicted root.

:func:`mapof_hybrid.reach.events.cross` bounds the guard's slope over every start and
every instant of one window that holds all the roots. When the roots are spread (a
shallow entry into, or exit from, a security disk: the switch time moves by a tenth of a
second per metre of start), that window is long, the slope of a start far from its own
root counts, and the interval of slopes contains 0 although no start crosses
tangentially. :func:`cross_band` asks only what the mean-value argument needs.

With ``tau_c`` the centre's root and ``T`` the first-order map of the crossing
(:func:`~mapof_hybrid.reach.events.linear_crossing`), write each state of the enclosure
(start offset ``u``, remainder ``r``) at elapsed time ``tau`` as
``sigma = tau - tau_c - T . u``: its time relative to its own predicted root. Over the
cells of a grid covering ``[tau_c - |T|_1 - eps - pad, tau_c + |T|_1 + eps]`` (each cell a
zonotope in ``(u, r, mu, mu u)`` with ``tau = tau_mid - h mu / 2``, :mod:`.affine`),
``sigma`` is a linear form of the cell's factors, so a condition on ``sigma`` is a slab
of the factor box, and the range of any linear form over the box and a slab is a
small linear programme, solved exactly by its one-multiplier dual. Certified, with
``s`` the sign of the centre's slope:

1. ``s g < 0`` wherever ``sigma <= -eps`` (no state crosses before its band);
2. ``s dg/dt > 0`` and the normal speed at least 0.05 m/s wherever ``|sigma| <= eps``;
3. ``s g > 0`` wherever ``sigma = eps``.

So each state has exactly one root before ``tau_c + T . u + eps`` and it lies within
``eps`` of ``tau_c + T . u``: the crossing time is ``tau_c + T u +- eps``, and the state
there is built as in :func:`~mapof_hybrid.reach.events.switch_state`. ``eps`` is the
first of a ladder that passes. Nonlinear terms (the circle's ``|G z|^2``, the products
of position and velocity in the slope, the chord errors) are bounded over the whole box,
only the linear parts see the slab.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (10); Althoff and Krogh, HSCC 2012 (guard
intersection); the mean-value / interval-Newton argument of :mod:`.events`.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ..sim.flow import ModeFlow
from .affine import ABS, REL, cell_sets, map_state, point_sets
from .events import (
    Crossing,
    Enclosure,
    GuardRow,
    guard_forms,
    linear_crossing,
    root_near,
    switch_state,
)
from .result import GrazingError

__all__ = ["cross_band", "slab_min"]

Array = NDArray[np.float64]

#: Band half-widths tried, s (the first that certifies is used).
EPS = (1e-5, 1e-4, 5e-4, 2e-3, 5e-3, 1e-2)
#: Early-side pad of the window, s (as :data:`mapof_hybrid.reach.events.PAD`).
PAD = 1e-3
#: Most cells of the grid over the window.
MAX_CELLS = 400


def slab_min(c0: Array, lin: Array, d: Array, a: Array, b: Array) -> Array:
    """``min c0 + lin . z`` over ``z in [-1, 1]^K`` with ``a <= d . z <= b``, per row.

    ``c0`` (N,), ``lin`` and ``d`` (N, K), ``a``, ``b`` (N,) (``-inf``/``inf`` for a
    missing side). Exact, by the dual ``max_l c0 + l a_or_b - sum |lin - l d|``
    (concave, piecewise linear: its maximum sits at ``l = 0`` or a breakpoint
    ``lin_i / d_i``). ``inf`` where the slab misses the box (no state there).
    """
    n1 = np.abs(d).sum(-1)
    empty = (a > n1) | (b < -n1)
    with np.errstate(divide="ignore", invalid="ignore"):
        bp = np.where(np.abs(d) > 0, lin / d, 0.0)
    lam = np.concatenate([np.zeros((len(c0), 1)), bp], axis=1)  # (N, K+1)
    side = np.where(lam > 0, a[:, None], np.where(lam < 0, b[:, None], 0.0))
    term = np.where(lam == 0, 0.0, lam * side)  # l * (a or b); 0 * inf is 0
    dev = np.abs(lin[:, None, :] - lam[..., None] * d[:, None, :])
    val = term - dev.sum(-1)
    # rounding of the sums (a large multiplier cancels large terms): charge it
    size = np.abs(term) + dev.sum(-1) + np.abs(lam) * np.abs(d).sum(-1)[:, None]
    val = val - 1e-14 * (lin.shape[1] + 2) * size
    val = np.where(np.isfinite(val), val, -np.inf)
    best = c0 + val.max(axis=1)
    return np.where(empty, np.inf, best)


def cross_band(flow: ModeFlow, enc: Enclosure, row: GuardRow, tau_est: float,
               tol: float | None = None, known: float = 0.0,
               max_eps: float = float("inf")) -> Crossing | str:
    """Carry ``enc`` through its first crossing of ``row`` near ``tau_est`` (module doc).

    ``known``: up to this elapsed time every start is certified on the side it leaves
    (the guard of a short visit, entered at the phase start). Where the predicted roots
    reach back to the phase start, the grid then begins at ``min(known, (tau_c - |T|_1 +
    eps) / 2)``: before it the caller's phase scan certifies the row's sign, and every
    start's band still ends after it, so each has exactly one root, in its band.

    ``max_eps``: only half-widths below it are tried (a crossing already enclosed
    with that root remainder is only worth redoing tighter).

    Returns a :class:`~mapof_hybrid.reach.events.Crossing` or the reason (str) no band
    half-width of :data:`EPS` certifies.
    """
    m = enc.m
    G = enc.generators()
    tau_c = root_near(flow, enc, row, tau_est, tol)
    if isinstance(tau_c, str):
        return tau_c
    ps = point_sets(flow, np.array([tau_c]), enc.c, G, order=3)
    p, v, a = ps.cen[0, 0] + flow.q, ps.cen[0, 1], ps.cen[0, 2]
    _, _, Phi = map_state(flow, tau_c, enc.c, G)
    grad = np.concatenate([2.0 * (p - row.c) if row.circle else row.n, np.zeros(2)])
    try:
        T, _ = linear_crossing(Phi, enc.X, grad, np.concatenate([v, a]), grazing_tol=1e-12)
    except GrazingError:
        return "band: the centre crosses tangentially"
    s_c = float(grad[:2] @ v)
    sgn = 1 if s_c > 0 else -1
    D = float(np.abs(T).sum())
    why = "band: no half-width certified"
    for eps in (e for e in EPS if e < max_eps):
        lo, hi = tau_c - D - eps - PAD, tau_c + D + eps
        if lo <= 0.0:
            lo = 0.5 * (tau_c - D - eps)
        if lo <= 0.0 and known > 0.0:
            lo = min(known, 0.5 * (tau_c - D + eps))
        if lo <= 0.0:
            why = "band: the roots reach back to the phase start"
            continue
        n = int(min(MAX_CELLS, max(16, math.ceil((hi - lo) / eps))))
        grid = np.linspace(lo, hi, n + 1)
        cs = cell_sets(flow, point_sets(flow, grid, enc.c, G))
        K = cs.pos_g.shape[-1]
        # factor layout of a cell: [u (m), r (4), mu (1), mu*z (m + 4)]
        d = np.zeros((n, K))
        d[:, :m] = T
        h = np.diff(grid)
        d[:, m + 4] = 0.5 * h  # T.u + h mu / 2 = tau_mid - tau_c - sigma
        tmid = 0.5 * (grid[:-1] + grid[1:]) - tau_c
        g0, gl, g_lo, g_hi, s0, sl, s_lo, s_hi, gn = guard_forms(
            row, cs.pos_c, cs.pos_g, cs.pos_err, cs.vel_c, cs.vel_g, cs.vel_err)
        inf = np.full(n, np.inf)
        slack_g = REL * (np.abs(g0) + np.abs(gl).sum(-1)) + ABS
        slack_s = REL * (np.abs(s0) + np.abs(sl).sum(-1)) + ABS
        # 1. sigma <= -eps  <=>  d . z >= tmid + eps: s g < 0 there
        if sgn > 0:
            worst = -slab_min(-g0, -gl, d, tmid + eps, inf) + g_hi + slack_g
            ok1 = bool(np.all(worst < 0.0))
        else:
            worst = slab_min(g0, gl, d, tmid + eps, inf) + g_lo - slack_g
            ok1 = bool(np.all(worst > 0.0))
        if not ok1:
            why = f"band: a start may cross before its band (eps = {eps:g} s)"
            continue
        # 2. |sigma| <= eps: s slope > 0, normal speed >= 0.05 m/s
        a2, b2 = tmid - eps, tmid + eps
        if sgn > 0:
            smin = slab_min(s0, sl, d, a2, b2) + s_lo - slack_s
        else:
            smin = slab_min(-s0, -sl, d, a2, b2) - s_hi - slack_s
        live = np.isfinite(smin)
        if not np.all(smin[live] > 0.05 * gn[live]):
            why = f"band: slope near the roots not certified (eps = {eps:g} s)"
            continue
        # 3. sigma = eps: s g > 0
        a3 = tmid - eps
        if sgn > 0:
            gmin = slab_min(g0, gl, d, a3, a3) + g_lo - slack_g
        else:
            gmin = slab_min(-g0, -gl, d, a3, a3) - g_hi - slack_g
        live = np.isfinite(gmin)
        if not (live.any() and np.all(gmin[live] > 0.0)):
            why = f"band: the guard not certified crossed at the band's end (eps = {eps:g} s)"
            continue
        win = cell_sets(flow, point_sets(flow, np.array([lo, hi]), enc.c, G))
        rt = eps * (1.0 + REL) + 1e-13 * max(1.0, tau_c)
        res = switch_state(flow, enc, row, tau_c, rt, win, sgn)
        return Crossing(res.enclosure, tau_c, lo, hi, sgn)
    return why
