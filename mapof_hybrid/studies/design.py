"""Certified design: gains, dwell times and switching rule chosen by certificates.

A :class:`Design` is a point of the design space (the four gains of Eq. 12, ``T_D1``,
``T_D2`` of Eq. 11, the supervisor's rule set and the maximum mode-4 time ``T_t`` of
Eq. 26 assumed by its stability certificate). A :class:`ScenarioClass` fixes the target
and obstacles and a box of starts (the ``scenario2`` preset of
:mod:`mapof_hybrid.safety.space`: starts at rest). The search (:func:`design_search`)

1. screens every candidate cheaply (:func:`screen_task`, on the runtime executor,
   resumable): :func:`mapof_hybrid.sim.simulate_batch` over a fixed grid of starts of
   the region (every run reaches the target, clearance > ``radius``, every mode-4 stay
   <= ``T_t``), then the falsifier (:func:`mapof_hybrid.safety.falsify.falsify`, random
   search at a small budget);
2. refines the continuous parameters around the fastest survivor (a pattern search:
   ``k_eta``, ``k_d``, ``T_D2`` moved by half the grid step, ``refine`` rounds);
3. certifies only the first survivors in :attr:`DesignBudget.order` (by default those
   whose sampled runs stay out of every security disk first, each group fastest first):
   the LMI dwell certificate for the design's
   dwell times and rule (:func:`mapof_hybrid.certify.lmi.recovery_certificate`, claim
   rules :data:`CERTIFIED_RULES`) and the region certificate of reach-avoid through the
   *injected* ``certify_region`` (``docs/design.md``; by default
   ``mapof_hybrid.safety.region.certify_region``, resolved when first needed);
4. returns the Pareto front: median time to target (minimise) against the certified
   clearance lower bound (maximise), over the designs whose stability certificate
   verified and whose reach-avoid verdict is ``"proved"``.

The objective is measured on the fixed sample: the time to target of each start (exact
runs), median and worst; a sampled figure, not a bound. Bundles are built by
:mod:`mapof_hybrid.studies.bundle`.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (11), (12), (26)-(28), (37), Section V-B.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..errors import MapofError, ParameterError
from ..model import paper
from ..model.params import DwellTimes, Gains, Scenario
from ..model.supervisor import Rules
from ..runtime import progress_lines
from .design_screen import outside_rules, sample_runs, screen_task
from .design_space import (
    CERTIFIED_RULES,
    DEFAULT_CERTIFY_LEAF,
    DEFAULT_CERTIFY_REGION,
    CertifierUnavailableError,
    Design,
    ScenarioClass,
    resolve_certifier,
)

__all__ = [
    "CERTIFIED_RULES",
    "CertifierUnavailableError",
    "DEFAULT_CERTIFY_LEAF",
    "DEFAULT_CERTIFY_REGION",
    "Design",
    "DesignBudget",
    "DesignResult",
    "ScenarioClass",
    "certify_candidate",
    "coarse_grid",
    "design_search",
    "outside_rules",
    "pareto_front",
    "reference_designs",
    "resolve_certifier",
    "sample_runs",
    "screen_task",
]

#: The clock automaton each supervisor rule set is certified under


# --------------------------------------------------------------------------- grid
#: Orders of certification (:attr:`DesignBudget.order`).
ORDERS = ("cheap", "fastest")


@dataclass(frozen=True)
class DesignBudget:
    """How much the search spends (``quick`` for CI and the notebook)."""

    n_sample: int = 64
    falsify_budget: int = 60
    refine: int = 1
    max_certify: int = 4
    k_eta: tuple[float, ...] = (2.4, 3.0, 3.77, 4.5)
    k_d: tuple[float, ...] = (4.37, 5.5, 7.5)
    #: gain of the avoidance modes' attraction to the virtual goal (Eq. 8)
    k_g: tuple[float, ...] = (paper.GAINS.k_g, 3.0)
    T_D2: tuple[float, ...] = (4.5, 6.25)
    T_D1: tuple[float, ...] = (paper.DWELL.T_D1,)
    rules: tuple[Rules, ...] = (Rules.COROLLARY, Rules.PROMPT)
    T_t: float = paper.T_T
    #: Values ``T_t`` may be raised to when a sampled mode-4 stay exceeds it.
    T_t_ladder: tuple[float, ...] = (0.75, 1.0)
    #: Box budget of the region certificate of one design (``certify_region``'s
    #: ``max_boxes``, unless ``region_options`` gives one): the scenario2 region under
    #: ``prompt`` with the paper's gains is proved in 3899 boxes (docs/safety.md).
    max_boxes: int = 6000
    #: Order of the certification among the survivors with a verified stability
    #: certificate: ``"cheap"``, first those none of whose sampled runs enters a security
    #: disk (each proved on the scenario2 region in about 30 s: a front in minutes), each
    #: group fastest first; ``"fastest"``, fastest first (designs that visit mode 4 take
    #: 5-12 min each on 2 workers, and some stay unknown at ``max_boxes``).
    order: str = "cheap"

    def __post_init__(self) -> None:
        if self.order not in ORDERS:
            raise ParameterError(f"order must be one of {', '.join(ORDERS)}, "
                                 f"got {self.order!r}")

    @classmethod
    def quick(cls) -> DesignBudget:
        return cls(n_sample=9, falsify_budget=10, refine=0, max_certify=1,
                   k_eta=(2.4, 3.77), k_d=(4.37,), k_g=(paper.GAINS.k_g,), T_D2=(6.25,),
                   max_boxes=2000)


def coarse_grid(budget: DesignBudget, base: Gains = paper.GAINS) -> list[Design]:
    """The grid ``rules x k_eta x k_d x k_g x T_D1 x T_D2`` (``k_zeta`` of ``base``;
    ``T_D2 < T_D1`` is raised to ``T_D1``)."""
    return [Design(replace(base, k_eta=ke, k_d=kd, k_g=kg), DwellTimes(T1, max(T2, T1)), r,
                   budget.T_t)
            for r in budget.rules for ke in budget.k_eta for kd in budget.k_d
            for kg in budget.k_g for T1 in budget.T_D1 for T2 in budget.T_D2]


def reference_designs(sclass: ScenarioClass | None = None) -> list[Design]:
    """The paper's design and its two remedies (``prompt``, the ``k_eta`` limit of
    :func:`mapof_hybrid.safety.remedy.gain_limited` for the scenario2 preset)."""
    from ..safety.remedy import gain_limited
    from ..safety.space import preset_space

    lim = gain_limited(preset_space("scenario2"))
    return [Design(paper.GAINS, paper.DWELL, Rules.COROLLARY, label="paper"),
            Design(paper.GAINS, paper.DWELL, Rules.PROMPT, label="prompt"),
            Design(lim.gains, paper.DWELL, Rules.COROLLARY, label="k_eta limit")]


def _neighbours(d: Design, budget: DesignBudget, round_: int) -> list[Design]:
    """Pattern-search moves of ``k_eta``, ``k_d``, ``T_D2`` (half the grid step, halved
    each round)."""
    def step(vals: tuple[float, ...], default: float) -> float:
        s = float(np.min(np.diff(sorted(vals)))) if len(vals) > 1 else default
        return s / 2 ** (round_ + 1)

    g, w = d.gains, d.dwell
    out = []
    for name, s in (("k_eta", step(budget.k_eta, 0.5)), ("k_d", step(budget.k_d, 0.5))):
        for sign in (-1, 1):
            v = getattr(g, name) + sign * s
            if v > 0:
                out.append(replace(d, gains=replace(g, **{name: v}), label=""))
    s = step(budget.T_D2, 1.0)
    for sign in (-1, 1):
        v = w.T_D2 + sign * s
        if v >= w.T_D1:
            out.append(replace(d, dwell=DwellTimes(w.T_D1, v), label=""))
    return out


# --------------------------------------------------------------------------- certify
def _json_map(rm: Any) -> dict[str, Any]:
    """The region map's ``as_dict()`` as plain JSON (a Scenario counterexample becomes its
    scenario-file record, numpy numbers Python numbers)."""
    from ..runtime.store import to_json_value
    from ..safety.evaluate import scenario_record

    d = dict(rm.as_dict())
    if isinstance(d.get("counterexample"), Scenario):
        d["counterexample"] = scenario_record(d["counterexample"])
    out = to_json_value(d, "the region map")
    if not isinstance(out, dict):
        raise MapofError(f"the region certifier's as_dict() is not a mapping: {type(out)}")
    return out


def _stability(design: Design, segments: int, stab: dict[str, Any]) -> None:
    from ..certify.lmi import recovery_certificate
    from ..errors import CertificateError

    try:
        c = recovery_certificate(design.gains, T_D1=design.dwell.T_D1,
                                 T_D2=design.dwell.T_D2, T_t=design.T_t,
                                 rules=design.certified_rules, segments=segments)
        c.verify(against=design.gains)
        stab.update(certificate=c.to_dict(), verified=True)
    except CertificateError as exc:
        stab["error"] = str(exc)


def certify_candidate(design: Design, sclass: ScenarioClass, *,
                      certify_region: Callable[..., Any] | None,
                      segments: int = 16,
                      region_options: Mapping[str, Any] | None = None,
                      progress: Callable[[str], None] | None = None,
                      stability: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Stability (LMI, verified against the gains) and, with ``certify_region``, the
    region certificate of reach-avoid over ``sclass``'s start box.

    Returns
    -------
    dict
        ``stability``: ``{"certificate": dict | None, "verified": bool, "error": str}``;
        ``safety``: the region map's ``as_dict()`` (plus ``method``) or None.
    """
    stab: dict[str, Any] = {"certificate": None, "verified": False, "error": "",
                            "rules": design.certified_rules, "T_t": design.T_t}
    if stability is not None:  # computed already (design_search: the LMI first)
        stab = dict(stability)
    else:
        _stability(design, segments, stab)
    safety = None
    if certify_region is not None:
        opts = dict(region_options or {})
        rm = certify_region(sclass.scenario, design.gains, sclass.geometry, design.dwell,
                            sclass.lo, sclass.hi, rules=design.rules.value,
                            radius=sclass.radius, horizon=sclass.horizon,
                            **({"progress": progress_lines(
                                progress, lambda n: f"  {n} boxes of the region map decided")}
                               if progress is not None else {}),
                            **opts)
        safety = _json_map(rm)
        safety.setdefault("method", getattr(rm, "method", opts.get("method", "set")))
    return {"stability": stab, "safety": safety}


