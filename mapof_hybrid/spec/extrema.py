"""Certified extrema of the smooth signals of one closed-form arc (no sampling).

On an exact affine arc (:class:`mapof_hybrid.sim.flow.Arc`) every derivative
``y_k = e^(k)`` of ``e = xi - q`` obeys the mode's equation ``y'' = -s y - k_d y'``,
so ``|y_k|`` over ``[a, a + h]`` is bounded from the state at ``a`` by
``gC |y_k(a)| + gS |d y_k(a) + y_{k+1}(a)|`` (:meth:`ModeFlow.growth`). The signals
handled here are smooth functions of ``(e, xi', xi'', ...)``:

====================  ========================  ==========================================
signal                 ``g``                      ``|g''|``, ``|g'''|`` bounded by
====================  ========================  ==========================================
distance to ``p``      ``||xi - p||^2``           ``2(V^2 + R A)``, ``2(3 V A + R J)``
speed                  ``||xi'||^2``              ``2(A^2 + V J)``, ``2(3 A J + V S)``
``x``, ``y``           ``xi_i``                   ``A``, ``J``
``vx``, ``vy``         ``xi'_i``                  ``J``, ``S``
====================  ========================  ==========================================

(``R >= ||xi - p||``, ``V, A, J, S`` bound ``|xi'|, |xi''|, |xi'''|, |xi''''|`` on the
step.) The minimum of ``g`` over ``[t0, t1]`` is found by the branch and bound of
:mod:`mapof_hybrid.sim.clearance` (chord lower bound ``min(g(a), g(b)) - M_2 h^2/8``,
monotone steps when ``|g'(a)| > M_3 h``, Brent on a certified unique sign change of
``g'``, splitting down to ``h_min`` = 1e-12 s); the maximum is the minimum of ``-g``.
The value returned is the exact extremum up to rounding of the closed form and the
Brent tolerance (1e-13 s), never a sampled value.

Units: m, s.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (13), (16), (19).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import brentq

from ..errors import ParameterError
from ..sim.flow import Arc

__all__ = ["KINDS", "arc_extremum"]

Array = NDArray[np.float64]

#: Signal kinds :func:`arc_extremum` knows.
KINDS = ("dist", "speed", "pos", "vel")

_INFLATE = 1.0 + 1e-9
_H0, _H_MIN, _XTOL = 0.02, 1e-12, 1e-13


def _derivs(arc: Arc, t: Array) -> Array:
    """``(6, N, 2)``: ``e, xi', xi'', xi''', xi'''', xi^(5)`` at ``t`` (ODE recursion)."""
    dv = arc.derivatives(t, 5)
    f = arc.flow
    y5 = -f.s * dv[3] - f.k_d * dv[4]
    return np.concatenate([dv, y5[None]], axis=0)


@dataclass(frozen=True)
class _Kernel:
    """``g, g'`` at times and ``M_2 >= |g''|, M_3 >= |g'''|`` on the steps between."""

    arc: Arc
    kind: str
    point: Array  # dist: the point p; pos/vel: unit vector of the component
    sign: float

    def g_dg(self, dv: Array) -> tuple[Array, Array]:
        if self.kind == "dist":
            r = dv[0] + (self.arc.flow.q - self.point)
            return (np.einsum("ni,ni->n", r, r), 2.0 * np.einsum("ni,ni->n", r, dv[1]))
        if self.kind == "speed":
            return (np.einsum("ni,ni->n", dv[1], dv[1]),
                    2.0 * np.einsum("ni,ni->n", dv[1], dv[2]))
        k = 0 if self.kind == "pos" else 1
        off = float(self.arc.flow.q @ self.point) if self.kind == "pos" else 0.0
        return dv[k] @ self.point + off, dv[k + 1] @ self.point

    def eval(self, t: Array) -> tuple[Array, Array, Array, Array]:
        dv = _derivs(self.arc, t)
        g, dg = self.g_dg(dv)
        h = np.diff(t)
        n = np.hypot(dv[:5, :-1, 0], dv[:5, :-1, 1])
        z = self.arc.flow.d * dv[:5, :-1] + dv[1:6, :-1]
        gC, gS = self.arc.flow.growth(h)
        E, V, A, J, S = gC * n + gS * np.hypot(z[..., 0], z[..., 1])
        if self.kind == "dist":
            R = float(np.hypot(*(self.arc.flow.q - self.point))) + E
            M2, M3 = 2.0 * (V * V + R * A), 2.0 * (3.0 * V * A + R * J)
        elif self.kind == "speed":
            M2, M3 = 2.0 * (A * A + V * J), 2.0 * (3.0 * A * J + V * S)
        elif self.kind == "pos":
            M2, M3 = A, J
        else:
            M2, M3 = J, S
        s = self.sign
        return s * g, s * dg, M2 * _INFLATE + 1e-300, M3 * _INFLATE + 1e-300

    def scalar(self, t: float, which: int) -> float:
        g, dg = self.g_dg(_derivs(self.arc, np.array([t])))
        return float(self.sign * (g if which == 0 else dg)[0])


def _scan(k: _Kernel, t: Array, best: list[float]) -> None:
    g, dg, M2, M3 = k.eval(t)
    if not np.all(np.isfinite(g)):
        raise ParameterError(f"non-finite signal on the arc near t = {t[0]:.6g} s")
    i = int(np.argmin(g))
    if g[i] < best[0]:
        best[0], best[1] = float(g[i]), float(t[i])
    h = np.diff(t)
    lower = np.minimum(g[:-1], g[1:]) - M2 * h * h / 8.0
    mono = np.abs(dg[:-1]) > M3 * h
    no_zero = ((dg[:-1] >= 0.0) == (dg[1:] >= 0.0)) & (
        mono | (np.minimum(np.abs(dg[:-1]), np.abs(dg[1:])) >= M3 * h * h / 8.0))
    dfun: Callable[[float], float] = lambda s: k.scalar(s, 1)  # noqa: E731
    for j in np.flatnonzero((lower < best[0]) & ~no_zero):
        a, b = float(t[j]), float(t[j + 1])
        if lower[j] >= best[0]:
            continue
        if mono[j]:
            if dg[j] < 0.0 <= dg[j + 1]:
                tz = float(brentq(dfun, a, b, xtol=_XTOL, rtol=4e-16))
                gz = k.scalar(tz, 0)
                if gz < best[0]:
                    best[0], best[1] = gz, tz
            continue
        if b - a <= _H_MIN:
            continue
        _scan(k, np.linspace(a, b, 9), best)


def arc_extremum(arc: Arc, kind: str, t0: float, t1: float, *, maximum: bool = False,
                 point: Array | None = None, axis: int = 0) -> tuple[float, float]:
    """Exact minimum (or maximum) of a signal over ``[t0, t1]`` on one arc, and its time.

    Parameters
    ----------
    arc : Arc
        A closed-form arc (a segment of an exact run).
    kind : {"dist", "speed", "pos", "vel"}
        ``||xi - point||``, ``||xi'||``, ``xi[axis]`` or ``xi'[axis]`` (table above).
    t0, t1 : float
        ``t0 <= t1``, inside the arc's segment, s.
    maximum : bool, default False
    point : (2,) ndarray
        The point of ``"dist"``, m.
    axis : {0, 1}

    Returns
    -------
    (value, time) : tuple of float
        In the signal's unit (m, m/s), and s.

    Examples
    --------
    >>> import numpy as np
    >>> from mapof_hybrid.model.paper import GAINS
    >>> from mapof_hybrid.sim.flow import mode_flow
    >>> arc = Arc(mode_flow(GAINS, 1, [18.0, -1.0]), 0.0, np.array([-5.0, 2.0]), np.zeros(2))
    >>> v, t = arc_extremum(arc, "speed", 0.0, 5.0, maximum=True)
    >>> 0.0 < t < 5.0 and v > 1.0
    True
    """
    if kind not in KINDS:
        raise ParameterError(f"kind must be one of {', '.join(KINDS)}, got {kind!r}")
    if not (math.isfinite(t0) and math.isfinite(t1) and t1 >= t0):
        raise ParameterError(f"need finite t0 <= t1, got [{t0!r}, {t1!r}]")
    if kind == "dist":
        if point is None:
            raise ParameterError("kind 'dist' needs the point")
        pt = np.asarray(point, dtype=float)
    else:
        pt = np.eye(2)[int(axis)]
    k = _Kernel(arc, kind, pt, -1.0 if maximum else 1.0)
    if t1 == t0:
        best = [k.scalar(t0, 0), t0]
    else:
        n = max(1, math.ceil((t1 - t0) / _H0 - 1e-9))
        best = [math.inf, t0]
        _scan(k, np.linspace(t0, t1, n + 1), best)
    v = k.sign * best[0]
    if kind in ("dist", "speed"):
        v = math.sqrt(max(v, 0.0))
    return v, best[1]
