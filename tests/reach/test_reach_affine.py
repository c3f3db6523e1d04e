"""The set primitives of reach.affine against independent computations.

* ``coefficients``: the 2x2 block ``e^{B_p tau}`` from ``scipy.linalg.expm`` (Eq. 17).
* ``cell_sets``: dense samples of exact arcs (:class:`mapof_hybrid.sim.flow.Arc`) from
  random starts of the set lie inside the step enclosures.
* ``dist_lower`` / ``dist_upper``: bracket the distance from a point to dense samples of
  the zonotope (vertices included).
"""

import numpy as np
import pytest
from scipy.linalg import expm

from mapof_hybrid.model import paper
from mapof_hybrid.model.modes import block_matrix
from mapof_hybrid.model.params import Mode
from mapof_hybrid.reach.affine import (
    cell_sets,
    coefficients,
    dist_lower,
    dist_upper,
    line_range,
    point_sets,
)
from mapof_hybrid.sim.flow import Arc, mode_flow

ETA, ZETA = np.array([18.0, -1.0]), np.array([6.0, 0.0])
G1, G2 = np.array([6.0, 4.5]), np.array([6.0, -4.5])


def _flow(mode):
    return mode_flow(paper.GAINS, mode, ETA, ZETA, G1, G2, obstacle=0)


@pytest.mark.parametrize("mode", [1, 2, 4])
def test_coefficients_are_the_exponential_of_the_block(mode):
    f = _flow(mode)
    B = block_matrix(paper.GAINS, Mode(mode))
    tau = np.array([0.0, 0.013, 0.4, 1.7])
    K = coefficients(f, tau, 2)
    for i, t in enumerate(tau):
        E = expm(B * t)
        np.testing.assert_allclose(K[i], E, rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("mode", [1, 3, 4])
def test_step_enclosures_contain_exact_arcs(mode):
    rng = np.random.default_rng(mode)
    f = _flow(mode)
    c = np.array([-1.0, 2.5, 3.0, -1.0])
    G = np.diag([0.2, 0.1, 0.3, 0.05])[:, :3]
    tau = np.linspace(0.0, 0.6, 13)
    ps = point_sets(f, tau, c, G)
    cs = cell_sets(f, ps)
    for _ in range(20):
        u = rng.uniform(-1, 1, 3)
        x0 = c + G @ u
        arc = Arc(f, 0.0, x0[:2], x0[2:])
        for i in range(len(tau) - 1):
            t = np.linspace(tau[i], tau[i + 1], 7)
            xi, v = arc.state(t)
            for pts, cen, gen, err in ((xi, cs.pos_c, cs.pos_g, cs.pos_err),
                                       (v, cs.vel_c, cs.vel_g, cs.vel_err)):
                # every point is in the zonotope inflated by err: check all directions
                for ang in np.linspace(0, np.pi, 12, endpoint=False):
                    nrm = np.array([[np.cos(ang), np.sin(ang)]])
                    lo, hi = line_range(nrm, np.zeros(1), cen[i:i + 1], gen[i:i + 1],
                                        err[i:i + 1])
                    proj = pts @ nrm[0]
                    assert np.all(proj >= lo[0, 0]) and np.all(proj <= hi[0, 0])


def test_distance_bounds_bracket_sampled_distances():
    rng = np.random.default_rng(7)
    for _ in range(30):
        cen = rng.uniform(-5, 5, (1, 2))
        gen = rng.normal(size=(1, 2, 5)) * rng.uniform(0.01, 2.0)
        z = rng.uniform(-8, 8, (3, 2))
        U = rng.choice([-1.0, 1.0], size=(4000, 5))
        U[:2000] = rng.uniform(-1, 1, (2000, 5))
        pts = cen[0] + U @ gen[0].T
        d = np.hypot(pts[:, None, 0] - z[None, :, 0], pts[:, None, 1] - z[None, :, 1])
        lb = dist_lower(z, cen, gen, np.zeros(1))[0]
        ub = dist_upper(z, cen, gen, np.zeros(1))[0]
        assert np.all(lb <= d.min(0) + 1e-12)
        assert np.all(ub >= d.max(0) - 1e-12)


def _qp_distance(z, cen, gen, err):
    """Exact distance from ``z`` to the zonotope ``cen + gen u`` (|u| <= 1) inflated by
    ``err``: a second-order cone programme (cvxpy with Clarabel), not the fan of
    separating directions ``dist_lower`` uses."""
    import cvxpy as cp

    u = cp.Variable(gen.shape[1])
    prob = cp.Problem(cp.Minimize(cp.norm(cen + gen @ u - z)), [cp.abs(u) <= 1])
    prob.solve(solver=cp.CLARABEL)
    return max(float(prob.value) - err, 0.0)


def test_min_only_distance_bound_is_sound_and_keeps_the_smallest():
    # many sets, some far from every point: min_only keeps the triangle bound there
    rng = np.random.default_rng(3)
    for _ in range(6):
        N, J = 12, 3
        cen = rng.uniform(-20, 20, (N, 2))
        gen = rng.normal(size=(N, 2, 4)) * rng.uniform(0.05, 1.5, (N, 1, 1))
        err = rng.uniform(0.0, 0.05, N)
        z = rng.uniform(-10, 10, (J, 2))
        full = dist_lower(z, cen, gen, err)
        fast = dist_lower(z, cen, gen, err, min_only=True)
        exact = np.array([[_qp_distance(z[j], cen[i], gen[i], err[i]) for j in range(J)]
                          for i in range(N)])
        assert np.all(fast <= exact + 1e-7) and np.all(full <= exact + 1e-7)
        assert np.all(fast <= full + 1e-12)  # the triangle bound is never the tighter
        assert fast.min() == full.min()  # the smallest entry is computed in full
        assert fast.min() >= exact.min() - 0.05 * (1.0 + exact.min())  # and stays close
