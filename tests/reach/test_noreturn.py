"""reach.noreturn: a row just crossed is not crossed back while g'' + k_d g' keeps its sign.

Independent references: sympy for the identity ``g'' + k_d g' = alpha`` (differentiating
the row along the mode's vector field), points sampled in each zonotope for the ranges,
scipy's ``solve_ivp`` for the runs that start on a row (they stay on their side up to the
time the phase holds the row, and one that is pulled back does cross back), and exact
runs of the hybrid simulator for a Scenario 2 box where some starts make a short visit
to a security circle and some do not (two switching sequences in one box).
"""

import dataclasses
import math

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

from mapof_hybrid.model import paper
from mapof_hybrid.model.geometry import Reading
from mapof_hybrid.reach.affine import CellSets, cell_sets, point_sets
from mapof_hybrid.reach.boxbound import _flows, box_bound
from mapof_hybrid.reach.events import Enclosure, GuardRow, curvature_range
from mapof_hybrid.reach.noreturn import damped_range, square_range
from mapof_hybrid.reach.phase import ON_ROW, Phase, guard_row
from mapof_hybrid.reach.zonetable import rows_of
from mapof_hybrid.sim import simulate
from mapof_hybrid.sim.flow import ModeFlow

SC = paper.SCENARIO_2


def _alpha_sympy():
    """alpha = g'' + k_d g' along xi'' = -s (xi - q) - k_d xi', by sympy."""
    x, y, vx, vy, s, kd, qx, qy, cx, cy, r, nx, ny, k = sp.symbols(
        "x y vx vy s kd qx qy cx cy r nx ny k", real=True)
    state = sp.Matrix([x, y, vx, vy])
    f = sp.Matrix([vx, vy, -s * (x - qx) - kd * vx, -s * (y - qy) - kd * vy])

    def lie(h):
        return (sp.Matrix([h]).jacobian(state) @ f)[0]

    out = {}
    for name, g in (("circle", (x - cx) ** 2 + (y - cy) ** 2 - r ** 2),
                    ("line", nx * x + ny * y - k)):
        g1 = lie(g)
        out[name] = sp.lambdify((x, y, vx, vy, s, kd, qx, qy, cx, cy, r, nx, ny, k),
                                sp.expand(lie(g1) + kd * g1))
    return out


ALPHA = _alpha_sympy()


def _alpha(row: GuardRow, flow: ModeFlow, X: np.ndarray) -> np.ndarray:
    fn = ALPHA["circle" if row.circle else "line"]
    return np.array([fn(*x, flow.s, flow.k_d, *flow.q, *row.c, row.r, *row.n, row.k)
                     for x in X])


def _cells(pos_c, pos_g, pos_err, vel_c, vel_g, vel_err) -> CellSets:
    n, m = pos_g.shape[0], pos_g.shape[2]
    z = np.zeros(n)
    return CellSets(z, z, pos_c, pos_g, pos_err, vel_c, vel_g, vel_err,
                    np.zeros((n, 2)), np.zeros((n, 2, m)), z)


def _sample(rng, cen, gen, err, k):
    u = rng.uniform(-1.0, 1.0, (k, gen.shape[-1]))
    ang = rng.uniform(0.0, 2.0 * math.pi, k)
    rad = err * np.sqrt(rng.uniform(0.0, 1.0, k))
    return cen + u @ gen.T + rad[:, None] * np.c_[np.cos(ang), np.sin(ang)]


ROWS = [GuardRow(True, np.zeros(2), 0.0, np.array([6.0, 0.0]), 3.0),
        GuardRow(False, np.array([0.6, -0.8]), 1.5, np.zeros(2), 0.0)]
FLOWS = [ModeFlow(1.9, 4.37, np.array([3.0, 4.0])), ModeFlow(-20.0, 4.37, np.array([6.0, 0.0])),
         ModeFlow(3.77, 4.37, np.array([40.0, 2.0]))]


@pytest.mark.parametrize("row", ROWS, ids=["circle", "line"])
@pytest.mark.parametrize("flow", FLOWS, ids=["mode2", "mode4", "mode1"])
def test_a_point_set_gives_sympys_alpha(row, flow):
    rng = np.random.default_rng(1)
    X = np.c_[rng.uniform(2.0, 9.0, (20, 2)), rng.uniform(-2.0, 2.0, (20, 2))]
    z = np.zeros((20, 2, 1))
    lo, hi = damped_range(row, flow, _cells(X[:, :2], z, np.zeros(20), X[:, 2:], z,
                                            np.zeros(20)))
    ref = _alpha(row, flow, X)
    assert np.all(lo <= ref) and np.all(ref <= hi)
    assert np.allclose(lo, ref, rtol=1e-7, atol=1e-9)
    assert np.allclose(hi, ref, rtol=1e-7, atol=1e-9)


