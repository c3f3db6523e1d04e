"""reach.dwellcross: a guard crossed while the dwell of the zone across it runs out.

A constructed fork: under ``prompt`` with a design that keeps out of the security disks
(k_eta 4.5, k_d 7.5, k_g 3.0), starts at rest near x = -5.8 m switch to mode 2 at about
0.28 s and back to mode 1 where they cross a wedge line of obstacle 0; below a line of
starts (found here by bisection on exact runs) they cross it before ``T_D1`` = 1.6 s has
elapsed and switch when the dwell ends, above it they switch at the crossing itself. A
box across that line holds both causes. Independent reference: exact runs of the
simulator (the switch's elapsed time is exactly ``T_D1`` for the early crossers).
"""

import dataclasses

import numpy as np
import pytest

from mapof_hybrid.model import paper
from mapof_hybrid.reach.boxbound import box_bound
from mapof_hybrid.sim import simulate, simulate_batch

SC, GEO, DW = paper.SCENARIO_2, paper.GEOMETRY, paper.DWELL
GAINS = dataclasses.replace(paper.GAINS, k_eta=4.5, k_d=7.5, k_g=3.0)
X = -5.8


def _second_switch_after_first(y: float) -> float:
    ev = simulate(SC.with_start((X, y)), GAINS, GEO, DW, rules="prompt").events
    return ev[1].t - ev[0].t


@pytest.fixture(scope="module")
def fork_y() -> float:
    a, b = -3.26, -3.24  # expiry switch at a, crossing switch at b (checked)
    assert abs(_second_switch_after_first(a) - DW.T_D1) < 1e-9
    assert _second_switch_after_first(b) > DW.T_D1 + 1e-4
    while b - a > 1e-9:
        m = 0.5 * (a + b)
        if abs(_second_switch_after_first(m) - DW.T_D1) < 1e-9:
            a = m
        else:
            b = m
    return 0.5 * (a + b)


@pytest.mark.parametrize("h", [5e-4, 2e-3])
def test_a_box_across_the_expiry_line_is_decided_and_holds_both_causes(fork_y, h):
    lo, hi = [X - h, fork_y - h, 0.0, 0.0], [X + h, fork_y + h, 0.0, 0.0]
    b = box_bound(SC, GAINS, GEO, DW, lo, hi, rules="prompt")
    assert b.reaches_target, b.reason
    assert b.clearance_lower_bound is not None and b.clearance_lower_bound > 0.05
    rng = np.random.default_rng(4)
    pts = list(rng.uniform(lo[:2], hi[:2], (80, 2)))
    pts += [np.array([X, fork_y + s]) for s in (-1e-9, 0.0, 1e-9, -1e-6, 1e-6)]
    runs = simulate_batch([SC.with_start((float(p[0]), float(p[1]))) for p in pts], GAINS,
                          GEO, DW, rules="prompt")
    causes = set()
    for r in runs:
        assert r.termination.name == "TARGET_REACHED"
        assert min(r.clearance) >= b.clearance_lower_bound - 1e-9
        dt = r.events[1].t - r.events[0].t
        causes.add("expiry" if abs(dt - DW.T_D1) < 1e-9 else "crossing")
    assert causes == {"expiry", "crossing"}
