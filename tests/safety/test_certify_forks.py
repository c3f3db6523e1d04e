"""Constructed forks: start boxes where two switching sequences meet (issue 19, part 1).

Each fork was built by bisecting a start parameter between two starts whose exact runs
(:func:`mapof_hybrid.sim.exact.simulate`) switch differently, then putting a box a few
micrometres wide (fixed start velocity) next to or around it. The independent check is
a dense sample of exact runs inside the box: the set of distinct switching sequences
(modes, active obstacles, and whether each switch is a dwell expiry) and the smallest
exact clearance. The tube's proof rests on every start following the centre's sequence,
so a box whose sample holds two sequences must never be "proved", and no proved box
may have a bound above its sampled minimum.

Before the repair (full margins in every switch window) the wedge-line and bisector
boxes below were "proved" although their samples hold two sequences (late crossers read
their zone while the tube checked only the r_m circles).
"""

import math
from dataclasses import replace

import numpy as np
import pytest

from mapof_hybrid import paper
from mapof_hybrid.errors import ParameterError
from mapof_hybrid.model.params import Mode
from mapof_hybrid.model.supervisor import Rules, SupervisorState, required_dwell
from mapof_hybrid.safety.certify import certify_start_set
from mapof_hybrid.safety.tube import hold_after, tube_certificate
from mapof_hybrid.sim.clearance import trajectory_clearance
from mapof_hybrid.sim.exact import simulate

G, GEO, DW = paper.GAINS, paper.GEOMETRY, paper.DWELL
S1, S2 = paper.SCENARIO_1, paper.SCENARIO_2
HW = 2e-6  # box half-width, m

# glancing entry into obstacle 0's detection disk next to its wedge axis (zones 2 | 3),
# start velocity 3 m/s along the disk's tangent (Scenario 1)
WEDGE = dict(sc=S1, c=(-2.0301711285089645, 0.5646695023295217),
             v=(0.2104358393774615, 2.9926103584505457), e=(0.078, 0.997))
# fast entry (20 m/s) where the active obstacle (0 | 1) is decided: one side passes
# 1.07 m from an obstacle, the other 2.91 m (Scenario 2)
BISECTOR = dict(sc=S2, c=(-1.5067214564880196, 2.9071692373686124),
                v=(9.087804678304135, 17.927961572052567), e=(0.932, -0.361))
# glancing entry into obstacle 0's detection disk at 14 m/s next to its wedge axis
# (Scenario 2): the centre goes round in mode 2 (2.22 m), a quarter of the box in
# mode 3 (0.73 m); before the repair "proved" with the bound 2.2209 m
WEDGE_S2 = dict(sc=S2, c=(-2.0064630148508362, -0.8360805701596524),
                v=(-1.4462667343248183, 13.960956719837842), e=(1.0, 0.0))
# the same kind at 14.6 m/s: "proved" at 2.0476 m before the repair, sampled 0.633 m
WEDGE_S2B = dict(sc=S2, c=(-2.025693727661397, -0.6250766918202268),
                 v=(2.764598393899771, 14.29534874427507), e=(1.0, 0.0))
# at rest, Scenario 1: the switch back to mode 1 is a dwell expiry on one side of the
# fork and a later zone crossing on the other
EXPIRY = dict(sc=S1, c=(-5.0, -3.0794311369550993), v=(0.0, 0.0), e=(0.0, 1.0))


def _signature(tr):
    out, prev = [], None
    for ev in tr.events:
        expiry = prev is not None and min(abs(ev.t - prev - DW.T_D1),
                                          abs(ev.t - prev - DW.T_D2)) < 1e-7
        out.append((int(ev.to_mode), int(ev.obstacle), expiry))
        prev = ev.t
    return tuple(out)


def _box(fork, offset):
    e = np.asarray(fork["e"], dtype=float)
    c = np.asarray(fork["c"]) + offset * HW * e / np.linalg.norm(e)
    return (c[0] - HW, c[0] + HW, c[1] - HW, c[1] + HW)


def _sample(sc, box, v, rules, n):
    """Distinct switching sequences and smallest exact clearance on an n x n grid."""
    seqs, dmin = set(), math.inf
    for x in np.linspace(box[0], box[1], n):
        for y in np.linspace(box[2], box[3], n):
            s = replace(sc, start=(float(x), float(y)), start_velocity=tuple(v))
            tr = simulate(s, G, GEO, DW, rules=rules)
            seqs.add(_signature(tr))
            dmin = min(dmin, trajectory_clearance(tr).distance)
    return seqs, dmin


