"""Exact clearance: the minimum distance from the UAV to each obstacle along the exact flow.

On one exact affine segment (:class:`mapof_hybrid.sim.flow.Arc`) the squared distance
to a point ``zeta``,

    g(t) = ||xi(t) - zeta||^2,    g'(t) = 2 (xi - zeta) . xi',
    g''(t) = 2 (||xi'||^2 + (xi - zeta) . xi''),
    g'''(t) = 2 (3 xi' . xi'' + (xi - zeta) . xi'''),

is smooth, and :meth:`Arc.bounds` bounds ``|e|, |xi'|, |xi''|, |xi'''|`` on any step
from the state at its left end (no sampling), so ``M_2 >= |g''|`` and ``M_3 >= |g'''|``
on every step ``[a, a + h]``. The minimum of ``g`` over ``[t0, t1]`` is at an end or at
a zero of ``g'`` where ``g'`` goes from negative to non-negative. It is found by
branch and bound, the same certificates as :func:`mapof_hybrid.sim.flow.first_crossing`:

* every step has the lower bound ``min(g(a), g(a + h)) - M_2 h^2 / 8`` (chord minus the
  interpolation error); a step whose lower bound is not below the best value found so
  far ``U`` cannot hold the minimum and is dropped;
* on a kept step, ``g'`` has no zero if it keeps its sign and
  ``min(|g'(a)|, |g'(a + h)|) >= M_3 h^2 / 8`` or ``|g'(a)| > M_3 h`` (monotone): the
  minimum over the step is at an end, already counted;
* if ``g'`` changes sign from ``-`` to ``+`` and ``|g'(a)| > M_3 h``, the zero is unique
  and Brent's method finds it to ``xtol`` (1e-13 s) plus ``4 eps |t|`` (scipy's
  smallest ``rtol``); ``g`` there is a candidate;
* otherwise the step is split in eight, down to ``h_min`` (1e-12 s), where the ends
  stand for the step: the error is at most ``M_2 h_min^2 / 8`` (about 1e-24 m^2).

So the value returned is the exact minimum up to floating-point rounding of the
closed form and the Brent tolerance (the distance at a zero of ``g'`` located to
``xtol`` is off by ``O(M_2 xtol^2)``), never a sampled value.

Units: m, s.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (13), (16), (19); Section V ("the minimum
distance between the UAV and the obstacle is mu = 5 cm").
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq

from ..errors import ParameterError
from ..model.params import Scenario
from .flow import Arc, ModeFlow
from .segment import Segment

__all__ = [
    "Clearance",
    "DEFAULT_RADIUS",
    "arc_clearance",
    "segment_clearance",
    "trajectory_clearance",
]

Array = NDArray[np.float64]

#: Section V: "the minimum distance between the UAV and the obstacle is mu = 5 cm" (m);
#: the same number as :data:`mapof_hybrid.model.paper.MU_MIN`.
DEFAULT_RADIUS = 0.05

_INFLATE = 1.0 + 1e-9

#: Brent's relative tolerance: scipy's smallest allowed, ``4 eps`` (8.9e-16; issue 21:
#: 4e-16 raised "rtol too small"). The bracket holds the unique zero of ``g'`` (certified
#: above), and Brent locates it to ``xtol + 4 eps |t|``, four ulps of ``t`` beyond ``xtol``:
#: the resolution of time itself. ``g`` there exceeds the minimum by at most
#: ``M_2 (xtol + 4 eps |t|)^2 / 2`` (below 1e-24 M_2 m^2 for ``t <= 100`` s).
_BRENT_RTOL = 4.0 * float(np.finfo(float).eps)


class SegmentedRun(Protocol):
    """What :func:`trajectory_clearance` reads of a run: its obstacles and its segments.

    :class:`mapof_hybrid.sim.trajectory.HybridTrajectory` is one; this module does not
    import it, so that the trajectory can delegate its ``min_distance`` here.
    """

    @property
    def scenario(self) -> Scenario: ...

    @property
    def segments(self) -> Sequence[Segment]: ...


@dataclass(frozen=True)
class Clearance:
    """Exact minimum distance of a trajectory to each obstacle.

    Attributes
    ----------
    per_obstacle : tuple of float
        ``min_t ||xi(t) - zeta_j||`` for each obstacle ``j``, m.
    times : tuple of float
        The argmin time for each obstacle, s.
    distance : float
        Minimum over the obstacles, m (``inf`` if there are none).
    obstacle : int
        Index of the closest obstacle (-1 if there are none).
    time : float
        Time of the closest approach, s (0 if there are no obstacles).
    """

    per_obstacle: tuple[float, ...]
    times: tuple[float, ...]
    distance: float
    obstacle: int
    time: float

    def robustness(self, radius: float = DEFAULT_RADIUS) -> float:
        """``distance - radius``: positive iff the UAV stays outside every disk of ``radius``.

        Parameters
        ----------
        radius : float, default 0.05
            Collision radius ``mu`` (Section V), m; finite and >= 0.
        """
        r = float(radius)
        if not (math.isfinite(r) and r >= 0):
            raise ParameterError(f"radius must be finite and >= 0, got {radius!r}")
        return self.distance - r


class _Dist:
    """``g``, ``g'`` and the step bounds ``M_2``, ``M_3`` of one arc and one point."""

    def __init__(self, arc: Arc, zeta: Array) -> None:
        self.arc = arc
        self.zeta = zeta
        self.off = arc.flow.q - zeta  # xi - zeta = e + off
        self.qz = float(np.hypot(*self.off))

    def eval(self, t: Array) -> tuple[Array, Array, Array, Array]:
        """``g, g'`` at ``t`` and ``M_2, M_3`` on the steps between consecutive times."""
        arc = self.arc
        dv = arc.derivatives(t, 5)
        r = dv[0] + self.off
        g = np.einsum("ni,ni->n", r, r)
        dg = 2.0 * np.einsum("ni,ni->n", r, dv[1])
        h = np.diff(t)
        # Arc.bounds(t[:-1], h) from the derivatives already at hand (one evaluation)
        n = np.hypot(dv[:4, :-1, 0], dv[:4, :-1, 1])
        z = arc.flow.d * dv[:4, :-1] + dv[1:5, :-1]
        gC, gS = arc.flow.growth(h)
        E, V, A, J = gC * n + gS * np.hypot(z[..., 0], z[..., 1])
        R = self.qz + E
        M2 = 2.0 * (V * V + R * A) * _INFLATE + 1e-300
        M3 = 2.0 * (3.0 * V * A + R * J) * _INFLATE + 1e-300
        return g, dg, M2, M3

    def g(self, t: float) -> float:
        r = self.arc.derivatives(t, 1)[0, 0] + self.off
        return float(r @ r)

    def dg(self, t: float) -> float:
        dv = self.arc.derivatives(t, 2)
        return float(2.0 * (dv[0, 0] + self.off) @ dv[1, 0])


