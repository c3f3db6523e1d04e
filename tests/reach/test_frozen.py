"""reach.frozen and the rows it relies on: lines no start at rest crosses in mode 1.

Independent references: the scalar ODE ``y'' + k_d y' + s y = 0`` integrated by scipy
(the first zero of ``a(t)``), the tangent lines from the target to a security circle by
plane geometry (``asin(r_m / d)`` either side of the line to the obstacle), exact runs of
the hybrid simulator for the boxes the certifier decides with them, and random points
for the tangent-line implication of ``Rows.possible``.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from mapof_hybrid.model import paper
from mapof_hybrid.model.geometry import Reading
from mapof_hybrid.model.params import Mode
from mapof_hybrid.reach.boxbound import box_bound
from mapof_hybrid.reach.frozen import frozen_lines, sign_span
from mapof_hybrid.reach.zonetable import rows_of
from mapof_hybrid.sim import simulate
from mapof_hybrid.sim.flow import ModeFlow, mode_flow

SC, GEO = paper.SCENARIO_2, paper.GEOMETRY
ETA = np.asarray(SC.target, dtype=float)


def _tangent_dir(j: int, side: int) -> np.ndarray:
    """Unit direction from the target along its tangent to obstacle j's security circle."""
    z = np.asarray(SC.obstacles[j], dtype=float)
    d = float(np.linalg.norm(z - ETA))
    u = (z - ETA) / d
    a = side * math.asin(GEO.r_m / d)
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]]) @ u


def _on_ray(j: int, side: int, x: float) -> np.ndarray:
    v = _tangent_dir(j, side)
    return ETA + (x - ETA[0]) / v[0] * v


@pytest.mark.parametrize("s, k_d", [(10.0, 1.0), (4.0, 1.5), (30.0, 4.37)])
def test_sign_span_is_the_first_zero_of_the_scalar_solution(s, k_d):
    flow = ModeFlow(s, k_d, np.zeros(2))
    assert flow.D < 0

    def zero(t, y):
        return y[0]

    zero.terminal, zero.direction = True, -1
    sol = solve_ivp(lambda t, y: [y[1], -s * y[0] - k_d * y[1]], (0.0, 50.0), [1.0, 0.0],
                    events=zero, rtol=1e-12, atol=1e-14)
    assert sign_span(flow) == pytest.approx(float(sol.t_events[0][0]), rel=1e-8)


@pytest.mark.parametrize("s, k_d", [(3.77, 4.37), (-20.0, 4.37), (4.0, 4.0)])
def test_sign_span_is_unbounded_without_oscillation(s, k_d):
    flow = ModeFlow(s, k_d, np.zeros(2))
    assert sign_span(flow) == math.inf
    sol = solve_ivp(lambda t, y: [y[1], -s * y[0] - k_d * y[1]], (0.0, 15.0), [1.0, 0.0],
                    dense_output=True, rtol=1e-10, atol=1e-20)
    assert np.all(sol.sol(np.linspace(0.0, 15.0, 1501))[0] > 0.0)


def test_frozen_lines_at_rest_are_the_target_lines_of_each_obstacle():
    rows = rows_of(SC, GEO, Reading.CORRECTED)
    flow = mode_flow(paper.GAINS, Mode.ATTRACTION, SC.eta)
    fz = frozen_lines(rows, flow, np.zeros(2), np.zeros(2))
    # per obstacle: the line to it from the target and the two tangents to its r_m circle
    dirs = []
    for j, z in enumerate(SC.obstacles):
        u = np.asarray(z, dtype=float) - ETA
        dirs += [u / np.linalg.norm(u), _tangent_dir(j, 1), _tangent_dir(j, -1)]
    assert len(fz) == len(dirs) == 9
    for row in fz:
        n = rows.n[row] / np.linalg.norm(rows.n[row])
        assert min(abs(float(n @ d)) for d in dirs) < 1e-12
        assert fz[row] == math.inf  # mode 1 is overdamped with the paper's gains
    # a start velocity along x moves every one of these lines (none is vertical)
    assert frozen_lines(rows, flow, np.array([0.0, 0.0]), np.array([0.5, 0.0])) == {}
    # and a mode whose equilibrium is elsewhere freezes none of them
    other = mode_flow(paper.GAINS, Mode.ATTRACTION, (0.0, 0.0))
    assert not set(frozen_lines(rows, other, np.zeros(2), np.zeros(2))) & set(fz)


def test_a_start_at_rest_keeps_its_side_of_a_line_through_the_target():
    k_eta, k_d = paper.GAINS.k_eta, paper.GAINS.k_d
    v = _tangent_dir(0, 1)
    n = np.array([-v[1], v[0]])
    p0 = _on_ray(0, 1, -5.0)
    for off in (1e-6, -1e-6, 1e-3, -1e-3):
        start = p0 + off * n
        sol = solve_ivp(lambda t, y: [y[2], y[3], *(-k_eta * (y[:2] - ETA) - k_d * y[2:])],
                        (0.0, 8.0), [*start, 0.0, 0.0], dense_output=True, rtol=1e-12,
                        atol=1e-16)
        # 8 s: past the obstacle; |g| stays above 1e-4 |off|, far above the tolerances
        g = n @ (sol.sol(np.linspace(0.0, 8.0, 801))[:2] - ETA[:, None])
        assert np.all(np.sign(g) == np.sign(off))


