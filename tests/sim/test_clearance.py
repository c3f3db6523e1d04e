"""Exact clearance (mapof_hybrid.sim.clearance).

Expected values are independent of the code under test: the minimum of the squared
distance on the mpmath solution ``x* + expm(A t)(x0 - x*)`` at 30 digits (the 4x4
matrix exponential of Eq. 17, not the module's cosh/sinh closed form), found by
mpmath.findroot on its derivative from every local minimum of a dense grid; a
dense-sampled lower/upper check; and the sampled HybridTrajectory.min_distance of the
independent solve_ivp route.
"""

import math

import mpmath as mp
import numpy as np
import pytest

from mapof_hybrid import paper
from mapof_hybrid.errors import ParameterError
from mapof_hybrid.model.modes import closed_loop_modes, state_from_position
from mapof_hybrid.model.paper import GAINS
from mapof_hybrid.model.params import Gains, Scenario
from mapof_hybrid.sim.clearance import (
    DEFAULT_RADIUS,
    Clearance,
    arc_clearance,
    segment_clearance,
    trajectory_clearance,
)
from mapof_hybrid.sim.exact import simulate
from mapof_hybrid.sim.flow import Arc, mode_flow

ETA = np.array([18.0, -1.0])
ZETA = np.array([6.0, 0.0])
G1, G2 = np.array([6.3, -4.5]), np.array([5.7, 4.5])
COMPLEX = Gains(k_eta=10.0, k_zeta=20.0, k_d=2.0, k_g=3.0)
REPEATED = Gains(k_eta=3.77, k_zeta=20.0, k_d=2.0, k_g=1.0)


def _mp_min(gains, mode, xi0, v0, zeta, t0, t1, n=40, window=None):
    """Global min of ||xi - zeta|| on [t0, t1] (arc starting at t0) in mpmath.

    With ``window = (a, b)`` (times after t0), only the grid on that window is searched.
    """
    with mp.workdps(25):
        am = closed_loop_modes(gains, ETA, ZETA, G1, G2)[mode]
        A = mp.matrix(am.A.tolist())
        xe = mp.matrix(am.x_eq.tolist())
        x0 = mp.matrix(state_from_position(xi0, v0, ETA).tolist())

        def d2(tau):
            x = xe + mp.expm(A * tau) * (x0 - xe)
            return (ETA[0] - x[0] - zeta[0]) ** 2 + (ETA[1] - x[1] - zeta[1]) ** 2

        a, b = (0.0, t1 - t0) if window is None else window
        grid = [mp.mpf(a) + (mp.mpf(b) - a) * i / n for i in range(n + 1)]
        vals = [d2(t) for t in grid]
        cands = [(vals[0], grid[0]), (vals[-1], grid[-1])]
        for i in range(1, n):
            if vals[i] <= vals[i - 1] and vals[i] <= vals[i + 1]:
                tm = mp.findroot(lambda t: mp.diff(d2, t), (grid[i - 1], grid[i + 1]),
                                 solver="anderson")
                cands.append((d2(tm), tm))
        v, tm = min(cands)
        return float(mp.sqrt(v)), float(tm) + t0


CASES = {
    # (gains, mode, xi0, v0, zeta, t0, t1)
    "mode 1 past the obstacle": (GAINS, 1, (-5.0, 2.0), (0.0, 0.0), (6.0, 0.0), 0.0, 12.0),
    "mode 4 saddle, oblique entry": (GAINS, 4, (3.2, 1.5), (4.0, -1.0), (6.0, 0.0), 0.0, 2.0),
    "mode 4 near the stable manifold": (GAINS, 4, (3.0, 0.0), (13.6, 0.05), (6.0, 0.0),
                                        0.5, 2.5),
    "mode 2 grazing a point": (GAINS, 2, (-5.0, 2.0), (8.0, -1.0), (4.0, 0.6), 0.0, 3.0),
    "complex pair, several local minima": (COMPLEX, 1, (-5.0, 2.0), (0.0, 9.0),
                                           (18.3, -0.8), 0.0, 6.0),
    "repeated eigenvalue": (REPEATED, 3, (-2.0, -3.0), (1.0, 2.0), (6.0, 4.0), 0.0, 8.0),
    "minimum at the left end": (GAINS, 1, (7.0, 0.0), (3.0, 0.0), (6.0, 0.0), 0.0, 4.0),
}


