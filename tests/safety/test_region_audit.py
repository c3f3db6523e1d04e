"""Auditing a region map with independent exact runs (safety.region_audit)."""

from __future__ import annotations

import math

import pytest

from mapof_hybrid import paper
from mapof_hybrid.errors import ParameterError
from mapof_hybrid.safety.region import Label, Leaf, RegionMap, certify_region
from mapof_hybrid.safety.region_audit import audit_region
from mapof_hybrid.sim.clearance import trajectory_clearance
from mapof_hybrid.sim.exact import simulate

ARGS = (paper.GAINS, paper.GEOMETRY, paper.DWELL)
S2 = paper.SCENARIO_2


def _map(leaves, lo, hi):
    fr = {lab.value: 0.0 for lab in Label}
    return RegionMap("unknown", tuple(leaves), fr, None, None, len(leaves), 0.0, 0.05,
                     "corollary", "fake", (lo, hi))


def test_false_promises_are_found_and_replay():
    # y in [0, 4] at x near -5 holds both violating and safe starts (docs/safety.md);
    # a map calling the lower half safe and the upper half unsafe must be caught twice
    lo, mid, hi = (-5.5, 0.0, 0.0, 0.0), 2.0, (-4.5, 4.0, 0.0, 0.0)
    leaves = [Leaf(lo, (hi[0], mid, 0.0, 0.0), Label.SAFE, 1.0, None, math.inf),
              Leaf((lo[0], mid, 0.0, 0.0), hi, Label.UNSAFE, None, 0.01, 0.0)]
    a = audit_region(_map(leaves, lo, hi), S2, *ARGS, n=60, seed=3)
    assert not a.sound and a.violating_in_safe and a.safe_in_unsafe
    assert a.runs == 60 and sum(a.by_label.values()) == 60
    for w, bad in ((a.violating_in_safe[0], True), (a.safe_in_unsafe[0], False)):
        d = trajectory_clearance(simulate(S2.with_start(w[:2]), *ARGS)).distance
        assert d == pytest.approx(w[4], abs=1e-9) and (d < 0.05) == bad


def test_a_proved_tube_map_passes_its_audit():
    lo, hi = (-5.01, 1.99, 0.0, 0.0), (-4.99, 2.01, 0.0, 0.0)
    m = certify_region(paper.SCENARIO_1, *ARGS, lo, hi, rules="corollary", method="tube")
    a = audit_region(m, paper.SCENARIO_1, *ARGS, n=100)
    assert a.sound and a.violating == 0 and a.by_label["safe"] == 100


def test_bad_n():
    lo, hi = (0.0, 0.0, 0.0, 0.0), (1.0, 1.0, 0.0, 0.0)
    with pytest.raises(ParameterError, match="n must"):
        audit_region(_map([], lo, hi), S2, *ARGS, n=0)
