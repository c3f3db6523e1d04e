"""The paper's scenarios and the narrative comparison (mapof_hybrid.sim.scenarios).

The detection time is checked against an independent mpmath root of
||xi(t) - zeta|| = r_d on the mode-1 closed form from rest (Eq. 13):
xi(t) = eta + (xi0 - eta)(l1 e^{l2 t} - l2 e^{l1 t})/(l1 - l2).
"""

import mpmath as mp
import pytest

from mapof_hybrid import paper
from mapof_hybrid.model.params import Mode
from mapof_hybrid.sim.scenarios import (
    chattering_study,
    dwell_binding,
    narrative_comparison,
    narrative_markdown,
    run_scenario1,
    run_scenario2,
    scenario1_facts,
    zeno_free,
)

IDS = {"scenario1_t_avoid", "scenario1_t_zone1", "scenario1_t_attract", "scenario1_stable_only",
       "scenario2_all_reach", "scenario2_all_avoid", "scenario2_eight_switches"}


def _t_detect_mp() -> float:
    g = paper.GAINS
    l1 = -g.k_d / 2 + mp.sqrt(g.k_d**2 / 4 - g.k_eta)
    l2 = -g.k_d / 2 - mp.sqrt(g.k_d**2 / 4 - g.k_eta)
    x0, eta, z = paper.SCENARIO_1.start, paper.SCENARIO_1.target, paper.SCENARIO_1.obstacles[0]

    def dist2(t):
        phi = (l1 * mp.exp(l2 * t) - l2 * mp.exp(l1 * t)) / (l1 - l2)
        return sum((eta[i] + (x0[i] - eta[i]) * phi - z[i]) ** 2 for i in range(2))

    return float(mp.findroot(lambda t: dist2(t) - paper.GEOMETRY.r_d**2, 0.3))


@pytest.mark.parametrize("reading", ["corrected", "literal"])
def test_detection_time_is_the_r_d_entry(reading):
    f = scenario1_facts(run_scenario1(reading=reading))
    assert f["t_detect"] == pytest.approx(_t_detect_mp(), abs=1e-10)


def test_scenario1_corrected_enters_avoidance_on_detection_and_stays_stable():
    f = scenario1_facts(run_scenario1(reading="corrected"))
    assert f["t_avoid"] == pytest.approx(_t_detect_mp(), abs=1e-10)
    assert f["stable_only"] and f["first_mode"] == Mode.AVOID_2


def test_scenario1_literal_has_no_avoidance_mode():
    """Literal Eq. (10): zones 2/3 empty when ||eta - zeta|| >= r_d; only modes 1 and 4."""
    tr = run_scenario1(reading="literal")
    assert set(tr.modes_visited) == {Mode.ATTRACTION, Mode.REPULSION}
    assert scenario1_facts(tr)["t_avoid"] is None


def test_narrative_rows_cover_every_claim_and_reading():
    rows = narrative_comparison()
    assert {r.claim_id for r in rows} == IDS
    assert len(rows) == len(IDS) * 6  # 3 readings x 2 rule sets
    assert {r.status for r in rows} <= {"match", "mismatch", "absent"}
    for r in rows:
        if r.claim_id.startswith("scenario1_t_") and r.simulated is not None:
            assert (r.status == "match") == (abs(r.simulated - r.paper) <= 0.005)
    md = narrative_markdown(rows)
    assert md.count("\n") == len(rows) + 1 and "scenario1_t_avoid" in md


def test_dwell_binding_detects_T_D2_hold():
    runs = run_scenario2(starts=((-5.0, -2.0),))
    tr = runs[0]
    held = [(p, c) for p, c in zip(tr.events, tr.events[1:], strict=False)
            if p.from_mode is Mode.REPULSION and c.to_mode is not Mode.REPULSION
            and abs(c.t - p.t - paper.DWELL.T_D2) < 1e-9]
    assert dwell_binding(tr, "T_D2") == bool(held)


def test_chattering_study_paper_scenarios_are_zeno_free():
    rows = chattering_study()
    assert len(rows) == 6 * 9  # 3 readings x 2 rule sets x (Scenario 1 + 8 starts)
    assert zeno_free(rows)
    for r in rows:
        if r.shortest_stay_mode4 is not None:
            assert r.shortest_stay_mode4 > 0.0
