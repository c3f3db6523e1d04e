"""The simulator under non-preset Partitions: every zone change is located.

Independent check: the zone of Eq. (10) evaluated directly (zone_of) at densely sampled
points of the exact trajectory must equal the zone the simulator recorded for that time
(HybridTrajectory.zone_changes); a boundary missing from Partition's boundaries would
leave a zone change unrecorded.
"""

import itertools

import numpy as np
import pytest

from mapof_hybrid.model import paper
from mapof_hybrid.model.geometry import zone_of
from mapof_hybrid.model.partition import CHOICES, Partition
from mapof_hybrid.sim.exact import simulate

CASES = [Partition(cone=c, rotation=r, goal_reference="circle", goal_distance=d)
         for c, r, d in itertools.product(CHOICES["cone"], CHOICES["rotation"], (4.5, 6.0))]
CASES.append(Partition(cone="p12_printed", goal_side="index", goal_distance=10.0,
                       goal_direction="normal", rotation="row"))


@pytest.mark.parametrize("p", CASES, ids=lambda p: p.value)
def test_recorded_zones_equal_direct_zones(p):
    sc = paper.SCENARIO_1
    tr = simulate(sc, paper.GAINS, paper.GEOMETRY, paper.DWELL, reading=p, horizon=12.0)
    changes = tr.zone_changes
    ts = np.linspace(0.0, tr.t_end, 1500)
    xi = tr.state(ts)[0]
    times = np.array([t for t, _, _ in changes])
    far = np.min(np.abs(ts[:, None] - times[None, :]), axis=1) > 1e-6
    for t, x in zip(ts[far], xi[far], strict=True):
        k = int(np.searchsorted(times, t, side="right")) - 1
        recorded = changes[k][1] if changes[k][2] >= 0 else 1
        direct = zone_of(x, sc.zetas[0], sc.eta, paper.GEOMETRY, p) if np.hypot(
            *(x - sc.zetas[0])) < paper.GEOMETRY.r_d else 1
        assert int(direct) == int(recorded), (t, x)
