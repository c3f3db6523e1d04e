"""Three-valued maps of a region of starts: every leaf safe, unsafe, mixed or unknown.

:func:`certify_region` covers a box of starts ``(x, y, vx, vy)`` (a side with
``lo == hi`` is fixed, e.g. starts at rest) by leaves, each decided by a leaf method
(:func:`~mapof_hybrid.safety.region_leaf.certify_leaf`: ``"set"``, the set-based engine
:func:`mapof_hybrid.reach.box_bound`, or ``"tube"``, the exact tube; or any injected
``leaf`` with the same signature returning a :class:`~mapof_hybrid.reach.BoxBound`).
A box the method leaves undecided is halved: along ``BoxBound.split_hint`` when given,
else along its widest side relative to the region; a box whose side to split is
narrower than ``min_width``, or any box once ``max_boxes`` boxes are spent, is a leaf.

Labels (every one a promise about every start of the leaf, radius mu):

``safe``
    lower bound > mu, and the claim covers the whole run (every start reaches the
    target, tail included: ``t_claim`` inf) or, for runs limited by the horizon, up to
    the horizon (then the region is at most ``proved_until``);
``unsafe``
    upper bound < mu: every start comes closer than mu;
``mixed``
    a concrete violating start and a concrete safe start (clearance >= mu), both
    exact runs (sampled with :func:`mapof_hybrid.sim.simulate_batch`, confirmed with
    :func:`mapof_hybrid.sim.exact.simulate`), inside the leaf;
``unknown``
    otherwise.

Region verdict: ``violated`` if any leaf is unsafe or any exact run violates (the
worst violating start is the counterexample, a replayable
:class:`~mapof_hybrid.model.params.Scenario`); ``proved`` if every leaf is safe with
``t_claim`` inf; ``proved_until`` if every leaf is safe, some only up to the horizon;
``unknown`` otherwise. ``area_fractions`` are fractions of the region's volume over
its free sides (area at rest).

Boxes run as tasks of :func:`mapof_hybrid.runtime.run_tasks` (in process, a local
process pool, dask), in rounds of the largest undecided boxes (:func:`_drive`); with
``store=FILE.jsonl`` (:class:`~mapof_hybrid.safety.region_store.RegionStore`) a rerun
skips every box already decided, and a kill loses only the boxes still running. The result is a
function of the inputs alone (seeds come from the boxes).

Units: m, m/s, s.

References
----------
Archila, Vande Wouwer, Schiffer, Section V ("the minimum distance between the UAV and
the obstacle is mu = 5 cm"), Section V-B (the start region of Scenario 2).
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from enum import Enum
from pathlib import Path
from typing import Any

from ..errors import ParameterError
from ..model.geometry import Reading, as_reading
from ..model.params import DwellTimes, Gains, Geometry, Scenario
from ..model.supervisor import Rules, _rules
from ..reach.result import BoxBound
from ..runtime.executors import WorkerPool, run_tasks
from .certify import StartBox, inside_security_disk
from .evaluate import scenario_record
from .region_leaf import METHODS, certify_leaf, check_box
from .region_store import RegionStore, fingerprint
from .region_tasks import box_key, leaf_name, problem_dict, region_task

__all__ = ["Label", "Leaf", "RegionMap", "certify_leaf", "certify_region", "label_of"]

Box4 = tuple[float, float, float, float]
Witness = tuple[float, float, float, float, float]


class Label(str, Enum):
    """The label of a leaf (module docstring)."""

    SAFE = "safe"
    UNSAFE = "unsafe"
    MIXED = "mixed"
    UNKNOWN = "unknown"


@dataclass(frozen=True)
class Leaf:
    """One leaf of a region map.

    Attributes
    ----------
    lo, hi : 4-tuples
        Corners over ``(x, y, vx, vy)``, m and m/s.
    label : Label
    clearance_lower_bound, clearance_upper_bound : float | None
        The leaf method's bounds on every start's clearance, m.
    t_claim : float
        Time up to which the lower bound holds (inf: the whole run), s.
    witness_unsafe, witness_safe : tuple | None
        ``(x, y, vx, vy, clearance)`` of a concrete start of the leaf whose exact run
        violates the radius (the worst one sampled) / keeps it, clearance in m.
    reason : str
        The leaf method's reason for an undecided box.
    """

    lo: Box4
    hi: Box4
    label: Label
    clearance_lower_bound: float | None
    clearance_upper_bound: float | None
    t_claim: float
    witness_unsafe: Witness | None = None
    witness_safe: Witness | None = None
    reason: str = ""

    def as_dict(self) -> dict[str, Any]:
        """JSON record: ``lo``, ``hi``, ``label``, the two bounds and the witnesses."""
        return {"lo": list(self.lo), "hi": list(self.hi), "label": self.label.value,
                "clearance_lower_bound": self.clearance_lower_bound,
                "clearance_upper_bound": self.clearance_upper_bound,
                "t_claim": None if math.isinf(self.t_claim) else self.t_claim,
                "witness_unsafe": None if self.witness_unsafe is None else list(
                    self.witness_unsafe),
                "witness_safe": None if self.witness_safe is None else list(self.witness_safe),
                "reason": self.reason}


@dataclass(frozen=True)
class RegionMap:
    """Result of :func:`certify_region`.

    Attributes
    ----------
    verdict : str
        ``"proved"``, ``"proved_until"``, ``"violated"`` or ``"unknown"``.
    leaves : tuple of Leaf
    area_fractions : dict
        ``safe``, ``unsafe``, ``mixed``, ``unknown``: fractions of the region's volume.
    clearance_lower_bound : float | None
        Smallest lower bound over the leaves when every leaf has one, m.
    counterexample : Scenario | None
        The worst concrete violating start found.
    boxes : int
        Boxes the leaf method examined (leaves and split ones).
    t_claim : float
        Time up to which a ``proved``/``proved_until`` holds (inf: every whole run);
        0 otherwise, s.
    radius : float
    rules : str
    method : str
        Leaf method (``"set"``, ``"tube"`` or the injected leaf's name).
    region : (lo, hi)
    sampled_min : float
        Smallest exact clearance over the witnesses confirmed by ``simulate``, m.
    """

    verdict: str
    leaves: tuple[Leaf, ...]
    area_fractions: dict[str, float]
    clearance_lower_bound: float | None
    counterexample: Scenario | None
    boxes: int
    t_claim: float
    radius: float
    rules: str
    method: str
    region: tuple[Box4, Box4]
    sampled_min: float = math.inf

    def as_dict(self) -> dict[str, Any]:
        """JSON record (keys of docs/safety.md "Region maps")."""
        ce = self.counterexample
        return {
            "verdict": self.verdict,
            "clearance_lower_bound": self.clearance_lower_bound,
            "counterexample": None if ce is None else scenario_record(ce),
            "boxes": self.boxes,
            "t_claim": None if math.isinf(self.t_claim) else self.t_claim,
            "area_fractions": dict(self.area_fractions),
            "leaves": [lf.as_dict() for lf in self.leaves],
            "radius": self.radius, "rules": self.rules, "method": self.method,
            "region": {"lo": list(self.region[0]), "hi": list(self.region[1])},
            "sampled_min": None if math.isinf(self.sampled_min) else self.sampled_min,
        }


def _bound(r: Mapping[str, Any]) -> BoxBound:
    return BoxBound(r["lb"], r["ub"], bool(r["reaches"]), float(r["t_claim"]),
                    int(r["branches"]), r["split_hint"], r["reason"])


def label_of(bound: BoxBound, radius: float, horizon: float) -> tuple[Label, float]:
    """The label a :class:`BoxBound` alone proves, and the leaf's claim time.

    ``unsafe`` if ``upper < radius``; ``safe`` if ``lower > radius`` and the claim
    reaches the end of every run (``reaches_target`` and ``t_claim`` inf) or at least
    the horizon (claim time ``min(t_claim, horizon)``); else ``unknown``.

    Examples
    --------
    >>> label_of(BoxBound(0.2, None, True, math.inf), 0.05, 60.0)
    (<Label.SAFE: 'safe'>, inf)
    >>> label_of(BoxBound(None, 0.01, False, 0.0), 0.05, 60.0)[0].value
    'unsafe'
    """
    if bound.clearance_upper_bound is not None and bound.clearance_upper_bound < radius:
        return Label.UNSAFE, bound.t_claim
    t = bound.t_claim if bound.reaches_target else min(bound.t_claim, horizon)
    lb = bound.clearance_lower_bound
    if lb is not None and lb > radius and t >= horizon:
        return Label.SAFE, t
    return Label.UNKNOWN, bound.t_claim


def _split_axis(lo: Box4, hi: Box4, region: tuple[Box4, Box4], hint: int | None,
                min_width: float) -> int | None:
    w = [b - a for a, b in zip(lo, hi, strict=True)]
    if hint is not None and w[hint] >= min_width and w[hint] > 0:
        return hint
    rw = [b - a for a, b in zip(*region, strict=True)]
    cands = [i for i in range(4) if rw[i] > 0 and w[i] > 0 and w[i] >= min_width]
    return max(cands, key=lambda k: (w[k] / rw[k], -k)) if cands else None


def _halves(lo: Box4, hi: Box4, i: int) -> list[tuple[Box4, Box4]]:
    m = 0.5 * (lo[i] + hi[i])
    h1, l2 = list(hi), list(lo)
    h1[i] = l2[i] = m
    return [(lo, tuple(h1)), (tuple(l2), hi)]  # type: ignore[list-item]


def _volume(lo: Box4, hi: Box4, free: Sequence[int]) -> float:
    v = 1.0
    for i in free:
        v *= hi[i] - lo[i]
    return v


class _Runner:
    """Runs rounds of tasks through run_tasks, with the region store and progress."""

    def __init__(self, store: RegionStore | None, path: Path | None,
                 executor: Mapping[str, Any], progress: Callable[[int], None] | None) -> None:
        self.store, self.path, self.ex, self.progress = store, path, dict(executor), progress
        self.done: dict[str, Any] = store.open() if store is not None else {}
        # one local pool for every round (not one per round: spawning the workers and
        # loading the kernels again cost about 2 s a round)
        local = (int(self.ex.get("workers", 1)) > 1 and not self.ex.get("dask")
                 and self.ex.get("scheduler") is None)
        self.pool = WorkerPool(int(self.ex["workers"])) if local else None

    def run(self, tasks: list[dict[str, Any]]) -> list[dict[str, Any]]:
        todo = [t for t in tasks if t["key"] not in self.done]
        if self.progress is not None and len(todo) < len(tasks):
            self.progress(len(tasks) - len(todo))
        if todo:
            part = None
            if self.path is not None:
                tag = fingerprint([t["key"] for t in todo])[:12]
                part = self.path.with_name(f"{self.path.name}.{tag}.part.jsonl")
            res = run_tasks(region_task, todo, out=part, progress=self.progress,
                            pool=self.pool, **self.ex)
            pairs = [(t["key"], r) for t, r in zip(todo, res, strict=True)]
            if self.store is not None:
                self.store.write(pairs)
            if part is not None:
                part.unlink(missing_ok=True)
            self.done.update(pairs)
        return [self.done[t["key"]] for t in tasks]

    def close(self, finished: bool) -> None:
        if self.pool is not None:
            self.pool.close()
        if self.store is not None:
            self.store.close()
        if finished and self.path is not None:  # partials of rounds merged before a kill
            for p in self.path.parent.glob(f"{self.path.name}.*.part.jsonl"):
                p.unlink(missing_ok=True)


def certify_region(
    scenario: Scenario,
    gains: Gains,
    geometry: Geometry,
    dwell: DwellTimes,
    lo: Sequence[float],
    hi: Sequence[float],
    *,
    rules: Rules | str,
    radius: float = 0.05,
    horizon: float = 60.0,
    method: str = "set",
    max_boxes: int = 2000,
    min_width: float = 1e-3,
    max_depth: int | None = None,
    executor: Mapping[str, Any] | None = None,
    store: str | Path | None = None,
    progress: Callable[[int], None] | None = None,
    reading: Reading | str = Reading.CORRECTED,
    samples: int | None = 4,
    leaf: Callable[..., BoxBound] | None = None,
) -> RegionMap:
    """Map a region of starts into safe / unsafe / mixed / unknown leaves.

    Parameters
    ----------
    scenario : Scenario
        Target and obstacles (its start is ignored).
    gains, geometry, dwell : Gains, Geometry, DwellTimes
    lo, hi : 4 numbers each
        The region's corners over ``(x, y, vx, vy)``, m and m/s.
    rules : Rules or str
        Dwell rule set; required.
    radius : float, default 0.05
        Collision radius mu (Section V), m.
    horizon : float, default 60
        Simulation horizon, s.
    method : {"set", "tube"}, default "set"
        Leaf method (:func:`~mapof_hybrid.safety.region_leaf.certify_leaf`).
    max_boxes : int, default 2000
        Budget of boxes given to the leaf method.
    min_width : float, default 1e-3
        A box is not split along a side narrower than this (m or m/s).
    max_depth : int, optional
        A box is not split after this many halvings (default: no limit).
    executor : mapping, optional
        Keyword arguments of :func:`mapof_hybrid.runtime.run_tasks` (``workers``,
        ``scheduler``, ``dask``, ``chunk``); default in process.
    store : str or Path, optional
        Resumable JSONL file (module docstring).
    progress : callable, optional
        ``progress(n)``: ``n`` more boxes (or sampled leaves) done.
    reading : Reading or str, default CORRECTED
    samples : int or None, default 4
        Seeded uniform starts sampled in each undecided or unsafe leaf, besides its
        centre and corners (0: centre and corners only; None: no exact runs at all, so
        no witnesses, no ``mixed`` and no counterexample).
    leaf : callable, optional
        A leaf method in place of ``method``, with :func:`certify_leaf`'s signature
        (without ``method``), defined at module top level.

    Returns
    -------
    RegionMap

    Raises
    ------
    ParameterError
        Malformed region, radius, horizon, budget, width, samples or method.
    MapofError
        A ``store`` of another problem.
    """
    a, b = check_box(lo, hi)
    region = (a, b)
    j_in = inside_security_disk(StartBox(a, b), scenario, geometry)
    if j_in is not None:
        raise ParameterError(
            f"every start of the region {a!r}..{b!r} is inside the security disk of obstacle "
            f"{j_in} at {tuple(float(c) for c in scenario.zetas[j_in])} (r_m = "
            f"{geometry.r_m:g} m); Section II assumes starts outside every security disk, "
            "||xi0 - zeta|| >= r_m")
    r = float(radius)
    if not (math.isfinite(r) and r >= 0):
        raise ParameterError(f"radius must be finite and >= 0, got {radius!r}")
    hz = float(horizon)
    if not (math.isfinite(hz) and hz > 0):
        raise ParameterError(f"horizon must be finite and > 0, got {horizon!r}")
    if not (isinstance(max_boxes, int) and not isinstance(max_boxes, bool) and max_boxes >= 1):
        raise ParameterError(f"max_boxes must be an integer >= 1, got {max_boxes!r}")
    if not (isinstance(min_width, int | float) and math.isfinite(min_width) and min_width > 0):
        raise ParameterError(f"min_width must be finite and > 0, got {min_width!r}")
    if max_depth is not None and not (isinstance(max_depth, int) and max_depth >= 0):
        raise ParameterError(f"max_depth must be an integer >= 0 or None, got {max_depth!r}")
    if samples is not None and not (
            isinstance(samples, int) and not isinstance(samples, bool) and samples >= 0):
        raise ParameterError(f"samples must be an integer >= 0 or None, got {samples!r}")
    rl, rd = _rules(rules), as_reading(reading)
    if not isinstance(rd, Reading):
        raise ParameterError(f"reading must be a Reading, got {reading!r}")
    lname = leaf_name(leaf) if leaf is not None else None
    if lname is None:
        if method not in METHODS:
            raise ParameterError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    prob = problem_dict(scenario, gains, geometry, dwell, rules=rl, reading=rd, radius=r,
                        horizon=hz, method=method, leaf=lname, samples=samples)
    path = Path(store) if store is not None else None
    fp = fingerprint({"problem": prob, "region": [list(a), list(b)]})
    rs = RegionStore(path, fp, lname or method) if path is not None else None
    runner = _Runner(rs, path, executor or {}, progress)
    finished = False
    try:
        final, boxes = _drive(runner, prob, region, max_boxes, min_width, max_depth, r, hz)
        leaves = _sample(runner, prob, final)
        finished = True
    finally:
        runner.close(finished)
    return _assemble(scenario, leaves, boxes, region, r, rl.value, lname or method)


#: Boxes split per round of tasks (one round of run_tasks each; a round keeps the
#: workers busy, and the largest undecided boxes go first).
ROUND = 256


def _drive(runner: _Runner, prob: dict[str, Any], region: tuple[Box4, Box4], max_boxes: int,
           min_width: float, max_depth: int | None, radius: float, horizon: float
           ) -> tuple[list[tuple[Box4, Box4, BoxBound | None, Label, float]], int]:
    """Best-first splitting in rounds of :data:`ROUND` boxes.

    The undecided boxes wait in a queue: first those no probe has seen both violating
    and safe (they may still be decided), largest first; then the boxes seen both ways
    (a boundary of the collision band: splitting narrows it but never removes it),
    largest first. Each round halves the first :data:`ROUND` of them and runs their
    children as one batch of tasks. The order is a function of the results alone, so a
    resumed run asks for the same boxes.
    """
    free = [i for i in range(4) if region[1][i] > region[0][i]]
    final: list[tuple[Box4, Box4, BoxBound | None, Label, float]] = []
    queue: list[tuple[tuple[bool, float, int], Box4, Box4, int, int, BoxBound, Label,
                      float]] = []
    count = 0

    def task(lo: Box4, hi: Box4) -> dict[str, Any]:
        return {"key": "bound " + box_key(lo, hi), "kind": "bound", "lo": list(lo),
                "hi": list(hi), "problem": prob}

    def place(lo: Box4, hi: Box4, depth: int, res: Mapping[str, Any]) -> None:
        nonlocal count
        bd = _bound(res)
        label, t = label_of(bd, radius, horizon)
        axis = None if label is not Label.UNKNOWN else _split_axis(
            lo, hi, region, bd.split_hint, min_width)
        if axis is None or (max_depth is not None and depth >= max_depth):
            final.append((lo, hi, bd, label, t))
            return
        seen = res.get("probe") or [0, 0]
        both = bool(seen[0]) and bool(seen[1])
        count += 1
        heapq.heappush(queue, ((both, -_volume(lo, hi, free), count), lo, hi, depth, axis,
                               bd, label, t))

    place(*region, 0, runner.run([task(*region)])[0])
    boxes = 1
    while queue:
        batch: list[tuple[tuple[bool, float, int], Box4, Box4, int, int, BoxBound, Label,
                          float]] = []
        while queue and len(batch) < ROUND and boxes + 2 * (len(batch) + 1) <= max_boxes:
            batch.append(heapq.heappop(queue))
        if not batch:
            break
        kids: list[tuple[Box4, Box4, int]] = []
        for _, lo, hi, depth, axis, _, _, _ in batch:
            kids.extend((a, b, depth + 1) for a, b in _halves(lo, hi, axis))
        results = runner.run([task(a, b) for a, b, _ in kids])
        boxes += len(kids)
        for (a, b, depth), res in zip(kids, results, strict=True):
            place(a, b, depth, res)
    final.extend((lo, hi, bd, label, t) for _, lo, hi, _, _, bd, label, t in sorted(queue))
    return final, boxes


def _sample(runner: _Runner, prob: dict[str, Any],
            final: list[tuple[Box4, Box4, BoxBound | None, Label, float]]) -> list[Leaf]:
    """Exact runs in every leaf not proved safe: witnesses, mixed labels."""
    idx = [] if prob["samples"] is None else [
        i for i, f in enumerate(final) if f[3] is not Label.SAFE]
    tasks = [{"key": "sample " + box_key(final[i][0], final[i][1]), "kind": "sample",
              "lo": list(final[i][0]), "hi": list(final[i][1]), "problem": prob} for i in idx]
    got = dict(zip(idx, runner.run(tasks), strict=True))
    leaves = []
    for i, (lo, hi, bd, label, t) in enumerate(final):
        s = got.get(i, {})
        wu = tuple(s["unsafe"]) if s.get("unsafe") else None
        ws = tuple(s["safe"]) if s.get("safe") else None
        if label is Label.UNKNOWN and wu is not None and ws is not None:
            label = Label.MIXED
        leaves.append(Leaf(lo, hi, label, None if bd is None else bd.clearance_lower_bound,
                           None if bd is None else bd.clearance_upper_bound, t,
                           wu, ws, "" if bd is None else bd.reason))
    return leaves


def _assemble(scenario: Scenario, leaves: list[Leaf], boxes: int, region: tuple[Box4, Box4],
              radius: float, rules: str, method: str) -> RegionMap:
    free = [i for i in range(4) if region[1][i] > region[0][i]]
    total = _volume(*region, free)
    fr = {lab.value: 0.0 for lab in Label}
    for lf in leaves:
        fr[lf.label.value] += (_volume(lf.lo, lf.hi, free) / total if total > 0
                               else 1.0 / len(leaves))
    wits = [lf.witness_unsafe for lf in leaves if lf.witness_unsafe is not None]
    worst = min(wits, key=lambda w: w[4]) if wits else None
    seen = [w[4] for lf in leaves for w in (lf.witness_unsafe, lf.witness_safe) if w]
    lbs = [lf.clearance_lower_bound for lf in leaves]
    lb = min(lbs) if lbs and all(v is not None for v in lbs) else None  # type: ignore[type-var]
    ce = None
    if worst is not None:
        ce = replace(scenario, start=(worst[0], worst[1]), start_velocity=(worst[2], worst[3]),
                     name=f"{scenario.name}-counterexample")
    t_claim = 0.0
    if worst is not None or any(lf.label is Label.UNSAFE for lf in leaves):
        verdict = "violated"
    elif all(lf.label is Label.SAFE for lf in leaves):
        t_claim = min(lf.t_claim for lf in leaves)
        verdict = "proved" if math.isinf(t_claim) else "proved_until"
    else:
        verdict = "unknown"
    return RegionMap(verdict, tuple(leaves), fr, lb, ce, boxes, t_claim, radius, rules,
                     method, region, min(seen, default=math.inf))
