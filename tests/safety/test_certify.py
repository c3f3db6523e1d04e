"""Certification of collision avoidance over a start box (mapof_hybrid.safety.certify).

Every "proved" verdict is attacked: dense and random sampling of the box (exact runs,
exact clearance) must never find a clearance below the certified bound. Boxes that
contain violating starts (Scenario 2, start (-5, 0): 4.3 cm from obstacle 1) must never
be proved.
"""

import math

import numpy as np
import pytest

from mapof_hybrid import paper
from mapof_hybrid.errors import ParameterError
from mapof_hybrid.safety.certify import StartBox, certify_start_set
from mapof_hybrid.safety.tube import log_norm, tube_certificate
from mapof_hybrid.sim.clearance import trajectory_clearance
from mapof_hybrid.sim.exact import simulate
from mapof_hybrid.sim.flow import mode_flow

G, GEO, DW = paper.GAINS, paper.GEOMETRY, paper.DWELL
S1 = paper.SCENARIO_1


def _clearance(sc, start, velocity=(0.0, 0.0), **kw):
    s = sc.with_start(start)
    s = type(s)(start=s.start, target=s.target, obstacles=s.obstacles,
                start_velocity=tuple(velocity))
    return trajectory_clearance(simulate(s, G, GEO, DW, **kw)).distance


def _attack(sc, box, vbox, n, rng, **kw):
    """Smallest exact clearance over corners, edge midpoints and n random starts."""
    xs = [box[0], 0.5 * (box[0] + box[1]), box[1]]
    ys = [box[2], 0.5 * (box[2] + box[3]), box[3]]
    pts = [((x, y), (0.0, 0.0)) for x in xs for y in ys]
    for _ in range(n):
        p = (rng.uniform(box[0], box[1]), rng.uniform(box[2], box[3]))
        v = (0.0, 0.0) if vbox is None else (rng.uniform(vbox[0], vbox[1]),
                                             rng.uniform(vbox[2], vbox[3]))
        pts.append((p, v))
    return min(_clearance(sc, p, v, **kw) for p, v in pts)


def test_scenario1_box_is_proved_and_sampling_never_breaks_the_bound():
    hw = 0.02
    box = (-5 - hw, -5 + hw, 2 - hw, 2 + hw)
    cert = certify_start_set(S1, G, GEO, DW, box)
    assert cert.verdict == "proved" and cert.counterexample is None
    assert math.isinf(cert.t_claim)  # the whole run, tail after the target included
    lb = cert.clearance_lower_bound
    sampled = _attack(S1, box, None, 40, np.random.default_rng(1))
    assert lb <= sampled and lb <= cert.sampled_min
    # close to the sampled minimum (3.11 m): the tube must stay outside r_m = 3 m
    assert sampled - lb < 0.15
    assert cert.boxes >= len(cert.leaves) >= 1
    d = cert.as_dict()
    assert set(d) >= {"verdict", "clearance_lower_bound", "counterexample", "boxes"}


def test_velocity_box_is_proved_and_unbroken():
    box = (-5.005, -4.995, 1.995, 2.005)
    vbox = (-0.01, 0.01, -0.01, 0.01)
    cert = certify_start_set(S1, G, GEO, DW, box, vbox)
    assert cert.verdict == "proved"
    assert cert.clearance_lower_bound <= _attack(S1, box, vbox, 25, np.random.default_rng(2))


def test_tube_bound_holds_on_the_boundary_of_its_ball():
    """The tube of one centre run against starts on the edge of its deviation ball."""
    tr = simulate(S1, G, GEO, DW)
    rho0 = 0.002
    res = tube_certificate(tr, rho0, 0.0)
    assert res.certified and res.lower_bound < trajectory_clearance(tr).distance
    for phi in np.linspace(0.0, 2 * np.pi, 24, endpoint=False):
        p = (S1.start[0] + rho0 * np.cos(phi), S1.start[1] + rho0 * np.sin(phi))
        assert _clearance(S1, p) >= res.lower_bound


def test_horizon_claim_is_not_a_proof():
    cert = certify_start_set(S1, G, GEO, DW, (-5.005, -4.995, 1.995, 2.005), horizon=2.0)
    assert cert.verdict == "proved_until" and cert.t_claim == pytest.approx(2.0)
    assert not cert.proved and "horizon" in cert.reason
    d = cert.as_dict()
    assert d["verdict"] == "proved_until" and d["t_claim"] == pytest.approx(2.0)
    assert all(b.status == "proved_until" for b in cert.leaves)


