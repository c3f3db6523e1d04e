"""reach.proposal: runs that propose a branch's sequence.

Independent reference: the exact run itself. A run continued from its own state at a
switch (the new mode's dwell clock started there) must repeat the rest of that run.
"""

import numpy as np
import pytest

from mapof_hybrid.model import paper
from mapof_hybrid.model.geometry import Reading
from mapof_hybrid.model.supervisor import Rules
from mapof_hybrid.reach.proposal import Sim, continued, sampled
from mapof_hybrid.sim import simulate

P = (paper.GAINS, paper.GEOMETRY, paper.DWELL)


def _sim(sc, rules):
    return Sim(sc, *P, Rules(rules), Reading.CORRECTED, 60.0, 0.05, 0.05)


@pytest.mark.parametrize("rules", ["corollary", "theorem", "prompt"])
def test_a_run_continued_from_its_first_switch_repeats_itself(rules):
    sc = paper.SCENARIO_2.with_start((-5.0, 2.0))
    tr = simulate(sc, *P, rules=rules)
    e = tr.events[0]
    assert int(e.from_mode) == 1  # the clock of the new mode starts at this switch
    xi, v = (a[0] for a in next(s for s in tr.segments if s.t0 <= e.t <= s.t1).state(
        np.array([e.t])))
    got = continued(_sim(sc, rules), tr, 0, np.concatenate([xi, v]), e.t, 1,
                    (int(e.to_mode), int(e.obstacle)))
    assert got is not None
    assert [(int(a.to_mode), a.obstacle) for a in got.events] == [
        (int(a.to_mode), a.obstacle) for a in tr.events]
    assert np.allclose([a.t for a in got.events], [a.t for a in tr.events], atol=1e-4)
    # its segments give the run's states after the switch
    t = 0.5 * (tr.events[0].t + tr.events[1].t)
    seg = next(s for s in got.segments if s.t0 <= t <= s.t1)
    ref = next(s for s in tr.segments if s.t0 <= t <= s.t1)
    assert np.allclose(seg.state(np.array([t]))[0], ref.state(np.array([t]))[0], atol=1e-3)


def test_a_continued_run_in_another_mode_is_refused():
    sc = paper.SCENARIO_2.with_start((-5.0, 2.0))
    tr = simulate(sc, *P, rules="corollary")
    e = tr.events[0]
    xi, v = (a[0] for a in tr.segments[0].state(np.array([e.t])))
    other = 3 if int(e.to_mode) == 2 else 2
    assert continued(_sim(sc, "corollary"), tr, 0, np.concatenate([xi, v]), e.t, 1,
                     (other, int(e.obstacle))) is None


def test_sampled_finds_the_start_that_takes_a_branch():
    sc = paper.SCENARIO_2
    a, b = (-5.0, 5.0, 0.0, 0.0), (-5.0, 5.3, 0.0, 0.0)  # two sides of a wedge line
    ta = simulate(sc.with_start(a[:2]), *P, rules="corollary")
    tb = simulate(sc.with_start(b[:2]), *P, rules="corollary")
    ka = (int(ta.events[0].to_mode), ta.events[0].obstacle)
    kb = (int(tb.events[0].to_mode), tb.events[0].obstacle)
    assert ka != kb
    got = sampled(_sim(sc, "corollary"), ta, 0, kb, [[np.array(a)], [np.array(b)]])
    assert got is not None and (int(got.events[0].to_mode), got.events[0].obstacle) == kb
    assert sampled(_sim(sc, "corollary"), ta, 0, (4, 7), [[np.array(a)]]) is None


def test_a_kept_mode_is_not_proposed_by_a_run_switching_before_the_window_closes():
    sc = paper.SCENARIO_2
    tr = simulate(sc.with_start((-5.0, -6.0)), *P, rules="prompt")
    other = (-6.5, -6.0, 0.0, 0.0)
    tb = simulate(sc.with_start(other[:2]), *P, rules="prompt")
    t_b = tb.events[0].t
    assert abs(t_b - tr.events[0].t) > 2e-2  # not the proposing run's own switch
    sim = _sim(sc, "prompt")
    got = sampled(sim, tr, 0, None, [[np.array(other)]], not_before=t_b - 1e-3)
    assert got is not None and got.events[0].t == pytest.approx(t_b, abs=1e-6)
    assert sampled(sim, tr, 0, None, [[np.array(other)]], not_before=t_b + 1e-3) is None


def test_a_run_continued_in_a_kept_avoidance_mode_keeps_its_obstacle():
    # a kept mode 2 or 3 was entered for an obstacle (switch i - 1): the continued run
    # must be accepted when it goes on in that mode for that obstacle (it was refused,
    # compared with obstacle -1, so a kept avoidance mode was never proposed this way)
    sc = paper.SCENARIO_2.with_start((-5.0, 2.0))
    tr = simulate(sc, *P, rules="corollary")
    e0, e1 = tr.events[0], tr.events[1]
    assert int(e0.to_mode) in (2, 3) and e0.obstacle >= 0
    t = e0.t + 0.25 * (e1.t - e0.t)
    xi, v = (a[0] for a in next(s for s in tr.segments if s.t0 <= t <= s.t1).state(
        np.array([t])))
    got = continued(_sim(sc, "corollary"), tr, 1, np.concatenate([xi, v]), t,
                    int(e0.to_mode), None)
    assert got is not None
    after = next(s for s in got.segments if s.t0 <= t + 1e-3 <= s.t1)
    assert (int(after.mode), after.obstacle) == (int(e0.to_mode), e0.obstacle)