@pytest.mark.parametrize("row", ROWS, ids=["circle", "line"])
@pytest.mark.parametrize("flow", FLOWS, ids=["mode2", "mode4", "mode1"])
def test_the_range_holds_every_state_of_the_set(row, flow):
    rng = np.random.default_rng(2)
    for _ in range(20):
        m = int(rng.integers(1, 5))
        pc, vc = rng.uniform(2.0, 9.0, (1, 2)), rng.uniform(-2.0, 2.0, (1, 2))
        pg, vg = rng.normal(size=(1, 2, m)) * 0.3, rng.normal(size=(1, 2, m)) * 0.5
        pe, ve = rng.uniform(0.0, 0.05, 1), rng.uniform(0.0, 0.1, 1)
        lo, hi = damped_range(row, flow, _cells(pc, pg, pe, vc, vg, ve))
        P = _sample(rng, pc[0], pg[0], pe[0], 400)
        V = _sample(rng, vc[0], vg[0], ve[0], 400)
        a = _alpha(row, flow, np.c_[P, V])
        assert lo[0] <= a.min() and a.max() <= hi[0]


def test_a_spread_along_the_centre_direction_costs_nothing_across_it():
    # |x|^2 over the segment from (2, 0) to (4, 0) plus nothing: exactly [4, 16]; a
    # box in (x, y) would give the same here, but a segment along (1, 1) / sqrt 2 from
    # a centre on that diagonal is exact only in the rotated pair
    lo, hi = square_range(np.array([[3.0, 0.0]]), np.array([[[1.0], [0.0]]]), np.zeros(1),
                          np.zeros(2))
    assert (lo[0], hi[0]) == pytest.approx((4.0, 16.0))
    c = np.array([[3.0, 3.0]]) / math.sqrt(2.0)
    g = np.array([[[1.0], [1.0]]]) / math.sqrt(2.0)
    lo, hi = square_range(c, g, np.zeros(1), np.zeros(2))
    assert (lo[0], hi[0]) == pytest.approx((4.0, 16.0))


def _exit_phase(spread: float):
    """Phase of mode 2 (obstacle 0) whose set is every state on an arc of the security
    circle with tangential speed 1.7 m/s and outward radial speed in [0, 2 spread]."""
    rows = rows_of(SC, paper.GEOMETRY, Reading.CORRECTED)
    k = rows.labels.index("circle r=3 obstacle 0")
    flow = _flows(paper.GAINS, paper.GEOMETRY, SC, Reading.CORRECTED)[(2, 0)]
    zeta, r = np.asarray(SC.zetas[0]), paper.GEOMETRY.r_m
    th0, dth = -1.9, 0.01
    u0, t0 = np.array([math.cos(th0), math.sin(th0)]), np.array([-math.sin(th0), math.cos(th0)])
    c = np.r_[zeta + r * math.cos(dth) * u0, 1.7 * t0 + spread * u0]
    X = np.zeros((4, 2))
    X[:2, 0] = r * math.sin(dth) * t0
    X[2:, 0] = 1.7 * dth * (-u0) + spread * dth * t0  # the turn of the frame over the arc
    X[2:, 1] = spread * u0
    rad = np.r_[np.full(2, r * (1 - math.cos(dth))), np.full(2, 2.0 * (1.7 + spread) * dth ** 2)]
    enc = Enclosure(c, X, rad, 1.0, np.zeros(2), 0.0)
    dz = {1: 0.0, 2: math.inf, 3: 0.0, 4: 0.0}
    ph = Phase(rows, flow, enc, 2, dz, np.asarray(SC.zetas), np.asarray(SC.eta), 0.05,
               ((k, 1, ON_ROW),))
    return ph, k, flow, zeta, r, (th0, dth, u0, t0)


def test_an_exit_with_spread_radial_speeds_is_held_where_the_curvature_is_not():
    ph, k, flow, *_ = _exit_phase(0.6)
    held = ph.known_until(k)
    cs = cell_sets(flow, point_sets(flow, np.array([0.0, 1e-3]), ph.enc.c, ph.G))
    lo2, _ = curvature_range(guard_row(ph.rows, k), cs)
    assert lo2[0] < 0.0  # g'' spans 0 on the set: the curvature alone holds nothing
    assert held >= 0.2   # alpha keeps its sign


@pytest.mark.parametrize("spread", [0.05, 0.3, 0.6])
def test_the_states_of_an_exit_stay_outside_up_to_the_held_time(spread):
    ph, k, flow, zeta, r, (th0, dth, u0, t0) = _exit_phase(spread)
    held = ph.known_until(k)
    assert held > 0.0
    rng = np.random.default_rng(3)

    def rhs(t, x):
        return [x[2], x[3], *(-flow.s * (x[:2] - flow.q) - flow.k_d * x[2:])]

    for th, rho in zip(th0 + dth * rng.uniform(-1, 1, 30), 2 * spread * rng.uniform(0, 1, 30),
                       strict=True):
        uu, tt = np.array([math.cos(th), math.sin(th)]), np.array([-math.sin(th), math.cos(th)])
        x0 = np.r_[zeta + r * uu, 1.7 * tt + rho * uu]
        sol = solve_ivp(rhs, (0.0, held), x0, rtol=1e-11, atol=1e-12, dense_output=True)
        ts = np.linspace(held / 400, held, 400)
        g = np.hypot(*(sol.sol(ts)[:2] - zeta[:, None])) - r
        assert g.min() > 0.0


