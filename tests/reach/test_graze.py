"""reach.events.window_state, cross_return, curvature_range and reach.graze: every claim
against states the closed loop really reaches.

Independent reference: the mode's flow as the linear ODE ``x' = A x + b`` solved by
:func:`scipy.linalg.expm` on the augmented matrix (not the closed form the enclosures
use), and :func:`scipy.optimize.brentq` for return times.
"""

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.optimize import brentq

from mapof_hybrid.model.params import Mode
from mapof_hybrid.reach.affine import cell_sets, point_sets
from mapof_hybrid.reach.events import (
    Enclosure,
    GuardRow,
    cross,
    cross_return,
    curvature_range,
    window_state,
)
from mapof_hybrid.sim.flow import ModeFlow

K_D = 4.37
ZETA = np.array([6.0, 0.0])
R_M = 3.0


def _expm_flow(flow: ModeFlow):
    """``x(tau)`` from ``x0`` for ``xi'' = -s (xi - q) - k_d xi'`` via expm (5 x 5)."""
    M = np.zeros((5, 5))
    M[0, 2] = M[1, 3] = 1.0
    M[2, 0] = M[3, 1] = -flow.s
    M[2, 2] = M[3, 3] = -flow.k_d
    M[2, 4], M[3, 4] = flow.s * flow.q

    def at(tau: float, x0: np.ndarray) -> np.ndarray:
        return (expm(M * tau) @ np.append(x0, 1.0))[:4]

    return at


def _inside(enc: Enclosure, x: np.ndarray, u: np.ndarray) -> bool:
    """``x`` within ``enc``'s remainder of its affine form at factors ``u``."""
    return bool(np.all(np.abs(x - enc.c - enc.X @ u) <= enc.rad * (1 + 1e-9) + 1e-12))


@pytest.mark.parametrize("seed", range(4))
def test_window_state_holds_every_state_of_the_window(seed):
    rng = np.random.default_rng(seed)
    flow = ModeFlow(s=1.9, k_d=K_D, q=rng.normal(size=2) * 3.0)
    m = 2
    c = np.concatenate([rng.normal(size=2) * 4.0, rng.normal(size=2)])
    X = rng.normal(size=(4, m)) * 0.02
    rad = np.abs(rng.normal(size=4)) * 1e-3
    enc = Enclosure(c, X, rad, 1.0, np.zeros(m), 0.0)
    a, b = sorted(rng.uniform(0.05, 1.5, 2))
    new = window_state(flow, enc, a, b)
    at = _expm_flow(flow)
    tau_m, h = 0.5 * (a + b), 0.5 * (b - a)
    for _ in range(200):
        u = rng.uniform(-1, 1, m)
        e = rng.uniform(-1, 1, 4)
        tau = rng.uniform(a, b) if rng.random() < 0.8 else rng.choice([a, b])
        theta = (tau - tau_m) / h
        x = at(tau, c + X @ u + rad * e)
        z = np.append(u, theta)
        assert _inside(new, x, z)
        # the switch time shares the new factor with the state
        assert abs(new.t + new.T @ z - (1.0 + tau)) <= new.rt + 1e-12


def _circle_starts(alpha0, d_alpha, vt, vr_lo, vr_hi):
    """Starts on the r_m circle at angles alpha0 +- d_alpha, tangential speed vt,
    inward radial speed in [vr_lo, vr_hi], and an enclosure holding them (a Taylor
    form in the angle and the radial speed; the second-order terms bounded)."""
    vr0, dvr = 0.5 * (vr_lo + vr_hi), 0.5 * (vr_hi - vr_lo)

    def state(u):
        al = alpha0 + d_alpha * u[0]
        vr = vr0 + dvr * u[1]
        n = np.array([np.cos(al), np.sin(al)])
        t = np.array([-np.sin(al), np.cos(al)])
        return np.concatenate([ZETA + R_M * n, vt * t - vr * n])

    c = state(np.zeros(2))
    eps = 1e-7
    X = np.column_stack([(state(np.array([eps, 0.0])) - state(np.array([-eps, 0.0]))) / (2 * eps),
                         (state(np.array([0.0, eps])) - state(np.array([0.0, -eps]))) / (2 * eps)])
    rad = np.concatenate([np.full(2, R_M * d_alpha**2 / 2),
                          np.full(2, (abs(vt) + vr_hi) * d_alpha**2 / 2 + d_alpha * dvr)])
    rad = rad * 1.01 + 1e-10
    return state, Enclosure(c, X, rad, 2.0, np.zeros(2), 0.0)


