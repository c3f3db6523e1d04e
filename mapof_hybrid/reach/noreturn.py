"""A row just crossed is not crossed back while its damped curvature keeps the sign.

Every mode is ``xi'' = -s (xi - q) - k_d xi'`` (Eq. 13, 17-19). For a zone-boundary row
``g`` (a circle ``|xi - c|^2 - r^2`` or a line ``n . xi - k``) the slope ``y = g'`` of
every start obeys, exactly,

    y' + k_d y = alpha(xi, xi'),
    alpha = 2 |xi'|^2 - 2 s (xi - c) . (xi - q)       (circle)
    alpha = -s n . (xi - q)                            (line)

(``g'' = 2 |xi'|^2 + 2 (xi - c) . xi''``, resp. ``n . xi''``, with the mode's
``xi''``). So ``y(t) = e^{-k_d t} y(0) + int_0^t e^{-k_d (t - r)} alpha(r) dr``. A start
that has just crossed the row to the side ``sign`` sits on it (``g = 0``) with
``sign y(0) >= 0`` (the crossing is a change of sign of ``g``). If ``sign alpha > 0`` on
every state of the set over ``[0, T]``, then ``sign y > 0`` on ``(0, T]``, ``sign g``
increases, and the start stays on its side up to ``T``: it is not back across the row.

Unlike the curvature ``g''`` itself (:func:`mapof_hybrid.reach.events.curvature_range`),
``alpha`` holds no velocity term along the row's normal: after the exit of a short visit
to a security circle (mode 4, a strong radial push), the starts leave over a window of
a few milliseconds with radial speeds a few tenths of a m/s apart, and the enclosure's
``g'' = alpha - k_d g'`` then spans zero while ``alpha`` (the tangential speed squared,
mostly) does not.

The squares ``|xi'|^2`` and ``|xi - m|^2`` (``m = (c + q) / 2``:
``(xi - c) . (xi - q) = |xi - m|^2 - |c - q|^2 / 4``) are bounded over a zonotope by its
ranges along an orthonormal pair aligned with the set's centre: exact along the
direction of the centre, so a spread across it (the radial one) costs nothing in the
other.

Units: m, s.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (10), (13), (17)-(19).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..sim.flow import ModeFlow
from .affine import REL, CellSets
from .events import GuardRow

__all__ = ["damped_range", "square_range"]

Array = NDArray[np.float64]


def square_range(cen: Array, gen: Array, err: Array, centre: Array) -> tuple[Array, Array]:
    """Range ``[lo, hi]`` (N,) of ``|x - centre|^2`` over each set ``cen + gen u``,
    ``u in [-1, 1]^m``, inflated by the disk ``err``.

    Parameters
    ----------
    cen : (N, 2) array
    gen : (N, 2, m) array
    err : (N,) array
        Radius of the disk added to each zonotope.
    centre : (2,) array

    Returns
    -------
    lo, hi : (N,) arrays
        ``|x - centre|^2 = (u1 . w)^2 + (u2 . w)^2`` for the orthonormal pair ``u1`` along
        ``cen - centre``; each projection's range is exact for the zonotope, widened by
        ``err``.
    """
    w = cen - np.asarray(centre, dtype=float)
    dw = np.hypot(w[:, 0], w[:, 1])
    u1 = np.where(dw[:, None] > 0, w / np.maximum(dw, 1e-300)[:, None], np.array([1.0, 0.0]))
    u2 = np.stack([-u1[:, 1], u1[:, 0]], axis=1)
    lo_sq, hi_sq = np.zeros(len(cen)), np.zeros(len(cen))
    for u in (u1, u2):
        mid = (u * w).sum(-1)
        rad = np.abs(np.einsum("nk,nkg->ng", u, gen)).sum(-1) + err
        lo, hi = mid - rad, mid + rad
        lo_sq += np.where((lo <= 0.0) & (hi >= 0.0), 0.0, np.minimum(lo * lo, hi * hi))
        hi_sq += np.maximum(lo * lo, hi * hi)
    return lo_sq, hi_sq


def damped_range(row: GuardRow, flow: ModeFlow, cs: CellSets) -> tuple[Array, Array]:
    """Range ``[lo, hi]`` (N,) of ``alpha = g'' + k_d g'`` of ``row`` under ``flow`` over
    each step of ``cs`` (module docstring), with rounding slack."""
    s, q = float(flow.s), np.asarray(flow.q, dtype=float)
    if not row.circle:
        mid = cs.pos_c @ row.n - float(row.n @ q)
        rad = (np.abs(np.einsum("k,nkg->ng", row.n, cs.pos_g)).sum(-1)
               + cs.pos_err * float(np.hypot(*row.n)))
        a, b = -s * (mid - rad), -s * (mid + rad)
        lo, hi = np.minimum(a, b), np.maximum(a, b)
    else:
        v_lo, v_hi = square_range(cs.vel_c, cs.vel_g, cs.vel_err, np.zeros(2))
        m = 0.5 * (row.c + q)
        d2 = 0.25 * float((row.c - q) @ (row.c - q))
        p_lo, p_hi = square_range(cs.pos_c, cs.pos_g, cs.pos_err, m)
        a, b = -2.0 * s * (p_lo - d2), -2.0 * s * (p_hi - d2)
        lo = 2.0 * v_lo + np.minimum(a, b)
        hi = 2.0 * v_hi + np.maximum(a, b)
    scale = np.abs(lo) + np.abs(hi)
    return lo - REL * scale - 1e-12, hi + REL * scale + 1e-12