def _certify(fork, box, rules, **kw):
    v = fork["v"]
    return certify_start_set(fork["sc"], G, GEO, DW, box, (v[0], v[0], v[1], v[1]),
                             rules=rules, **kw)


def _assert_sound(cert, seqs, dmin):
    if cert.verdict in ("proved", "proved_until"):
        assert len(seqs) == 1, f"proved a box holding {len(seqs)} switching sequences"
        assert cert.clearance_lower_bound <= dmin
    else:
        assert cert.verdict in ("unknown", "violated")


@pytest.mark.parametrize("rules", ["corollary", "prompt"])
def test_wedge_fork_box_is_never_proved(rules):
    box = _box(WEDGE, -1.5)  # "proved" before the repair (COROLLARY)
    seqs, dmin = _sample(WEDGE["sc"], box, WEDGE["v"], rules, 7)
    assert len(seqs) >= 2  # the construction: two sequences meet inside the box
    cert = _certify(WEDGE, box, rules, max_boxes=1, max_depth=0)
    _assert_sound(cert, seqs, dmin)
    assert cert.verdict == "unknown"


def test_wedge_fork_splitting_never_proves_the_fork():
    box = _box(WEDGE, -1.5)
    cert = _certify(WEDGE, box, "corollary", max_boxes=15, max_depth=4)
    assert cert.verdict != "proved"
    for leaf in cert.leaves:  # every proved leaf holds one sequence and keeps its bound
        if leaf.status == "proved":
            lo, hi = leaf.box.lo, leaf.box.hi
            seqs, dmin = _sample(S1, (lo[0], hi[0], lo[1], hi[1]), WEDGE["v"], "corollary", 3)
            assert len(seqs) == 1 and leaf.lower_bound <= dmin


@pytest.mark.parametrize("fork", [WEDGE_S2, WEDGE_S2B], ids=["14.0m/s", "14.6m/s"])
def test_wedge_fork_with_a_dangerous_branch_is_never_proved(fork):
    box = _box(fork, 0.0)
    seqs, dmin = _sample(fork["sc"], box, fork["v"], "corollary", 7)
    assert len(seqs) >= 2 and dmin < 0.8  # the mode-3 branch passes 0.63-0.73 m away
    cert = _certify(fork, box, "corollary", max_boxes=1, max_depth=0)
    _assert_sound(cert, seqs, dmin)
    assert cert.verdict == "unknown"
    cert = _certify(fork, box, "corollary", max_boxes=7, max_depth=2)
    _assert_sound(cert, seqs, dmin)


@pytest.mark.parametrize("offset", [0.4, 1.0])
def test_bisector_fork_box_is_never_proved(offset):
    box = _box(BISECTOR, offset)  # both "proved" (bound 1.073 m) before the repair
    seqs, dmin = _sample(BISECTOR["sc"], box, BISECTOR["v"], "corollary", 5)
    assert len(seqs) >= 2
    cert = _certify(BISECTOR, box, "corollary", max_boxes=1, max_depth=0)
    _assert_sound(cert, seqs, dmin)
    assert cert.verdict == "unknown"


@pytest.mark.parametrize("offset", [-0.5, 0.5])
def test_expiry_fork_box_is_never_proved(offset):
    box = _box(EXPIRY, offset)
    seqs, dmin = _sample(EXPIRY["sc"], box, EXPIRY["v"], "corollary", 5)
    assert len(seqs) >= 2
    cert = _certify(EXPIRY, box, "corollary", max_boxes=3, max_depth=1)
    _assert_sound(cert, seqs, dmin)


def test_boxes_on_one_side_of_a_fork_are_still_decided():
    # far enough from the wedge fork the box holds one sequence and is proved, with a
    # bound at or below its sampled minimum
    box = _box(WEDGE, -6.0)
    seqs, dmin = _sample(WEDGE["sc"], box, WEDGE["v"], "corollary", 3)
    cert = _certify(WEDGE, box, "corollary", max_boxes=8)
    _assert_sound(cert, seqs, dmin)
    assert cert.verdict == "proved" and len(seqs) == 1


def test_prompt_box_bound_holds_against_sampling():
    """Under PROMPT mode 1 is not held: the box is proved only with every margin."""
    box = (-5.002, -4.998, 1.998, 2.002)
    cert = certify_start_set(S1, G, GEO, DW, box, rules="prompt", max_boxes=16)
    seqs, dmin = _sample(S1, box, (0.0, 0.0), "prompt", 4)
    _assert_sound(cert, seqs, dmin)


# -- which modes are held: the tube's table against the supervisor's state machine ------

