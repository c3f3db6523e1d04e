"""Corners of the zone partition on the runs: two boundaries uncertain at one switch.

A design that keeps out of the security disks (prompt, k_eta 4.5, k_d 7.5, k_g 3.0) has
starts at rest near (-4.33, 8.50) whose runs meet obstacle 0's detection circle where the
bisector between obstacles 0 and 1 crosses it (0.80 s): the window of the circle's row
has the bisector uncertain too, and the fork after it a branch no sampled start takes.
Two changes of 0.3.5 decide these boxes: the window reads the other uncertain row
three-valued (its checks hold for either sign) instead of refusing, and a fork's branch
without a sampled start is proposed by the run continued from its centre state moved onto
its side of the cutting rows. Independent reference: exact runs from the boxes.
"""

import dataclasses

import numpy as np
import pytest

from mapof_hybrid.model import paper
from mapof_hybrid.reach.boxbound import box_bound
from mapof_hybrid.sim import simulate_batch

SC, GEO, DW = paper.SCENARIO_2, paper.GEOMETRY, paper.DWELL
GAINS = dataclasses.replace(paper.GAINS, k_eta=4.5, k_d=7.5, k_g=3.0)
W = 2.0 ** -10  # the region map's smallest boxes, m


@pytest.mark.parametrize("lo", [(-4.3330078125, 8.5), (-4.34375, 8.501953125),
                                (-4.330078125, 8.5)])
def test_a_box_at_a_corner_is_decided_and_its_starts_agree(lo):
    a = [lo[0], lo[1], 0.0, 0.0]
    b = [lo[0] + W, lo[1] + W, 0.0, 0.0]
    bb = box_bound(SC, GAINS, GEO, DW, a, b, rules="prompt")
    assert bb.reaches_target, bb.reason
    assert bb.clearance_lower_bound is not None and bb.clearance_lower_bound > 0.05
    rng = np.random.default_rng(8)
    pts = list(rng.uniform(a[:2], b[:2], (60, 2))) + [np.array(a[:2]), np.array(b[:2])]
    runs = simulate_batch([SC.with_start((float(p[0]), float(p[1]))) for p in pts], GAINS,
                          GEO, DW, rules="prompt")
    for r in runs:
        assert r.termination.name == "TARGET_REACHED"
        assert min(r.clearance) >= bb.clearance_lower_bound - 1e-9
