"""Affine images of a set of states inside one affine mode, and their enclosures over time.

Inside mode ``p`` (Eq. 16-18) every coordinate axis obeys ``e'' + k_d e' + s_p e = 0``
with ``e = xi - q_p`` (:mod:`mapof_hybrid.sim.flow`), so at a fixed elapsed time ``tau``
every derivative of ``e`` is linear in the state at ``tau = 0``:

    e^{(k)}(tau) = c_k(tau) e_0 + s_k(tau) xi'_0,

with ``c_0 = C + d S``, ``s_0 = S``, ``c_1 = -s_p S``, ``s_1 = C - d S`` (``C, S`` the
damped functions of :meth:`~mapof_hybrid.sim.flow.ModeFlow.cs`, ``d = k_d / 2``) and
``c_{k+2} = -s_p c_k - k_d c_{k+1}`` (the same ODE). A set ``{c + G u : u in [-1, 1]^n}``
of states (a zonotope; its first columns are the start offsets, the last ones a
remainder box) is therefore mapped *exactly* at any fixed elapsed time.

Over a time step ``[a, b]`` each start's position lies within ``(b - a)^2 / 8 max|xi''|``
of its chord, and every chord point lies in the zonotope
``(Z_a + Z_b) / 2 + mu (Z_a - Z_b) / 2`` (``mu in [-1, 1]``, the products ``mu u_i`` taken
as new independent factors, as CORA's convex-hull enclosure does). ``max|xi''|`` over the
step comes from the derivatives at ``a`` through the growth bounds of
:meth:`~mapof_hybrid.sim.flow.ModeFlow.growth`.

Distances of a point to a 2-D zonotope: a lower bound by separating directions
(``dist >= u . (z - c) - sum |u . g_i|`` for every unit ``u``; a fan of directions around
the centre's), an upper bound by ``|w + G u|^2 <= |w|^2 + 2 sum |w . g_i| + (sum |g_i|)^2``.

Units: m, s.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (13), (16)-(19); Althoff, "Reachability analysis
and its application to the safety assessment of autonomous cars", TU Munich 2010
(zonotopes, convex hull enclosure).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..sim.flow import ModeFlow

__all__ = [
    "CellSets",
    "PointSets",
    "coefficients",
    "dist_lower",
    "dist_upper",
    "map_state",
    "point_sets",
    "cell_sets",
]

Array = NDArray[np.float64]

#: Relative and absolute slack added to every computed bound (rounding of the closed
#: forms and of the linear algebra is ~1e-15 relative; this is 1e6 times more).
REL, ABS = 1e-9, 1e-9

_FAN = np.linspace(-1.0, 1.0, 9)


def coefficients(flow: ModeFlow, tau: Array, order: int = 5) -> Array:
    """``(N, order, 2)``: ``(c_k(tau), s_k(tau))`` for ``k < order`` (module docstring)."""
    tau = np.atleast_1d(np.asarray(tau, dtype=float))
    Ch, Sh = flow.cs(tau)
    d, s, kd = flow.d, flow.s, flow.k_d
    out = np.empty((len(tau), order, 2))
    out[:, 0, 0], out[:, 0, 1] = Ch + d * Sh, Sh
    if order > 1:
        out[:, 1, 0], out[:, 1, 1] = -s * Sh, Ch - d * Sh
    for k in range(2, order):
        out[:, k] = -s * out[:, k - 2] - kd * out[:, k - 1]
    return out


def map_state(flow: ModeFlow, tau: float, c: Array, G: Array) -> tuple[Array, Array, Array]:
    """Exact image of the zonotope ``c + G u`` (4-D states) after ``tau`` s in ``flow``.

    Returns the centre (4,), the generators (4, n) and ``Phi(tau)`` (4, 4).
    """
    k = coefficients(flow, np.array([tau]), 2)[0]
    I2 = np.eye(2)
    Phi = np.block([[k[0, 0] * I2, k[0, 1] * I2], [k[1, 0] * I2, k[1, 1] * I2]])
    xs = np.concatenate([flow.q, np.zeros(2)])
    return xs + Phi @ (c - xs), Phi @ G, Phi


@dataclass(frozen=True)
class PointSets:
    """Derivative zonotopes at grid times.

    ``e^{(k)}``: centres ``(N, K, 2)``, generators ``(N, K, 2, n)``.
    """

    tau: Array
    cen: Array
    gen: Array
    norm: Array  # (N, K) upper bounds of |e^{(k)}| over the set

    def pos(self, q: Array) -> tuple[Array, Array]:
        """Position zonotopes ``(N, 2)``, ``(N, 2, n)``."""
        return self.cen[:, 0] + q, self.gen[:, 0]


def _maxnorm(cen: Array, gen: Array) -> Array:
    return np.hypot(cen[..., 0], cen[..., 1]) + np.hypot(gen[..., 0, :], gen[..., 1, :]).sum(-1)


def point_sets(flow: ModeFlow, tau: Array, c: Array, G: Array, order: int = 6) -> PointSets:
    """The set's derivatives ``e, xi', xi'', ...`` at the elapsed times ``tau`` (exact)."""
    K = coefficients(flow, tau, order)
    e0, v0 = c[:2] - flow.q, c[2:]
    cen = K[..., 0, None] * e0 + K[..., 1, None] * v0
    gen = K[..., 0, None, None] * G[None, None, :2] + K[..., 1, None, None] * G[None, None, 2:]
    return PointSets(np.asarray(tau, dtype=float), cen, gen, _maxnorm(cen, gen))


@dataclass(frozen=True)
class CellSets:
    """Enclosures over the steps ``[tau_i, tau_{i+1}]`` of a grid.

    ``pos_c`` (N, 2), ``pos_g`` (N, 2, n'), ``pos_err`` (N,): every start's position over
    step ``i`` is within ``pos_err[i]`` of the zonotope; likewise ``vel_*`` and ``acc_*``.
    """

    a: Array
    b: Array
    pos_c: Array
    pos_g: Array
    pos_err: Array
    vel_c: Array
    vel_g: Array
    vel_err: Array
    acc_c: Array
    acc_g: Array
    acc_err: Array


def _hull(ca: Array, ga: Array, cb: Array, gb: Array) -> tuple[Array, Array]:
    cen = 0.5 * (ca + cb)
    gen = np.concatenate([0.5 * (ga + gb), 0.5 * (ca - cb)[..., None], 0.5 * (ga - gb)], axis=-1)
    return cen, gen


def cell_sets(flow: ModeFlow, ps: PointSets) -> CellSets:
    """Enclosures of position, velocity, acceleration over each step of ``ps.tau``."""
    h = np.diff(ps.tau)
    gC, gS = flow.growth(h)
    d = flow.d
    K = ps.cen.shape[1]
    # bounds of |e^{(k)}| over each step, k = 2..K-2 (needs k+1 at the left end)
    comb_c = d * ps.cen[:-1, :-1] + ps.cen[:-1, 1:]
    comb_g = d * ps.gen[:-1, :-1] + ps.gen[:-1, 1:]
    B = gC[:, None] * ps.norm[:-1, :-1] + gS[:, None] * _maxnorm(comb_c, comb_g)
    B = B * (1.0 + REL) + ABS
    err = (h * h / 8.0)[:, None] * B  # (N-1, K-1): chord error of derivative k uses B[k+2]
    out = []
    for k in range(3):
        cen, gen = _hull(ps.cen[:-1, k], ps.gen[:-1, k], ps.cen[1:, k], ps.gen[1:, k])
        e = err[:, k + 2] if k + 2 < K - 1 else np.full(len(h), np.inf)
        out.append((cen, gen, e))
    (pc, pg, pe), (vc, vg, ve), (ac, ag, ae) = out
    return CellSets(ps.tau[:-1], ps.tau[1:], pc + flow.q, pg, pe, vc, vg, ve, ac, ag, ae)


def dist_lower(z: Array, cen: Array, gen: Array, err: Array, min_only: bool = False
               ) -> Array:
    """Lower bounds ``(N, J)`` of the distance of points ``z`` (J, 2) to each set.

    The set ``i`` is the zonotope ``cen[i] + gen[i] u`` inflated by ``err[i]``.
    ``min_only``: only the smallest entry is wanted exactly; entries whose triangle
    bound ``|z - cen| - sum |g| - err`` exceeds the smallest ``|z - cen|`` (no entry can
    be below that, so they are not the smallest) keep the triangle bound, a valid but
    looser one (the fan of separating directions runs only where it can matter).
    """
    w = z[None, :, :] - cen[:, None, :]  # (N, J, 2)
    dw = np.hypot(w[..., 0], w[..., 1])
    ext = np.hypot(gen[:, 0], gen[:, 1]).sum(-1)  # (N,)
    if min_only and dw.size:
        tri = dw - ext[:, None] - err[:, None]
        near = np.flatnonzero((tri <= dw.min()).any(axis=1))
        out = np.maximum(tri - REL * (dw + ext[:, None]) - ABS, 0.0)
        if len(near) < len(cen):
            out[near] = dist_lower(z, cen[near], gen[near], err[near])
            return out
    th = np.arctan2(ext[:, None], np.maximum(dw, 1e-300))
    th = np.minimum(th, 0.5 * np.pi)
    base = np.arctan2(w[..., 1], w[..., 0])
    ang = base[..., None] + th[..., None] * _FAN  # (N, J, F)
    ux, uy = np.cos(ang), np.sin(ang)
    sep = ux * w[..., 0, None] + uy * w[..., 1, None]
    # support of the zonotope's generators in direction u: sum |u . g_i|
    sup = np.abs(ux[..., None] * gen[:, None, None, 0, :]
                 + uy[..., None] * gen[:, None, None, 1, :]).sum(-1)
    lb = (sep - sup).max(-1) - err[:, None]
    lb = lb - REL * (dw + ext[:, None]) - ABS
    return np.maximum(lb, 0.0)


def dist_upper(z: Array, cen: Array, gen: Array, err: Array) -> Array:
    """Upper bounds ``(N, J)`` of the largest distance from points ``z`` to each set."""
    w = cen[:, None, :] - z[None, :, :]
    ww = (w * w).sum(-1)
    cross = np.abs(np.einsum("njk,nkg->njg", w, gen)).sum(-1)
    ext = np.hypot(gen[:, 0], gen[:, 1]).sum(-1)
    ub = np.sqrt(ww + 2.0 * cross + (ext * ext)[:, None]) + err[:, None]
    return ub * (1.0 + REL) + ABS


def line_range(n: Array, k: Array, cen: Array, gen: Array, err: Array) -> tuple[Array, Array]:
    """Range ``[lo, hi]`` (N, L) of ``n . xi - k`` over each set (exact for the zonotope)."""
    mid = cen @ n.T - k
    rad = np.abs(np.einsum("lk,nkg->nlg", n, gen)).sum(-1) + err[:, None]
    slack = REL * (np.abs(cen) @ np.abs(n).T + np.abs(k)) + ABS
    return mid - rad - slack, mid + rad + slack