@pytest.mark.parametrize("vr_lo, vr_hi", [(0.005, 0.05), (0.02, 0.1), (0.1, 0.4), (0.2, 0.25)])
def test_cross_return_encloses_every_exit_of_a_short_visit(vr_lo, vr_hi):
    # mode 4 pushes away from the obstacle (s = -k_zeta): every start entering the
    # security disk at a slant returns to its circle; the shallower, the sooner
    flow = ModeFlow(s=-20.0, k_d=K_D, q=ZETA, mode=Mode.REPULSION, obstacle=0)
    row = GuardRow(True, np.zeros(2), 0.0, ZETA, R_M)
    state, enc = _circle_starts(2.2, 0.004, 1.5, vr_lo, vr_hi)
    at = _expm_flow(flow)
    rng = np.random.default_rng(0)
    us = np.vstack([rng.uniform(-1, 1, (150, 2)), [[-1, -1], [-1, 1], [1, -1], [1, 1]]])

    def g(tau, x0):
        p = at(tau, x0)[:2] - ZETA
        return p @ p - R_M**2

    roots = []
    for u in us:
        x0 = state(u)
        hi = 0.05
        while g(hi, x0) < 0:
            hi *= 2
        lo = 1e-7
        while g(lo, x0) >= 0:  # a sliver right at the entry
            lo *= 0.5
        roots.append(brentq(g, lo, hi, args=(x0,), xtol=1e-15))
    tau_est = float(np.median(roots))
    res = cross_return(flow, enc, row, tau_est, +1, tol=1.0)
    assert not isinstance(res, str), res
    new = res.enclosure
    for u, tau in zip(us, roots, strict=True):
        rho = (enc.t + tau - new.t - new.T[:2] @ u) / new.T[2]
        assert abs(rho) <= 1 + 1e-9  # the return time within its map and remainder
        assert _inside(new, at(tau, state(u)), np.append(u, rho))
        # before its return each start is still inside, at least up to ``held``
        for s in np.linspace(0, res.held, 7)[1:]:
            assert g(s, state(u)) < 0
    # the ordinary crossing has no transversal window there (the set's slope runs from
    # the entry's to the exit's): what cross_return is for
    assert isinstance(cross(flow, enc, row, tau_est, 1.0), str)


def test_cross_return_refuses_a_concave_return():
    # an attracting mode does not make the circle's g convex from inside: refused, not
    # guessed
    flow = ModeFlow(s=1.9, k_d=K_D, q=ZETA + np.array([0.5, 0.0]))
    row = GuardRow(True, np.zeros(2), 0.0, ZETA, R_M)
    _, enc = _circle_starts(2.2, 0.004, 1.5, 0.05, 0.3)
    got = cross_return(flow, enc, row, 0.5, +1, tol=1.0)
    assert isinstance(got, str)


@pytest.mark.parametrize("circle", [True, False])
def test_curvature_range_bounds_the_guard_second_derivative(circle):
    rng = np.random.default_rng(3)
    flow = ModeFlow(s=-20.0 if circle else 1.9, k_d=K_D, q=ZETA)
    row = (GuardRow(True, np.zeros(2), 0.0, ZETA, R_M) if circle else
           GuardRow(False, np.array([0.6, -0.8]), 1.0, np.zeros(2), 0.0))
    _, enc = _circle_starts(2.0, 0.01, 1.2, 0.0, 0.5)
    tau = np.linspace(0.0, 0.3, 13)
    lo, hi = curvature_range(row, cell_sets(flow, point_sets(flow, tau, enc.c,
                                                             enc.generators())))
    at = _expm_flow(flow)
    for _ in range(300):
        u = rng.uniform(-1, 1, 2)
        x0 = enc.c + enc.X @ u + enc.rad * rng.uniform(-1, 1, 4)
        i = rng.integers(len(tau) - 1)
        t = rng.uniform(tau[i], tau[i + 1])
        x = at(t, x0)
        acc = -flow.s * (x[:2] - flow.q) - flow.k_d * x[2:]
        if circle:
            d2 = 2.0 * (x[2:] @ x[2:] + (x[:2] - ZETA) @ acc)
        else:
            d2 = row.n @ acc
        assert lo[i] <= d2 <= hi[i]


