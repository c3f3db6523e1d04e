"""The paper's two scenarios (Section V), the narrative comparison and a chattering study.

Everything here runs :func:`mapof_hybrid.sim.exact.simulate` with the paper's printed
constants (:mod:`mapof_hybrid.model.paper`) and reports what comes out beside what the
paper says. Nothing is tuned.

References
----------
Archila, Vande Wouwer, Schiffer, Section V-A (Scenario 1), V-B (Scenario 2), Eq. (11).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ..model import paper
from ..model.geometry import Reading, Zone, as_reading
from ..model.params import DwellTimes, Gains, Geometry, Mode
from ..model.partition import Partition
from ..model.supervisor import Rules
from .exact import HybridTrajectory, Termination, simulate

__all__ = [
    "ChatterRow",
    "NarrativeRow",
    "chattering_study",
    "dwell_binding",
    "narrative_comparison",
    "narrative_markdown",
    "run_scenario1",
    "run_scenario2",
    "scenario1_facts",
    "zeno_free",
]

#: Half a unit in the last printed digit of the narrative times (0.33, 1.71, 1.93 s).
TIME_TOL = 0.005


def run_scenario1(
    gains: Gains = paper.GAINS,
    geometry: Geometry = paper.GEOMETRY,
    dwell: DwellTimes = paper.DWELL,
    **kwargs: Any,
) -> HybridTrajectory:
    """Scenario 1 of Section V-A (obstacle (6, 0), target (18, -1), start (-5, 2))."""
    return simulate(paper.SCENARIO_1, gains, geometry, dwell, **kwargs)


def run_scenario2(
    gains: Gains = paper.GAINS,
    geometry: Geometry = paper.GEOMETRY,
    dwell: DwellTimes = paper.DWELL,
    starts: tuple[tuple[float, float], ...] = paper.SCENARIO_2_STARTS,
    **kwargs: Any,
) -> tuple[HybridTrajectory, ...]:
    """Scenario 2 of Section V-B, one run per start (our eight starts by default)."""
    return tuple(
        simulate(paper.SCENARIO_2.with_start(s, name=f"scenario2 start {s}"), gains, geometry,
                 dwell, **kwargs)
        for s in starts
    )


def dwell_binding(tr: HybridTrajectory, which: str = "T_D2", tol: float = 1e-9) -> bool:
    """Whether some switch happened exactly when a dwell time expired (the dwell held it).

    ``which="T_D2"``: a stable-to-stable switch at ``t_k + T_D2`` out of a stable mode
    entered from mode 4. ``which="T_D1"``: a switch at ``t_k + T_D1`` out of a stable
    mode not entered from mode 4.
    """
    ev = tr.events
    for prev, cur in zip(ev, ev[1:], strict=False):
        from4 = prev.from_mode is Mode.REPULSION
        stable = cur.to_mode is not Mode.REPULSION and cur.from_mode is not Mode.REPULSION
        gap = cur.t - prev.t
        if which == "T_D2" and from4 and stable and abs(gap - tr.dwell.T_D2) < tol:
            return True
        if which == "T_D1" and not from4 and cur.from_mode.stable and abs(
            gap - tr.dwell.T_D1
        ) < tol:
            return True
    return False


def scenario1_facts(tr: HybridTrajectory) -> dict[str, Any]:
    """The quantities the Section V-A narrative talks about, from one run.

    Returns
    -------
    dict
        ``t_detect`` (first time an obstacle is within ``r_d``), ``t_avoid`` (first
        switch into mode 2 or 3), ``t_zone1`` (first return of ``sigma_s`` to zone 1
        after the avoidance mode was entered), ``t_attract`` (first switch back to
        mode 1 after avoidance), ``t_first_switch``, ``first_mode`` (mode entered at
        the first switch), ``stable_only``, ``held_by_T_D1``.
    """
    t_detect = next((t for t, _, a in tr.zone_changes if a >= 0), None)
    t_avoid = next((e.t for e in tr.events if e.to_mode in (Mode.AVOID_1, Mode.AVOID_2)), None)
    t_zone1 = t_attract = None
    if t_avoid is not None:
        t_zone1 = next(
            (t for t, z, _ in tr.zone_changes if t > t_avoid and z is Zone.ATTRACTION), None
        )
        t_attract = next(
            (e.t for e in tr.events if e.t > t_avoid and e.to_mode is Mode.ATTRACTION), None
        )
    return {
        "t_detect": t_detect,
        "t_avoid": t_avoid,
        "t_zone1": t_zone1,
        "t_attract": t_attract,
        "t_first_switch": tr.events[0].t if tr.events else None,
        "first_mode": int(tr.events[0].to_mode) if tr.events else None,
        "stable_only": all(m.stable for m in tr.modes_visited),
        "held_by_T_D1": dwell_binding(tr, "T_D1"),
    }


@dataclass(frozen=True)
class NarrativeRow:
    """One claim of the Section V narrative beside the simulated value.

    ``status`` is ``"match"`` (within the printed precision, or the same truth
    value), ``"mismatch"`` or ``"absent"`` (the simulated run has no such event).
    """

    claim_id: str
    paper: Any
    simulated: Any
    reading: str
    rules: str
    status: str
    note: str = ""


def _time_row(cid: str, paper_v: float, sim: float | None, rd: str, rl: str, note: str) -> (
    NarrativeRow
):
    if sim is None:
        return NarrativeRow(cid, paper_v, None, rd, rl, "absent", note)
    status = "match" if abs(sim - paper_v) <= TIME_TOL else "mismatch"
    return NarrativeRow(cid, paper_v, round(sim, 4), rd, rl, status, note)


def narrative_comparison(
    readings: tuple[Reading | Partition, ...] = (
        Reading.CORRECTED, Reading.LITERAL, Reading.MINIMAL),
    rules: tuple[Rules, ...] = (Rules.COROLLARY, Rules.THEOREM),
    method: str = "exact",
) -> list[NarrativeRow]:
    """Section V narrative claims against the simulator, per reading and rule set.

    Claim ids: ``scenario1_t_avoid`` (0.33 s), ``scenario1_t_zone1`` (1.71 s),
    ``scenario1_t_attract`` (1.93 s), ``scenario1_stable_only`` (True),
    ``scenario2_all_reach`` (True), ``scenario2_all_avoid`` (True: every run keeps
    at least ``MU_MIN`` = 5 cm from every obstacle, the paper's minimum distance),
    ``scenario2_eight_switches`` (some start switches eight times and uses T_D2).
    A reading may be a :class:`~mapof_hybrid.model.partition.Partition` (its
    ``value`` labels the rows).
    """
    rows: list[NarrativeRow] = []
    nar = paper.SCENARIO_1_NARRATIVE
    for rd in readings:
        for rl in rules:
            r, u = as_reading(rd).value, Rules(rl).value
            f = scenario1_facts(run_scenario1(reading=rd, rules=rl, method=method))
            det = f"obstacle within r_d at {f['t_detect']:.4f} s" if f["t_detect"] else ""
            rows.append(_time_row("scenario1_t_avoid", nar["t_avoid"], f["t_avoid"], r, u,
                                  det + (f"; first switch to mode {f['first_mode']} at "
                                         f"{f['t_first_switch']:.4f} s"
                                         if f["first_mode"] else "")))
            rows.append(_time_row("scenario1_t_zone1", nar["t_zone1"], f["t_zone1"], r, u,
                                  "sigma_s back to zone 1 after avoidance"))
            rows.append(_time_row("scenario1_t_attract", nar["t_attract"], f["t_attract"], r,
                                  u, "held by T_D1" if f["held_by_T_D1"] else
                                  "not held by T_D1"))
            rows.append(NarrativeRow("scenario1_stable_only", True, f["stable_only"], r, u,
                                     "match" if f["stable_only"] else "mismatch"))
            runs = run_scenario2(reading=rd, rules=rl, method=method)
            reach = all(t.reached_target for t in runs)
            dmin = min(min(d for d, _ in t.min_distance) for t in runs)
            rows.append(NarrativeRow(
                "scenario2_all_reach", True, reach, r, u, "match" if reach else "mismatch",
                f"{sum(t.reached_target for t in runs)}/{len(runs)} reach the target"))
            rows.append(NarrativeRow(
                "scenario2_all_avoid", True, dmin >= paper.MU_MIN, r, u,
                "match" if dmin >= paper.MU_MIN else "mismatch",
                f"smallest distance to an obstacle over all runs {dmin:.3f} m"))
            eight = [t.scenario.start for t in runs if t.switches == 8 and dwell_binding(t)]
            counts = ",".join(str(t.switches) for t in runs)
            rows.append(NarrativeRow(
                "scenario2_eight_switches", True, bool(eight), r, u,
                "match" if eight else "mismatch",
                f"switches per start: {counts}; eight and T_D2: {eight or 'none'}"))
    return rows


@dataclass(frozen=True)
class ChatterRow:
    """Switching at the ``r_m`` circle for one run (Eq. 11 lets 4 be entered/left at once)."""

    scenario: str
    reading: str
    rules: str
    termination: str
    switches: int
    entries_mode4: int
    shortest_stay: float | None
    shortest_stay_mode4: float | None
    max_switches_per_second: int


def chattering_study(
    readings: tuple[Reading, ...] = (Reading.CORRECTED, Reading.LITERAL, Reading.MINIMAL),
    rules: tuple[Rules, ...] = (Rules.COROLLARY, Rules.THEOREM),
    **kwargs: Any,
) -> list[ChatterRow]:
    """Run both scenarios under each reading and rule set and measure fast switching."""
    rows = []
    for rd in readings:
        for rl in rules:
            runs = (run_scenario1(reading=rd, rules=rl, **kwargs),) + run_scenario2(
                reading=rd, rules=rl, **kwargs)
            for tr in runs:
                stays4 = [b - a for m, a, b in tr.mode_intervals()[1:-1]
                          if m is Mode.REPULSION]
                times = [e.t for e in tr.events]
                per_s = max((sum(1 for u in times if t <= u < t + 1.0) for t in times),
                            default=0)
                rows.append(ChatterRow(
                    tr.scenario.name, Reading(rd).value, Rules(rl).value, tr.termination.value,
                    tr.switches, sum(e.to_mode is Mode.REPULSION for e in tr.events),
                    tr.shortest_dwell, min(stays4) if stays4 else None, per_s))
    return rows


def zeno_free(rows: list[ChatterRow]) -> bool:
    """True if no run stopped on Zeno suspicion or the switch limit."""
    return all(r.termination not in (Termination.ZENO.value, Termination.SWITCH_LIMIT.value)
               for r in rows)


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return "-" if math.isnan(v) else f"{v:.4g}"
    return "-" if v is None else str(v)


def narrative_markdown(rows: list[NarrativeRow]) -> str:
    """The comparison as a Markdown table (used for ``docs/scenarios.md``)."""
    out = ["| claim | paper | simulated | reading | rules | status | note |",
           "|---|---|---|---|---|---|---|"]
    for r in rows:
        out.append(f"| {r.claim_id} | {_fmt(r.paper)} | {_fmt(r.simulated)} | {r.reading} | "
                   f"{r.rules} | {r.status} | {r.note} |")
    return "\n".join(out)
