"""Tests of mapof_hybrid.bounds.dwell: formulas typed from the paper, mode-4 passages."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from mapof_hybrid import paper
from mapof_hybrid.bounds.dwell import (
    DwellValues,
    T_D1_bound,
    T_D2_corollary,
    T_D2_theorem,
    T_in_bound,
    T_t_bound,
    critical_speed,
    dwell_report,
    energy_speed_bound,
    entry_speed_for_exit_time,
    mode1_max_speed_from_rest,
    mode4_passage,
    radial_speed_for_min_distance,
)
from mapof_hybrid.errors import ParameterError
from mapof_hybrid.model.params import Gains

G = paper.GAINS


# ------------------------------------------------------------ formulas, typed from the paper
def test_eq27_td1_exact_rational():
    # T_D1 >= (a + rho) / alpha^-  (Eq. 27), evaluated in exact rationals
    a, am, rho = Fraction(2, 3), Fraction(1, 2), Fraction(1, 10)
    assert T_D1_bound(float(a), float(am), float(rho)) == pytest.approx(
        float((a + rho) / am), rel=1e-15
    )


def test_eq28_and_eq37_exact_rational():
    a, am, ap, tt, rho = (Fraction(7, 10), Fraction(49, 100), Fraction(279, 100),
                          Fraction(1, 2), Fraction(1, 10))
    thm = (2 * a + ap * tt + rho) / am  # Eq. (28)
    cor = (3 * a + ap * tt + rho) / am  # Eq. (37)
    args = tuple(float(x) for x in (a, am, ap, tt, rho))
    assert T_D2_theorem(*args) == pytest.approx(float(thm), rel=1e-15)
    assert T_D2_corollary(*args) == pytest.approx(float(cor), rel=1e-15)
    assert T_D2_corollary(*args) - T_D2_theorem(*args) == pytest.approx(float(a / am))


def test_eq26_tt():
    # 0 < T_t <= (log(r_m / mu) - a) / alpha^+  (Eq. 26); log(60) typed by hand
    assert T_t_bound(0.5, 2.0, 3.0, 0.05) == pytest.approx((4.0943445622221 - 0.5) / 2.0)
    assert T_t_bound(math.inf, 2.0, 3.0, 0.05) == -math.inf


def test_eq43_tin():
    # T_in <= (a - log(1 - d_in / L)) / alpha^-  and it solves Eq. (42) with equality
    a, am, d, L = 0.7, 0.49, 2.0, 5.0
    T = T_in_bound(a, am, d, L)
    assert L * math.exp(a - am * T) == pytest.approx(L - d, rel=1e-13)


def test_no_decay_gives_inf():
    assert T_D1_bound(0.0, -0.4, 0.1) == math.inf
    assert T_D2_theorem(math.inf, 0.5, 2.0, 0.5, 0.1) == math.inf


@pytest.mark.parametrize(
    "call",
    [
        lambda: T_D1_bound(0.5, 0.5, 0.0),
        lambda: T_D1_bound(math.nan, 0.5, 0.1),
        lambda: T_t_bound(0.5, 2.0, 3.0, 3.0),
        lambda: T_t_bound(0.5, 0.0, 3.0, 0.05),
        lambda: T_in_bound(0.5, 0.5, 5.0, 5.0),
        lambda: T_D2_theorem(0.5, 0.5, 2.0, math.nan, 0.1),
        lambda: dwell_report(G, paper.GEOMETRY, -0.1, 0.05),
        lambda: dwell_report(G, paper.GEOMETRY, 0.1, 3.5),
        lambda: dwell_report(G, paper.GEOMETRY, 0.1, 0.05, T_t=0.0),
    ],
)
def test_bad_input_raises(call):
    with pytest.raises(ParameterError):
        call()


# ------------------------------------------------------------ dwell_report interface
def test_dwell_report_interface_and_labels():
    r = dwell_report(G, paper.GEOMETRY, paper.RHO, paper.MU_MIN, T_t=paper.T_T)
    assert {"paper", "tight", "eigvec", "lognorm"} <= set(r.by_label)
    for lab, v in r.by_label.items():
        assert isinstance(v, DwellValues) and v.label == lab and v.method
        assert v.T_t == paper.T_T
        # the three dwell formulas, re-typed
        if v.alpha_minus > 0:
            assert v.T_D1 == pytest.approx((v.a + 0.1) / v.alpha_minus)
            assert v.T_D2_theorem == pytest.approx(
                (2 * v.a + v.alpha_plus * 0.5 + 0.1) / v.alpha_minus
            )
        else:
            assert v.T_D1 == math.inf


def test_dwell_report_tt_from_eq26_when_not_given():
    r = dwell_report(G, paper.GEOMETRY, 0.1, 0.05, labels=("tight",))
    v = r.by_label["tight"]
    assert v.T_t == pytest.approx((math.log(60.0) - v.a) / v.alpha_plus)


def test_paper_alpha_minus_from_eq21():
    # alpha^- = min(alpha_1, alpha_2); alpha_2 = k_d/2 - sqrt(k_d^2/4 - k_g) (typed)
    v = dwell_report(G, paper.GEOMETRY, 0.1, 0.05, labels=("paper",)).by_label["paper"]
    assert v.alpha_minus == pytest.approx(4.37 / 2 - math.sqrt(4.37**2 / 4 - 1.90))
    assert v.alpha_plus == pytest.approx(4.37 / 2 + math.sqrt(4.37**2 / 4 + 20.0))


# ------------------------------------------------------------ mode 4 passages
def _ivp_passage(gains: Gains, r_m: float, v: float, th: float, T: float):
    def rhs(t, y):
        return [y[2], y[3], gains.k_zeta * y[0] - gains.k_d * y[2],
                gains.k_zeta * y[1] - gains.k_d * y[3]]

    def leave(t, y):
        return math.hypot(y[0], y[1]) - r_m

    leave.terminal = True
    leave.direction = 1
    y0 = [r_m, 0.0, -v * math.cos(th), v * math.sin(th)]
    sol = solve_ivp(rhs, (0, T), y0, events=leave, rtol=1e-12, atol=1e-13,
                    dense_output=True)
    t_exit = float(sol.t_events[0][0])
    ts = np.linspace(0, t_exit, 20001)
    Y = sol.sol(ts)
    return t_exit, float(np.min(np.hypot(Y[0], Y[1])))


@pytest.mark.parametrize("v,th", [(5.0, 0.0), (15.0, 0.0), (20.0, 0.3), (30.0, 0.6)])
def test_mode4_passage_matches_solve_ivp(v, th):
    p = mode4_passage(G, 3.0, v, th)
    t_exit, dmin = _ivp_passage(G, 3.0, v, th, 10.0)
    assert p.exit_time == pytest.approx(t_exit, abs=1e-8)
    assert p.min_distance == pytest.approx(dmin, abs=1e-6)


def test_critical_speed_is_rm_times_stable_eigenvalue():
    lam = 4.37 / 2 + math.sqrt(4.37**2 / 4 + 20)  # |stable eigenvalue of A_4|, typed
    vc = critical_speed(G, 3.0)
    assert vc == pytest.approx(3.0 * lam)
    # just below: turns back with a long passage; just above: reaches the obstacle
    assert mode4_passage(G, 3.0, vc * 0.999).reaches_obstacle is False
    assert mode4_passage(G, 3.0, vc * 1.001).reaches_obstacle is True
    assert mode4_passage(G, 3.0, vc * 0.999999).exit_time > mode4_passage(
        G, 3.0, vc * 0.999).exit_time
    on = mode4_passage(G, 3.0, vc)
    assert on.exit_time == math.inf or on.exit_time > 5.0


def test_speed_for_min_distance_and_exit_time_roundtrip():
    v = radial_speed_for_min_distance(G, 3.0, 0.05)
    t_exit, dmin = _ivp_passage(G, 3.0, v, 0.0, 20.0)
    assert dmin == pytest.approx(0.05, abs=1e-6)
    v2 = entry_speed_for_exit_time(G, 3.0, 0.5)
    t2, _ = _ivp_passage(G, 3.0, v2, 0.0, 5.0)
    assert t2 == pytest.approx(0.5, abs=1e-8)


def test_mode1_max_speed_from_rest_vs_ivp():
    d = 10.0
    sol = solve_ivp(lambda t, y: [y[1], -3.77 * y[0] - 4.37 * y[1]], (0, 10), [d, 0.0],
                    rtol=1e-12, atol=1e-12, dense_output=True)
    ts = np.linspace(0, 10, 200001)
    assert mode1_max_speed_from_rest(G, d) == pytest.approx(
        float(np.max(np.abs(sol.sol(ts)[1]))), rel=1e-7
    )
    under = Gains(k_eta=10.0, k_zeta=20.0, k_d=1.0, k_g=1.9)
    sol = solve_ivp(lambda t, y: [y[1], -10 * y[0] - 1 * y[1]], (0, 10), [d, 0.0],
                    rtol=1e-12, atol=1e-12, dense_output=True)
    assert mode1_max_speed_from_rest(under, d) == pytest.approx(
        float(np.max(np.abs(sol.sol(ts)[1]))), rel=1e-7
    )


def test_energy_speed_bound_formula():
    # v^2 <= v0^2 + k_eta d0^2 + k_g (r_d + offset)^2, typed
    b = energy_speed_bound(G, paper.GEOMETRY, 10.0, 1.0)
    assert b == pytest.approx(math.sqrt(1 + 3.77 * 100 + 1.9 * 12.5**2))
    with pytest.raises(ParameterError):
        energy_speed_bound(G, paper.GEOMETRY, -1.0)


def test_passage_bad_input():
    with pytest.raises(ParameterError, match="angle"):
        mode4_passage(G, 3.0, 5.0, 2.0)
    with pytest.raises(ParameterError, match="speed"):
        mode4_passage(G, 3.0, 0.0)


def test_no_nan_when_constants_are_infinite():
    # k_d^2 = 4 k_eta: the paper's reading bounds mode 1 at its Jordan eigenvalue (a = inf)
    g = Gains(k_eta=4.0, k_zeta=20.0, k_d=4.0, k_g=1.9)
    rep = dwell_report(g, paper.GEOMETRY, 0.1, 0.05)
    for v in rep.by_label.values():
        for x in (v.a, v.T_t, v.T_D1, v.T_D2_theorem, v.T_D2_corollary):
            assert not math.isnan(x), v
    p = rep.by_label["paper"]
    assert p.a == math.inf and p.T_D2_theorem == math.inf and p.notes
    with pytest.raises(ParameterError, match="T_t"):
        T_D2_theorem(0.5, 0.5, 2.0, -1.0, 0.1)
    with pytest.raises(ParameterError, match="-inf"):
        T_D1_bound(-math.inf, 0.5, 0.1)
