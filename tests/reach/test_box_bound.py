"""reach.box_bound against dense sampling of exact runs (the independent second algorithm).

Every number of a BoxBound is a promise about every start of the box: each sampled
start's exact clearance (:func:`mapof_hybrid.sim.clearance.trajectory_clearance` of
:func:`mapof_hybrid.sim.simulate`) must lie within ``[lower, upper]`` and, when
``reaches_target``, each sampled run must reach the target. Boxes: Scenario 1's start
box at the widths of issue 19, random boxes of the Scenario 2 start region under the
three rule sets, and constructed forks (a glancing entry into a detection disk, boxes
across the fork of Scenario 2's start (-5, 2)) where two switching sequences meet: there
the result must be undecided or still bracket the samples.
"""

from dataclasses import replace

import numpy as np
import pytest

from mapof_hybrid.errors import ParameterError
from mapof_hybrid.model import paper
from mapof_hybrid.reach import BoxBound, box_bound
from mapof_hybrid.sim import simulate
from mapof_hybrid.sim.clearance import trajectory_clearance

P = (paper.GAINS, paper.GEOMETRY, paper.DWELL)


def _sample(sc, lo, hi, rules, n, rng):
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    U = rng.uniform(size=(n, 4))
    U[:4, :2] = [[0, 0], [0, 1], [1, 0], [1, 1]]  # corners of the position box
    out = []
    for u in U:
        x = lo + (hi - lo) * u
        s2 = replace(sc, start=(x[0], x[1]), start_velocity=(x[2], x[3]))
        tr = simulate(s2, *P, rules=rules)
        seq = tuple((int(e.to_mode), int(e.obstacle)) for e in tr.events)
        out.append((trajectory_clearance(tr).distance, tr.reached_target, seq))
    return out


def _assert_sound(b: BoxBound, samples):
    cl = np.array([s[0] for s in samples])
    if b.clearance_lower_bound is not None:
        assert cl.min() >= b.clearance_lower_bound - 1e-12, (b, cl.min())
    if b.clearance_upper_bound is not None:
        assert cl.max() <= b.clearance_upper_bound + 1e-12, (b, cl.max())
    if b.reaches_target:
        assert all(s[1] for s in samples)


@pytest.mark.parametrize("w", [0.125, 0.25, 0.5])
def test_scenario1_boxes_are_certified_and_sound(w):
    lo, hi = (-5 - w / 2, 2 - w / 2, 0, 0), (-5 + w / 2, 2 + w / 2, 0, 0)
    b = box_bound(paper.SCENARIO_1, *P, lo, hi, rules="corollary")
    assert b.reaches_target and b.t_claim == np.inf and b.branches == 1
    # issue 19's bar: the 0.5 m box with a bound of at least 3.0 m
    assert b.clearance_lower_bound >= 3.0
    _assert_sound(b, _sample(paper.SCENARIO_1, lo, hi, "corollary", 24,
                             np.random.default_rng(int(w * 1000))))


def test_scenario1_box_with_velocities_is_sound():
    lo, hi = (-5.05, 1.95, -0.1, -0.1), (-4.95, 2.05, 0.1, 0.1)
    b = box_bound(paper.SCENARIO_1, *P, lo, hi, rules="theorem")
    _assert_sound(b, _sample(paper.SCENARIO_1, lo, hi, "theorem", 24,
                             np.random.default_rng(5)))
    assert b.clearance_lower_bound is not None


@pytest.mark.parametrize("rules", ["corollary", "theorem", "prompt"])
def test_random_scenario2_boxes_are_sound(rules):
    rng = np.random.default_rng({"corollary": 1, "theorem": 2, "prompt": 3}[rules])
    decided = 0
    for _ in range(8):
        c = rng.uniform([-7, -7], [-3, 9])
        w = rng.choice([0.02, 0.05, 0.125, 0.25])
        lo, hi = (c[0] - w / 2, c[1] - w / 2, 0, 0), (c[0] + w / 2, c[1] + w / 2, 0, 0)
        b = box_bound(paper.SCENARIO_2, *P, lo, hi, rules=rules)
        _assert_sound(b, _sample(paper.SCENARIO_2, lo, hi, rules, 10, rng))
        decided += b.clearance_lower_bound is not None
    assert decided >= 2  # the method decides boxes, not only refuses


@pytest.mark.parametrize("sc, rules, ys", [
    (paper.SCENARIO_1, "corollary", np.arange(2.0, 12.0, 0.25)),
    (paper.SCENARIO_1, "prompt", np.arange(2.0, 12.0, 0.25)),
    (paper.SCENARIO_1, "theorem", np.arange(-8.0, 2.0, 0.25)),
    (paper.SCENARIO_2, "corollary", np.arange(2.0, 9.0, 0.25)),
], ids=["s1-corollary", "s1-prompt", "s1-theorem", "s2-corollary"])
@pytest.mark.parametrize("w", [1e-6, 1e-3, 0.05])
def test_fork_boxes_are_never_proved_wrongly(sc, rules, ys, w, fork_y):
    y = fork_y(sc, -5.0, ys, rules)
    lo, hi = (-5.0, y - w / 2, 0, 0), (-5.0, y + w / 2, 0, 0)
    b = box_bound(sc, *P, lo, hi, rules=rules)
    s = _sample(sc, lo, hi, rules, 12, np.random.default_rng(11))
    assert len({x[2] for x in s}) > 1  # the box is a fork
    _assert_sound(b, s)
    assert (b.clearance_lower_bound is None and b.split_hint == 1) or b.branches > 1
    assert b.reason or b.branches > 1


