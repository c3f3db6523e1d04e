"""Closed-form safety limits (mapof_hybrid.safety.limits).

Independent references: the explicit radial closed form of the mode-4 minimum distance
evaluated in mpmath (not the brentq inversion of mode4_passage), eigenvalues of A_4 from
numpy, the mode-1 speed sampled on the exact flow, and exact simulation (LITERAL
reading: zones 1 and 4 only) bisected on the start distance.
"""

import math

import mpmath as mp
import numpy as np
import pytest

from mapof_hybrid import paper
from mapof_hybrid.errors import ParameterError
from mapof_hybrid.model.modes import block_matrix
from mapof_hybrid.model.params import Gains, Mode, Scenario
from mapof_hybrid.safety.limits import (
    head_on_safe_distance,
    mode1_profile,
    passage_from_state,
    safety_limits,
)
from mapof_hybrid.sim.clearance import trajectory_clearance
from mapof_hybrid.sim.exact import simulate
from mapof_hybrid.sim.flow import Arc, mode_flow

G, GEO = paper.GAINS, paper.GEOMETRY
COMPLEX = Gains(k_eta=10.0, k_zeta=20.0, k_d=2.0, k_g=3.0)


def _radial_min_distance_mp(gains, r, v):
    """z_min(v) = (r + v/l+) [|l-| (l+ r + v) / (l+ (|l-| r - v))]^(-|l-|/(l+ - l-))."""
    with mp.workdps(30):
        h = mp.mpf(gains.k_d) / 2
        s = mp.sqrt(h * h + gains.k_zeta)
        lp, lm = -h + s, h + s  # l+ and |l-|
        r, v = mp.mpf(r), mp.mpf(v)
        return (r + v / lp) * (lm * (lp * r + v) / (lp * (lm * r - v))) ** (-lm / (lp + lm))


@pytest.mark.parametrize("gains", [G, COMPLEX], ids=["paper", "complex"])
@pytest.mark.parametrize("R", [0.05, 0.5, 2.0])
def test_critical_entry_speed_gives_the_clearance(gains, R):
    lim = safety_limits(gains, GEO, R)
    assert float(_radial_min_distance_mp(gains, GEO.r_m, lim.critical_entry_speed)) == (
        pytest.approx(R, rel=1e-9))
    assert lim.critical_entry_speed < lim.stable_manifold_speed
    # slower entries keep more clearance
    assert float(_radial_min_distance_mp(gains, GEO.r_m, 0.99 * lim.critical_entry_speed)) > R


def test_stable_manifold_speed_is_r_m_times_the_stable_eigenvalue():
    lam = np.linalg.eigvals(block_matrix(G, Mode.REPULSION)).real
    assert safety_limits(G, GEO).stable_manifold_speed == pytest.approx(
        GEO.r_m * abs(lam.min()), rel=1e-12)


@pytest.mark.parametrize("gains", [G, COMPLEX], ids=["paper", "complex"])
def test_mode1_peak_speed_ratio_against_the_exact_flow(gains):
    D = 17.0
    arc = Arc(mode_flow(gains, 1, [0.0, 0.0]), 0.0, np.array([-D, 0.0]), np.zeros(2))
    ts = np.linspace(0.0, 5.0, 200_001)
    speed = np.hypot(*arc.state(ts)[1].T)
    ratio = safety_limits(gains, GEO).mode1_peak_speed_ratio
    assert speed.max() / D == pytest.approx(ratio, rel=1e-8)
    g, h, t_peak = mode1_profile(gains)
    assert ts[np.argmax(speed)] == pytest.approx(t_peak, abs=1e-4)
    xi, _ = arc.state(np.array([0.3, 1.1]))
    assert np.allclose(-xi[:, 0] / D, [h(0.3), h(1.1)], rtol=1e-12)


def _head_on_clearance(gains, D, L):
    """Exact run from rest at (-D, 0) to eta = 0 through an obstacle at (-L, 0), LITERAL
    reading (mode 1 up to the security disk), stopped after the first mode-4 passage."""
    sc = Scenario(start=(-D, 0.0), target=(0.0, 0.0), obstacles=((-L, 0.0),))
    tr = simulate(sc, gains, GEO, paper.DWELL, reading="literal", horizon=10.0,
                  max_switches=2)
    assert [int(e.to_mode) for e in tr.events] == [4, 1]
    return trajectory_clearance(tr).distance


