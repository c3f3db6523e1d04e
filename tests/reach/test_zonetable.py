"""The three-valued zone reading of reach.zonetable against zones_multi (Eq. 10).

For random points the zone and active obstacle of ``zones_multi`` must be among the
pairs that ``Rows.possible`` allows for the point's sign vector, also with random rows
made uncertain (sign 0): the reading must never exclude the true zone.
"""

import numpy as np
import pytest

from mapof_hybrid.model import paper
from mapof_hybrid.model.geometry import Reading, zones_multi
from mapof_hybrid.reach.zonetable import ALL, rows_of


@pytest.mark.parametrize("sc", [paper.SCENARIO_1, paper.SCENARIO_2], ids=["s1", "s2"])
def test_possible_contains_the_true_zone(sc):
    rows = rows_of(sc, paper.GEOMETRY, Reading.CORRECTED)
    rng = np.random.default_rng(3)
    lo = np.min(sc.zetas, axis=0) - 10.0
    hi = np.max(sc.zetas, axis=0) + 10.0
    pts = rng.uniform(lo, hi, (3000, 2))
    S = rows.signs_at(pts)
    keep = np.all(S != 0, axis=1)
    pts, S = pts[keep], S[keep]
    zone, act = zones_multi(pts, sc.zetas, sc.eta, paper.GEOMETRY, Reading.CORRECTED)
    exact_hits = 0
    for i in range(len(pts)):
        sv = S[i].copy()
        poss = rows.possible(tuple(int(x) for x in sv))
        assert poss == ALL or (int(zone[i]), int(act[i])) in poss
        exact_hits += poss == frozenset({(int(zone[i]), int(act[i]))})
        sv[rng.random(len(sv)) < 0.15] = 0
        poss = rows.possible(tuple(int(x) for x in sv))
        assert poss == ALL or (int(zone[i]), int(act[i])) in poss
    # a reading that always answered ALL would pass the above: it must also decide
    assert exact_hits > 0.95 * len(pts)
