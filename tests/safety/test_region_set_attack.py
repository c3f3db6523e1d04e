"""The set method's promises attacked where they are weakest, through the region driver.

Regions in the band of Section V-B's start region where the switching sequences of
neighbouring starts meet (the band y in [-0.55, 2.63] m where starts at rest violate under
the paper's rules, and its edge), under each rule set. Every decided leaf is sampled
(corners, edge midpoints, centre, seeded random starts), each start run by the batch
simulator (an independent code path from the set engine): a start in a ``safe`` leaf must
keep at least the leaf's certified lower bound and reach the target; a start in an
``unsafe`` leaf must come closer than the radius and not exceed the upper bound. These are
the checks of docs/safety.md "The maps measured", kept small enough for CI.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from mapof_hybrid.model import paper
from mapof_hybrid.safety.region import Label, certify_region
from mapof_hybrid.safety.space import preset_space
from mapof_hybrid.sim import simulate_batch
from mapof_hybrid.sim.trajectory import Termination

SP = preset_space("scenario2")
S2 = SP.decode([0.5] * SP.dim, name="scenario2")
ARGS = (paper.GAINS, paper.GEOMETRY, paper.DWELL)


def _samples(lo, hi, rng, k=4):
    lo, hi = np.asarray(lo[:2], float), np.asarray(hi[:2], float)
    c = (lo + hi) / 2
    pts = [lo, hi, (lo[0], hi[1]), (hi[0], lo[1]), c,
           (lo[0], c[1]), (hi[0], c[1]), (c[0], lo[1]), (c[0], hi[1])]
    pts += list(rng.uniform(lo, hi, (k, 2)))
    return [tuple(map(float, p)) for p in pts]


def _attack(rmap, rules):
    rng = np.random.default_rng(5)
    decided = [lf for lf in rmap.leaves if lf.label in (Label.SAFE, Label.UNSAFE)]
    starts, owner = [], []
    for lf in decided:
        for p in _samples(lf.lo, lf.hi, rng):
            starts.append(replace(S2, start=p, start_velocity=(0.0, 0.0)))
            owner.append(lf)
    runs = simulate_batch(starts, *ARGS, rules=rules)
    for lf, sc, r in zip(owner, starts, runs, strict=True):
        c = min(r.clearance)
        if lf.label is Label.SAFE:
            assert c >= lf.clearance_lower_bound - 1e-9, (lf.lo, lf.hi, sc.start, c)
            assert r.termination is Termination.TARGET_REACHED, (sc.start, r.termination)
        else:
            assert c < rmap.radius, (lf.lo, lf.hi, sc.start, c)
            assert c <= lf.clearance_upper_bound + 1e-9, (lf.lo, lf.hi, sc.start, c)
    return len(decided), len(starts)


@pytest.mark.parametrize("rules, lo, hi, want", [
    # inside the band: every decided leaf is unsafe (each start passes within 5 cm)
    ("corollary", (-5.7, 0.4, 0.0, 0.0), (-5.3, 0.8, 0.0, 0.0), {Label.UNSAFE}),
    # the band's upper edge: safe and unsafe leaves side by side
    ("corollary", (-5.2, 2.4, 0.0, 0.0), (-4.8, 2.8, 0.0, 0.0), {Label.SAFE}),
    ("theorem", (-5.2, 2.4, 0.0, 0.0), (-4.8, 2.8, 0.0, 0.0), set()),
    # the remedy on the patch where the paper's rules collide
    ("prompt", (-5.7, 0.4, 0.0, 0.0), (-5.3, 0.8, 0.0, 0.0), {Label.SAFE}),
])
def test_decided_leaves_keep_their_promises(rules, lo, hi, want):
    m = certify_region(S2, *ARGS, lo, hi, rules=rules, max_boxes=120, samples=0)
    labels = {lf.label for lf in m.leaves}
    assert want <= labels, labels  # the case exercises the promise it is meant to attack
    n_leaves, n_runs = _attack(m, rules)
    assert n_runs >= 9 * n_leaves