def _refine(
    dist: _Dist, a: float, b: float, best: list[float], h_min: float, xtol: float
) -> None:
    """Branch and bound on ``[a, b]``; ``best = [g_min, t_min]`` is updated in place."""
    t = np.linspace(a, b, 9)
    g, dg, M2, M3 = dist.eval(t)
    _scan(dist, t, g, dg, M2, M3, best, h_min, xtol)


def _scan(
    dist: _Dist, t: Array, g: Array, dg: Array, M2: Array, M3: Array,
    best: list[float], h_min: float, xtol: float,
) -> None:
    if not np.all(np.isfinite(g)):
        raise ParameterError(f"non-finite state on the arc near t = {t[0]:.6g} s")
    i = int(np.argmin(g))
    if g[i] < best[0]:
        best[0], best[1] = float(g[i]), float(t[i])
    h = np.diff(t)
    lower = np.minimum(g[:-1], g[1:]) - M2 * h * h / 8.0
    mono = np.abs(dg[:-1]) > M3 * h
    no_zero = ((dg[:-1] >= 0.0) == (dg[1:] >= 0.0)) & (
        mono | (np.minimum(np.abs(dg[:-1]), np.abs(dg[1:])) >= M3 * h * h / 8.0)
    )
    for k in np.flatnonzero((lower < best[0]) & ~no_zero):
        a, b = float(t[k]), float(t[k + 1])
        if lower[k] >= best[0]:  # best may have improved during this loop
            continue
        if mono[k]:
            if dg[k] < 0.0 <= dg[k + 1]:  # unique zero of g': a local minimum
                tz = float(brentq(dist.dg, a, b, xtol=xtol, rtol=_BRENT_RTOL))
                gz = dist.g(tz)
                if gz < best[0]:
                    best[0], best[1] = gz, tz
            continue  # monotone g' going + to -: a maximum, the ends are counted
        if b - a <= h_min:
            continue  # ends counted; the interior is within M_2 h_min^2 / 8 of them
        _refine(dist, a, b, best, h_min, xtol)


