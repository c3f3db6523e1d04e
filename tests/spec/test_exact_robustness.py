"""Exact dense-time robustness against independent computations.

Expected values come from outside :mod:`mapof_hybrid.spec.exact`: the exact clearance of
:mod:`mapof_hybrid.sim.clearance` (a second bracketing code), the switching events of the
run (stay lengths read off ``mode_intervals``), and the discrete-time robustness on dense
samples of the same run (:mod:`mapof_hybrid.spec.discrete`), which must agree within
the sampling error and, for ``G``-type formulas, never lie below the exact value (the
exact infimum is below every sample).
"""

import math
from functools import cache

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mapof_hybrid import paper
from mapof_hybrid.errors import ParameterError
from mapof_hybrid.model.params import Mode
from mapof_hybrid.sim.clearance import trajectory_clearance
from mapof_hybrid.sim.exact import simulate
from mapof_hybrid.spec import (
    Always,
    And,
    Atom,
    Eventually,
    Implies,
    Not,
    Or,
    Prop,
    Until,
    arc_extremum,
    requirements,
    robustness,
    sampled_robustness,
    sampled_trace,
)

DT = 2e-3


@cache
def run(i):
    """Scenario 1 and five Scenario-2 starts (seeded), exact simulator."""
    if i == 0:
        return simulate(paper.SCENARIO_1, paper.GAINS, paper.GEOMETRY, paper.DWELL)
    rng = np.random.default_rng(i)
    start = (rng.uniform(-7.0, -3.0), rng.uniform(-7.0, 9.0))
    sc = paper.SCENARIO_2.with_start(start)
    return simulate(sc, paper.GAINS, paper.GEOMETRY, paper.DWELL, horizon=25.0)


@cache
def trace(i):
    return sampled_trace(run(i), DT)


@cache
def lipschitz(i, signal="vx"):
    """Twice the largest |ds/dt| of ``signal`` on the samples: speed for positions and
    distances, acceleration for velocities and speed, 1 for times."""
    tr = trace(i)
    if signal in ("t", "since_switch", "last_stay"):
        return 2.0
    if signal in ("vx", "vy", "speed"):
        acc = np.hypot(np.diff(tr.signal("vx")), np.diff(tr.signal("vy"))) / np.diff(tr.t)
        return 2.0 * float(np.max(acc))
    return 2.0 * float(np.max(tr.signal("speed")))


def _atoms(f):
    if isinstance(f, Atom):
        return [f.signal]
    kids = [getattr(f, k) for k in ("arg", "lhs", "rhs") if hasattr(f, k)]
    kids += list(getattr(f, "args", ()))
    return [a for k in kids for a in _atoms(k)]


def test_clearance_equals_the_exact_clearance():
    for i in range(4):
        c = trajectory_clearance(run(i))
        r = robustness("G (dist_obstacle >= 0.05)", run(i))
        assert r.exact and abs(r.value - (c.distance - 0.05)) <= 1e-12
        for j in range(len(c.per_obstacle)):
            rj = robustness(f"G (dist_obstacle[{j}] > 0)", run(i))
            assert abs(rj.value - c.per_obstacle[j]) <= 1e-12


def _stays(tr):
    return [(m, b - a) for m, a, b in tr.mode_intervals()]


def test_mode4_time_is_T_t_minus_the_longest_stay_in_mode_4():
    seen = False
    for i in range(1, 6):
        tr = run(i)
        m4 = [d for m, d in _stays(tr) if m is Mode.REPULSION]
        r = robustness(requirements()["mode4_time"].formula, tr)
        expect = paper.T_T - max(m4) if m4 else math.inf
        assert r.exact and (r.value == expect or abs(r.value - expect) <= 1e-12)
        seen |= bool(m4)
    assert seen


