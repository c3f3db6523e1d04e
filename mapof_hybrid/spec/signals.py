"""The signals of an exact run: values at a time, constancy cells and exact extrema.

:class:`RunSignals` views a :class:`~mapof_hybrid.sim.trajectory.HybridTrajectory` of the
exact simulator as the signals of :data:`~mapof_hybrid.spec.formula.QUANTITATIVE` and
:data:`~mapof_hybrid.spec.formula.DISCRETE`:

* the time axis ``[0, t_end]`` is cut into *cells* at every segment end, switching event
  and zone change (:attr:`RunSignals.breaks`); on a cell every discrete signal is
  constant (right-continuous at the cut), ``since_switch`` and ``t`` are affine,
  ``last_stay`` is constant, and position, velocity, speed and the distances are the
  closed-form functions of one :class:`~mapof_hybrid.sim.flow.Arc`;
* :meth:`RunSignals.extremum` gives the exact infimum or supremum of a quantitative
  signal over (the closure of) a sub-interval of one cell: closed form for the affine
  and constant signals, certified bracketing (:func:`~mapof_hybrid.spec.extrema.arc_extremum`)
  for the smooth ones. One case is not exact: the *supremum* of ``dist_obstacle`` (a
  minimum over several obstacles) is the largest of dense samples (step 1 ms plus the
  cell ends) and is flagged as such.

Units: m, s.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (10), (11), (13).
"""

from __future__ import annotations

import math
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from ..errors import ParameterError
from ..sim.flow import Arc
from ..sim.trajectory import HybridTrajectory
from .extrema import arc_extremum

__all__ = ["RunSignals"]

Array = NDArray[np.float64]

#: Sampling step of the one approximate extremum (sup of dist_obstacle, several obstacles).
SUP_SAMPLE_STEP = 1e-3


