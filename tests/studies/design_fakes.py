"""FAKE region certifier and leaf method for the design-bundle tests. NOT SOUND.

They have the signatures of ``mapof_hybrid.safety.region.certify_region`` /
``certify_leaf`` (docs: /work/briefs/region_api.md, docs/design.md) so that the bundle
logic (writing, verification, tampering, the Pareto front) is tested for real; their
numbers are not bounds: the "lower bound" of a box is the smallest exact clearance of
the runs from its corners minus 0.5 m. Deterministic, so a leaf re-certifies to the
same number.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from mapof_hybrid.reach.result import BoxBound
from mapof_hybrid.sim import simulate_batch

FAKE_MARGIN = 0.5
CALLS: dict[str, int] = {"region": 0, "leaf": 0}
#: the executor each fake region call was given
EXECUTORS: list[Any] = []


def fake_certify_leaf(scenario, gains, geometry, dwell, lo, hi, *, rules, radius=0.05,
                      horizon=60.0, method="set") -> BoxBound:
    CALLS["leaf"] += 1
    xs = sorted({lo[0], hi[0]})
    ys = sorted({lo[1], hi[1]})
    scs = [scenario.with_start((x, y)) for x in xs for y in ys]
    rs = simulate_batch(scs, gains, geometry, dwell, rules=rules, horizon=horizon)
    lb = min(min(r.clearance) for r in rs) - FAKE_MARGIN
    return BoxBound(lb, None, all(r.time_to_target is not None for r in rs), math.inf,
                    reason="fake")


@dataclass(frozen=True)
class FakeRegionMap:
    verdict: str
    leaves: tuple[dict[str, Any], ...]
    area_fractions: dict[str, float]
    clearance_lower_bound: float | None
    boxes: int
    method: str = "fake"
    t_claim: float = math.inf
    rules: str = ""
    extra: dict[str, Any] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        return {"verdict": self.verdict, "clearance_lower_bound": self.clearance_lower_bound,
                "counterexample": None, "boxes": self.boxes, "t_claim": None,
                "area_fractions": self.area_fractions, "leaves": list(self.leaves),
                "method": self.method}


def fake_certify_region(scenario, gains, geometry, dwell, lo, hi, *, rules, radius=0.05,
                        horizon=60.0, method="set", max_boxes=100, min_width=0.0,
                        executor=None, store=None, progress=None) -> FakeRegionMap:
    """Split the (x, y) box into 2 x 2 leaves; a leaf is safe when the fake bound is."""
    CALLS["region"] += 1
    EXECUTORS.append(executor)
    leaves = []
    mx, my = 0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])
    for x0, x1 in ((lo[0], mx), (mx, hi[0])):
        for y0, y1 in ((lo[1], my), (my, hi[1])):
            a, b = (x0, y0, lo[2], lo[3]), (x1, y1, hi[2], hi[3])
            bb = fake_certify_leaf(scenario, gains, geometry, dwell, a, b, rules=rules,
                                   radius=radius, horizon=horizon, method=method)
            safe = bb.clearance_lower_bound > radius and bb.reaches_target
            leaves.append({"lo": list(a), "hi": list(b), "label": "safe" if safe else "unknown",
                           "clearance_lower_bound": bb.clearance_lower_bound,
                           "clearance_upper_bound": None})
    n_safe = sum(lf["label"] == "safe" for lf in leaves)
    fr = {"safe": n_safe / 4, "unsafe": 0.0, "mixed": 0.0, "unknown": 1 - n_safe / 4}
    proved = n_safe == 4
    return FakeRegionMap("proved" if proved else "unknown", tuple(leaves), fr,
                         min(lf["clearance_lower_bound"] for lf in leaves) if proved else None,
                         4)
