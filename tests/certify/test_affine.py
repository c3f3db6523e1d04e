"""Affine part: the target basin of mode 1 and the ultimate bound.

Independent checks: the basin's boundary sampled and flowed with scipy.linalg.expm;
the ultimate bound checked against exact piecewise-affine simulations of random
signals that obey the certified dwell rules.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from mapof_hybrid.certify.affine import target_basin, ultimate_bound
from mapof_hybrid.certify.lmi import certify
from mapof_hybrid.certify.switching_graph import SwitchingGraph, dwell_automaton
from mapof_hybrid.errors import CertificateError, ParameterError
from mapof_hybrid.model.modes import block_matrix, mode_matrices
from mapof_hybrid.model.paper import GAINS, GEOMETRY, SCENARIO_1

ETA = SCENARIO_1.eta
ZETAS = SCENARIO_1.zetas


def _boundary(basin, n=24):
    """Points of the basin's boundary (4-dim), built from P (x) I_2 in floats."""
    P = np.kron(np.array([[float(v) for v in r] for r in basin.P]), np.eye(2))
    L = np.linalg.cholesky(P)
    th = np.linspace(0, 2 * np.pi, n, endpoint=False)
    pts = []
    for a in th:
        for b in th[::6]:
            u = np.array([np.cos(a) * np.cos(b), np.sin(a) * np.cos(b),
                          np.cos(a) * np.sin(b), np.sin(a) * np.sin(b)])
            pts.append(np.linalg.solve(L.T, u) * np.sqrt(float(basin.level)))
    return np.array(pts)


def test_target_basin_stays_clear_of_detection_disks():
    basin = target_basin(GAINS, ETA, ZETAS, GEOMETRY.r_d)
    A = mode_matrices(GAINS)[1]
    worst = np.inf
    for x0 in _boundary(basin):
        for t in (0.0, 0.3, 1.0, 3.0):
            x = expm(A * t) @ x0
            xi = ETA - x[:2]
            worst = min(worst, min(np.hypot(*(xi - z)) for z in ZETAS))
            assert basin.contains(x * (1 - 1e-9))
    assert worst >= GEOMETRY.r_d - 1e-9
    # closed form: the largest position error on the set is exactly the clearance
    d = min(np.hypot(*(ETA - z)) for z in ZETAS)
    assert basin.clearance == pytest.approx(d - GEOMETRY.r_d, rel=1e-9)
    assert not basin.contains([basin.clearance * 1.01, 0, 0, 0])


def test_target_basin_bad_input():
    with pytest.raises(ParameterError, match="within r_d"):
        target_basin(GAINS, ETA, [ETA + 1.0], GEOMETRY.r_d)
    with pytest.raises(CertificateError, match="Lyapunov"):
        target_basin(GAINS, ETA, ZETAS, GEOMETRY.r_d, P=[[1.0, 0.0], [0.0, -1.0]])
    with pytest.raises(ParameterError, match="r_d"):
        target_basin(GAINS, ETA, ZETAS, -1.0)
    with pytest.raises(ParameterError, match="4 entries"):
        target_basin(GAINS, ETA, ZETAS, GEOMETRY.r_d).contains([0.0, 0.0])


def test_ultimate_bound_holds_on_random_signals():
    As = {m: block_matrix(GAINS, m) for m in (1, 2)}
    T = 1.6
    cert = certify(As, dwell_automaton(SwitchingGraph.complete((1, 2)), T), method="expm")
    x_eq = {1: np.zeros(4), 2: np.array([3.0, -2.0, 0.0, 0.0])}
    ub = ultimate_bound(cert.kron(2), x_eq)
    assert np.isfinite(ub.state_bound)
    assert all(0.0 <= g < 1.0 for g in ub.contraction.values())
    A4 = mode_matrices(GAINS)
    rng = np.random.default_rng(0)
    peak_late = 0.0
    for _ in range(8):
        x, mode = rng.normal(size=4) * 5, 1
        for k in range(50):
            tau = T + rng.exponential(0.5)
            for s in np.linspace(0, tau, 6):
                z = expm(A4[mode] * s) @ (x - x_eq[mode]) + x_eq[mode]
                if k > 30:
                    peak_late = max(peak_late, float(np.linalg.norm(z)))
            x = z
            mode = 3 - mode
    assert peak_late <= ub.state_bound


def test_ultimate_bound_bad_equilibria():
    As = {m: block_matrix(GAINS, m) for m in (1, 2)}
    cert = certify(As, dwell_automaton(SwitchingGraph.complete((1, 2)), 1.6), method="expm")
    with pytest.raises(ParameterError, match="lack mode 2"):
        ultimate_bound(cert, {1: np.zeros(2)})
    with pytest.raises(ParameterError, match="shape"):
        ultimate_bound(cert, {1: np.zeros(4), 2: np.zeros(4)})