class RunSignals:
    """The signals of one exact run (module docstring).

    Parameters
    ----------
    tr : HybridTrajectory
        Simulated with ``method="exact"`` (every segment a closed-form arc).

    Raises
    ------
    ParameterError
        A segment is not a closed-form arc (``method="solve_ivp"``).
    """

    def __init__(self, tr: HybridTrajectory) -> None:
        for s in tr.segments:
            if not isinstance(s.evaluator, Arc):
                raise ParameterError(
                    "exact robustness needs a run of the exact simulator (method='exact'); "
                    f"got a segment evaluated by {type(s.evaluator).__name__}: use the "
                    "sampled semantics (spec.sampled_trace) instead")
        self.tr = tr
        self.t_end = float(tr.t_end)
        self.stay_t = np.array([0.0] + [e.t for e in tr.events], dtype=float)
        self.stay_mode = [int(tr.initial_mode)] + [int(e.to_mode) for e in tr.events]
        self.seg_t = np.array([s.t0 for s in tr.segments], dtype=float)
        zc = tr.zone_changes
        self.zone_t = np.array([z[0] for z in zc], dtype=float)
        self.zone_v = [int(z[1]) for z in zc]
        self.zetas = [np.asarray(z, dtype=float) for z in tr.scenario.zetas]
        self.eta = np.asarray(tr.scenario.eta, dtype=float)

    @cached_property
    def breaks(self) -> Array:
        """Sorted cell boundaries in ``[0, t_end]``, first 0 and last ``t_end``, s."""
        pts = np.concatenate([[0.0, self.t_end], self.seg_t, self.stay_t,
                              self.zone_t, [s.t1 for s in self.tr.segments]])
        pts = pts[(pts >= 0.0) & (pts <= self.t_end)]
        return np.unique(pts)

    # -- discrete values and the stay at a time -------------------------------------
    def _stay(self, t: float) -> int:
        return max(0, int(np.searchsorted(self.stay_t, t, side="right")) - 1)

    def discrete(self, name: str, t: float) -> int:
        """Value of a discrete signal at ``t`` (right-continuous; the last value at ``t_end``)."""
        k = self._stay(t)
        if name == "mode":
            return self.stay_mode[k]
        if name == "switches":
            return k
        if name == "prev_mode":
            return self.stay_mode[k - 1] if k >= 1 else 0
        if name == "prev_entry":
            return self.stay_mode[k - 2] if k >= 2 else 0
        if name == "zone":
            if len(self.zone_t) == 0:
                raise ParameterError("the run records no zone changes: 'zone' is not "
                                     "available (simulate with the exact simulator)")
            j = max(0, int(np.searchsorted(self.zone_t, t, side="right")) - 1)
            return self.zone_v[j]
        raise ParameterError(f"unknown discrete signal {name!r}")

    def _arc(self, t: float) -> Arc:
        j = int(np.clip(np.searchsorted(self.seg_t, t, side="right") - 1, 0,
                        len(self.seg_t) - 1))
        ev = self.tr.segments[j].evaluator
        assert isinstance(ev, Arc)  # checked in __init__
        return ev

    # -- quantitative values -------------------------------------------------------
    def value(self, name: str, index: int | None, t: float) -> float:
        """Value of a quantitative signal at ``t`` (right-continuous at switches)."""
        if name == "t":
            return t
        if name in ("since_switch", "last_stay"):
            k = self._stay(t)
            if name == "since_switch":
                return t - float(self.stay_t[k])
            return float(self.stay_t[k] - self.stay_t[k - 1]) if k >= 1 else math.inf
        xi, v = self._arc(t).state(np.array([t]))
        p, w = xi[0], v[0]
        if name == "x":
            return float(p[0])
        if name == "y":
            return float(p[1])
        if name == "vx":
            return float(w[0])
        if name == "vy":
            return float(w[1])
        if name == "speed":
            return float(np.hypot(*w))
        if name == "dist_target":
            return float(np.hypot(*(p - self.eta)))
        if name == "dist_obstacle":
            zs = self._obstacles(index)
            return min((float(np.hypot(*(p - z))) for z in zs), default=math.inf)
        raise ParameterError(f"unknown signal {name!r}")

    def _obstacles(self, index: int | None) -> list[Array]:
        if index is None:
            return self.zetas
        if index >= len(self.zetas):
            raise ParameterError(f"dist_obstacle[{index}]: the run has {len(self.zetas)} "
                                 f"obstacles (indices 0..{len(self.zetas) - 1})")
        return [self.zetas[index]]

    def extremum(self, name: str, index: int | None, c: float, d: float,
                 maximum: bool) -> tuple[float, bool]:
        """``inf`` (or ``sup``) of a signal over ``[c, d]`` inside one cell, and whether exact.

        The signal's right-continuous value at ``c`` and its continuous extension on
        ``[c, d]`` are used (the closure of the cell's piece).
        """
        if d < c:
            raise ParameterError(f"need c <= d, got [{c!r}, {d!r}]")
        if name == "t":
            return (d if maximum else c), True
        if name in ("since_switch", "last_stay"):
            k = self._stay(c)  # one stay on a cell
            if name == "last_stay":
                return self.value(name, None, c), True
            return (d if maximum else c) - float(self.stay_t[k]), True
        arc = self._arc(c)
        if name in ("x", "y", "vx", "vy"):
            kind = "pos" if name in ("x", "y") else "vel"
            axis = 0 if name in ("x", "vx") else 1
            return arc_extremum(arc, kind, c, d, maximum=maximum, axis=axis)[0], True
        if name == "speed":
            return arc_extremum(arc, "speed", c, d, maximum=maximum)[0], True
        if name == "dist_target":
            return arc_extremum(arc, "dist", c, d, maximum=maximum, point=self.eta)[0], True
        if name == "dist_obstacle":
            zs = self._obstacles(index)
            if not zs:
                return math.inf, True
            if not maximum or len(zs) == 1:
                vals = [arc_extremum(arc, "dist", c, d, maximum=maximum, point=z)[0]
                        for z in zs]
                return (max(vals) if maximum else min(vals)), True
            n = max(2, math.ceil((d - c) / SUP_SAMPLE_STEP) + 1)
            xi = arc.state(np.linspace(c, d, n))[0]
            dm = np.min([np.hypot(*(xi - z).T) for z in zs], axis=0)
            return float(np.max(dm)), False
        raise ParameterError(f"unknown signal {name!r}")