def test_dwell_T_D1_is_the_shortest_qualifying_stay_minus_T_D1():
    for i in range(6):
        tr = run(i)
        iv = tr.mode_intervals()
        stable = [int(m) <= 3 for m, _, _ in iv]
        cand = [iv[k][2] - iv[k][1] for k in range(1, len(iv) - 1)
                if stable[k] and stable[k + 1] and stable[k - 1]]
        expect = min(cand) - paper.DWELL.T_D1 * (1 - 1e-9) if cand else math.inf
        r = robustness(requirements()["dwell_T_D1"].formula, tr)
        assert r.value == pytest.approx(expect, abs=1e-12) if cand else r.value == math.inf


def test_reach_is_the_radius_minus_the_closest_approach_to_the_target():
    tr = run(0)
    ts = np.linspace(0, tr.t_end, 20001)
    d = np.hypot(*(tr.state(ts)[0] - np.asarray(tr.scenario.eta)).T)
    r = robustness("F[0, 60] (dist_target <= 0.1)", tr)
    assert r.exact and 0.0 <= r.value - (0.1 - d.min()) <= 1e-9 + 1e-6  # exact min below samples


def test_scenario1_narrative_matches_the_events():
    tr = run(0)
    first = tr.events[0].t
    r = robustness(requirements()["scenario1_narrative"].formula, tr)
    # avoidance entered at 0.33 +- 0.005 s is necessary for the narrative
    if not (0.325 <= first <= 0.335):
        assert r.value == -math.inf
    # each printed clause on its own, from the events
    assert robustness("G[0, 0.3] (mode == 1)", tr).value == (math.inf if first > 0.3 else -math.inf)
    assert robustness("G (mode != 4)", tr).value == math.inf  # only stable modes (Scenario 1)


def test_arc_extremum_against_dense_sampling():
    tr = run(1)
    for s in tr.segments[:6]:
        if s.t1 - s.t0 < 1e-6:
            continue
        ts = np.linspace(s.t0, s.t1, 4001)
        xi, v = s.state(ts)
        for kind, vals, kw in (
                ("speed", np.hypot(*v.T), {}),
                ("pos", xi[:, 1], {"axis": 1}),
                ("vel", v[:, 0], {"axis": 0}),
                ("dist", np.hypot(*(xi - np.asarray(tr.scenario.eta)).T),
                 {"point": np.asarray(tr.scenario.eta)})):
            lo, _ = arc_extremum(s.evaluator, kind, s.t0, s.t1, **kw)
            hi, _ = arc_extremum(s.evaluator, kind, s.t0, s.t1, maximum=True, **kw)
            assert lo <= vals.min() + 1e-9 and hi >= vals.max() - 1e-9
            step = (s.t1 - s.t0) / 4000
            assert vals.min() - lo <= lipschitz(1) * step and hi - vals.max() <= lipschitz(1) * step


def test_bad_input():
    with pytest.raises(ParameterError, match="t must lie"):
        robustness("x > 0", run(0), t=-1.0)
    with pytest.raises(ParameterError, match="obstacles"):
        robustness("G dist_obstacle[7] > 0", run(0))
    with pytest.raises(ParameterError, match="kind"):
        arc_extremum(run(0).segments[0].evaluator, "jerk", 0.0, 1.0)
    tr = simulate(paper.SCENARIO_1, paper.GAINS, paper.GEOMETRY, paper.DWELL, method="solve_ivp")
    with pytest.raises(ParameterError, match="exact simulator"):
        robustness("G x > 0", tr)


# -- random formulas on random runs: exact against dense samples -------------------
_quant = st.sampled_from([("dist_obstacle", 0.0, 12.0), ("dist_target", 0.0, 30.0),
                          ("speed", 0.0, 10.0), ("x", -5.0, 40.0), ("y", -6.0, 8.0),
                          ("vx", -3.0, 6.0), ("since_switch", 0.0, 5.0), ("t", 0.0, 10.0)])
_atom = st.builds(lambda s, u, op: Atom(s[0], None, op, round(s[1] + u * (s[2] - s[1]), 3)),
                  _quant, st.floats(0, 1), st.sampled_from(["<=", ">="]))
