"""The starts of one branch of a fork, as a smaller parallelotope of start offsets.

Where the zone after a switch differs inside a box, the starts that take one branch are
those on one side of a zone boundary at their own switch state. With the state an affine
form ``c + X z`` (``z = (w, rho)``: the branch's start parameters ``w in [-1, 1]^n`` first,
then the crossings' remainder factors) within a remainder box, "on the side ``s`` of the
line ``n . xi = k``" implies the linear constraint

    a . w >= beta,   a = s (n^T X)_w,   beta = -s (n . c - k) - |n|.rad - sum |(n^T X)_rho|

(every start of the branch satisfies it; so do a few starts of the other side within the
remainder). The polytope ``P = {w in [-1, 1]^n : a . w >= beta}`` is enclosed by the
parallelotope ``{L w in [lo, hi]}`` whose rows are ``a`` and ``n - 1`` coordinate axes,
each side the exact extreme of that row over ``P``
(:func:`~mapof_hybrid.reach.band.slab_min`); the axis left out is the one giving the
smallest volume. Writing ``w = w0 + M w'`` with ``w' in [-1, 1]^n`` re-parameterises the
enclosure (:func:`cut`): every check downstream runs unchanged on a set that holds the
branch's starts and none of the other side's beyond the remainder. A parallelotope may
reach outside the box: those points are not starts, only part of an enclosing set, so
the enclosure's affine form need not describe them.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (10); Althoff and Krogh, HSCC 2012 (guard
intersection: a reachable set split by the guard, each part followed with its
constraint); Kochdumper and Althoff, HSCC 2020 (constrained zonotopes).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .affine import ABS, REL
from .band import slab_min
from .events import Enclosure

__all__ = ["Cut", "circle_constraint", "cut", "half_space_parallelotope", "line_constraint"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Cut:
    """A branch's enclosure and how its parameters map to the parent's: ``w = w0 + M w'``."""

    enclosure: Enclosure
    w0: Array
    M: Array


def half_space_parallelotope(a: Array, beta: float) -> tuple[Array, Array] | None:
    """``(w0, M)`` with ``{w in [-1, 1]^n : a . w >= beta}`` inside ``{w0 + M w' : w' in
    [-1, 1]^n}``; ``None`` if that set is empty; ``(0, I)`` if the constraint cuts
    nothing off."""
    a = np.asarray(a, dtype=float)
    n = len(a)
    s1 = float(np.abs(a).sum())
    if beta <= -s1:
        return np.zeros(n), np.eye(n)
    if beta > s1 * (1.0 + 1e-12) + 1e-300:
        return None
    best: tuple[float, Array, Array] | None = None
    inf = np.array([np.inf])
    for i in np.flatnonzero(np.abs(a) > 1e-12 * s1):
        L = np.eye(n)
        L[i] = a
        lo, hi = np.empty(n), np.empty(n)
        lo[i], hi[i] = beta, s1
        for j in range(n):
            if j == i:
                continue
            e = np.zeros((1, n))
            e[0, j] = 1.0
            lo[j] = float(slab_min(np.zeros(1), e, a[None], np.array([beta]), inf)[0])
            hi[j] = -float(slab_min(np.zeros(1), -e, a[None], np.array([beta]), inf)[0])
            lo[j], hi[j] = max(lo[j], -1.0), min(hi[j], 1.0)
        half = np.maximum(0.5 * (hi - lo), 0.0)
        vol = float(np.prod(half)) / abs(float(a[i]))
        if best is None or vol < best[0]:
            Linv = np.linalg.inv(L)
            best = (vol, np.asarray(Linv @ (0.5 * (lo + hi)), dtype=float),
                    np.asarray(Linv * half[None, :], dtype=float))
    if best is None:  # a == 0 and beta <= 0 was handled above
        return np.zeros(n), np.eye(n)
    return best[1], best[2]


def line_constraint(enc: Enclosure, n_w: int, normal: Array, k: float, sign: int,
                    margin: float) -> tuple[Array, float]:
    """``(a, beta)``: the constraint on ``w`` (the first ``n_w`` factors) implied by
    ``sign (normal . xi - k) > 0`` for a position within ``margin`` of ``enc``'s."""
    nX = sign * (normal @ enc.X[:2])
    off = sign * (float(normal @ enc.c[:2]) - k)
    slack = (float(np.abs(normal) @ enc.rad[:2]) + float(np.hypot(*normal)) * margin
             + float(np.abs(nX[n_w:]).sum()))
    slack += REL * (abs(off) + float(np.abs(nX).sum()) + slack) + ABS
    return nX[:n_w], -off - slack


def circle_constraint(enc: Enclosure, n_w: int, centre: Array, r: float, sign: int,
                      margin: float) -> tuple[Array, float]:
    """``(a, beta)``: the constraint on ``w`` implied by ``sign (|xi - centre| - r) > 0``
    for a position within ``margin`` of ``enc``'s: with ``xi = centre + v + G z + e``,
    ``|G z|^2`` in ``[0, (sum |g_i|)^2]`` and ``|e| <= |rad| + margin``, outside gives
    ``2 v . G z > (r - |e|)^2 - |v|^2 - (sum |g_i|)^2``, inside
    ``-2 v . G z > |v|^2 - (r + |e|)^2``."""
    v = enc.c[:2] - centre
    G = enc.X[:2]
    ext = float(np.hypot(G[0], G[1]).sum())
    e = float(np.hypot(*enc.rad[:2])) + margin
    vv = float(v @ v)
    lin = 2.0 * (v @ G)
    if sign > 0:
        a, beta = lin, max(r - e, 0.0) ** 2 - vv - ext * ext
    else:
        a, beta = -lin, vv - (r + e) ** 2
    slack = float(np.abs(a[n_w:]).sum())
    slack += REL * (vv + r * r + float(np.abs(a).sum()) + ext * ext) + ABS
    return a[:n_w], beta - slack


def cut(enc: Enclosure, n_w: int, a: Array, beta: float) -> Cut | None:
    """``enc`` restricted to ``a . w >= beta`` (module docstring); ``None`` if no start
    satisfies it."""
    pm = half_space_parallelotope(a, beta)
    if pm is None:
        return None
    w0, M = pm
    Xw = enc.X[:, :n_w]
    c = enc.c + Xw @ w0
    X = enc.X.copy()
    X[:, :n_w] = Xw @ M
    T = enc.T.copy()
    T[:n_w] = enc.T[:n_w] @ M
    t = enc.t + float(enc.T[:n_w] @ w0)
    # rounding of the re-parameterisation (M, w0 from an inverse): charged to the rests
    size = np.abs(Xw) @ (np.abs(w0) + np.abs(M).sum(1))
    rad = enc.rad + REL * (size + np.abs(enc.c)) + 1e-12
    rt = enc.rt + REL * (float(np.abs(enc.T[:n_w]) @ (np.abs(w0) + np.abs(M).sum(1)))
                         + abs(enc.t)) + 1e-13
    return Cut(Enclosure(c, X, rad, t, T, rt), w0, M)
