"""reach.sensitivity against central differences of exact runs and against mpmath.

* Central differences (h = 1e-6) of the event times and event states of
  :func:`mapof_hybrid.sim.simulate` runs: Scenario 1 (an r_d entry, a wedge-line exit, the
  target stop), Scenario 2 from (-5, 6) (a bisector, r_m entry and exit of mode 4, a
  T_D2 dwell expiry, the target), PROMPT.
* mpmath at 40 digits: the first switch time of Scenario 1 (root of the r_d circle on the
  mode-1 flow written with ``mp.expm`` of the companion block, Eq. 17) and the state
  Jacobian at a fixed time after it (composition of two mode flows), differentiated with
  ``mp.diff``; independent of the closed forms and of the saltation formula.
"""

from dataclasses import replace

import mpmath as mp
import numpy as np
import pytest

from mapof_hybrid.errors import ParameterError
from mapof_hybrid.model import paper
from mapof_hybrid.reach import GrazingError, sensitivity
from mapof_hybrid.reach.events import linear_crossing
from mapof_hybrid.sim import simulate

P = (paper.GAINS, paper.GEOMETRY, paper.DWELL)


def _events(sc, rules, x):
    s2 = replace(sc, start=(x[0], x[1]), start_velocity=(x[2], x[3]))
    tr = simulate(s2, *P, rules=rules)
    ts = [e.t for e in tr.events] + [tr.t_end]
    st = []
    for t in ts:
        seg = [s for s in tr.segments if s.t0 <= t <= s.t1][-1]
        xi, v = seg.state(np.array([t]))
        st.append(np.concatenate([xi[0], v[0]]))
    return np.array(ts), np.array(st)


@pytest.mark.parametrize("sc, rules", [
    (paper.SCENARIO_1, "corollary"),
    (paper.SCENARIO_2.with_start((-5.0, 6.0)), "corollary"),
    (paper.SCENARIO_1.with_start((-5.0, 1.0)), "prompt"),
], ids=["s1", "s2-(-5,6)", "s1-prompt"])
def test_matches_central_differences(sc, rules):
    S = sensitivity(sc, *P, rules=rules)
    x0 = np.array([*sc.start, *sc.start_velocity], float)
    h = 1e-6
    cols_t, cols_x = [], []
    for j in range(4):
        e = np.zeros(4)
        e[j] = h
        tp, sp = _events(sc, rules, x0 + e)
        tm, sm = _events(sc, rules, x0 - e)
        assert len(tp) == len(tm) == len(S.events)
        cols_t.append((tp - tm) / (2 * h))
        cols_x.append((sp - sm) / (2 * h))
    dT = np.array(cols_t).T
    dX = np.array(cols_x).transpose(1, 2, 0)
    kinds = {ev.kind for ev in S.events}
    assert "crossing" in kinds and "target" in kinds
    for k, ev in enumerate(S.events):
        assert abs(ev.t - _events(sc, rules, x0)[0][k]) < 1e-9
        np.testing.assert_allclose(ev.dt_dx0, dT[k], atol=1e-7)
        np.testing.assert_allclose(ev.dx_dx0, dX[k], atol=1e-7 * max(1.0, np.abs(dX[k]).max()))


def test_expiry_inherits_the_clock_of_the_switch_that_started_it():
    S = sensitivity(paper.SCENARIO_2.with_start((-5.0, 6.0)), *P, rules="corollary")
    k = next(i for i, e in enumerate(S.events) if e.kind == "expiry")
    np.testing.assert_array_equal(S.events[k].dt_dx0, S.events[k - 1].dt_dx0)


def _mp_flow(s, kd, q, x, tau):
    B = mp.matrix([[0, 1], [-s, -kd]])
    E = mp.expm(B * tau)
    out = []
    for ax in range(2):
        e0, v0 = x[ax] - q[ax], x[2 + ax]
        out.append((E[0, 0] * e0 + E[0, 1] * v0 + q[ax], E[1, 0] * e0 + E[1, 1] * v0))
    return [out[0][0], out[1][0], out[0][1], out[1][1]]


def test_matches_mpmath_first_switch_and_state_jacobian():
    mp.mp.dps = 40
    sc = paper.SCENARIO_1
    S = sensitivity(sc, *P, rules="corollary")
    f1 = S._phases[0][1]
    f2 = S._phases[1][1]
    zeta = [mp.mpf(6), mp.mpf(0)]
    r_d = mp.mpf(8)
    t_star = 1.0

    def t1(x):
        def g(t):
            y = _mp_flow(f1.s, f1.k_d, f1.q, x, t)
            return (y[0] - zeta[0]) ** 2 + (y[1] - zeta[1]) ** 2 - r_d**2
        return mp.findroot(g, mp.mpf(S.events[0].t))

    def state(x, i):
        t = t1(x)
        y = _mp_flow(f1.s, f1.k_d, f1.q, x, t)
        return _mp_flow(f2.s, f2.k_d, f2.q, y, mp.mpf(t_star) - t)[i]

    x0 = [mp.mpf(-5), mp.mpf(2), mp.mpf(0), mp.mpf(0)]
    for j in range(4):
        def tj(u, j=j):
            x = list(x0)
            x[j] += u
            return t1(x)
        d = float(mp.diff(tj, 0))
        assert abs(d - S.events[0].dt_dx0[j]) < 1e-10 * max(1.0, abs(d))
    J = S.state_jacobian(t_star)
    for i in range(4):
        for j in range(4):
            def sij(u, i=i, j=j):
                x = list(x0)
                x[j] += u
                return state(x, i)
            d = float(mp.diff(sij, 0))
            assert abs(d - J[i, j]) < 1e-9 * max(1.0, abs(d)), (i, j, d, J[i, j])


def test_grazing_crossing_is_reported_not_differentiated():
    Phi, X = np.eye(4), np.eye(4)
    grad = np.array([1.0, 0.0, 0.0, 0.0])
    f = np.array([0.0, 2.0, 1.0, 0.0])  # tangent to the guard
    with pytest.raises(GrazingError, match="grazing"):
        linear_crossing(Phi, X, grad, f, 1e-6)


def test_bad_input():
    with pytest.raises(ParameterError, match="grazing_tol"):
        sensitivity(paper.SCENARIO_1, *P, rules="corollary", grazing_tol=0.0)
    with pytest.raises(ParameterError, match="rules"):
        sensitivity(paper.SCENARIO_1, *P, rules="never")
    S = sensitivity(paper.SCENARIO_1, *P, rules="corollary")
    with pytest.raises(ParameterError, match="t must lie"):
        S.state_jacobian(-1.0)