@pytest.mark.parametrize("rules", ["prompt", "corollary"])
def test_a_box_straddling_a_shallow_visit_to_r_m_is_split_at_its_window(rules):
    """Scenario 2, starts at rest in a 1.6 x 1.6 cm box at (-5.74, -3.88): most starts
    stay in mode 2 past obstacle 0 (2 -> 1 at 1.9 s), a sliver grazes its security
    disk (2 -> 4 -> 2, a visit of about a millisecond at 0.97 s). The set straddles r_m
    there and no crossing map exists at the tangency; the window switch follows both
    (0.3.2 left the box unknown). The bounds must hold for every sampled start of
    either sequence, the exact reference simulator's too."""
    from mapof_hybrid.model import paper
    from mapof_hybrid.reach import box_bound
    from mapof_hybrid.sim import simulate, simulate_batch
    from mapof_hybrid.sim.clearance import trajectory_clearance

    P = (paper.GAINS, paper.GEOMETRY, paper.DWELL)
    lo, hi = (-5.75, -3.890625, 0, 0), (-5.734375, -3.875, 0, 0)
    b = box_bound(paper.SCENARIO_2, *P, lo, hi, rules=rules)
    assert b.reaches_target and b.clearance_lower_bound is not None and b.branches >= 2
    rng = np.random.default_rng(5)
    pts = np.vstack([rng.uniform(lo[:2], hi[:2], (1500, 2)),
                     [[lo[0], lo[1]], [lo[0], hi[1]], [hi[0], lo[1]], [hi[0], hi[1]]]])
    rs = simulate_batch([paper.SCENARIO_2.with_start(tuple(p)) for p in pts], *P, rules=rules)
    # the sliver: 2 -> 4 at about 1 s (the others reach mode 4, if at all, after 3 s)
    visit = np.array([any(int(e.to_mode) == 4 and e.t < 1.5 for e in r.events) for r in rs])
    assert 0 < visit.sum() < len(pts)  # both sequences are in the box
    cl = np.array([min(r.clearance) for r in rs])
    assert all(r.termination.value == "target_reached" for r in rs)
    assert b.clearance_lower_bound <= cl.min() and cl.max() <= b.clearance_upper_bound
    for p in pts[np.flatnonzero(visit)[:3]]:  # the sliver, by the reference simulator
        ref = simulate(paper.SCENARIO_2.with_start(tuple(p)), *P, rules=rules)
        assert any(int(e.to_mode) == 4 and e.t < 1.5 for e in ref.events)
        d = trajectory_clearance(ref).distance
        assert b.clearance_lower_bound <= d <= b.clearance_upper_bound


def test_centre_root_finds_the_crossing_and_refuses_a_line_never_reached():
    import warnings

    from mapof_hybrid.reach.events import centre_root, root_near

    flow = ModeFlow(s=3.77, k_d=K_D, q=np.array([0.0, 0.0]))
    c = np.array([5.0, 1.0, 0.0, 0.0])  # at rest, pulled towards the origin
    at = _expm_flow(flow)
    # the line x = 2 is crossed once: brentq on the expm flow gives the time
    line = GuardRow(False, np.array([1.0, 0.0]), 2.0, np.zeros(2), 0.0)
    t_ref = brentq(lambda t: at(t, c)[0] - 2.0, 0.0, 5.0, xtol=1e-14)
    assert centre_root(flow, c, line, t_ref + 0.05) == pytest.approx(t_ref, abs=1e-10)
    # x = 10 is never reached (the flow moves away from it for ever): Newton runs off
    # towards infinity; it must stop and be refused, with no overflow on the way
    far = GuardRow(False, np.array([1.0, 0.0]), 10.0, np.zeros(2), 0.0)
    enc = Enclosure(c, np.zeros((4, 1)), np.zeros(4), 0.0, np.zeros(1), 0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert centre_root(flow, c, far, 1.0) == -1.0
        assert isinstance(root_near(flow, enc, far, 1.0, None), str)
