"""The tasks of the region certifier, run by :func:`mapof_hybrid.runtime.run_tasks`.

A task is a JSON dict: the problem (target, obstacles, gains, geometry, dwell, rules,
reading, radius, horizon, leaf method), a box ``lo, hi`` and its kind:

``"bound"``
    the leaf method on the box (:func:`~mapof_hybrid.safety.region_leaf.certify_leaf`,
    or an injected ``leaf`` named ``"module:qualname"``) -> the :class:`BoxBound`'s
    fields;
``"sample"``
    exact runs of a few starts of the box (its centre, its corners, ``samples`` seeded
    uniform starts) with the batch engine :func:`mapof_hybrid.sim.simulate_batch`, the
    chosen witnesses confirmed with :func:`mapof_hybrid.sim.exact.simulate`: the worst
    violating start and the safest start (clearance >= radius), each with its exact
    clearance.

:func:`region_task` is a top-level function of its task alone (seeds come from the
box), so results do not depend on the backend, the number of workers or the order.

Units: m, m/s, s.
"""

from __future__ import annotations

import hashlib
import importlib
import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, replace
from typing import Any

import numpy as np

from ..errors import MapofError, ParameterError
from ..model.geometry import Reading
from ..model.params import DwellTimes, Gains, Geometry, Scenario, check_scenario
from ..model.supervisor import Rules
from ..reach.result import BoxBound
from .region_leaf import certify_leaf

__all__ = ["box_key", "leaf_name", "problem_dict", "region_task", "resolve_leaf"]

LeafFn = Callable[..., BoxBound]


def problem_dict(
    scenario: Scenario, gains: Gains, geometry: Geometry, dwell: DwellTimes, *,
    rules: Rules, reading: Reading, radius: float, horizon: float, method: str,
    leaf: str | None, samples: int | None,
) -> dict[str, Any]:
    """The JSON form of everything a task's result depends on (but the box)."""
    return {
        "target": list(scenario.target), "obstacles": [list(o) for o in scenario.obstacles],
        "name": scenario.name, "gains": asdict(gains), "geometry": asdict(geometry),
        "dwell": asdict(dwell), "rules": rules.value, "reading": reading.value,
        "radius": radius, "horizon": horizon, "method": method, "leaf": leaf,
        "samples": samples,
    }


def leaf_name(leaf: LeafFn) -> str:
    """``"module:qualname"`` of an injected leaf method (it must be importable).

    Raises
    ------
    ParameterError
        ``leaf`` is a lambda, a local function or has no module.
    """
    mod, qn = getattr(leaf, "__module__", None), getattr(leaf, "__qualname__", "")
    if not mod or not qn or "<" in qn:
        raise ParameterError(f"leaf must be a top-level function (importable by worker "
                             f"processes), got {leaf!r}")
    return f"{mod}:{qn}"


def resolve_leaf(name: str) -> LeafFn:
    """The function named ``"module:qualname"``."""
    mod, _, qn = name.partition(":")
    try:
        obj: Any = importlib.import_module(mod)
        for part in qn.split("."):
            obj = getattr(obj, part)
    except (ImportError, AttributeError) as exc:
        raise MapofError(f"cannot import the leaf method {name!r}: {exc}") from None
    return obj  # type: ignore[no-any-return,unused-ignore]


def box_key(lo: Sequence[float], hi: Sequence[float]) -> str:
    """A key that determines the box exactly (``repr`` of every float)."""
    return "[" + ",".join(repr(float(v)) for v in lo) + "]-[" + ",".join(
        repr(float(v)) for v in hi) + "]"


def _unpack(p: dict[str, Any]) -> tuple[Scenario, Gains, Geometry, DwellTimes]:
    obs = tuple(tuple(o) for o in p["obstacles"])
    sc = Scenario(start=(0.0, 0.0), target=tuple(p["target"]), obstacles=obs,  # type: ignore[arg-type,unused-ignore]
                  name=p["name"])
    return sc, Gains(**p["gains"]), Geometry(**p["geometry"]), DwellTimes(**p["dwell"])


def _bound_task(task: dict[str, Any]) -> dict[str, Any]:
    p = task["problem"]
    sc, g, geo, dw = _unpack(p)
    kw = dict(rules=Rules(p["rules"]), radius=p["radius"], horizon=p["horizon"],
              reading=Reading(p["reading"]))
    try:
        if p["leaf"] is not None:
            b = resolve_leaf(p["leaf"])(sc, g, geo, dw, task["lo"], task["hi"], **kw)
        else:
            b = certify_leaf(sc, g, geo, dw, task["lo"], task["hi"], method=p["method"], **kw)
    except MapofError as exc:  # a box the method cannot handle is undecided, not fatal
        b = BoxBound(None, None, False, 0.0, reason=f"leaf method: {exc}")
    if not isinstance(b, BoxBound):
        raise MapofError(f"the leaf method returned {type(b).__name__}, not a BoxBound")
    out: dict[str, Any] = {"lb": b.clearance_lower_bound, "ub": b.clearance_upper_bound,
                           "reaches": b.reaches_target, "t_claim": b.t_claim,
                           "branches": b.branches, "split_hint": b.split_hint,
                           "reason": b.reason}
    r = float(p["radius"])
    decided = (b.clearance_upper_bound is not None and b.clearance_upper_bound < r) or (
        b.clearance_lower_bound is not None and b.clearance_lower_bound > r
        and b.reaches_target)
    if not decided and p["samples"] is not None:
        out["probe"] = _probe(task, sc, g, geo, dw)
    return out