def test_scenario2_near_collision_box_is_violated_with_a_real_counterexample():
    box = (-5.05, -4.95, -0.05, 0.05)
    cert = certify_start_set(paper.SCENARIO_2, G, GEO, DW, box, max_boxes=8)
    assert cert.verdict == "violated"
    ce = cert.counterexample
    assert box[0] <= ce.start[0] <= box[1] and box[2] <= ce.start[1] <= box[3]
    d = trajectory_clearance(simulate(ce, G, GEO, DW)).distance
    assert d < 0.05 and d == pytest.approx(cert.sampled_min, abs=1e-12)


def test_box_with_safe_centre_but_violating_corner_is_never_proved():
    # centre (-5, -0.2) passes 5.5 cm from obstacle 1, the edge y = -0.1 at 4.9 cm
    box = (-5.1, -4.9, -0.3, -0.1)
    assert _clearance(paper.SCENARIO_2, (-5.0, -0.2)) > 0.05
    cert = certify_start_set(paper.SCENARIO_2, G, GEO, DW, box, max_boxes=4, max_depth=1)
    assert cert.verdict in ("violated", "unknown")
    assert cert.verdict == "violated"  # a corner at y = -0.1 is found
    assert _clearance(paper.SCENARIO_2, cert.counterexample.start) < 0.05


def test_a_larger_radius_is_not_proved_when_the_box_comes_closer():
    # Scenario 1 passes 3.11 m from the obstacle: a radius of 3.2 m is violated
    cert = certify_start_set(S1, G, GEO, DW, (-5.005, -4.995, 1.995, 2.005), radius=3.2,
                             max_boxes=4)
    assert cert.verdict == "violated"


def test_log_norm_bounds_the_exponential():
    from scipy.linalg import expm

    from mapof_hybrid.model.modes import block_matrix

    for mode in (1, 2, 4):
        f = mode_flow(G, mode, [18.0, -1.0], [6.0, 0.0], [6.0, 4.5], [6.0, -4.5])
        mu = log_norm(f)
        B = block_matrix(G, mode)
        for u in (0.01, 0.1, 0.5, 1.0):
            assert np.linalg.norm(expm(B * u), 2) <= math.exp(mu * u) * (1 + 1e-12)


def test_start_box_split_and_corners():
    b = StartBox((0.0, 0.0, 0.0, 0.0), (2.0, 1.0, 0.0, 0.0))
    b1, b2 = b.split()
    assert b1.hi[0] == 1.0 and b2.lo[0] == 1.0 and b1.depth == 1
    assert len(b.corners()) == 4


def test_bad_input():
    with pytest.raises(ParameterError, match="start_box"):
        certify_start_set(S1, G, GEO, DW, (1.0, 0.0, 0.0, 1.0))
    with pytest.raises(ParameterError, match="velocity_box"):
        certify_start_set(S1, G, GEO, DW, (0.0, 1.0, 0.0, 1.0), (0.0, 1.0, 0.0))
    with pytest.raises(ParameterError, match="radius"):
        certify_start_set(S1, G, GEO, DW, (0.0, 1.0, 0.0, 1.0), radius=-1.0)


def test_falsifier_restricted_to_a_proved_box_never_beats_the_bound():
    from mapof_hybrid.safety.falsify import falsify
    from mapof_hybrid.safety.space import space_from_dict

    box = (-5.02, -4.98, 1.98, 2.02)
    cert = certify_start_set(S1, G, GEO, DW, box)
    assert cert.verdict == "proved"
    lb = cert.clearance_lower_bound
    space = space_from_dict({"start": [[box[0], box[1]], [box[2], box[3]]],
                             "target": list(S1.target), "obstacles": [list(S1.obstacles[0])]})
    for optimizer in ("random", "de"):
        res = falsify(space, optimizer=optimizer, budget=30, seed=3, radius=lb)
        assert res.evaluations > 0 and min(res.history) >= 0.0  # clearance >= bound


def test_box_around_a_falsifier_counterexample_is_violated():
    # found by falsify(preset_space("scenario2"), optimizer="cmaes", budget=60, seed=0):
    # clearance 2.8 mm from obstacle 1 (docs/safety.md)
    start = (-5.389856097177919, 0.7834996615895875)
    box = (start[0] - 0.05, start[0] + 0.05, start[1] - 0.05, start[1] + 0.05)
    cert = certify_start_set(paper.SCENARIO_2, G, GEO, DW, box, max_boxes=4)
    assert cert.verdict == "violated"
    assert _clearance(paper.SCENARIO_2, cert.counterexample.start) < 0.01
