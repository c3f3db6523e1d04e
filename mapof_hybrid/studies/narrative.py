"""Scenario 1's narrative (Section V-A) against the quantities the paper leaves open.

The paper says: avoidance at 0.33 s, back in the attraction zone at 1.71 s, attraction
again at 1.93 s (held by ``T_D1``), stable modes only. None of our three readings tells
that story (corrected: 0.342 / 3.143 / 3.143 s; minimal: 0.342 / 0.881 / 1.942 s and the
UAV enters the security disk). :func:`narrative_study` simulates Scenario 1 exactly, with
the printed gains and dwell times, under every :class:`~mapof_hybrid.model.partition.Partition`
of a grid over the open quantities (goal distance and its reference, the cone points of
Eq. 10, the rotation and angle conventions, the goal direction and sides) and reports
which of them reproduce the narrative. Nothing is tuned: the grid is fixed in advance.

Definitions (the same as :func:`mapof_hybrid.sim.scenarios.scenario1_facts`, which
computes them):

``t_avoid``
    time of the first switch of the applied mode ``sigma`` into mode 2 or 3;
``t_zone1``
    first time after ``t_avoid`` at which the zone ``sigma_s`` of Eq. (10) changes to
    zone 1 (``HybridTrajectory.zone_changes``), whether or not the supervisor switches;
``t_attract``
    time of the first switch of ``sigma`` back to mode 1 after ``t_avoid``.

Each is ``None`` when the run has no such event. ``min_clearance`` is the exact smallest
distance of the UAV to the obstacle over the whole run
(:func:`mapof_hybrid.sim.clearance.trajectory_clearance`); ``enters_security_disk`` is
``min_clearance < r_m``. A case *matches* (:func:`narrative_matches`) when all three
times are within :data:`MATCH_TOL` = 0.02 s of the printed ones and the security disk
is not entered.

References
----------
Archila, Vande Wouwer, Schiffer, Section V-A, Eq. (2)-(11).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from ..model import paper
from ..model.geometry import Reading, virtual_goals, zone_of
from ..model.params import DwellTimes, Gains, Geometry, Scenario
from ..model.partition import CHOICES, Partition, partition_cone_points, partition_goals
from ..sim.clearance import trajectory_clearance
from ..sim.exact import HybridTrajectory, simulate
from ..sim.scenarios import scenario1_facts

__all__ = [
    "GOAL_DISTANCES",
    "MATCH_TOL",
    "MAX_SWITCHES",
    "NarrativeCase",
    "NarrativeStudy",
    "PARTITION_CLAIMS",
    "claim_changes",
    "narrative_grid",
    "narrative_matches",
    "narrative_study",
    "run_key",
    "simulate_case",
]

#: Tolerance of :func:`narrative_matches` on each of the three printed times, s.
MATCH_TOL = 0.02
#: Runs stop after this many switches (``Termination.SWITCH_LIMIT``): the narrative has
#: two, and a goal on the security circle chatters hundreds of times (2 s per run).
MAX_SWITCHES = 40
#: Goal distances of the grid, m: 3 to 9 in steps of 0.5 (from the centre or the circle).
GOAL_DISTANCES: tuple[float, ...] = tuple(3.0 + 0.5 * i for i in range(13))
#: The grid's dimensions besides the goal distance (``distance_condition`` is fixed at
#: ``"uav"``: the printed condition on the target leaves zones 2 and 3 empty under
#: Section II's assumption, so no case of it can enter avoidance).
GRID_FIELDS = ("goal_reference", "cone", "rotation", "angle", "goal_direction", "goal_side")


def narrative_matches(
    t_avoid: float | None,
    t_zone1: float | None,
    t_attract: float | None,
    enters_security_disk: bool,
    tol: float = MATCH_TOL,
) -> bool:
    """Whether a run tells the Section V-A story: all three times within ``tol`` s of
    0.33 / 1.71 / 1.93 s (``paper.SCENARIO_1_NARRATIVE``) and no entry into the
    security disk.

    Examples
    --------
    >>> narrative_matches(0.342, 1.72, 1.942, False)
    True
    >>> narrative_matches(0.342, 1.72, 1.942, True)
    False
    >>> narrative_matches(0.342, None, 1.942, False)
    False
    """
    nar = paper.SCENARIO_1_NARRATIVE
    got = {"t_avoid": t_avoid, "t_zone1": t_zone1, "t_attract": t_attract}
    return not enters_security_disk and all(
        v is not None and abs(v - nar[k]) <= tol for k, v in got.items()
    )


@dataclass(frozen=True)
class NarrativeCase:
    """Scenario 1 under one Partition (times in s, clearance in m; module docstring)."""

    partition: Partition
    t_avoid: float | None
    t_zone1: float | None
    t_attract: float | None
    min_clearance: float
    enters_security_disk: bool
    matches: bool
    stable_only: bool
    termination: str

    @property
    def deviation(self) -> float:
        """Largest ``|t - printed|`` over the three times (inf if one is missing), s."""
        nar = paper.SCENARIO_1_NARRATIVE
        got = {"t_avoid": self.t_avoid, "t_zone1": self.t_zone1, "t_attract": self.t_attract}
        dev = [math.inf if v is None else abs(v - nar[k]) for k, v in got.items()]
        return max(dev)

    def as_dict(self) -> dict[str, Any]:
        """JSON record: the Partition's fields, then the results."""
        return {
            **self.partition.as_dict(),
            "t_avoid": self.t_avoid,
            "t_zone1": self.t_zone1,
            "t_attract": self.t_attract,
            "min_clearance": self.min_clearance,
            "enters_security_disk": self.enters_security_disk,
            "matches": self.matches,
            "stable_only": self.stable_only,
            "termination": self.termination,
        }