@pytest.mark.parametrize("rules", ["corollary", "prompt", "theorem"])
def test_fork_boxes_of_scenario2_are_undecided_or_sound(rules):
    # around (-5, 2) of Scenario 2 the sequences differ across a 0.125 m box
    lo, hi = (-5.0625, 1.9375, 0, 0), (-4.9375, 2.0625, 0, 0)
    b = box_bound(paper.SCENARIO_2, *P, lo, hi, rules=rules)
    s = _sample(paper.SCENARIO_2, lo, hi, rules, 16, np.random.default_rng(2))
    _assert_sound(b, s)
    if len({x[2] for x in s}) > 1:
        assert b.clearance_lower_bound is None or b.branches > 1


def test_horizon_limits_the_claim():
    w = 0.1
    lo, hi = (-5 - w / 2, 2 - w / 2, 0, 0), (-5 + w / 2, 2 + w / 2, 0, 0)
    b = box_bound(paper.SCENARIO_1, *P, lo, hi, rules="corollary", horizon=3.0)
    assert not b.reaches_target
    assert b.t_claim <= 3.0


@pytest.mark.parametrize("kw, match", [
    (dict(lo=(0, 0, 0), hi=(1, 1, 0, 0)), "lo must be 4"),
    (dict(lo=(0, 0, 0, 0), hi=(1, np.nan, 0, 0)), "hi must be 4 finite"),
    (dict(lo=(1, 0, 0, 0), hi=(0, 1, 0, 0)), "exceeds"),
    (dict(radius=0.0), "radius"),
    (dict(horizon=-1.0), "horizon"),
    (dict(rules="sometimes"), "rules must be one of"),
])
def test_bad_input_raises_parameter_error(kw, match):
    args = dict(lo=(-5.1, 1.9, 0, 0), hi=(-4.9, 2.1, 0, 0), rules="corollary")
    args.update(kw)
    with pytest.raises(ParameterError, match=match):
        box_bound(paper.SCENARIO_1, *P, **args)


def test_centimetre_boxes_are_decided_and_sound():
    """A box a centimetre wide crosses each guard within a window of a few tenths of a
    millisecond; the step before the window must still end off the guard for its
    earliest crosser (the window's early pad). Without the pad 77 % of such boxes of the
    Scenario 2 region were undecided (at elapsed times right before their first switch);
    now the undecided ones are the grazing entries into r_m."""
    rng = np.random.default_rng(5)
    decided = 0
    for c in rng.uniform([-7, -7], [-3, 9], (12, 2)):
        lo, hi = (c[0] - 0.005, c[1] - 0.005, 0, 0), (c[0] + 0.005, c[1] + 0.005, 0, 0)
        b = box_bound(paper.SCENARIO_2, *P, lo, hi, rules="corollary")
        _assert_sound(b, _sample(paper.SCENARIO_2, lo, hi, "corollary", 6, rng))
        decided += b.clearance_lower_bound is not None
    assert decided >= 10
    # the box that showed it: first switch (1 -> 3) at t = 0.6673 s
    c = (-3.7799883050184793, 5.9270526357839)
    b = box_bound(paper.SCENARIO_2, *P, (c[0] - 0.005, c[1] - 0.005, 0, 0),
                  (c[0] + 0.005, c[1] + 0.005, 0, 0), rules="corollary")
    assert b.reaches_target and b.clearance_lower_bound > 2.0


@pytest.mark.parametrize("rules", ["corollary", "prompt"])
def test_a_fork_at_a_wedge_line_is_followed_both_ways(rules, fork_y):
    """Scenario 2, starts at rest at x = -5 around the y where the first avoidance mode
    flips (2 4 2 1 4 3 1 on one side, 3 4 3 1 on the other: the wedge line of obstacle 0
    at the r_d entry): a box across it is decided by following both sequences (each on
    the whole enclosure), and its bounds bracket every sampled start of both."""
    ys = np.arange(5.0, 5.3, 0.01)
    y = fork_y(paper.SCENARIO_2, -5.0, ys, rules)
    for w in (1e-3, 1e-2):
        lo, hi = (-5.0, y - w / 2, 0, 0), (-5.0, y + w / 2, 0, 0)
        b = box_bound(paper.SCENARIO_2, *P, lo, hi, rules=rules)
        s = _sample(paper.SCENARIO_2, lo, hi, rules, 16, np.random.default_rng(3))
        assert len({x[2] for x in s}) == 2
        assert b.branches == 2 and b.reaches_target and b.t_claim == np.inf
        _assert_sound(b, s)


def test_zone_after_an_exit_is_read_at_the_crossing_states():
    """Scenario 2 from (-7.0 .. -6.969, -0.6875 .. -0.672) at rest: a 40-90 ms visit to
    mode 4 at obstacle 2 (1 4 3 at t = 9.5 s), exit near a wedge line. Read over the
    whole exit window (all states before and after their own exit), the zone after it
    was 1 or 3 and no start takes 1; read at each start's own exit state it is 3. The box
    passes 8 cm from the obstacle: decided safe, and every sampled start agrees."""
    lo, hi = (-7.0, -0.6875, 0, 0), (-6.96875, -0.671875, 0, 0)
    b = box_bound(paper.SCENARIO_2, *P, lo, hi, rules="corollary")
    assert b.reaches_target and b.clearance_lower_bound > paper.MU_MIN
    s = _sample(paper.SCENARIO_2, lo, hi, "corollary", 24, np.random.default_rng(8))
    _assert_sound(b, s)