def _probe(task: dict[str, Any], sc: Scenario, g: Gains, geo: Geometry, dw: DwellTimes
           ) -> list[int]:
    """``[violating, safe]`` counts among the centre and corners of an undecided box.

    Batch-kernel runs, not confirmed: the driver only uses them to put boxes that are
    already seen both ways (a boundary of the collision band, which splitting never
    removes) behind the boxes that may still be decided. Labels come from
    ``"sample"`` tasks.
    """
    from ..sim.batch import simulate_batch

    p = task["problem"]
    r = float(p["radius"])
    scs = []
    for s in sample_starts(task["lo"], task["hi"], 0, 0):
        cand = replace(sc, start=(s[0], s[1]), start_velocity=(s[2], s[3]), name="start")
        try:
            check_scenario(cand, geo)
        except ParameterError:
            continue
        scs.append(cand)
    try:
        res = simulate_batch(scs, g, geo, dw, reading=p["reading"], rules=p["rules"],
                             horizon=p["horizon"]) if scs else []
    except MapofError:
        return [0, 0]
    d = [min(x.clearance, default=math.inf) for x in res]
    return [sum(v < r for v in d), sum(v >= r for v in d)]


def _seed(key: str) -> int:
    return int.from_bytes(hashlib.sha256(key.encode()).digest()[:8], "little")


def sample_starts(lo: Sequence[float], hi: Sequence[float], n: int, seed: int
                  ) -> list[tuple[float, ...]]:
    """Centre, distinct corners, then ``n`` seeded uniform starts of the box."""
    centre = tuple(0.5 * (a + b) for a, b in zip(lo, hi, strict=True))
    sides = [sorted({float(a), float(b)}) for a, b in zip(lo, hi, strict=True)]
    pts = [centre] + [tuple(c) for c in itertools.product(*sides)]
    rng = np.random.default_rng(seed)
    u = rng.random((n, 4))
    lo_a, hi_a = np.asarray(lo, float), np.asarray(hi, float)
    pts += [tuple(float(v) for v in lo_a + r * (hi_a - lo_a)) for r in u]
    return pts


def _sample_task(task: dict[str, Any]) -> dict[str, Any]:
    from ..sim.batch import simulate_batch
    from ..sim.clearance import trajectory_clearance
    from ..sim.exact import simulate

    p = task["problem"]
    sc, g, geo, dw = _unpack(p)
    r = float(p["radius"])
    opts = dict(reading=p["reading"], rules=p["rules"], horizon=p["horizon"])
    scs, starts = [], []
    for s in sample_starts(task["lo"], task["hi"], int(p["samples"]), _seed(task["key"])):
        cand = replace(sc, start=(s[0], s[1]), start_velocity=(s[2], s[3]), name="start")
        try:
            check_scenario(cand, geo)
        except ParameterError:
            continue  # a start that breaks Section II's assumptions is not a run
        scs.append(cand)
        starts.append(s)
    runs: list[tuple[float, tuple[float, ...], bool]] = []
    if scs:
        try:
            res = simulate_batch(scs, g, geo, dw, **opts)
            runs = [(min(x.clearance, default=math.inf), s, x.fallback)
                    for x, s in zip(res, starts, strict=True)]
        except MapofError:
            runs = []

    def confirm(cands: list[tuple[float, tuple[float, ...], bool]], bad: bool
                ) -> list[float] | None:
        for d, s, exact in cands:
            if not exact:
                st = replace(sc, start=(s[0], s[1]), start_velocity=(s[2], s[3]), name="start")
                try:
                    d = trajectory_clearance(simulate(st, g, geo, dw, **opts)).distance
                except MapofError:
                    continue
            if (d < r) == bad:
                return [*s, float(d)]
        return None

    viol = sorted((x for x in runs if x[0] < r), key=lambda x: x[0])
    safe = sorted((x for x in runs if x[0] >= r), key=lambda x: -x[0])
    return {"unsafe": confirm(viol, True), "safe": confirm(safe, False),
            "runs": len(runs), "min": min((x[0] for x in runs), default=math.inf)}


def region_task(task: dict[str, Any]) -> dict[str, Any]:
    """Run one task of the region certifier (module docstring); JSON in, JSON out."""
    if task["kind"] == "bound":
        return _bound_task(task)
    if task["kind"] == "sample":
        return _sample_task(task)
    raise ParameterError(f"unknown region task kind {task['kind']!r}")
