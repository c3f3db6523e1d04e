"""Gain sweeps: grid shape, consistency with single runs, bad input."""

import math

import numpy as np
import pytest

from mapof_hybrid import ParameterError, paper
from mapof_hybrid.studies.sweep import sweep_gains


def test_sweep_without_certificates_matches_eq37_and_geometry():
    r = sweep_gains([1.5, 2.5], [4.37], certify=False)
    assert r.T_D1_certified is None and r.T_D2_certified is None
    assert r.min_clearance.shape == (2, 1) and r.reached.all()
    # Eq. (37) typed from the paper with each point's tight constants
    from mapof_hybrid.bounds.dwell import dwell_report

    for i, kg in enumerate([1.5, 2.5]):
        g = paper.GAINS.__class__(k_eta=3.77, k_zeta=20.0, k_d=4.37, k_g=kg)
        v = dwell_report(g, paper.GEOMETRY, 0.1, 0.05, T_t=0.5).by_label["tight"]
        assert r.T_D2_tight[i, 0] == pytest.approx(
            (3 * v.a + v.alpha_plus * 0.5 + 0.1) / v.alpha_minus)
    # the UAV starts 11.2 m from the obstacle and never enters the security disk
    # under the corrected reading: clearance between r_m and the start distance
    start = math.dist(paper.SCENARIO_1.start, paper.SCENARIO_1.obstacles[0])
    assert np.all((r.min_clearance > paper.GEOMETRY.r_m) & (r.min_clearance < start))


@pytest.mark.slow
def test_sweep_with_certificates_paper_point():
    r = sweep_gains([paper.GAINS.k_g], [paper.GAINS.k_d], segments=4)
    assert r.T_D1_certified is not None and r.T_D2_certified is not None
    assert 0 <= r.T_D1_certified[0, 0] < 0.01  # modes 1-3 share a quadratic Lyapunov function
    # mode 4 for T_t = 0.5 s then mode 2 for 3.3 s, repeated, diverges (spectral radius of
    # the monodromy matrix > 1), so no valid certificate can give T_D2 below 3.3 s
    from scipy.linalg import expm

    A2 = np.array([[0.0, 1.0], [-1.9, -4.37]])
    A4 = np.array([[0.0, 1.0], [20.0, -4.37]])
    assert max(abs(np.linalg.eigvals(expm(3.3 * A2) @ expm(0.5 * A4)))) > 1
    assert r.T_D2_certified[0, 0] >= 3.3


def test_sweep_bad_input():
    with pytest.raises(ParameterError, match="non-empty"):
        sweep_gains([], [1.0])
    with pytest.raises(ParameterError, match="k_g must be > 0"):
        sweep_gains([-1.0], [1.0], certify=False)