def pareto_front(points: Sequence[tuple[float, float]]) -> list[int]:
    """Indices of the non-dominated points ``(time, clearance)``: no other point has
    time <= and clearance >= with one strict. Sorted by time."""
    idx = []
    for i, (t, c) in enumerate(points):
        if not all(math.isfinite(v) for v in (t, c)):
            continue
        dom = any((t2 <= t and c2 >= c) and (t2 < t or c2 > c)
                  for j, (t2, c2) in enumerate(points) if j != i
                  and all(math.isfinite(v) for v in (t2, c2)))
        if not dom:
            idx.append(i)
    return sorted(idx, key=lambda i: (points[i][0], -points[i][1]))


@dataclass(frozen=True)
class DesignResult:
    """What :func:`design_search` found.

    ``screened``: every screening record (task order); ``certified``: key -> record of
    :func:`certify_candidate` with ``design`` and ``sample``; ``front``: keys of the
    Pareto front (median time to target vs certified clearance), fastest first;
    ``references``: key per reference design label; ``stability``: key -> whether the
    LMI certificate of each screening survivor verified (and why not).
    """

    sclass: ScenarioClass
    screened: tuple[dict[str, Any], ...]
    certified: dict[str, dict[str, Any]]
    front: tuple[str, ...]
    references: dict[str, str]
    budget: DesignBudget
    stability: dict[str, dict[str, Any]] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        return {"scenario_class": self.sclass.as_dict(), "screened": list(self.screened),
                "certified": self.certified, "front": list(self.front),
                "references": self.references,
                "stability": self.stability,
                "budget": {"n_sample": self.budget.n_sample,
                           "falsify_budget": self.budget.falsify_budget,
                           "refine": self.budget.refine, "max_certify": self.budget.max_certify,
                           "max_boxes": self.budget.max_boxes, "order": self.budget.order}}