@pytest.mark.parametrize("name", list(CASES))
def test_matches_mpmath_minimisation(name):
    gains, mode, xi0, v0, zeta, t0, t1 = CASES[name]
    xi0, v0, zeta = np.array(xi0), np.array(v0), np.array(zeta)
    flow = mode_flow(gains, mode, ETA, ZETA, G1, G2)
    d, t = arc_clearance(flow, t0, xi0, v0, t1, zeta)
    d_mp, t_mp = _mp_min(gains, mode, xi0, v0, zeta, t0, t1)
    assert abs(d - d_mp) < 1e-11 * (1.0 + d_mp)
    # the argmin is well defined unless the minimum is flat; compare where it is sharp
    assert abs(t - t_mp) < 1e-5


@pytest.mark.parametrize("name", list(CASES))
def test_dense_sampling_brackets_the_exact_minimum(name):
    """sampled min >= exact min >= sampled min - v_max dt / 2 (10^5 samples)."""
    gains, mode, xi0, v0, zeta, t0, t1 = CASES[name]
    arc = Arc(mode_flow(gains, mode, ETA, ZETA, G1, G2), t0, np.array(xi0), np.array(v0))
    d, _ = arc_clearance(arc.flow, t0, xi0, v0, t1, zeta)
    ts = np.linspace(t0, t1, 100_001)
    xi, v = arc.state(ts)
    dist = np.hypot(*(xi - np.array(zeta)).T)
    dt = ts[1] - ts[0]
    vmax = float(np.max(np.hypot(*v.T)))
    assert d <= dist.min() + 1e-12
    assert d >= dist.min() - vmax * dt / 2 - 1e-12


def test_tiny_dip_between_coarse_samples_is_found():
    """A minimum that a 0.02 s grid misses by far: a fast pass 1 mm from a point."""
    xi0, v0 = np.array([-5.0, 2.0]), np.array([8.0, -1.0])
    arc = Arc(mode_flow(GAINS, 2, ETA, ZETA, G1, G2), 0.0, xi0, v0)
    t_star = 0.737
    p, vv = arc.state(t_star)
    nrm = np.array([-vv[0, 1], vv[0, 0]]) / np.hypot(*vv[0])
    zeta = p[0] + 1e-3 * nrm
    d, t = arc_clearance(arc.flow, 0.0, xi0, v0, 3.0, zeta)
    d_mp, t_mp = _mp_min(GAINS, 2, xi0, v0, zeta, 0.0, 3.0, n=8, window=(0.73, 0.745))
    assert abs(d - d_mp) < 1e-12 and d < 1e-3 + 1e-6
    ts = np.linspace(0.0, 3.0, 301)  # a 0.01 s grid sees nothing closer than 5 mm
    assert np.min(np.hypot(*(arc.state(ts)[0] - zeta).T)) > 5e-3
    assert abs(t - t_mp) < 1e-9


def test_passing_through_the_point_gives_zero():
    xi0, v0 = np.array([0.0, 0.0]), np.array([2.0, 0.0])
    arc = Arc(mode_flow(GAINS, 2, ETA, ZETA, G1, G2), 0.0, xi0, v0)
    p, _ = arc.state(0.4)
    d, t = arc_clearance(arc.flow, 0.0, xi0, v0, 2.0, p[0])
    assert d < 1e-7 and abs(t - 0.4) < 1e-7


def _scenario2(start):
    return simulate(paper.SCENARIO_2.with_start(start), paper.GAINS, paper.GEOMETRY,
                    paper.DWELL)