def run_key(case: NarrativeCase, digits: int = 9) -> tuple[float | None, ...]:
    """The case's times and clearance rounded to ``digits``: equal for cases whose
    partitions realise the same goals and cone up to rounding (for grouping)."""
    vals = (case.t_avoid, case.t_zone1, case.t_attract, case.min_clearance)
    return tuple(None if v is None else round(v, digits) for v in vals)


def _clearance(tr: HybridTrajectory) -> float:
    """Smallest UAV-obstacle distance over the run, m (exact, on the closed-form flow)."""
    return trajectory_clearance(tr).distance


def _case(p: Partition, tr: HybridTrajectory) -> NarrativeCase:
    f = scenario1_facts(tr)
    dmin = _clearance(tr)
    enters = dmin < tr.geometry.r_m
    return NarrativeCase(
        p, f["t_avoid"], f["t_zone1"], f["t_attract"], dmin, enters,
        narrative_matches(f["t_avoid"], f["t_zone1"], f["t_attract"], enters),
        bool(f["stable_only"]), tr.termination.value,
    )


def simulate_case(
    partition: Partition | Reading | str,
    gains: Gains = paper.GAINS,
    geometry: Geometry = paper.GEOMETRY,
    dwell: DwellTimes = paper.DWELL,
    scenario: Scenario = paper.SCENARIO_1,
    max_switches: int = MAX_SWITCHES,
) -> NarrativeCase:
    """Simulate ``scenario`` (exact method, Corollary 1 rules) under one partition."""
    p = partition if isinstance(partition, Partition) else Partition.preset(partition)
    return _case(p, simulate(scenario, gains, geometry, dwell, reading=p,
                             max_switches=max_switches))


def narrative_grid(
    distances: Sequence[float] = GOAL_DISTANCES,
) -> tuple[Partition, ...]:
    """Every Partition of the study: ``distances`` x each choice of :data:`GRID_FIELDS`.

    1248 partitions for the default 13 distances (13 x 2 x 3 x 2 x 2 x 2 x 2), with
    ``distance_condition="uav"``.
    """
    out = []
    for ref in CHOICES["goal_reference"]:
        for d in distances:
            base = Partition(goal_reference=ref, goal_distance=float(d))
            for rest in itertools.product(*(CHOICES[k] for k in GRID_FIELDS[1:])):
                out.append(base.with_(**dict(zip(GRID_FIELDS[1:], rest, strict=True))))
    return tuple(out)


