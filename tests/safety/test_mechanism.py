"""Mechanism records, checked against the switching events and the closed-form passage."""

import pytest

from mapof_hybrid import Mode, paper
from mapof_hybrid.bounds.dwell import radial_speed_for_min_distance
from mapof_hybrid.model.geometry import Zone
from mapof_hybrid.safety.evaluate import SimSettings
from mapof_hybrid.safety.mechanism import explain_trajectory

NEAR = paper.SCENARIO_2.with_start((-5.0, 0.0))  # docs/scenarios.md: 0.043 m


@pytest.fixture(scope="module")
def corollary():
    tr = SimSettings().simulate(NEAR)
    return tr, explain_trajectory(tr)


def test_t_d1_hold_after_the_t_d2_release(corollary):
    tr, m = corollary
    assert m.violated and m.obstacle == 1
    # the switch that starts the hold: mode 3 -> 1, the release after T_D2
    release = next(e for e in tr.events if e.from_mode is Mode.AVOID_2
                   and e.to_mode is Mode.ATTRACTION and e.obstacle == 0)
    assert m.hold == "T_D1"
    assert m.hold_from == release.t
    assert m.hold_until == pytest.approx(release.t + paper.DWELL.T_D1, abs=1e-12)
    assert m.request_zone is Zone.AVOID_1 and release.t < m.request_time < m.hold_until


def test_entry_speed_and_the_closed_form_passage(corollary):
    tr, m = corollary
    # COROLLARY: mode 4 at once on entry, and nothing else acts until the minimum, so
    # the closed-form mode-4 passage from the entry state must give the same distance
    to4 = next(e for e in tr.events if e.to_mode is Mode.REPULSION and e.obstacle == 1)
    assert m.entry_time == to4.t and m.mode4_delay == 0.0
    assert m.mode_at_entry is Mode.REPULSION
    assert m.mode4_prediction == pytest.approx(m.clearance, abs=1e-6)
    assert m.entry_radial_speed > radial_speed_for_min_distance(paper.GAINS, 3.0, 0.05)
    assert m.entry_radial_speed > m.critical_radial_speed
    assert m.time_in_mode4 > m.T_t == paper.T_T
    assert "T_D1" in m.explanation and "VIOLATION" in m.explanation


def test_theorem_rules_keep_mode_4_off():
    tr = SimSettings(rules="theorem").simulate(NEAR)
    m = explain_trajectory(tr)
    assert m.violated and m.hold == "T_D1"
    assert m.mode4_delay is None and m.time_in_mode4 == 0.0
    assert m.mode_at_entry is not Mode.REPULSION


def test_safe_run():
    tr = SimSettings().simulate(paper.SCENARIO_1)
    m = explain_trajectory(tr)
    assert not m.violated and m.explanation.startswith("ok")
    assert m.as_dict()["obstacle"] == 0


def test_attraction_released_by_t_d2_at_rest(corollary):
    tr, m = corollary
    # mode 1 starts when T_D2 releases mode 3 (entered from mode 4 at obstacle 0)
    back = next(e for e in tr.events if e.from_mode is Mode.REPULSION and e.obstacle == 0)
    assert m.attraction_start == pytest.approx(back.t + paper.DWELL.T_D2, abs=1e-9)
    xi, v = (a[0] for a in tr.state(m.attraction_start))
    assert m.attraction_speed == pytest.approx(float((v @ v) ** 0.5), abs=1e-12)
    assert m.attraction_distance > 30.0


def test_tiny_radius_critical_speed_is_the_stable_manifold_speed(corollary):
    from mapof_hybrid.bounds.dwell import critical_speed

    tr, _ = corollary
    m = explain_trajectory(tr, radius=5e-324)
    assert m.critical_radial_speed == pytest.approx(critical_speed(paper.GAINS, 3.0),
                                                    rel=1e-9)
