"""collision_avoidance (Section V): the verdict and counterexample come from the falsifier;
the counterexample is re-simulated here through the public simulator."""

from mapof_hybrid import paper
from mapof_hybrid.claims.registry import Status, check_claims
from mapof_hybrid.model.params import Scenario
from mapof_hybrid.sim.clearance import trajectory_clearance
from mapof_hybrid.sim.exact import simulate


def test_collision_avoidance_claim():
    (c,) = check_claims(["collision_avoidance"])
    assert c.equation == "Section V"
    rec = c.recomputed
    if c.status is Status.NOT_REPRODUCED:
        ce = rec["counterexample"]
        sc = Scenario(start=ce["start"], target=ce["target"], obstacles=ce["obstacles"],
                      start_velocity=ce["start_velocity"])
        d = trajectory_clearance(simulate(sc, paper.GAINS, paper.GEOMETRY, paper.DWELL))
        assert d.distance < paper.MU_MIN
        assert abs(d.distance - rec["best_clearance"]) <= 1e-9
        assert rec["first_violation"] >= 1
    else:
        assert c.status is Status.AMBIGUOUS and rec["counterexample"] is None
        assert rec["best_clearance"] >= paper.MU_MIN