def _bisect_distance(gains, L, R, lo, hi):
    for _ in range(24):
        mid = 0.5 * (lo + hi)
        if _head_on_clearance(gains, mid, L) >= R:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def test_head_on_safe_distance_worst_placement_by_simulation_bisection():
    lim = safety_limits(G, GEO, 0.05)
    D = lim.head_on_safe_distance
    _, h, t_peak = mode1_profile(G)
    L = D * h(t_peak) - GEO.r_m  # obstacle where the run enters the disk at its peak speed
    assert L >= GEO.r_d  # the peak placement is admissible (Section II) for these gains
    D_sim = _bisect_distance(G, L, 0.05, 0.9 * D, 1.1 * D)
    assert D_sim == pytest.approx(D, rel=1e-5)
    # the worst placement is the worst: other placements allow longer runs
    for L2 in (L - 3.0, L + 3.0):
        assert head_on_safe_distance(G, GEO, 0.05, L2) > D
        assert _head_on_clearance(G, D, L2) > 0.05


def test_head_on_safe_distance_for_a_given_obstacle_by_simulation_bisection():
    L = 9.0
    D = head_on_safe_distance(COMPLEX, GEO, 0.2, L)
    D_sim = _bisect_distance(COMPLEX, L, 0.2, 0.8 * D, 1.2 * D)
    assert D_sim == pytest.approx(D, rel=1e-5)


def test_head_on_unreachable_speed_is_infinite():
    # paper gains, obstacle 8 m from the target: mode 1 never reaches 21.4 m/s at 11 m
    assert head_on_safe_distance(G, GEO, 0.05, 8.0) == math.inf


def test_passage_from_state_is_rotation_and_reflection_invariant():
    zeta = np.array([6.0, 0.0])
    speed, ang = 9.0, 0.4
    ref = passage_from_state(G, GEO, zeta + [-3.0, 0.0],
                             speed * np.array([math.cos(ang), math.sin(ang)]), zeta)
    for phi in (0.3, 2.0, -1.1):
        n = np.array([math.cos(phi), math.sin(phi)])
        t = np.array([-n[1], n[0]])
        for sgn in (1.0, -1.0):
            v = speed * (-math.cos(ang) * n + sgn * math.sin(ang) * t)
            p = passage_from_state(G, GEO, zeta + GEO.r_m * n, v, zeta)
            assert p.min_distance == pytest.approx(ref.min_distance, rel=1e-12)
            assert p.exit_time == pytest.approx(ref.exit_time, rel=1e-12)
    # against the exact mode-4 flow
    arc = Arc(mode_flow(G, 4, [18.0, -1.0], zeta, [6.0, 4.5], [6.0, -4.5]), 0.0,
              zeta + [-3.0, 0.0], speed * np.array([math.cos(ang), math.sin(ang)]))
    ts = np.linspace(0.0, ref.exit_time, 100_001)
    d = np.hypot(*(arc.state(ts)[0] - zeta).T)
    assert d.min() == pytest.approx(ref.min_distance, abs=1e-6)
    assert d[-1] == pytest.approx(GEO.r_m, abs=1e-9)


def test_bad_input():
    with pytest.raises(ParameterError, match="radius"):
        safety_limits(G, GEO, 3.0)
    with pytest.raises(ParameterError, match="radius"):
        safety_limits(G, GEO, -0.1)
    with pytest.raises(ParameterError, match="obstacle_distance"):
        head_on_safe_distance(G, GEO, 0.05, 2.0)
    with pytest.raises(ParameterError, match="security circle"):
        passage_from_state(G, GEO, [0.0, 0.0], [1.0, 0.0], [6.0, 0.0])
    with pytest.raises(ParameterError, match="into"):
        passage_from_state(G, GEO, [3.0, 0.0], [-1.0, 0.0], [6.0, 0.0])


def test_unresolvable_radius_is_a_named_error():
    with pytest.raises(ParameterError, match="resolvable"):
        safety_limits(G, GEO, 5e-324)
    with pytest.raises(ParameterError, match="resolvable"):
        head_on_safe_distance(G, GEO, 1e-10)