def arc_clearance(
    flow: ModeFlow,
    t0: float,
    xi0: ArrayLike,
    v0: ArrayLike,
    t1: float,
    zeta: ArrayLike,
    *,
    h0: float = 0.02,
    h_min: float = 1e-12,
    xtol: float = 1e-13,
) -> tuple[float, float]:
    """Exact ``min_{t0 <= t <= t1} ||xi(t) - zeta||`` and its argmin on the flow of one mode.

    Parameters
    ----------
    flow : ModeFlow
        The mode (Eq. 13, 16).
    t0 : float
        Time of the initial state, s.
    xi0, v0 : (2,) array_like
        Position (m) and velocity (m/s) at ``t0``.
    t1 : float
        End of the interval, s; ``t1 >= t0``.
    zeta : (2,) array_like
        The point (obstacle), m.
    h0 : float, default 0.02
        Coarse step, s (speed only; steps that cannot be decided are split).
    h_min, xtol : float
        Finest step and Brent tolerance, s (module docstring).

    Returns
    -------
    (distance, time) : tuple of float
        Minimum distance (m) and the time it is attained (s).

    Examples
    --------
    >>> from mapof_hybrid.model.paper import GAINS
    >>> from mapof_hybrid.sim.flow import mode_flow
    >>> f = mode_flow(GAINS, 1, [18.0, -1.0])
    >>> d, t = arc_clearance(f, 0.0, [-5.0, 2.0], [0.0, 0.0], 10.0, [6.0, 0.0])
    >>> round(d, 6) < 2.0
    True
    """
    return _arc_clearance(Arc(flow, float(t0), np.asarray(xi0, dtype=float),
                              np.asarray(v0, dtype=float)),
                          float(t0), float(t1), zeta, h0=h0, h_min=h_min, xtol=xtol)


def _arc_clearance(
    arc: Arc, t0: float, t1: float, zeta: ArrayLike, *,
    h0: float = 0.02, h_min: float = 1e-12, xtol: float = 1e-13,
) -> tuple[float, float]:
    z = np.asarray(zeta, dtype=float)
    if z.shape != (2,) or not np.all(np.isfinite(z)):
        raise ParameterError(f"zeta must be a finite point of shape (2,), got {zeta!r}")
    if not (math.isfinite(t0) and math.isfinite(t1) and t1 >= t0):
        raise ParameterError(f"need finite t0 <= t1, got [{t0!r}, {t1!r}]")
    if not (math.isfinite(h0) and h0 > 0):
        raise ParameterError(f"h0 must be finite and > 0, got {h0!r}")
    dist = _Dist(arc, z)
    if t1 == t0:
        return math.sqrt(dist.g(t0)), t0
    n = max(1, math.ceil((t1 - t0) / h0 - 1e-9))
    t = np.linspace(t0, t1, n + 1)
    g, dg, M2, M3 = dist.eval(t)
    best = [math.inf, t0]
    _scan(dist, t, g, dg, M2, M3, best, h_min, xtol)
    return math.sqrt(max(best[0], 0.0)), best[1]


def segment_clearance(segment: Segment, zeta: ArrayLike) -> tuple[float, float]:
    """Exact ``min_t ||xi(t) - zeta||`` over ``[segment.t0, segment.t1]`` and its argmin time.

    Parameters
    ----------
    segment : Segment
        A segment of a trajectory simulated with ``method="exact"`` (its evaluator is
        the closed-form :class:`~mapof_hybrid.sim.flow.Arc`).
    zeta : (2,) array_like
        The obstacle, m.

    Returns
    -------
    (distance, time) : tuple of float

    Raises
    ------
    ParameterError
        The segment comes from ``method="solve_ivp"`` (its dense output has no
        certified derivative bounds).
    """
    arc = segment.evaluator
    if not isinstance(arc, Arc):
        raise ParameterError(
            "segment_clearance needs a segment of an exact (closed-form) simulation; "
            f"got an evaluator of type {type(arc).__name__} (simulate with method='exact')"
        )
    return _arc_clearance(arc, float(segment.t0), float(segment.t1), zeta)


def trajectory_clearance(tr: SegmentedRun) -> Clearance:
    """Exact minimum distance to each obstacle over the whole trajectory ``[0, t_end]``.

    Parameters
    ----------
    tr : HybridTrajectory or SegmentedRun
        Simulated with ``method="exact"``.

    Returns
    -------
    Clearance

    Raises
    ------
    ParameterError
        ``tr`` is not a HybridTrajectory, or was simulated with ``method="solve_ivp"``.

    Examples
    --------
    >>> from mapof_hybrid import paper
    >>> from mapof_hybrid.sim.exact import simulate
    >>> tr = simulate(paper.SCENARIO_1, paper.GAINS, paper.GEOMETRY, paper.DWELL)
    >>> c = trajectory_clearance(tr)
    >>> c.obstacle, c.robustness() > 0
    (0, True)
    """
    if not (isinstance(getattr(tr, "scenario", None), Scenario)
            and isinstance(getattr(tr, "segments", None), Sequence)):
        # a structural check (SegmentedRun): this module must not import the trajectory
        raise ParameterError(f"tr must be a HybridTrajectory (from simulate), got "
                             f"{type(tr).__name__}: {tr!r:.80}")
    per, times = [], []
    for zeta in tr.scenario.zetas:
        best = (math.inf, 0.0)
        for s in tr.segments:
            d, t = segment_clearance(s, zeta)
            if d < best[0]:
                best = (d, t)
        per.append(best[0])
        times.append(best[1])
    if not per:
        return Clearance((), (), math.inf, -1, 0.0)
    j = int(np.argmin(per))
    return Clearance(tuple(per), tuple(times), per[j], j, times[j])
