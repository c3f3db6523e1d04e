"""The centre run's switching sequence: boundary functions, crossings, dwell expiries.

The zone (Eq. 10) can only change where one of the boundary functions changes sign
(circles ``r_m``, ``r_d`` and the wedge lines of every obstacle, the bisectors of close
obstacles). :func:`centre_events` lists, along the exact run of a box centre, every
crossing of one of them (certified search of :func:`mapof_hybrid.sim.flow.first_crossing`
on each exact arc) and every switch, labelled as a crossing switch or a dwell expiry
(Eq. 11) with the switch it follows. Used by :mod:`mapof_hybrid.safety.tube`.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (10), (11).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..model.geometry import Reading
from ..model.params import Geometry, Scenario
from ..model.partition import Partition
from ..sim.exact import boundary_rows
from ..sim.flow import Arc, EventFunctions, first_crossing
from ..sim.trajectory import HybridTrajectory

__all__ = ["Event", "boundary_functions", "boundary_table", "centre_events"]

Array = NDArray[np.float64]

_DEDUP = 2e-7  # crossings of one function closer than this are one crossing (s)
_MATCH = 2e-7  # a switch within this of a crossing happened at the crossing (s)


def boundary_functions(
    scenario: Scenario, geometry: Geometry, reading: Reading | Partition | str
) -> tuple[EventFunctions, Array, NDArray[np.bool_]]:
    """The zone boundaries (Eq. 10) as event functions, with their radii and kinds.

    Returns
    -------
    funcs : EventFunctions
        Circles ``r_m``, ``r_d`` and wedge lines of every obstacle, and the bisector of
        every pair of obstacles whose detection disks overlap (the active obstacle).
    radius : (K,) ndarray
        Radius of each circle (0 for lines).
    is_circle : (K,) ndarray of bool
    """
    funcs, radius, is_circle, _, _ = boundary_table(scenario, geometry, reading)
    return funcs, radius, is_circle


def boundary_table(
    scenario: Scenario, geometry: Geometry, reading: Reading | Partition | str
) -> tuple[EventFunctions, Array, NDArray[np.bool_], NDArray[np.int64], NDArray[np.int64]]:
    """:func:`boundary_functions` plus, per function, the kind (0: ``r_m`` circle,
    1: ``r_d`` circle, 2: wedge line, 3: bisector) and the obstacles it belongs to."""
    rows, kind, owner = boundary_rows(scenario, geometry, reading)
    funcs = EventFunctions.build(rows)
    is_circle = funcs.w_p > 0
    radius = np.where(is_circle, np.sqrt(np.where(is_circle, funcs.k, 0.0)), 0.0)
    return (funcs, radius, is_circle, np.array(kind, dtype=np.int64),
            np.array(owner, dtype=np.int64).reshape(-1, 2))


@dataclass(frozen=True)
class Event:
    """One event of the centre run (a crossing of function ``k`` or, ``k = -1``, a dwell
    expiry following the switch at index ``source``)."""

    t: float
    k: int  # crossing function, -1 for a dwell expiry
    switch: bool
    before: int  # segment index before / after t
    after: int
    source: int  # for an expiry: index (in the event list) of the switch it follows


def centre_events(tr: HybridTrajectory, funcs: EventFunctions) -> tuple[list[Event], str]:
    """Crossings of every boundary function by the centre, and its dwell expiries.

    Returns the events in time order and "" or, if the run cannot be labelled, [] and
    the reason.
    """
    segs = [s for s in tr.segments if s.t1 > s.t0]
    found: list[tuple[float, int]] = []
    for si, s in enumerate(segs):
        arc = s.evaluator
        assert isinstance(arc, Arc)  # noqa: S101 (simulate(method="exact") makes Arcs)
        t_from = s.t0 if si == 0 else s.t0 + _DEDUP
        while True:
            hit = first_crossing(arc, funcs, t_from, s.t1 + _DEDUP / 2)
            if hit is None:
                break
            found.append(hit)
            t_from = hit[0] + 1e-9
    found.sort()
    crossings: list[tuple[float, int]] = []
    for t, k in found:
        if not any(kk == k and abs(t - tt) < _DEDUP for tt, kk in crossings):
            crossings.append((t, k))

    def seg_at(t: float, after: bool) -> int:
        for i, s in enumerate(segs):
            if (s.t0 <= t < s.t1) if after else (s.t0 < t <= s.t1):
                return i
        return len(segs) - 1 if not after else 0

    groups: list[float] = []
    for sw in tr.events:
        if not groups or abs(sw.t - groups[-1]) > 1e-12 * max(1.0, sw.t):
            groups.append(sw.t)
    out: list[Event] = []
    used: set[int] = set()
    for ts in groups:
        match = [i for i, (tc, _) in enumerate(crossings) if abs(tc - ts) <= _MATCH]
        if len(match) > 1:
            return [], f"two boundaries crossed at once at t = {ts:.6f} s"
        if match:
            used.add(match[0])
            out.append(Event(ts, crossings[match[0]][1], True, seg_at(ts, False),
                              seg_at(ts, True), -1))
        else:
            out.append(Event(ts, -1, True, seg_at(ts, False), seg_at(ts, True), -1))
    for i, (tc, k) in enumerate(crossings):
        if i not in used and tc < tr.t_end:
            si = seg_at(tc, True)
            out.append(Event(tc, k, False, si, si, -1))
    out.sort(key=lambda e: e.t)
    dwell = tr.dwell
    fixed: list[Event] = []
    for e in out:
        if e.k < 0:
            src = [i for i, f in enumerate(fixed) if f.switch and f.t < e.t - 1e-12]
            if not src:
                return [], f"a switch at t = {e.t:.6f} s with no crossing and no dwell"
            gap = e.t - fixed[src[-1]].t
            if min(abs(gap - dwell.T_D1), abs(gap - dwell.T_D2)) > 1e-9:
                return [], f"a switch at t = {e.t:.6f} s is neither a crossing nor an expiry"
            e = Event(e.t, -1, True, e.before, e.after, src[-1])
        fixed.append(e)
    return fixed, ""