@pytest.mark.parametrize("rules", list(Rules))
@pytest.mark.parametrize("before", [1, 2, 3, 4])
@pytest.mark.parametrize("after", [1, 2, 3, 4])
def test_hold_after_matches_the_supervisor(rules, before, after):
    if before == after:
        return
    state = SupervisorState(Mode(after), 0.0, from_repulsion=before == 4, switches=1)
    # the hold the tube assumes is the dwell before the next stable-to-stable switch
    stable = [m for m in (1, 2, 3) if m != after]
    waits = {required_dwell(state, m, DW, rules) for m in stable}
    hold = hold_after(rules, DW, before, after)
    if hold is None:
        assert waits == {0.0}
    else:
        assert waits == {hold}


def test_tube_rules_must_agree_with_the_centre_run():
    tr = simulate(S1, G, GEO, DW, rules="prompt")
    with pytest.raises(ParameterError, match="disagree"):
        tube_certificate(tr, 1e-3, 0.0, rules="corollary")
    assert tube_certificate(tr, 1e-3, 0.0).t_claim == tube_certificate(
        tr, 1e-3, 0.0, rules="prompt").t_claim
    with pytest.raises(ParameterError, match="rho0"):
        tube_certificate(tr, -1.0, 0.0)


# -- issue 21 item 2: the target inside the box; starts inside a security disk ---------

def test_box_at_the_target_is_proved_with_the_closed_form_bound():
    # the run stops at once; every start stays at the target: clearance ||eta - zeta||
    cert = certify_start_set(S1, G, GEO, DW, (18.0, 18.0, -1.0, -1.0))
    assert cert.verdict == "proved"
    assert cert.clearance_lower_bound == pytest.approx(math.hypot(12.0, 1.0), abs=1e-6)
    assert cert.clearance_lower_bound <= math.hypot(12.0, 1.0)


def test_box_containing_the_target_is_proved_and_unbroken():
    box = (17.5, 18.5, -1.5, -0.5)
    cert = certify_start_set(S1, G, GEO, DW, box)
    assert cert.verdict == "proved"
    # mode-1 energy at rest: every start stays within |xi0 - eta| <= sqrt(0.5) of eta
    assert cert.clearance_lower_bound == pytest.approx(math.hypot(12, 1) - math.sqrt(0.5),
                                                       abs=1e-6)
    _, dmin = _sample(S1, box, (0.0, 0.0), "corollary", 3)
    assert cert.clearance_lower_bound <= dmin


def test_box_inside_a_security_disk_is_refused():
    with pytest.raises(ParameterError, match="Section II"):
        certify_start_set(S1, G, GEO, DW, (5.0, 7.0, -1.0, 1.0))


def test_box_mostly_inside_a_security_disk_says_why_it_is_unknown():
    cert = certify_start_set(S1, G, GEO, DW, (2.5, 8.5, -1.0, 1.0), max_boxes=12)
    assert cert.verdict == "unknown"
    assert "security disk" in cert.reason and "Section II" in cert.reason
    assert any("security disk" in b.reason for b in cert.leaves)
    assert cert.as_dict()["reason"] == cert.reason


# -- the command line: one line and exit 2 for a refused box; the horizon in the JSON ---

def _s1_file(tmp_path):
    import json

    p = tmp_path / "s1.json"
    p.write_text(json.dumps({"start": [-5, 2], "target": [18, -1], "obstacles": [[6, 0]]}))
    return str(p)


def test_cli_refuses_a_box_inside_a_security_disk(tmp_path, capsys):
    from mapof_hybrid.cli import main

    f = _s1_file(tmp_path)
    assert main(["safety", "certify", "--scenario", f, "--start-box", "5", "7", "-1", "1",
                 "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "Section II" in err[0]


def test_cli_target_box_and_horizon_json(tmp_path, capsys):
    import json

    from mapof_hybrid.cli import main

    f = _s1_file(tmp_path)
    assert main(["safety", "certify", "--scenario", f, "--start-box", "18", "18", "-1", "-1",
                 "--quiet"]) == 0
    assert "verdict proved:" in capsys.readouterr().out
    out = tmp_path / "h.json"
    assert main(["safety", "certify", "--scenario", f, "--start-box", "-5.005", "-4.995",
                 "1.995", "2.005", "--horizon", "2", "--json", str(out), "--quiet"]) == 0
    data = json.loads(out.read_text())
    assert data["verdict"] == "proved_until" and data["t_claim"] == pytest.approx(2.0)
    assert "proved_until" in capsys.readouterr().out