_prop = st.builds(Prop, st.sampled_from(["mode", "zone"]), st.sampled_from(["==", "!="]),
                  st.integers(1, 4))
# state formulas of the exact fragment (every temporal-free formula; an inf of a max
# of atoms is decided by branch and bound to 1e-9)
_state = st.one_of(
    _atom,
    st.builds(lambda a, b: And((a, b)), _atom, _atom),
    st.builds(lambda a, b: Or((a, b)), _atom, _atom),
    st.builds(lambda p, a, b: Implies(And((p, a)), b), _prop, _atom, _atom),
    st.builds(Implies, _prop, _atom),
    st.builds(lambda p, a: Or((p, a)), _prop, _atom),
    st.builds(lambda p, a, b: And((Implies(p, a), b)), _prop, _atom, _atom),
    st.builds(lambda a: Not(a), _atom))
_iv = st.tuples(st.floats(0, 4), st.floats(0, 6)).map(
    lambda p: (round(p[0], 3), round(p[0] + p[1], 3)))


def _check(f, i, sign):
    tr = run(i)
    ex = robustness(f, tr)
    ends = [getattr(f, "lo", 0.0), getattr(f, "hi", 0.0)]
    samp = sampled_robustness(f, sampled_trace(tr, DT, extra=ends) if ends[1] < math.inf
                              else trace(i))
    # the one approximation the generator can hit: sup of a min over several obstacles
    assert ex.exact or all("several obstacles" in a for a in ex.approximations)
    if math.isinf(ex.value) or math.isinf(samp):
        assert ex.value == samp
        return
    tol = max([lipschitz(i, a) for a in _atoms(f)] + [0.0]) * DT + 1e-9
    assert abs(ex.value - samp) <= tol, (str(f), ex.value, samp)
    if sign and ex.exact:  # G: exact inf below every sample; F: exact sup above every sample
        assert sign * (samp - ex.value) >= -1e-9, (str(f), ex.value, samp)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 5), _state, _iv)
def test_G_exact_never_above_the_samples(i, psi, iv):
    _check(Always(psi, *iv), i, 1)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 5), _state, _iv)
def test_F_exact_never_below_the_samples(i, psi, iv):
    # sup of not psi = -inf psi: the dual of the G fragment
    _check(Eventually(Not(psi), *iv), i, -1)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 5), st.one_of(_prop, _atom), st.one_of(_prop, _atom), _iv)
def test_until_agrees_with_the_samples(i, lhs, rhs, iv):
    if isinstance(lhs, Atom) and isinstance(rhs, Atom):
        lhs = Prop("mode", "!=", 4)  # both varying is the approximated case
    _check(Until(lhs, rhs, *iv), i, 0)


def test_unbounded_G_on_every_run():
    for i in range(6):
        _check(Always(Implies(Prop("mode", "==", 4), Atom("speed", None, "<=", 20.0))), i, 1)


def test_inf_of_a_max_by_branch_and_bound():
    # G (a -> b) with two varying atoms: a certified lower bound within 1e-9 of the inf;
    # the dense samples (every 0.1 ms on the few cells) bracket it from above
    f = "G[0, 4] (dist_target <= 40 -> speed <= 3)"
    r = robustness(f, run(1))
    assert r.exact
    fine = sampled_robustness(f, sampled_trace(run(1), 1e-4, extra=[4.0]))
    assert r.value <= fine + 1e-9 and fine - r.value <= lipschitz(1, "speed") * 1e-4


def test_approximations_are_reported():
    r = robustness("G[0, 2] F[0, 1] speed >= 2", run(1))
    assert not r.exact and "nested" in r.approximations[0]
    samp = sampled_robustness("G[0, 2] F[0, 1] speed >= 2", trace(1))
    assert abs(r.value - samp) <= lipschitz(1) * 0.01
