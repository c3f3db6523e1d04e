"""reach.band: the slab linear programme against scipy's HiGHS, and the start-by-start
crossing against exact runs.

Independent references: :func:`scipy.optimize.linprog` (a simplex / interior-point
solver) for :func:`slab_min`; exact runs of :func:`mapof_hybrid.sim.simulate_batch` for
the crossing (their switch times and clearances must lie inside what the enclosure
promises).
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from mapof_hybrid.model import paper
from mapof_hybrid.reach import box_bound
from mapof_hybrid.reach.band import slab_min
from mapof_hybrid.sim import simulate_batch

P = (paper.GAINS, paper.GEOMETRY, paper.DWELL)


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 7), st.integers(0, 2**31 - 1), st.sampled_from(["both", "lo", "hi", "eq"]))
def test_slab_min_is_the_linear_programme(k, seed, kind):
    rng = np.random.default_rng(seed)
    c0, lin, d = rng.normal(), rng.normal(size=k), rng.normal(size=k)
    if rng.random() < 0.3:
        d[rng.integers(k)] = 0.0
    t = rng.uniform(-1.2, 1.2) * np.abs(d).sum()
    w = rng.uniform(0, 0.5) * np.abs(d).sum()
    a, b = {"both": (t - w, t + w), "lo": (t, np.inf), "hi": (-np.inf, t),
            "eq": (t, t)}[kind]
    got = slab_min(np.array([c0]), lin[None], d[None], np.array([a]), np.array([b]))[0]
    A, ub = [], []
    if np.isfinite(b):
        A.append(d), ub.append(b)
    if np.isfinite(a):
        A.append(-d), ub.append(-a)
    res = linprog(lin, A_ub=np.array(A), b_ub=np.array(ub), bounds=[(-1, 1)] * k,
                  method="highs")
    if res.status == 2:  # infeasible: no state in the slab
        assert got == np.inf or abs(np.abs(d).sum() - abs(t)) < 1e-9
    else:
        assert res.status == 0
        assert got <= c0 + res.fun + 1e-9  # a lower bound (what soundness needs) ...
        assert got >= c0 + res.fun - 1e-7  # ... and the exact one


def test_shallow_exit_from_a_security_disk_is_certified_and_sound():
    # Scenario 2, starts at rest around (-5, 1.6): a 41 ms visit to mode 4 at obstacle 0
    # (3 -> 4 -> 3), then a pass 2.3 cm from obstacle 1. The exit times spread +-8 ms
    # across the 3 cm box, so the slope over one window holds 0 (events.cross refuses);
    # start by start it is positive, and the box is decided: every start violates.
    lo, hi = (-5.015, 1.585, 0, 0), (-4.985, 1.615, 0, 0)
    b = box_bound(paper.SCENARIO_2, *P, lo, hi, rules="corollary")
    assert b.reaches_target and b.clearance_upper_bound < paper.MU_MIN
    rng = np.random.default_rng(0)
    pts = np.vstack([rng.uniform(lo[:2], hi[:2], (300, 2)),
                     [[lo[0], lo[1]], [lo[0], hi[1]], [hi[0], lo[1]], [hi[0], hi[1]]]])
    rs = simulate_batch([paper.SCENARIO_2.with_start(tuple(p)) for p in pts], *P)
    cl = np.array([min(r.clearance) for r in rs])
    assert len({tuple(int(e.to_mode) for e in r.events) for r in rs}) == 1
    assert b.clearance_lower_bound <= cl.min() and cl.max() <= b.clearance_upper_bound


def test_a_visit_to_r_m_shorter_than_its_entry_spread_is_certified_and_sound():
    """Scenario 2 under PROMPT, starts at rest in a 3 x 1.6 cm box at (-4.45, -2.85):
    mode 2 grazes obstacle 0's security disk, a 19-22 ms visit to mode 4 whose entry
    times spread over more than the visit. One window's root remainder at the entry
    (7 ms) put some exits before their entries; the band crossing at the entry (2 ms),
    and the exit's grid begun where the entry's guard still holds every start inside
    (the phase scan certifies the rest), decide the box: 0.3.1 left it unknown."""
    lo, hi = (-4.46875, -2.859375, 0, 0), (-4.4375, -2.84375, 0, 0)
    b = box_bound(paper.SCENARIO_2, *P, lo, hi, rules="prompt")
    assert b.reaches_target and b.clearance_lower_bound is not None
    rng = np.random.default_rng(1)
    pts = np.vstack([rng.uniform(lo[:2], hi[:2], (200, 2)),
                     [[lo[0], lo[1]], [lo[0], hi[1]], [hi[0], lo[1]], [hi[0], hi[1]]]])
    rs = simulate_batch([paper.SCENARIO_2.with_start(tuple(p)) for p in pts], *P,
                        rules="prompt")
    seqs = {tuple(int(e.to_mode) for e in r.events) for r in rs}
    assert len(seqs) == 1 and next(iter(seqs))[:4] == (2, 4, 2, 1)
    visits = np.array([r.events[2].t - r.events[1].t for r in rs])
    entries = np.array([r.events[1].t for r in rs])
    assert visits.max() < 0.03 and entries.max() - entries.min() > visits.min()
    cl = np.array([min(r.clearance) for r in rs])
    assert b.clearance_lower_bound <= cl.min() and cl.max() <= b.clearance_upper_bound


@pytest.mark.parametrize("rules", ["corollary", "prompt"])
def test_band_boxes_in_the_collision_band_are_sound(rules):
    # boxes across the band of shallow visits (x = -6 .. -4, y = 1.2 .. 2.6): whatever
    # the engine decides must bracket every sampled start
    rng = np.random.default_rng({"corollary": 4, "prompt": 5}[rules])
    for _ in range(6):
        c = rng.uniform([-6.0, 1.2], [-4.0, 2.6])
        w = rng.choice([0.01, 0.03])
        lo, hi = (c[0] - w / 2, c[1] - w / 2, 0, 0), (c[0] + w / 2, c[1] + w / 2, 0, 0)
        b = box_bound(paper.SCENARIO_2, *P, lo, hi, rules=rules)
        pts = rng.uniform(lo[:2], hi[:2], (60, 2))
        rs = simulate_batch([paper.SCENARIO_2.with_start(tuple(p)) for p in pts], *P,
                            rules=rules)
        cl = np.array([min(r.clearance) for r in rs])
        if b.clearance_lower_bound is not None:
            assert cl.min() >= b.clearance_lower_bound - 1e-12
        if b.clearance_upper_bound is not None:
            assert cl.max() <= b.clearance_upper_bound + 1e-12
        if b.reaches_target:
            assert all(r.time_to_target is not None for r in rs)