@pytest.mark.parametrize("start", paper.SCENARIO_2_STARTS)
def test_agrees_with_dense_sampling_and_the_solve_ivp_route(start):
    tr = _scenario2(start)
    c = trajectory_clearance(tr)
    ts = np.linspace(0.0, tr.t_end, 200_001)
    xi, v = tr.state(ts)
    slack = float(np.max(np.hypot(*v.T))) * (ts[1] - ts[0]) / 2
    for j, zeta in enumerate(tr.scenario.zetas):
        sampled = float(np.min(np.hypot(*(xi - zeta).T)))
        assert sampled - slack - 1e-12 <= c.per_obstacle[j] <= sampled + 1e-12
    # DOP853 route with the sampled min_distance (5 ms grid + Brent): an upper bound on
    # the minimum of the same trajectory up to the integrator's 1e-12 tolerance
    ivp = simulate(tr.scenario, paper.GAINS, paper.GEOMETRY, paper.DWELL, method="solve_ivp")
    for j, (d_ivp, _) in enumerate(ivp.min_distance):
        assert c.per_obstacle[j] <= d_ivp + 1e-8
        assert c.per_obstacle[j] >= d_ivp - 1e-3
    assert tr.min_distance == tuple(zip(c.per_obstacle, c.times, strict=True))
    assert c.distance == min(c.per_obstacle)
    assert c.per_obstacle[c.obstacle] == c.distance
    assert c.times[c.obstacle] == c.time


def test_sampled_min_distance_missed_a_minimum_next_to_a_segment_end():
    """Start (-5, 4): the 5 ms sampled minimum (still used for solve_ivp runs) reports
    3.50804 m at a segment end; the exact minimum 1.8 ms later is 0.39 mm closer."""
    tr = _scenario2((-5.0, 4.0))
    ivp = simulate(tr.scenario, paper.GAINS, paper.GEOMETRY, paper.DWELL, method="solve_ivp")
    d, t = trajectory_clearance(tr).per_obstacle[0], trajectory_clearance(tr).times[0]
    assert ivp.min_distance[0][0] - d > 3e-4
    # the exact minimum is a real point of the solve_ivp trajectory too
    zeta = tr.scenario.zetas[0]
    assert abs(float(np.hypot(*(ivp.state(t)[0][0] - zeta))) - d) < 1e-9


def test_scenario2_near_collision_start():
    """Start (-5, 0): the paper's Scenario 2 run passes about 4.3 cm from obstacle 1."""
    c = trajectory_clearance(_scenario2((-5.0, 0.0)))
    assert c.obstacle == 1
    assert 0.04 < c.distance < 0.045
    assert c.robustness() == pytest.approx(c.distance - DEFAULT_RADIUS)
    assert c.robustness() < 0 and c.robustness(0.04) > 0
    assert DEFAULT_RADIUS == paper.MU_MIN


def test_segment_clearance_is_min_over_the_segment():
    tr = simulate(paper.SCENARIO_1, paper.GAINS, paper.GEOMETRY, paper.DWELL)
    per = [segment_clearance(s, tr.scenario.zetas[0]) for s in tr.segments]
    c = trajectory_clearance(tr)
    assert c.distance == min(d for d, _ in per)
    for s, (d, t) in zip(tr.segments, per, strict=True):
        assert s.t0 <= t <= s.t1
        xi, _ = s.state(np.array([s.t0, s.t1]))
        assert d <= float(np.min(np.hypot(*(xi - tr.scenario.zetas[0]).T))) + 1e-15


def test_no_obstacles():
    sc = Scenario(start=(0.0, 0.0), target=(5.0, 0.0), obstacles=())
    tr = simulate(sc, paper.GAINS, paper.GEOMETRY, paper.DWELL)
    c = trajectory_clearance(tr)
    assert c == Clearance((), (), math.inf, -1, 0.0)
    assert c.robustness() == math.inf


def test_rejects_solve_ivp_segments_and_bad_input():
    tr = simulate(paper.SCENARIO_1, paper.GAINS, paper.GEOMETRY, paper.DWELL,
                  method="solve_ivp")
    with pytest.raises(ParameterError, match="method='exact'"):
        segment_clearance(tr.segments[0], (6.0, 0.0))
    with pytest.raises(ParameterError, match="method='exact'"):
        trajectory_clearance(tr)
    flow = mode_flow(GAINS, 1, ETA)
    with pytest.raises(ParameterError, match="zeta"):
        arc_clearance(flow, 0.0, (0, 0), (0, 0), 1.0, (np.nan, 0.0))
    with pytest.raises(ParameterError, match="t0 <= t1"):
        arc_clearance(flow, 1.0, (0, 0), (0, 0), 0.0, (1.0, 0.0))
    with pytest.raises(ParameterError, match="radius"):
        Clearance((1.0,), (0.0,), 1.0, 0, 0.0).robustness(-1.0)