def _proved(rec: Mapping[str, Any]) -> bool:
    s = rec.get("safety")
    return bool(rec["stability"]["verified"] and s is not None and s.get("verdict") == "proved"
                and s.get("clearance_lower_bound") is not None)


def design_search(
    sclass: ScenarioClass | None = None,
    *,
    budget: DesignBudget | None = None,
    certify_region: str | Callable[..., Any] | None = DEFAULT_CERTIFY_REGION,
    region_options: Mapping[str, Any] | None = None,
    candidates: Sequence[Design] | None = None,
    seed: int = 0,
    segments: int = 16,
    executor: Mapping[str, Any] | None = None,
    certified_store: Any = None,
    progress: Callable[[str], None] | None = None,
) -> DesignResult:
    """Coarse-to-fine search with cheap screening first (module docstring).

    Parameters
    ----------
    sclass : ScenarioClass, optional
        Default :meth:`ScenarioClass.preset` ``("scenario2")``.
    budget : DesignBudget, optional
    certify_region : callable, ``"module:function"`` or None
        The region certifier (signature of ``safety.region.certify_region``, including
        its ``executor`` keyword, which receives ``executor`` without ``out`` unless
        ``region_options`` gives one); None skips the safety certificate (then the
        front is empty).
    region_options : mapping, optional
        Extra keyword arguments of ``certify_region`` (``max_boxes``, ``method``, ...).
    candidates : sequence of Design, optional
        Instead of :func:`coarse_grid`; the references are always added.
    executor : mapping, optional
        ``workers``, ``scheduler``, ``dask``, ``out`` (the screening store, JSONL) of
        :func:`mapof_hybrid.runtime.run_tasks`.
    certified_store : mapping-like, optional
        Where certification records are kept between runs (key -> record; e.g. a dict
        backed by files, see ``cli/design_cmds``): a certified key is not recomputed.
    progress : callable, optional
        One line per stage and per certified design.

    Raises
    ------
    CertifierUnavailableError
        ``certify_region`` names a module that is not installed.
    """
    from ..runtime import run_tasks

    sclass = ScenarioClass.preset("scenario2") if sclass is None else sclass
    budget = DesignBudget() if budget is None else budget
    cert_fn = None if certify_region is None else resolve_certifier(certify_region)
    say = progress or (lambda s: None)
    refs = reference_designs(sclass)
    pool: dict[str, Design] = {}
    for d in [*refs, *(coarse_grid(budget) if candidates is None else candidates)]:
        pool.setdefault(d.key, d)
    ex = dict(executor or {})
    out_path = ex.pop("out", None)
    region_options = dict(region_options or {})
    if cert_fn is not None:
        region_options.setdefault("max_boxes", budget.max_boxes)
    if cert_fn is not None and "executor" not in region_options:
        # the region's boxes on the same workers (a certifier takes ``executor``, as
        # ``safety.region.certify_region`` does)
        region_options["executor"] = dict(ex)

    def screen(designs: list[Design], stage: str) -> list[dict[str, Any]]:
        tasks = [{"key": d.key, "design": d.as_dict(), "scenario_class": sclass.as_dict(),
                  "n_sample": budget.n_sample, "falsify_budget": budget.falsify_budget,
                  "T_t_ladder": list(budget.T_t_ladder), "seed": seed} for d in designs]
        say(f"{stage}: screening {len(tasks)} designs ({budget.n_sample} sampled starts, "
            f"falsifier budget {budget.falsify_budget})")
        path = None if out_path is None else f"{out_path}.{stage}.jsonl"
        return run_tasks(screen_task, tasks, out=path, **ex)

    screened = screen(list(pool.values()), "coarse")
    for r in range(budget.refine):
        ok = [s for s in screened if s["passed"]]
        if not ok:
            break
        best = min(ok, key=lambda s: s["sample"]["median"])
        new = [d for d in _neighbours(Design.from_dict(best["design"]), budget, r)
               if d.key not in pool]
        for d in new:
            pool[d.key] = d
        if new:
            screened += screen(new, f"refine{r + 1}")
    # certified in the budget's order: "cheap" puts first the designs none of whose
    # sampled runs enters a security disk (proved in about 30 s each); a design that
    # visits mode 4 may be proved too (since 0.3.6, docs/reach.md step 2h) but takes
    # minutes, and some stay unknown; "fastest" ignores that. The front is over every
    # proved design.
    survivors = sorted((s for s in screened if s["passed"]),
                       key=lambda s: ((budget.order == "cheap"
                                       and s["sample"]["max_mode4_stay"] > 0.0),
                                      s["sample"]["median"]))
    say(f"{len(survivors)} of {len(screened)} designs survived screening")
    store: Any = {} if certified_store is None else certified_store
    certified: dict[str, dict[str, Any]] = {}
    stable: dict[str, dict[str, Any]] = {}
    for s in survivors:  # the LMI first (about a second each), fastest first
        if s["key"] in store:
            certified[s["key"]] = store[s["key"]]
            continue
        d = Design.from_dict(s["design"])
        stable[s["key"]] = certify_candidate(d, sclass, certify_region=None,
                                             segments=segments)["stability"]
    ok = [s for s in survivors if (certified[s["key"]]["stability"]["verified"]
                                   if s["key"] in certified
                                   else stable[s["key"]]["verified"])]
    n = min(len(ok), budget.max_certify)
    say(f"{len(ok)} with a verified stability certificate; " + (
        f"region certificate for the {n} fastest" if cert_fn is not None
        else f"no region certifier: the {n} fastest kept without a reach-avoid verdict"))
    for s in ok[:budget.max_certify]:
        if s["key"] in certified:
            continue
        d = Design.from_dict(s["design"])
        rec = {"stability": stable[s["key"]], "safety": None}
        if cert_fn is not None:
            say(f"certifying {d.key}")
            rec = certify_candidate(d, sclass, certify_region=cert_fn, segments=segments,
                                    region_options=region_options, stability=rec["stability"],
                                    progress=progress)
        rec.update(key=s["key"], design=s["design"], sample=s["sample"])
        store[s["key"]] = rec
        certified[s["key"]] = rec
        if rec["safety"] is not None:
            say(f"  reach-avoid {rec['safety']['verdict']}")
    keys = [k for k, rec in certified.items() if _proved(rec)]
    pts = [(certified[k]["sample"]["median"], certified[k]["safety"]["clearance_lower_bound"])
           for k in keys]
    front = tuple(keys[i] for i in pareto_front(pts))
    stab_summary = {k: {"verified": v["verified"], "error": v["error"]}
                    for k, v in stable.items()}
    stab_summary.update({k: {"verified": r["stability"]["verified"],
                             "error": r["stability"]["error"]} for k, r in certified.items()})
    return DesignResult(sclass, tuple(screened), certified, front,
                        {d.label: d.key for d in refs}, budget, stab_summary)
