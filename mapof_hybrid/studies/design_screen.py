"""The screening stage of the design search: exact batch runs over the fixed sample of
the region, the falsifier at a small budget (:func:`screen_task`, a picklable task of
:func:`mapof_hybrid.runtime.run_tasks`), and the switches a run makes outside the rules
its stability certificate covers (:func:`outside_rules`).

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (11), (26), Section V (mu = 5 cm).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from .design_space import Design, ScenarioClass

__all__ = ["outside_rules", "sample_runs", "screen_task"]


def _mode4_stays(r: Any) -> list[float]:
    ev = list(r.events)
    out = []
    for a, b in zip(ev, [*ev[1:], None], strict=True):
        if int(a.to_mode) == 4:
            out.append((b.t if b is not None else r.t_end) - a.t)
    return out


def outside_rules(events: Sequence[Any], design: Design) -> int:
    """Switches of one run that its stability certificate's automaton does not allow.

    Each stay after the first (the initial mode may be left at once, see
    :mod:`mapof_hybrid.model.supervisor`) is located (``p`` or ``p*``, entered from 4 or
    not) and its length compared with the guard of its edge in
    ``mapof_automaton(rules=design.certified_rules)``: a shorter stay (e.g. ``p* -> 4``
    before ``T_D2``, which the supervisor's Eq. (11) allows and the certified rules do
    not) is a switch the certificate says nothing about.
    """
    from ..certify.switching_graph import mapof_automaton

    aut = mapof_automaton(T_D1=design.dwell.T_D1, T_D2=design.dwell.T_D2, T_t=design.T_t,
                          rules=design.certified_rules)
    guard = {(e.src, e.dst): float(e.after) for e in aut.edges}
    bad = 0
    for k in range(1, len(events)):
        a, b = events[k - 1], events[k]
        m = int(a.to_mode)
        src = f"{m}*" if int(a.from_mode) == 4 and m != 4 else str(m)
        n = int(b.to_mode)
        dst = f"{n}*" if m == 4 else str(n)
        need = guard.get((src, dst))
        if need is None or (b.t - a.t) < need - 1e-9 * max(1.0, b.t):
            bad += 1
    return bad


def _or_inf(t: float | None) -> float:
    return math.inf if t is None else t


def sample_runs(design: Design, sclass: ScenarioClass, n: int) -> dict[str, Any]:
    """Exact runs of ``design`` from the fixed sample of ``sclass`` (simulate_batch)."""
    from ..sim.batch import simulate_batch

    starts = sclass.sample(n)
    scs = [sclass.scenario_at(s, f"{sclass.name} start {i}") for i, s in enumerate(starts)]
    rs = simulate_batch(scs, design.gains, sclass.geometry, design.dwell, rules=design.rules,
                        horizon=sclass.horizon)
    ttt = [r.time_to_target for r in rs]
    clear = [min(r.clearance) if r.clearance else math.inf for r in rs]
    m4 = [max(_mode4_stays(r), default=0.0) for r in rs]
    outside = [outside_rules(r.events, design) for r in rs]
    reached = [t for t in ttt if t is not None]
    worst = max(range(len(rs)), key=lambda i: _or_inf(ttt[i]))
    return {
        "n": len(rs), "reached": len(reached),
        "median": float(np.median(reached)) if reached else None,
        "worst": None if len(reached) < len(rs) else float(max(reached)),
        "worst_index": worst, "worst_start": list(starts[worst]),
        "min_clearance": float(min(clear)), "max_mode4_stay": float(max(m4)),
        "runs_outside_certified_rules": sum(o > 0 for o in outside),
        "times": [None if t is None else float(t) for t in ttt],
    }


def screen_task(task: dict[str, Any]) -> dict[str, Any]:
    """Picklable task of the screening stage: sample runs, then the falsifier.

    ``task``: ``design`` (:meth:`Design.as_dict`), ``scenario_class``
    (:meth:`ScenarioClass.as_dict`), ``n_sample``, ``falsify_budget``, ``seed``.
    Returns the sampled objective and ``passed`` (every sampled run reaches the target
    with clearance > radius and mode-4 stays <= T_t, and the falsifier found no
    violation) with ``reason`` when not.
    """
    from ..safety.evaluate import SimSettings
    from ..safety.falsify import falsify
    from ..safety.space import Box, SearchSpace

    d = Design.from_dict(task["design"])
    sc = ScenarioClass.from_dict(task["scenario_class"])
    runs = sample_runs(d, sc, int(task["n_sample"]))
    out: dict[str, Any] = {"key": task["key"], "design": task["design"], "sample": runs,
                           "falsifier": None}
    reason = ""
    if runs["reached"] < runs["n"]:
        reason = f"{runs['n'] - runs['reached']} of {runs['n']} sampled runs miss the target"
    elif runs["min_clearance"] <= sc.radius:
        reason = f"a sampled run comes within {runs['min_clearance']:.4g} m of an obstacle"
    elif runs["max_mode4_stay"] > d.T_t:
        # T_t is the stability certificate's assumption (Eq. 26): take the smallest
        # value of the ladder the sample does not refute (a sample cannot prove it)
        up = [t for t in task.get("T_t_ladder", ()) if t >= runs["max_mode4_stay"]]
        if up:
            d = replace(d, T_t=float(min(up)))
            out["design"] = d.as_dict()
        else:
            reason = (f"a sampled mode-4 stay lasts {runs['max_mode4_stay']:.4g} s > T_t = "
                      f"{d.T_t:g} s")
    budget = int(task["falsify_budget"])
    if not reason and budget > 0:
        space = SearchSpace(start=Box((sc.lo[0], sc.hi[0]), (sc.lo[1], sc.hi[1])),
                            target=Box.point(sc.scenario.target),
                            obstacles=tuple(Box.point(z) for z in sc.scenario.obstacles),
                            start_velocity=Box((sc.lo[2], sc.hi[2]), (sc.lo[3], sc.hi[3])),
                            name=sc.name)
        st = SimSettings(gains=d.gains, geometry=sc.geometry, dwell=d.dwell, rules=d.rules,
                         horizon=sc.horizon)
        f = falsify(space, optimizer="random", budget=budget, seed=int(task["seed"]),
                    radius=sc.radius, settings=st, keep=1)
        out["falsifier"] = {"budget": budget, "best_clearance": f.best_clearance,
                            "violated": f.violated}
        if f.violated:
            reason = f"the falsifier found clearance {f.best_clearance:.4g} m"
    out["passed"] = not reason
    out["reason"] = reason
    return out