def _realised(p: Partition, scenario: Scenario, geometry: Geometry) -> tuple[Any, ...]:
    """What a run depends on through the partition: cone points, goals, condition.

    Two partitions with the same key give the same zones (Eq. 10), boundaries and
    goals for ``scenario``, hence the same run (e.g. ``angle`` for a target to the right
    of the obstacle, or a goal 4.5 m from the circle and 7.5 m from the centre).
    """
    key: list[Any] = [p.distance_condition]
    for zeta in scenario.zetas:
        pts = partition_cone_points(zeta, scenario.eta, geometry.r_m, p) + partition_goals(
            zeta, scenario.eta, geometry, p)
        key.append(tuple(tuple(float(c) for c in q) for q in pts))
    return tuple(key)


@dataclass(frozen=True)
class NarrativeStudy:
    """The grid's cases and what they say.

    Attributes
    ----------
    cases : tuple of NarrativeCase
    simulations : int
        Distinct runs (cases realising the same cone points and goals share one).
    gains, geometry, dwell : Gains, Geometry, DwellTimes
    """

    cases: tuple[NarrativeCase, ...]
    simulations: int
    gains: Gains
    geometry: Geometry
    dwell: DwellTimes

    @property
    def matching(self) -> tuple[NarrativeCase, ...]:
        """The cases that tell the Section V-A story (:func:`narrative_matches`)."""
        return tuple(c for c in self.cases if c.matches)

    def closest(self, n: int = 5, *, safe_only: bool = False) -> tuple[NarrativeCase, ...]:
        """The ``n`` cases with the smallest :attr:`NarrativeCase.deviation`."""
        pool = [c for c in self.cases if not (safe_only and c.enters_security_disk)]
        return tuple(sorted(pool, key=lambda c: c.deviation)[:n])

    def sensitivity(self) -> list[dict[str, Any]]:
        """How ``t_zone1`` moves with the goals' distance ``rho`` from the centre, per family.

        A family fixes every field but the goal distance and reference (a goal ``d`` m
        from the circle is ``r_m + d`` m from the centre: same ``rho``, same run). Per
        family: ``dt_dd_centre_4.5`` and ``dt_dd_circle_4.5``, central differences of
        ``t_zone1`` over the grid neighbours ``rho +- 0.5`` m at ``rho = 4.5`` and
        ``rho = r_m + 4.5``; ``rho_cross``, where ``t_zone1`` crosses the printed 1.71 s
        (linear interpolation between the grid's bracketing points, ``None`` if it does
        not cross), and ``dt_dd_cross``, the slope of that bracket (s/m). ``None`` where
        a point has no ``t_zone1``.
        """
        t1 = paper.SCENARIO_1_NARRATIVE["t_zone1"]
        by: dict[tuple[Any, ...], dict[float, float | None]] = {}
        for c in self.cases:
            p = c.partition
            fam = tuple(getattr(p, k) for k in GRID_FIELDS[1:])
            by.setdefault(fam, {})[p.goal_radius(self.geometry)] = c.t_zone1

        def slope(ts: dict[float, float | None], rho: float) -> float | None:
            lo, hi = ts.get(rho - 0.5), ts.get(rho + 0.5)
            return None if lo is None or hi is None else hi - lo

        rows = []
        circle = self.geometry.r_m + 4.5
        for fam, ts in sorted(by.items()):
            rhos = sorted(ts)
            cross = d_cross = None
            for a, b in itertools.pairwise(rhos):
                ta, tb = ts[a], ts[b]
                if ta is not None and tb is not None and (ta - t1) * (tb - t1) <= 0 and ta != tb:
                    cross = a + (t1 - ta) * (b - a) / (tb - ta)
                    d_cross = (tb - ta) / (b - a)
                    break
            rows.append({**dict(zip(GRID_FIELDS[1:], fam, strict=True)),
                         "t_zone1_centre_4.5": ts.get(4.5), "dt_dd_centre_4.5": slope(ts, 4.5),
                         "t_zone1_circle_4.5": ts.get(circle),
                         "dt_dd_circle_4.5": slope(ts, circle),
                         "rho_cross": cross, "dt_dd_cross": d_cross})
        return rows

    def as_dict(self) -> dict[str, Any]:
        """JSON record of ``narrative-study --json``."""
        return {
            "printed": dict(paper.SCENARIO_1_NARRATIVE),
            "match_tol": MATCH_TOL,
            "gains": self.gains.__dict__,
            "geometry": self.geometry.__dict__,
            "dwell": self.dwell.__dict__,
            "simulations": self.simulations,
            "cases": [c.as_dict() for c in self.cases],
            "matching": [c.as_dict() for c in self.matching],
            "closest": [c.as_dict() for c in self.closest()],
            "closest_safe": [c.as_dict() for c in self.closest(safe_only=True)],
            "presets": {r.value: simulate_case(r, self.gains, self.geometry,
                                               self.dwell).as_dict() for r in Reading},
            "sensitivity": self.sensitivity(),
        }