def test_a_start_pulled_back_across_a_line_is_not_held_past_its_return():
    # a line row with the mode's equilibrium on its far side: alpha < 0 on the near side,
    # so nothing holds the row beyond what the slope proves, and the run does come back
    rows = rows_of(SC, paper.GEOMETRY, Reading.CORRECTED)
    k = int(np.flatnonzero(rows.is_line)[0])
    n, kk = rows.n[k], float(rows.k[k])
    nn = n / float(n @ n)
    p0 = kk * nn + np.array([-n[1], n[0]]) / float(np.hypot(*n))  # a point on the line
    q = p0 - 2.0 * n / float(np.hypot(*n))
    flow = ModeFlow(3.0, 1.0, q)
    v0 = 0.2 * n / float(np.hypot(*n))  # leaves the line slowly to its positive side
    enc = Enclosure(np.r_[p0, v0], np.zeros((4, 1)), np.full(4, 1e-12), 0.0, np.zeros(1), 0.0)
    ph = Phase(rows, flow, enc, 1, {1: math.inf, 2: 0.0, 3: 0.0, 4: 0.0},
               np.asarray(SC.zetas), np.asarray(SC.eta), 0.05, ((k, 1, ON_ROW),))
    held = ph.known_until(k)

    def back(t, x):
        return float(n @ x[:2] - kk)

    back.terminal, back.direction = True, -1
    sol = solve_ivp(lambda t, x: [x[2], x[3], *(-flow.s * (x[:2] - q) - flow.k_d * x[2:])],
                    (1e-6, 5.0), enc.c + 1e-6 * np.r_[v0, -flow.s * (p0 - q) - flow.k_d * v0],
                    events=back, rtol=1e-11, atol=1e-12)
    t_back = float(sol.t_events[0][0])
    assert 0.0 < held < t_back


@pytest.mark.parametrize("rules, forks", [("prompt", True), ("corollary", True),
                                          ("theorem", False)])
def test_a_box_with_and_without_a_short_visit_to_a_security_circle_is_decided(rules, forks):
    # leaf of the prompt map of 0.3.5 left unknown: the re-entry branch after the exit;
    # under PROMPT and COROLLARY its starts take two sequences (a visit of a few ms to
    # mode 4 or none), under THEOREM the sampled starts take one
    lo, hi = (-5.28125, -3.6328125, 0.0, 0.0), (-5.265625, -3.625, 0.0, 0.0)
    b = box_bound(SC, paper.GAINS, paper.GEOMETRY, paper.DWELL, lo, hi, rules=rules)
    assert b.clearance_lower_bound is not None and b.reaches_target, b.reason
    rng = np.random.default_rng(0)
    seqs, worst = set(), math.inf
    for p in rng.uniform(lo, hi, (40, 4)):
        tr = simulate(dataclasses.replace(SC, start=(p[0], p[1])), paper.GAINS,
                      paper.GEOMETRY, paper.DWELL, rules=rules)
        seqs.add(tuple(int(e.to_mode) for e in tr.events))
        worst = min(worst, min(d for d, _ in tr.min_distance))
    if forks:
        assert len(seqs) >= 2  # starts that visit r_m for milliseconds and some that do not
    assert b.clearance_lower_bound <= worst


def test_an_exit_pulled_back_into_the_security_disk_is_not_held_past_its_return():
    # mode 2 pulls towards its virtual goal, through the obstacle for a start that leaves
    # the security circle on the far side: alpha < 0 there, and the run does re-enter
    rows = rows_of(SC, paper.GEOMETRY, Reading.CORRECTED)
    k = rows.labels.index("circle r=3 obstacle 0")
    flow = _flows(paper.GAINS, paper.GEOMETRY, SC, Reading.CORRECTED)[(2, 0)]
    zeta, r = np.asarray(SC.zetas[0]), paper.GEOMETRY.r_m
    u = (zeta - flow.q) / float(np.hypot(*(zeta - flow.q)))  # away from the virtual goal
    x0 = np.r_[zeta + r * u, 0.3 * u + 0.2 * np.array([-u[1], u[0]])]
    enc = Enclosure(x0, np.zeros((4, 1)), np.full(4, 1e-12), 0.0, np.zeros(1), 0.0)
    ph = Phase(rows, flow, enc, 2, {1: 0.0, 2: math.inf, 3: 0.0, 4: 0.0},
               np.asarray(SC.zetas), np.asarray(SC.eta), 0.05, ((k, 1, ON_ROW),))
    held = ph.known_until(k)

    def back(t, x):
        return float(np.hypot(*(x[:2] - zeta)) - r)

    back.terminal, back.direction = True, -1
    f = np.r_[x0[2:], -flow.s * (x0[:2] - flow.q) - flow.k_d * x0[2:]]
    sol = solve_ivp(lambda t, x: [x[2], x[3], *(-flow.s * (x[:2] - flow.q) - flow.k_d * x[2:])],
                    (1e-6, 5.0), x0 + 1e-6 * f, events=back, rtol=1e-11, atol=1e-12)
    t_back = float(sol.t_events[0][0])
    assert 0.0 <= held < t_back
