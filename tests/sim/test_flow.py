"""Closed-form mode flow (Eq. 16-19) and certified event location (mapof_hybrid.sim.flow).

Expected values come from mpmath: the 4x4 matrix exponential of A_p (Eq. 17) at 30
digits, and crossing times found with mpmath.findroot on that solution.
"""

import math

import mpmath as mp
import numpy as np
import pytest

from mapof_hybrid.errors import ParameterError
from mapof_hybrid.model.modes import closed_loop_modes, state_from_position
from mapof_hybrid.model.paper import GAINS
from mapof_hybrid.model.params import Gains
from mapof_hybrid.sim.flow import Arc, EventFunctions, ModeFlow, first_crossing, mode_flow

mp.mp.dps = 30
ETA = np.array([18.0, -1.0])
ZETA = np.array([6.0, 0.0])
G1, G2 = np.array([6.3, -4.5]), np.array([5.7, 4.5])

GAIN_SETS = {
    "paper (real distinct)": GAINS,
    "complex pair": Gains(k_eta=10.0, k_zeta=20.0, k_d=2.0, k_g=3.0),
    "repeated (k_g = k_d^2/4)": Gains(k_eta=3.77, k_zeta=20.0, k_d=2.0, k_g=1.0),
    "nearly repeated": Gains(k_eta=3.77, k_zeta=20.0, k_d=2.0, k_g=1.0 + 1e-10),
}


def _mp_solution(gains, mode, xi0, v0, t):
    """xi(t), xi'(t) from x(t) = x* + expm(A t)(x0 - x*) in mpmath (Eq. 16, 19)."""
    am = closed_loop_modes(gains, ETA, ZETA, G1, G2)[mode]
    A = mp.matrix(am.A.tolist())
    xe = mp.matrix(am.x_eq.tolist())
    x0 = mp.matrix(state_from_position(xi0, v0, ETA).tolist())
    x = xe + mp.expm(A * t) * (x0 - xe)
    return [ETA[0] - x[0], ETA[1] - x[1]], [-x[2], -x[3]]


@pytest.mark.parametrize("name", list(GAIN_SETS))
@pytest.mark.parametrize("mode", [1, 2, 3, 4])
def test_closed_form_matches_matrix_exponential(name, mode):
    gains = GAIN_SETS[name]
    xi0, v0 = np.array([-5.0, 2.0]), np.array([1.5, -0.7])
    arc = Arc(mode_flow(gains, mode, ETA, ZETA, G1, G2), 2.0, xi0, v0)
    for tau in (0.0, 1e-7, 0.03, 0.4, 1.7, 3.0):
        xi, v = arc.state(2.0 + tau)
        xe, ve = _mp_solution(gains, mode, xi0, v0, mp.mpf(tau))
        scale = 1.0 + max(abs(float(c)) for c in xe + ve)
        assert np.allclose(xi[0], [float(c) for c in xe], rtol=0, atol=1e-12 * scale)
        assert np.allclose(v[0], [float(c) for c in ve], rtol=0, atol=1e-12 * scale)


def test_repulsion_is_the_saddle_closed_form():
    """Mode 4 (Eq. 17): e = c_+ e^{l_+ t} + c_- e^{l_- t}, l = -k_d/2 +- sqrt(k_d^2/4 + k_zeta)."""
    kd, kz = GAINS.k_d, GAINS.k_zeta
    lp, lm = -kd / 2 + math.sqrt(kd**2 / 4 + kz), -kd / 2 - math.sqrt(kd**2 / 4 + kz)
    e0, v0 = np.array([3.0, -1.0]), np.array([-2.0, 0.5])
    cp = (v0 - lm * e0) / (lp - lm)
    cm = e0 - cp
    arc = Arc(mode_flow(GAINS, 4, ETA, ZETA, G1, G2), 0.0, ZETA + e0, v0)
    t = np.array([0.0, 0.2, 1.0, 2.5])
    xi, v = arc.state(t)
    want = np.outer(np.exp(lp * t), cp) + np.outer(np.exp(lm * t), cm)
    assert np.allclose(xi - ZETA, want, rtol=1e-12, atol=1e-12)
    # the unstable direction grows like e^{l_+ t}: the obstacle is the saddle's equilibrium
    assert arc.flow.q.tolist() == ZETA.tolist() and arc.flow.s == -kz


def test_attraction_only_converges_to_target():
    arc = Arc(mode_flow(GAINS, 1, ETA), 0.0, np.array([-5.0, 2.0]), np.zeros(2))
    xi, v = arc.state(np.array([20.0, 40.0]))
    assert np.all(np.hypot(*(xi - ETA).T) < 1e-8) and np.all(np.hypot(*v.T) < 1e-8)


def _circle(c, r):
    return EventFunctions.build([(1.0, c, (0.0, 0.0), 0.0, r * r, "circle")])


