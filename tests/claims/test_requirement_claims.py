"""Behavioural claims decided by STL requirements: counterexamples replay, no falsifier
alone says 'reproduced', the Scenario 1 narrative follows the run's own events."""

import math

from mapof_hybrid import paper
from mapof_hybrid.claims import Status, check_claims
from mapof_hybrid.model.params import Mode, Scenario
from mapof_hybrid.sim.exact import simulate


def _replay(rec):
    sc = Scenario(start=rec["start"], target=rec["target"], obstacles=rec["obstacles"],
                  start_velocity=rec["start_velocity"], name=rec["name"])
    return simulate(sc, paper.GAINS, paper.GEOMETRY, paper.DWELL)


def test_T_t_bounded_has_a_concrete_run_beyond_T_t():
    (c,) = check_claims(["T_t_bounded"])
    v = c.recomputed["requirement"]
    assert c.status is Status.NOT_REPRODUCED and v["violated"]
    tr = _replay(v["counterexample"])
    m4 = max(b - a for m, a, b in tr.mode_intervals() if m is Mode.REPULSION)
    assert m4 > paper.T_T  # Eq. (25)-(26): an activation longer than 0.5 s
    assert abs(v["robustness"] - (paper.T_T - m4)) <= 1e-12
    assert "theory" in c.recomputed  # the closed-form argument is kept


def test_collision_counterexample_replays():
    (c,) = check_claims(["collision_avoidance"])
    v = c.recomputed["requirement"]
    if v["violated"]:
        assert c.status is Status.NOT_REPRODUCED
        d = min(d for d, _ in _replay(v["counterexample"]).min_distance)
        assert abs((d - paper.MU_MIN) - v["robustness"]) <= 1e-9
    else:
        assert c.status is Status.AMBIGUOUS


def test_no_falsifier_alone_reproduces():
    (dw,) = check_claims(["dwell_held"])
    assert dw.status in (Status.AMBIGUOUS, Status.NOT_REPRODUCED)
    if dw.status is Status.AMBIGUOUS:
        assert "no violation" in dw.explanation and "within budget" in dw.explanation
    (r,) = check_claims(["scenario2_all_reach"])
    if r.status is Status.REPRODUCED:  # only with the eight starts evaluated as well
        assert all(rho >= 0 for rho in r.recomputed["eight_starts_robustness"])
        assert not r.recomputed["requirement"]["violated"]


def test_scenario1_narrative_follows_the_events():
    (c,) = check_claims(["scenario1_narrative"])
    tr = simulate(paper.SCENARIO_1, paper.GAINS, paper.GEOMETRY, paper.DWELL)
    t_avoid = tr.events[0].t
    ok = abs(t_avoid - 0.33) <= 0.005
    # avoidance entered within 0.33 +- 0.005 s is necessary for the narrative (Section V-A)
    if not ok:
        assert c.status is Status.NOT_REPRODUCED
        assert c.recomputed["robustness"] == str(-math.inf)
