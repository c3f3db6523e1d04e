"""Narrative study: presets reproduce today's Scenario 1 times, the match test, the CLI.

Expected times: the corrected and minimal readings' Scenario 1 times as documented in
docs/scenarios.md and issue 16 (0.342 / 3.143 / 3.143 s and 0.342 / 0.881 / 1.942 s),
and the Reading code path of the simulator (no Partition involved).
"""

import json

import pytest

from mapof_hybrid.cli import main
from mapof_hybrid.model import paper
from mapof_hybrid.model.partition import Partition
from mapof_hybrid.sim.scenarios import run_scenario1, scenario1_facts
from mapof_hybrid.studies import narrative
from mapof_hybrid.studies.narrative import (
    GOAL_DISTANCES,
    NarrativeCase,
    narrative_grid,
    narrative_matches,
    narrative_study,
    simulate_case,
)

TIMES = ("t_avoid", "t_zone1", "t_attract")
TODAY = {"corrected": (0.342, 3.143, 3.143), "minimal": (0.342, 0.881, 1.942)}
# the grid members that realise the two readings (goals 4.5 m from the centre)
GRID_TWIN = {
    "corrected": Partition(goal_distance=4.5),
    "minimal": Partition(angle="arctan", rotation="row", cone="pc_printed",
                         goal_side="index", goal_distance=4.5),
}


@pytest.mark.parametrize("reading", ["corrected", "minimal"])
def test_presets_and_grid_twins_reproduce_todays_times(reading):
    ref = scenario1_facts(run_scenario1(reading=reading))  # the Reading code path
    assert tuple(round(ref[k], 3) for k in TIMES) == TODAY[reading]
    assert GRID_TWIN[reading] in narrative_grid()
    for p in (Partition.preset(reading), GRID_TWIN[reading]):
        c = simulate_case(p)
        for k in TIMES:
            assert getattr(c, k) == pytest.approx(ref[k], abs=1e-9)
        assert c.enters_security_disk == (reading == "minimal")
        assert not c.matches


def test_matches_predicate_hand_made_cases():
    assert narrative_matches(0.33, 1.71, 1.93, False)
    assert narrative_matches(0.3499, 1.6901, 1.9499, False)  # just under 0.02 s off each
    assert not narrative_matches(0.3502, 1.71, 1.93, False)
    assert not narrative_matches(0.33, 1.7302, 1.93, False)
    assert not narrative_matches(0.33, 1.71, 1.9098, False)
    assert not narrative_matches(0.33, 1.71, 1.93, True)  # enters the security disk
    assert not narrative_matches(0.33, None, 1.93, False)
    assert not narrative_matches(None, 1.71, 1.93, False)
    assert narrative_matches(0.342, 0.881, 1.942, False, tol=1.0)
    assert not narrative_matches(0.342, 0.881, 1.942, False)  # the minimal reading


def test_grid_shape():
    grid = narrative_grid()
    assert GOAL_DISTANCES[0] == 3.0 and GOAL_DISTANCES[-1] == 9.0 and len(GOAL_DISTANCES) == 13
    assert len(grid) == 13 * 2 * 3 * 2 * 2 * 2 * 2 == len(set(grid))
    assert {p.distance_condition for p in grid} == {"uav"}


def test_study_shares_runs_between_equal_realisations():
    parts = [Partition(goal_reference="circle", goal_distance=4.5),
             Partition(goal_distance=7.5),  # the same goals: 3 + 4.5 m from the centre
             Partition(goal_distance=7.5, angle="arctan"),  # same mu in Scenario 1
             Partition(goal_distance=4.5)]
    ticks = []
    s = narrative_study(parts, progress=ticks.append)
    assert sum(ticks) == 4 and s.simulations == 2
    a, b, c, d = s.cases
    assert (a.t_zone1, a.min_clearance) == (b.t_zone1, b.min_clearance) == (
        c.t_zone1, c.min_clearance)
    direct = simulate_case(parts[1])
    assert direct.t_zone1 == pytest.approx(a.t_zone1, abs=1e-9)
    assert d.t_zone1 == pytest.approx(TODAY["corrected"][1], abs=5e-4)
    # the goals further out: the avoidance ends earlier
    assert a.t_zone1 < d.t_zone1
    assert s.closest(1)[0].deviation == min(x.deviation for x in s.cases)
    rec = a.as_dict()
    for k in ("goal_reference", "goal_distance", "cone", "rotation", "angle", "t_avoid",
              "t_zone1", "t_attract", "min_clearance", "enters_security_disk", "matches"):
        assert k in rec
    sens = s.sensitivity()
    assert {r["cone"] for r in sens} == {"tangent"}


def test_deviation():
    p = Partition()
    c = NarrativeCase(p, 0.34, 1.75, 1.94, 3.5, False, False, True, "target_reached")
    assert c.deviation == pytest.approx(0.04)
    assert NarrativeCase(p, 0.34, None, 1.94, 3.5, False, False, True, "x").deviation == float(
        "inf")


def test_cli_narrative_study(tmp_path, monkeypatch, capsys):
    small = (Partition(goal_reference="circle", goal_distance=5.0),
             Partition(goal_distance=4.5, cone="pc_printed", rotation="row"))
    monkeypatch.setattr(narrative, "narrative_grid", lambda: small)
    out, png = tmp_path / "n.json", tmp_path / "n.png"
    assert main(["narrative-study", "--json", str(out), "--plot", str(png), "--quiet"]) == 0
    rec = json.loads(out.read_text())
    assert len(rec["cases"]) == 2 and png.stat().st_size > 10_000
    assert [c["matches"] for c in rec["cases"]] == [c.matches for c in narrative_study(small).cases]
    assert rec["matching"] == [c for c in rec["cases"] if c["matches"]]
    assert rec["printed"] == paper.SCENARIO_1_NARRATIVE
    assert set(rec["presets"]) == {"literal", "corrected", "minimal"}
    assert "matching:" in capsys.readouterr().out


def test_claims_under_the_corrected_preset_equal_check_claims():
    # the default reading as a Partition must give exactly check-paper's statuses
    rows = narrative.claim_changes(Partition())  # unnamed: its own rows and label
    assert [r["claim_id"] for r in rows] == list(narrative.PARTITION_CLAIMS)
    assert not any(r["changed"] for r in rows)
