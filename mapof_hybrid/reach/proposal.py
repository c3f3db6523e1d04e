"""Which switching sequence a branch of a box follows: runs that propose it.

:func:`mapof_hybrid.reach.box_bound` re-derives and checks every event of a proposed
sequence for the whole enclosure, so a proposal needs no guarantee: a wrong one only
leaves the box undecided. The box centre's exact run proposes the first sequence; at a
fork, each branch needs a run that takes it:

* :func:`sampled`: batch-kernel runs of given starts, the first whose first switches
  are the branch's;
* :func:`continued`: where no sampled start takes a branch (a sliver of the box, or a
  part of its enclosure no start reaches), the run continued from the branch
  enclosure's centre state at the switch, in the branch's mode with its dwell clock
  started there (``dwell_from_start``), prefixed by the sequence so far.

Units: m, s.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (10)-(13).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Protocol, cast

import numpy as np
from numpy.typing import NDArray

from ..errors import ParameterError
from ..model.geometry import Reading, Zone
from ..model.params import DwellTimes, Gains, Geometry, Mode, Scenario, check_scenario
from ..model.partition import Partition
from ..model.supervisor import Rules
from ..sim.batch import simulate_batch
from ..sim.flow import Arc
from ..sim.segment import Segment
from ..sim.trajectory import HybridTrajectory, SwitchEvent, Termination

__all__ = ["Proposal", "Run", "Sim", "continued", "sampled"]

Array = NDArray[np.float64]


class Run(Protocol):
    """A switching sequence with the centre's states: a run or a :class:`Proposal`."""

    @property
    def events(self) -> Sequence[SwitchEvent]: ...

    @property
    def segments(self) -> Sequence[Segment]: ...


@dataclass(frozen=True)
class Proposal:
    """A sequence pieced together: ``events`` and the ``segments`` to read states from
    (searched in order: the continued run's first)."""

    events: tuple[SwitchEvent, ...]
    segments: tuple[Segment, ...]


@dataclass(frozen=True)
class Sim:
    """The closed loop a box is certified for (what every proposing run shares)."""

    sc: Scenario
    gains: Gains
    geometry: Geometry
    dwell: DwellTimes
    rules: Rules
    reading: Reading | Partition
    horizon: float
    tol_pos: float
    tol_vel: float

    def scenarios(self, pts: Sequence[Array]) -> list[Scenario]:
        """Scenarios from starts ``(x, y, vx, vy)``, those the simulator accepts."""
        out = []
        for p in pts:
            cand = replace(self.sc, start=(float(p[0]), float(p[1])),
                           start_velocity=(float(p[2]), float(p[3])))
            try:
                check_scenario(cand, self.geometry)
            except ParameterError:
                continue  # inside a security disk: not a run
            out.append(cand)
        return out

    def run(self, sc: Scenario, horizon: float | None = None,
            dwell_from_start: bool = False) -> HybridTrajectory:
        return cast(HybridTrajectory, simulate_batch(
            [sc], self.gains, self.geometry, self.dwell, full=True, reading=self.reading,
            rules=self.rules, horizon=self.horizon if horizon is None else horizon,
            tol_pos=self.tol_pos, tol_vel=self.tol_vel, dwell_from_start=dwell_from_start
        )[0].trajectory)


def _key(e: SwitchEvent) -> tuple[int, int]:
    return int(e.to_mode), int(e.obstacle)


def sampled(sim: Sim, tr: Run, i: int, to: tuple[int, int] | None,
            tries: Sequence[Sequence[Array]], not_before: float = -np.inf
            ) -> HybridTrajectory | None:
    """The first run among the starts of ``tries`` (tried list by list) whose first ``i``
    switches are ``tr``'s and whose switch ``i`` goes to ``to``; ``to`` None: a branch
    that keeps the mode (switch ``i``, if any, is not ``tr``'s within 10 ms, nor before
    ``not_before`` s: a kept mode the branch knows to last that long)."""
    want = [_key(e) for e in tr.events[:i]] + ([] if to is None else [to])
    t_i = tr.events[i].t if i < len(tr.events) else np.inf
    # only the first i + 1 switches are compared: runs up to 5 s past the proposing
    # run's switch i suffice (a run's cost grows with its switches)
    horizon = min(sim.horizon, t_i + 5.0)
    for pts in tries:
        scs = sim.scenarios(pts)
        # events only (building every run's trajectory was a fifth of a box's time);
        # the run that takes the branch is rerun in full
        for sc, r in zip(scs, simulate_batch(
                scs, sim.gains, sim.geometry, sim.dwell, reading=sim.reading,
                rules=sim.rules, horizon=horizon, tol_pos=sim.tol_pos,
                tol_vel=sim.tol_vel), strict=True):
            if r.termination not in (Termination.TARGET_REACHED, Termination.HORIZON):
                continue
            if [_key(e) for e in r.events[:len(want)]] != want:
                continue
            if to is None and i < len(r.events) and (
                    _key(r.events[i]) == _key(tr.events[i]) and abs(r.events[i].t - t_i) < 1e-2):
                continue  # the proposing run's own switch, not a kept mode
            if to is None and i < len(r.events) and r.events[i].t < not_before:
                continue  # a switch the branch has ruled out (e.g. inside its window)
            return sim.run(sc)
    return None


def _shifted(seg: Segment, dt: float) -> Segment:
    a = cast(Arc, seg.evaluator)  # the batch kernel's runs are closed-form arcs
    return Segment(seg.t0 + dt, seg.t1 + dt, seg.mode, seg.obstacle,
                   Arc(a.flow, a.t0 + dt, a.xi0, a.v0))


def continued(sim: Sim, tr: Run, i: int, state: Array, t_sw: float, mode: int,
              to: tuple[int, int] | None) -> Proposal | None:
    """``tr``'s first ``i`` switches, then switch ``i`` at ``t_sw`` to ``to`` (None: the
    mode ``mode`` is kept), then the run from ``state`` (4,) at ``t_sw`` with the new
    mode's dwell clock started there. None if that run does not start in the branch's
    mode (read at ``state`` moved 1e-6 s along its velocity, off the guard it sits on)
    or does not end at the target or the horizon."""
    if sim.horizon - t_sw <= 0:
        return None
    p = np.asarray(state, dtype=float).copy()
    p[:2] += 1e-6 * p[2:]
    scs = sim.scenarios([p])
    if not scs:
        return None
    try:
        r = sim.run(scs[0], horizon=sim.horizon - t_sw, dwell_from_start=to is not None)
    except ParameterError:
        return None
    if r.termination not in (Termination.TARGET_REACHED, Termination.HORIZON):
        return None
    s0 = r.segments[0]
    # a kept mode keeps the obstacle it was entered for (switch i - 1 of ``tr``)
    kept = int(tr.events[i - 1].obstacle) if (i > 0 and mode != 1) else -1
    z, j = (mode, kept) if to is None else to
    if int(s0.mode) != z or (z != 1 and int(s0.obstacle) != j):
        return None
    head = list(tr.events[:i])
    if to is not None:
        head.append(SwitchEvent(t_sw, Mode(mode), Mode(z), Zone(z), j))
    evs = tuple(head) + tuple(replace(e, t=e.t + t_sw) for e in r.events)
    segs = tuple(_shifted(s, t_sw) for s in r.segments) + tuple(tr.segments)
    return Proposal(evs, segs)
