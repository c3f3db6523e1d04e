"""The PROMPT remedy: its supervisor rule, its effect and its cost."""

import pytest

from mapof_hybrid import paper
from mapof_hybrid.errors import ParameterError
from mapof_hybrid.model.params import Mode
from mapof_hybrid.model.supervisor import Rules, SupervisorState, required_dwell
from mapof_hybrid.safety.evaluate import SimSettings, evaluate_scenarios
from mapof_hybrid.safety.remedy import compare_remedy, paper_scenarios
from mapof_hybrid.safety.space import preset_space

D = paper.DWELL


def test_prompt_rule():
    s1 = SupervisorState(Mode.ATTRACTION, 0.0, switches=1)
    for tgt in (Mode.AVOID_1, Mode.AVOID_2, Mode.REPULSION):
        assert required_dwell(s1, tgt, D, Rules.PROMPT) == 0.0
        assert required_dwell(s1, tgt, D, Rules.THEOREM) == D.T_D1
    s2 = SupervisorState(Mode.AVOID_1, 0.0, switches=1)
    assert required_dwell(s2, Mode.ATTRACTION, D, Rules.PROMPT) == D.T_D1
    s3 = SupervisorState(Mode.AVOID_2, 0.0, from_repulsion=True, switches=2)
    assert required_dwell(s3, Mode.ATTRACTION, D, Rules.PROMPT) == D.T_D2
    assert required_dwell(s3, Mode.REPULSION, D, Rules.PROMPT) == 0.0


def test_prompt_removes_the_known_near_collision():
    sc = paper.SCENARIO_2.with_start((-5.0, 0.0))
    base, rem = (evaluate_scenarios([sc], SimSettings(rules=r))[0]
                 for r in ("corollary", "prompt"))
    assert base.clearance < 0.05 < rem.clearance
    assert rem.time_to_target is not None


def test_compare_remedy_small():
    c = compare_remedy("prompt", [preset_space("scenario2")], optimizer="random", budget=2,
                       seed=0)
    assert len(c.paper_runs) == len(paper_scenarios()) == 9
    assert [r.scenario for r in c.layout_runs] == [x.scenario for x in c.baseline[0].best]
    # the baseline column is the paper's run, recomputed independently here
    o = evaluate_scenarios([paper.SCENARIO_1], SimSettings())[0]
    assert c.paper_runs[0].clearance == o.clearance
    assert c.paper_runs[0].time_to_target == o.time_to_target
    d = c.as_dict()
    assert d["spaces"][0]["budget"] == 2 and d["name"] == "prompt"


def test_unknown_remedy():
    with pytest.raises(ParameterError, match="unknown remedy"):
        compare_remedy("bigger_r_m", [preset_space("scenario2")])
    with pytest.raises(ParameterError, match="at least one"):
        compare_remedy("prompt", [])


def test_gain_limited_equates_the_closed_forms():
    from mapof_hybrid.bounds.dwell import (
        mode1_max_speed_from_rest,
        radial_speed_for_min_distance,
    )
    from mapof_hybrid.safety.remedy import gain_limited

    sp = preset_space("scenario2")
    st = gain_limited(sp)
    # farthest corner of the start box (-7, -7) from the target (40, 2)
    D = ((40.0 + 7.0) ** 2 + (2.0 + 7.0) ** 2) ** 0.5
    assert st.gains.k_eta < paper.GAINS.k_eta
    assert mode1_max_speed_from_rest(st.gains, D) == pytest.approx(
        radial_speed_for_min_distance(paper.GAINS, 3.0, 0.05), rel=1e-9)
    assert st.gains.k_d == paper.GAINS.k_d and st.rules is Rules.COROLLARY


def test_certify_remedy_on_a_counterexample_box():
    from mapof_hybrid.safety.remedy import certify_remedy
    from mapof_hybrid.sim.clearance import trajectory_clearance
    from mapof_hybrid.sim.exact import simulate

    # a small box around a counterexample of the falsifier (docs/safety.md)
    box = (-4.79, -4.69, 0.86, 0.96)
    base, rem = certify_remedy("prompt", paper.SCENARIO_2, box, max_boxes=1)
    assert base.verdict == "violated"
    ce = base.counterexample
    assert box[0] <= ce.start[0] <= box[1] and box[2] <= ce.start[1] <= box[3]
    tr = simulate(ce, paper.GAINS, paper.GEOMETRY, paper.DWELL)
    assert trajectory_clearance(tr).distance < 0.05
    assert rem.verdict in ("proved", "unknown")
    assert rem.sampled_min > 0.05