def narrative_study(
    partitions: Sequence[Partition] | None = None,
    *,
    gains: Gains = paper.GAINS,
    geometry: Geometry = paper.GEOMETRY,
    dwell: DwellTimes = paper.DWELL,
    max_switches: int = MAX_SWITCHES,
    progress: Callable[[int], None] | None = None,
) -> NarrativeStudy:
    """Simulate Scenario 1 under each partition (default :func:`narrative_grid`).

    Parameters
    ----------
    partitions : sequence of Partition, optional
    gains, geometry, dwell
        Default: the printed values of Section V.
    max_switches : int, default :data:`MAX_SWITCHES`
    progress : callable, optional
        Called with ``1`` after each case.

    Returns
    -------
    NarrativeStudy
    """
    parts = narrative_grid() if partitions is None else tuple(partitions)
    sc = paper.SCENARIO_1
    runs: dict[tuple[Any, ...], NarrativeCase] = {}
    cases = []
    for p in parts:
        key = _realised(p, sc, geometry)
        if key not in runs:
            runs[key] = simulate_case(p, gains, geometry, dwell, sc, max_switches)
        r = runs[key]
        cases.append(NarrativeCase(p, r.t_avoid, r.t_zone1, r.t_attract, r.min_clearance,
                                   r.enters_security_disk, r.matches, r.stable_only,
                                   r.termination))
        if progress is not None:
            progress(1)
    return NarrativeStudy(tuple(cases), len(runs), gains, geometry, dwell)


#: The claims of ``check-paper`` that depend on the partition: the Section V narrative
#: (simulated) and Lemma 1's "the virtual goals lie in zone 1". The other claims
#: (modes, bounds, dwell times, certificates) do not use Eq. (2)-(10).
PARTITION_CLAIMS = (
    "scenario1_t_avoid", "scenario1_t_zone1", "scenario1_t_attract", "scenario1_stable_only",
    "scenario2_all_reach", "scenario2_all_avoid", "scenario2_eight_switches",
    "lemma1_goals_in_zone1",
)


def _goals_in_zone1(p: Partition) -> tuple[str, Any]:
    eta, zeta = paper.SCENARIO_1.eta, paper.SCENARIO_1.zetas[0]
    z = [int(zone_of(g, zeta, eta, paper.GEOMETRY, p))
         for g in virtual_goals(zeta, eta, paper.GEOMETRY, p)]
    return ("reproduced" if z == [1, 1] else "not_reproduced"), z


def claim_changes(partition: Partition) -> list[dict[str, Any]]:
    """The partition-dependent claims of ``check-paper`` with ``partition`` as default.

    For each id of :data:`PARTITION_CLAIMS`: the status under the default reading
    (``check_claims``) and with ``partition`` as the default reading
    (:func:`mapof_hybrid.claims.scenarios.scenario_claims_under`; for
    ``lemma1_goals_in_zone1`` the zones of ``partition``'s goals), and whether it changes.
    """
    from ..claims import check_claims
    from ..claims.scenarios import scenario_claims_under

    base = {c.id: c for c in check_claims(PARTITION_CLAIMS)}
    under = {c.id: (c.status.value, c.recomputed) for c in scenario_claims_under(partition)}
    under["lemma1_goals_in_zone1"] = _goals_in_zone1(partition)
    key = f"{partition.value}/corollary"
    out = []
    for cid in PARTITION_CLAIMS:
        st, val = under[cid]
        if isinstance(val, dict):
            val = val.get(key, val)
        b = base[cid]
        bval = b.recomputed.get("corrected/corollary", b.recomputed) if isinstance(
            b.recomputed, dict) else b.recomputed
        out.append({"claim_id": cid, "status_default": b.status.value, "status_under": st,
                    "changed": st != b.status.value, "value_default": bval,
                    "value_under": val})
    return out