def test_a_tangent_line_keeps_its_far_side_out_of_zone_4():
    rows = rows_of(SC, GEO, Reading.CORRECTED)
    rng = np.random.default_rng(5)
    for j, zeta in enumerate(np.asarray(SC.obstacles, dtype=float)):
        rm = rows.obstacles[j][0]
        assert len(rows.tangent[j]) == 2
        for row, away in rows.tangent[j]:
            n, k = rows.n[row], rows.k[row]
            # plane geometry: a point strictly on the far side is outside the open disk
            p = zeta + rng.uniform(-4.0, 4.0, (20000, 2))
            far = p[away * (p @ n - k) > 0]
            assert np.all(np.hypot(*(far - zeta).T) >= GEO.r_m - 1e-12)
            # the sign vector of a far-side point next to the tangent point, its r_m row
            # uncertain: no zone 4; the same with the line uncertain or on the near side
            t = zeta - (n @ zeta - k) / (n @ n) * n  # the tangent point
            sv = rows.signs_at((t + 1e-3 * away * n / np.linalg.norm(n))[None])[0]
            assert sv[row] == away
            sv[rm] = 0
            assert (4, j) not in rows.possible(tuple(int(x) for x in sv))
            for s in (0, -away):
                sv2 = sv.copy()
                sv2[row] = s
                assert (4, j) in rows.possible(tuple(int(x) for x in sv2))


@pytest.mark.parametrize("rules", ["prompt", "corollary"])
@pytest.mark.parametrize("side", [1, -1])
def test_a_box_on_a_tangent_ray_is_decided_and_its_starts_agree(rules, side):
    # a start box at rest across the ray from the target tangent to obstacle 0's security
    # circle: the starts on one side switch at the detection circle, the others follow the
    # line past the circle in mode 1 (no switch window closes; undecided before 0.3.5)
    p0 = _on_ray(0, side, -5.0)
    h = 0.01
    lo, hi = [p0[0] - h, p0[1] - h, 0.0, 0.0], [p0[0] + h, p0[1] + h, 0.0, 0.0]
    b = box_bound(SC, paper.GAINS, GEO, paper.DWELL, lo, hi, rules=rules)
    assert b.reaches_target
    assert b.clearance_lower_bound is not None and b.clearance_lower_bound > 0.05
    v = _tangent_dir(0, side)
    n = np.array([-v[1], v[0]])
    rng = np.random.default_rng(11)
    starts = [p0 + s * n for s in (0.0, 1e-12, -1e-12, 1e-9, -1e-9, 1e-6, -1e-6)]
    starts += list(p0 + rng.uniform(-h, h, (12, 2)))
    starts += [np.array([x, y]) for x in (lo[0], hi[0]) for y in (lo[1], hi[1])]
    seqs = set()
    for p in starts:
        tr = simulate(SC.with_start((float(p[0]), float(p[1]))), paper.GAINS, GEO,
                      paper.DWELL, rules=rules)
        assert tr.termination.name == "TARGET_REACHED"
        assert min(d for d, _ in tr.min_distance) >= b.clearance_lower_bound - 1e-9
        seqs.add(tuple(int(e.to_mode) for e in tr.events))
    assert len(seqs) >= 2  # the box does hold two switching sequences


def test_a_fork_that_keeps_mode_1_keeps_its_side_of_the_line(monkeypatch):
    # this box forks at its detection-circle entry (0.31 s): the starts on the far side
    # of obstacle 0's tangent keep mode 1 and re-follow index 0 from there, cut to that
    # side. They are still on their runs from rest, so the line is split again there,
    # on that side only (a 0.3.5 draft split both sides there: an empty branch that no
    # run proposes left the box unknown); exact runs from the box keep its bound.
    import mapof_hybrid.reach.boxbound as bb

    split_at = []
    real = bb._split_frozen

    def spy(ctx, tr, ph, st, *a):
        got = real(ctx, tr, ph, st, *a)
        if got is not None:
            split_at.append((ph.enc.t, [e for e in ph.given if len(e) == 2]))
        return got

    monkeypatch.setattr(bb, "_split_frozen", spy)
    lo, hi = [-7.0, 3.0, 0.0, 0.0], [-6.9961, 3.5, 0.0, 0.0]
    b = box_bound(SC, paper.GAINS, GEO, paper.DWELL, lo, hi, rules="prompt")
    assert any(t > 0.0 and given for t, given in split_at)
    assert b.reaches_target and b.clearance_lower_bound is not None
    rng = np.random.default_rng(2)
    for p in rng.uniform(lo[:2], hi[:2], (16, 2)):
        tr = simulate(SC.with_start((float(p[0]), float(p[1]))), paper.GAINS, GEO,
                      paper.DWELL, rules="prompt")
        assert min(d for d, _ in tr.min_distance) >= b.clearance_lower_bound - 1e-9