def _mp_distance_min(arc_args, c, t_lo, t_hi):
    gains, mode, xi0, v0 = arc_args

    def d2(t):
        xe, _ = _mp_solution(gains, mode, xi0, v0, t)
        return (xe[0] - c[0]) ** 2 + (xe[1] - c[1]) ** 2

    tm = mp.findroot(lambda t: mp.diff(d2, t), (t_lo + t_hi) / 2)
    return tm, mp.sqrt(d2(tm)), d2


@pytest.fixture(scope="module")
def grazing_setup():
    """A mode-2 arc and the point of its path nearest to c = (4, 0.6)."""
    xi0, v0 = np.array([-5.0, 2.0]), np.array([8.0, -1.0])
    args = (GAINS, 2, xi0, v0)
    c = np.array([4.0, 0.6])
    tm, dmin, d2 = _mp_distance_min(args, c, mp.mpf("0.5"), mp.mpf("1.5"))
    return args, c, tm, dmin, d2


def test_grazing_circle_entered_and_left_within_one_coarse_step(grazing_setup):
    args, c, tm, dmin, d2 = grazing_setup
    r = float(dmin) + 1e-7  # the path dips 0.1 um into the circle
    arc = Arc(mode_flow(GAINS, 2, ETA, ZETA, G1, G2), 0.0, args[2], args[3])
    hit = first_crossing(arc, _circle(c, r), 0.0, 3.0, h0=0.05)
    assert hit is not None
    t_in = mp.findroot(lambda t: d2(t) - r * r, tm - mp.mpf("1e-4"))
    t_out = mp.findroot(lambda t: d2(t) - r * r, tm + mp.mpf("1e-4"))
    assert float(t_out - t_in) < 1e-3  # far shorter than the 0.05 s coarse step
    assert abs(hit[0] - float(t_in)) < 1e-11
    # a sampled integrator at the coarse step would see no sign change at all
    grid = np.arange(0.0, 3.0, 0.05)
    g = np.hypot(*(arc.state(grid)[0] - c).T) - r
    assert np.all(g > 0)


def test_touching_from_outside_is_not_a_crossing(grazing_setup):
    args, c, tm, dmin, d2 = grazing_setup
    arc = Arc(mode_flow(GAINS, 2, ETA, ZETA, G1, G2), 0.0, args[2], args[3])
    assert first_crossing(arc, _circle(c, float(dmin) - 1e-9), 0.0, 3.0) is None


def test_line_crossed_twice_within_one_coarse_step():
    """Complex-pair mode: the path overshoots a line by 1e-6 m and comes back."""
    gains = GAIN_SETS["complex pair"]
    xi0, v0 = np.array([-5.0, 2.0]), np.zeros(2)
    arc = Arc(mode_flow(gains, 1, ETA), 0.0, xi0, v0)

    def x(t):
        return _mp_solution(gains, 1, xi0, v0, t)[0][0]

    t_max = mp.findroot(lambda t: mp.diff(x, t), mp.pi / 3)  # first overshoot past eta_x
    level = float(x(t_max)) - 1e-6
    line = EventFunctions.build([(0.0, (0.0, 0.0), (1.0, 0.0), 0.0, level, "x = level")])
    t1 = mp.findroot(lambda t: x(t) - level, t_max - mp.mpf("1e-3"))
    t2 = mp.findroot(lambda t: x(t) - level, t_max + mp.mpf("1e-3"))
    assert float(t2 - t1) < 0.05
    hit = first_crossing(arc, line, 0.0, 5.0, h0=0.1)
    assert hit is not None and abs(hit[0] - float(t1)) < 1e-11
    hit2 = first_crossing(arc, line, hit[0] + 1e-9, 5.0, h0=0.1)
    assert hit2 is not None and abs(hit2[0] - float(t2)) < 1e-11


def test_path_along_a_line_is_fast_and_crossing_free():
    """A path running exactly along a boundary line (g = 0 to rounding) is no crossing."""
    arc = Arc(mode_flow(GAINS, 1, np.array([40.0, 2.0])), 0.0, np.array([-5.0, 2.0]), np.zeros(2))
    line = EventFunctions.build([(0.0, (0.0, 0.0), (0.0, 1.0), 0.0, 2.0, "y = 2")])
    assert first_crossing(arc, line, 0.0, 20.0) is None


def test_bad_input():
    with pytest.raises(ParameterError, match="k_d"):
        ModeFlow(s=1.0, k_d=0.0, q=np.zeros(2))
    with pytest.raises(ParameterError, match="q must"):
        ModeFlow(s=1.0, k_d=1.0, q=np.array([np.nan, 0.0]))
    arc = Arc(mode_flow(GAINS, 1, ETA), 0.0, np.zeros(2), np.zeros(2))
    with pytest.raises(ParameterError, match="finite"):
        first_crossing(arc, _circle(ZETA, 3.0), 0.0, math.inf)
    with pytest.raises(ParameterError, match="at least one"):
        EventFunctions.build([])
