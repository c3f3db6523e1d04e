"""Sampled-data MAPOF: its force path equals model.forces.control, it converges to the
exact hybrid simulator as the rate grows, and with noise the dwell rules of Eq. (11)
still hold at the sampled switches (the dwell times are what stops the chattering)."""

import numpy as np
import pytest

from mapof_hybrid.baselines import MapofSampled, simulate_zoh
from mapof_hybrid.model import paper
from mapof_hybrid.model.forces import control
from mapof_hybrid.model.geometry import virtual_goals
from mapof_hybrid.model.params import DwellTimes, Mode
from mapof_hybrid.sim.exact import simulate

C = MapofSampled(paper.GAINS, paper.GEOMETRY, paper.DWELL)


def test_scalar_force_path_equals_model_control():
    rng = np.random.default_rng(0)
    eta, zetas = paper.SCENARIO_2.eta, paper.SCENARIO_2.zetas
    for _ in range(30):
        xi, v = rng.uniform(-5, 40, 2), rng.normal(0, 3, 2)
        mode, obs = Mode(int(rng.integers(1, 5))), int(rng.integers(0, 3))
        g1, g2 = virtual_goals(zetas[obs], eta, paper.GEOMETRY)
        ref = control(int(mode), xi, v, paper.GAINS, eta, zetas[obs], g1, g2)
        np.testing.assert_allclose(C.control(mode, obs, xi, v, eta, zetas), ref, rtol=1e-13)


def test_converges_to_the_exact_simulator():
    tr = simulate(paper.SCENARIO_1, paper.GAINS, paper.GEOMETRY, paper.DWELL)
    run = simulate_zoh(paper.SCENARIO_1, C, rate=500.0, horizon=15.0)
    sw = [(run.t[k], run.tags[k - 1], run.tags[k]) for k in range(1, len(run.tags))
          if run.tags[k] != run.tags[k - 1]]
    assert [(a, b) for _, a, b in sw] == [(int(e.from_mode), int(e.to_mode)) for e in tr.events]
    for (t, _, _), e in zip(sw, tr.events, strict=True):
        assert abs(t - e.t) <= 2.0 / 500.0  # within two samples (the paths differ by O(dt))
    assert run.time_to_target == pytest.approx(tr.time_to_target, abs=0.02)
    d_exact = tr.min_distance[0][0]
    assert run.clearance()[0][0] == pytest.approx(d_exact, abs=0.02)


def _stays(run):
    t_sw = [run.t[k] for k in range(1, len(run.tags)) if run.tags[k] != run.tags[k - 1]]
    modes = [run.tags[0]] + [run.tags[k] for k in range(1, len(run.tags))
                             if run.tags[k] != run.tags[k - 1]]
    return t_sw, modes


def test_dwell_rules_hold_under_noise_and_nodwell_switches_more():
    sc = paper.SCENARIO_1
    runs = {}
    for name, dw in (("dwell", paper.DWELL), ("nodwell", DwellTimes(0.0, 0.0))):
        c = MapofSampled(paper.GAINS, paper.GEOMETRY, dw, name=name)
        runs[name] = simulate_zoh(sc, c, noise=0.3, rng=np.random.default_rng(3), horizon=12.0)
    t_sw, modes = _stays(runs["dwell"])
    # corollary rules: out of a stable mode that was not entered from 4, wait T_D1
    # (a switch into mode 4 is immediate); every such stay lasts >= T_D1 to the sample
    for j in range(1, len(t_sw)):
        prev, cur, nxt = modes[j - 1], modes[j], modes[j + 1]
        if cur != 4 and nxt != 4:
            need = paper.DWELL.T_D2 if prev == 4 else paper.DWELL.T_D1
            assert t_sw[j] - t_sw[j - 1] >= need - 1e-9
    n_dw, n_no = len(t_sw), len(_stays(runs["nodwell"])[0])
    assert n_no > n_dw  # measured here: noise near a zone boundary makes it chatter
