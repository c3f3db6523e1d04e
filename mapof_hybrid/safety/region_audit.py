"""Audit a region map against an independent sample of exact runs.

A ``safe`` leaf promises that every start in it keeps the radius; an ``unsafe`` leaf
that every start violates. :func:`audit_region` draws seeded uniform starts over the
map's region, runs each exactly (:func:`mapof_hybrid.sim.simulate_batch`, the batch
engine that repeats the reference's decisions), finds the leaf of each start and
counts the broken promises: violating starts in safe leaves and safe starts in unsafe
leaves (both must be 0 for a sound map). Starts on a shared face belong to every leaf
that contains them (closed boxes), so a promise is checked against each.

Units: m, m/s, s.

References
----------
Archila, Vande Wouwer, Schiffer, Section V (mu = 5 cm).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..model.params import DwellTimes, Gains, Geometry, Scenario, check_scenario
from .region import Label, RegionMap

__all__ = ["RegionAudit", "audit_region"]


@dataclass(frozen=True)
class RegionAudit:
    """Result of :func:`audit_region`.

    Attributes
    ----------
    runs : int
        Exact runs made (infeasible starts, e.g. inside a security disk, are skipped).
    violating : int
        Runs closer than the radius to an obstacle.
    by_label : dict
        Runs per label of the leaf that contains the start.
    violating_in_safe : tuple
        ``(x, y, vx, vy, clearance)`` of every violating start inside a safe leaf.
    safe_in_unsafe : tuple
        The same for every start that keeps the radius inside an unsafe leaf.
    """

    runs: int
    violating: int
    by_label: dict[str, int]
    violating_in_safe: tuple[tuple[float, ...], ...]
    safe_in_unsafe: tuple[tuple[float, ...], ...]

    @property
    def sound(self) -> bool:
        """No broken promise found."""
        return not self.violating_in_safe and not self.safe_in_unsafe

    def as_dict(self) -> dict[str, Any]:
        return {"runs": self.runs, "violating": self.violating, "by_label": self.by_label,
                "violating_in_safe": [list(w) for w in self.violating_in_safe],
                "safe_in_unsafe": [list(w) for w in self.safe_in_unsafe], "sound": self.sound}


def audit_region(
    rmap: RegionMap, scenario: Scenario, gains: Gains, geometry: Geometry, dwell: DwellTimes,
    *, n: int = 5000, seed: int = 0, horizon: float = 60.0, reading: str = "corrected",
) -> RegionAudit:
    """Check ``rmap``'s safe and unsafe leaves against ``n`` seeded uniform exact runs.

    Parameters
    ----------
    rmap : RegionMap
    scenario : Scenario
        Target and obstacles the map was made for (its start is ignored).
    gains, geometry, dwell : Gains, Geometry, DwellTimes
        As for the map.
    n : int, default 5000
    seed : int, default 0
    horizon, reading
        As for the map.

    Returns
    -------
    RegionAudit

    Raises
    ------
    ParameterError
        ``n`` < 1.
    """
    from ..sim.batch import simulate_batch

    if not (isinstance(n, int) and n >= 1):
        raise ParameterError(f"n must be an integer >= 1, got {n!r}")
    lo, hi = (np.asarray(v, float) for v in rmap.region)
    pts = lo + np.random.default_rng(seed).random((n, 4)) * (hi - lo)
    scs, kept = [], []
    for p in pts:
        sc = replace(scenario, start=(float(p[0]), float(p[1])),
                     start_velocity=(float(p[2]), float(p[3])), name="audit")
        try:
            check_scenario(sc, geometry)
        except ParameterError:
            continue
        scs.append(sc)
        kept.append(p)
    res = simulate_batch(scs, gains, geometry, dwell, rules=rmap.rules, horizon=horizon,
                         reading=reading) if scs else []
    L = np.array([lf.lo for lf in rmap.leaves], float)
    H = np.array([lf.hi for lf in rmap.leaves], float)
    labels = [lf.label for lf in rmap.leaves]
    by_label = {lab.value: 0 for lab in Label}
    bad_safe: list[tuple[float, ...]] = []
    bad_unsafe: list[tuple[float, ...]] = []
    violating = 0
    r = rmap.radius
    for p, out in zip(kept, res, strict=True):
        d = min(out.clearance, default=float("inf"))
        violating += d < r
        inside = np.flatnonzero(np.all((L <= p) & (p <= H), axis=1))
        if len(inside):
            by_label[labels[int(inside[0])].value] += 1
        for i in inside:
            if labels[i] is Label.SAFE and d < r:
                bad_safe.append((*map(float, p), float(d)))
            if labels[i] is Label.UNSAFE and d >= r:
                bad_unsafe.append((*map(float, p), float(d)))
    return RegionAudit(len(kept), int(violating), by_label, tuple(bad_safe), tuple(bad_unsafe))
