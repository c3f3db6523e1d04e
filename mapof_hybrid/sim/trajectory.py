"""The result of a hybrid simulation: an immutable arc with its switching events.

HyEQ-style: a solution is the flow segments (each evaluable exactly at any time),
the jumps (switching events with the zone and the obstacle), a termination cause,
and derived facts (minimum distance to each obstacle, time to target, number of
switches, shortest time spent in a mode). Produced by
:func:`mapof_hybrid.sim.exact.simulate`. A :class:`Segment` (re-exported here) is defined in
:mod:`~mapof_hybrid.sim.segment`; the exact minimum distance is the engine of
:mod:`~mapof_hybrid.sim.clearance`, which reads the segments and knows nothing of this class.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (10)-(13); Section V (the quantities the
narrative talks about).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import ParameterError
from ..model.geometry import Reading, Zone
from ..model.params import DwellTimes, Gains, Geometry, Mode, Scenario
from ..model.partition import Partition
from ..model.supervisor import Rules
from .clearance import trajectory_clearance
from .segment import Segment

__all__ = ["HybridTrajectory", "Segment", "SwitchEvent", "Termination"]

Array = NDArray[np.float64]


class Termination(str, Enum):
    """Why a simulation stopped."""

    TARGET_REACHED = "target_reached"
    HORIZON = "horizon"
    ZENO = "zeno"
    SWITCH_LIMIT = "switch_limit"
    ERROR = "error"


@dataclass(frozen=True)
class SwitchEvent:
    """One jump of the applied mode.

    Attributes
    ----------
    t : float
        Switching time, s.
    from_mode, to_mode : Mode
    zone : Zone
        ``sigma_s`` (Eq. 10) at ``t``.
    obstacle : int
        Active obstacle at ``t`` (-1 if none); for ``to_mode`` 2, 3, 4 it is the
        obstacle the new mode uses.
    """

    t: float
    from_mode: Mode
    to_mode: Mode
    zone: Zone
    obstacle: int

    def as_dict(self) -> dict[str, Any]:
        """The JSON record ``{"t", "from", "to", "zone", "obstacle"}``."""
        return {
            "t": self.t,
            "from": int(self.from_mode),
            "to": int(self.to_mode),
            "zone": int(self.zone),
            "obstacle": self.obstacle,
        }


@dataclass(frozen=True, eq=False)
class HybridTrajectory:
    """An immutable hybrid arc: flow segments, switching events and derived facts.

    Attributes
    ----------
    scenario, gains, geometry, dwell, reading, rules, method
        What was simulated.
    segments : tuple of Segment
        Consecutive, covering ``[0, t_end]``.
    events : tuple of SwitchEvent
    termination : Termination
    message : str
    t_end : float
    crossings : int
        Boundary crossings located (including those that changed nothing).
    zone_changes : tuple of (t, Zone, obstacle)
        Every change of ``sigma_s`` (Eq. 10) or of the active obstacle, whether or
        not the supervisor switched; the first entry is the initial zone at ``t = 0``.
    """

    scenario: Scenario
    gains: Gains
    geometry: Geometry
    dwell: DwellTimes
    reading: Reading | Partition
    rules: Rules
    method: str
    segments: tuple[Segment, ...]
    events: tuple[SwitchEvent, ...]
    termination: Termination
    message: str
    t_end: float
    crossings: int
    zone_changes: tuple[tuple[float, Zone, int], ...] = ()

    @property
    def switches(self) -> int:
        """Number of switches of the applied mode."""
        return len(self.events)

    @property
    def reached_target(self) -> bool:
        return self.termination is Termination.TARGET_REACHED

    @property
    def time_to_target(self) -> float | None:
        """Time at which the target test first holds, s (None if not reached)."""
        return self.t_end if self.reached_target else None

    @property
    def initial_mode(self) -> Mode:
        return self.segments[0].mode

    @property
    def modes_visited(self) -> tuple[Mode, ...]:
        """Distinct applied modes, in order of first visit."""
        seen: list[Mode] = []
        for s in self.segments:
            if s.mode not in seen:
                seen.append(s.mode)
        return tuple(seen)

    def state(self, t: ArrayLike) -> tuple[Array, Array]:
        """Position and velocity at times ``t`` in ``[0, t_end]``; ``(N, 2)`` each."""
        ts = np.atleast_1d(np.asarray(t, dtype=float))
        if np.any(ts < 0) or np.any(ts > self.t_end + 1e-12):
            raise ParameterError(f"times must lie in [0, {self.t_end:g}] s")
        xi = np.empty((len(ts), 2))
        v = np.empty((len(ts), 2))
        starts = np.array([s.t0 for s in self.segments])
        idx = np.clip(np.searchsorted(starts, ts, side="right") - 1, 0, len(starts) - 1)
        for j in np.unique(idx):
            sel = idx == j
            xi[sel], v[sel] = self.segments[j].state(ts[sel])
        return xi, v

    def mode_at(self, t: ArrayLike) -> NDArray[np.int64]:
        """Applied mode at times ``t`` (right-continuous at switches)."""
        ts = np.atleast_1d(np.asarray(t, dtype=float))
        starts = np.array([s.t0 for s in self.segments])
        idx = np.clip(np.searchsorted(starts, ts, side="right") - 1, 0, len(starts) - 1)
        return np.array([int(self.segments[j].mode) for j in idx], dtype=np.int64)

    def sample(self, dt: float = 0.01) -> tuple[Array, Array]:
        """Times every ``dt`` (plus switch times and ``t_end``) and positions there."""
        if not (math.isfinite(dt) and dt > 0):
            raise ParameterError(f"dt must be finite and > 0, got {dt!r}")
        ts = np.union1d(np.arange(0.0, self.t_end, dt), [e.t for e in self.events] + [self.t_end])
        return ts, self.state(ts)[0]

    @property
    def final_position(self) -> Array:
        return self.state(self.t_end)[0][0]

    @property
    def final_velocity(self) -> Array:
        return self.state(self.t_end)[1][0]

    @cached_property
    def min_distance(self) -> tuple[tuple[float, float], ...]:
        """Per obstacle, ``(min_t ||xi(t) - zeta||, argmin t)`` over ``[0, t_end]``.

        ``method="exact"``: the exact minimum of
        :func:`mapof_hybrid.sim.clearance.trajectory_clearance` (certified bracketing on
        the closed-form flow). ``method="solve_ivp"``: sampled every 5 ms per segment,
        each local minimum refined by bounded Brent.
        """
        from scipy.optimize import minimize_scalar

        if self.method == "exact":
            c = trajectory_clearance(self)
            return tuple(zip(c.per_obstacle, c.times, strict=True))
        out = []
        for zeta in self.scenario.zetas:
            best = (math.inf, 0.0)
            for s in self.segments:
                n = max(5, math.ceil((s.t1 - s.t0) / 0.005) + 1)
                ts = np.linspace(s.t0, s.t1, n)
                d = np.hypot(*(s.state(ts)[0] - zeta).T)
                cand = [0, n - 1] + [
                    i for i in range(1, n - 1) if d[i] <= d[i - 1] and d[i] <= d[i + 1]
                ]
                for i in cand:
                    if 0 < i < n - 1:
                        r = minimize_scalar(
                            lambda t, s=s, zeta=zeta: float(
                                np.hypot(*(s.state(t)[0][0] - zeta))
                            ),
                            bounds=(ts[i - 1], ts[i + 1]),
                            method="bounded",
                            options={"xatol": 1e-10},
                        )
                        val, tt = float(r.fun), float(r.x)
                    else:
                        val, tt = float(d[i]), float(ts[i])
                    if val < best[0]:
                        best = (val, tt)
            out.append(best)
        return tuple(out)

    def mode_intervals(self) -> tuple[tuple[Mode, float, float], ...]:
        """``(mode, start, end)`` for each stay in a mode, from the switching events."""
        times = [0.0] + [e.t for e in self.events] + [self.t_end]
        modes = [self.initial_mode] + [e.to_mode for e in self.events]
        return tuple((m, times[i], times[i + 1]) for i, m in enumerate(modes))

    @property
    def shortest_dwell(self) -> float | None:
        """Shortest stay between two switches, s (None with fewer than two switches)."""
        stays = [b - a for _, a, b in self.mode_intervals()[1:-1]]
        return min(stays) if stays else None

    def summary(self) -> dict[str, Any]:
        """The JSON record of the CLI (``events``, ``final_position``, ``min_distance``, ...)."""
        return {
            "name": self.scenario.name,
            "start": list(self.scenario.start),
            "method": self.method,
            "reading": self.reading.value,
            "rules": self.rules.value,
            "events": [e.as_dict() for e in self.events],
            "final_position": self.final_position.tolist(),
            "min_distance": [d for d, _ in self.min_distance],
            "min_distance_time": [t for _, t in self.min_distance],
            "reached_target": self.reached_target,
            "time_to_target": self.time_to_target,
            "switches": self.switches,
            "shortest_dwell": self.shortest_dwell,
            "modes_visited": [int(m) for m in self.modes_visited],
            "termination": self.termination.value,
            "message": self.message,
            "t_end": self.t_end,
        }
