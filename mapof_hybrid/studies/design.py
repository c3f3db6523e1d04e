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
3. certifies only the fastest survivors: the LMI dwell certificate for the design's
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

import importlib
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..errors import MapofError, ParameterError
from ..model import paper
from ..model.params import DwellTimes, Gains, Geometry, Scenario
from ..model.supervisor import Rules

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
    "screen_task",
]

#: The clock automaton each supervisor rule set is certified under
#: (:func:`mapof_hybrid.certify.switching_graph.mapof_automaton`; docs/design.md).
CERTIFIED_RULES = {Rules.COROLLARY: "corollary1", Rules.THEOREM: "theorem1",
                   Rules.PROMPT: "prompt"}

#: Default region certifier and leaf method (region_api: safety.region).
DEFAULT_CERTIFY_REGION = "mapof_hybrid.safety.region:certify_region"
DEFAULT_CERTIFY_LEAF = "mapof_hybrid.safety.region:certify_leaf"


class CertifierUnavailableError(MapofError):
    """The region certifier named by the design search cannot be imported."""


def resolve_certifier(spec: str | Callable[..., Any]) -> Callable[..., Any]:
    """A callable from ``spec``: itself, or ``"module:function"`` imported now.

    Raises
    ------
    CertifierUnavailableError
        The module or the function does not exist.
    """
    if callable(spec):
        return spec
    if not isinstance(spec, str) or ":" not in spec:
        raise ParameterError(f"a certifier is a callable or 'module:function', got {spec!r}")
    mod, _, fn = spec.partition(":")
    try:
        m = importlib.import_module(mod)
    except ImportError as exc:
        raise CertifierUnavailableError(
            f"the region certifier {spec!r} is not available ({exc}); it comes with "
            "mapof_hybrid.safety.region (region certification), or pass another with "
            "the same signature") from None
    f = getattr(m, fn, None)
    if not callable(f):
        raise CertifierUnavailableError(f"{mod} has no function {fn!r} (region certifier)")
    return f


# --------------------------------------------------------------------------- values
def _num(name: str, v: Any) -> float:
    try:
        f = float(v)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number, got {v!r}") from None
    if isinstance(v, bool) or not math.isfinite(f):
        raise ParameterError(f"{name} must be a finite number, got {v!r}")
    return f


@dataclass(frozen=True)
class Design:
    """One point of the design space.

    Parameters
    ----------
    gains : Gains
        ``k_eta``, ``k_zeta``, ``k_d``, ``k_g`` (Eq. 8, 12).
    dwell : DwellTimes
        ``T_D1``, ``T_D2`` (s, Eq. 11).
    rules : Rules
        The supervisor's rule set (:mod:`mapof_hybrid.model.supervisor`).
    T_t : float
        Maximum time in mode 4 assumed by the stability certificate (s, Eq. 26).
    label : str
        A name for tables ("paper", "prompt", ...); not part of the design.
    """

    gains: Gains
    dwell: DwellTimes
    rules: Rules = Rules.COROLLARY
    T_t: float = paper.T_T
    label: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.gains, Gains) or not isinstance(self.dwell, DwellTimes):
            raise ParameterError("a Design needs Gains and DwellTimes")
        try:
            object.__setattr__(self, "rules", Rules(self.rules))
        except ValueError:
            raise ParameterError(f"rules must be one of {[r.value for r in Rules]}, got "
                                 f"{self.rules!r}") from None
        T_t = _num("T_t", self.T_t)
        if T_t <= 0:
            raise ParameterError(f"T_t must be a time > 0 s, got {self.T_t!r}")
        object.__setattr__(self, "T_t", T_t)

    @property
    def key(self) -> str:
        """A stable identifier of the design (its numbers, repr-exact)."""
        g, d = self.gains, self.dwell
        return (f"{self.rules.value}|{g.k_eta!r}|{g.k_zeta!r}|{g.k_d!r}|{g.k_g!r}|"
                f"{d.T_D1!r}|{d.T_D2!r}|{self.T_t!r}")

    @property
    def certified_rules(self) -> str:
        """The claim's rules name of its stability certificate."""
        return CERTIFIED_RULES[self.rules]

    def as_dict(self) -> dict[str, Any]:
        g, d = self.gains, self.dwell
        return {"gains": {"k_eta": g.k_eta, "k_zeta": g.k_zeta, "k_d": g.k_d, "k_g": g.k_g},
                "dwell": {"T_D1": d.T_D1, "T_D2": d.T_D2}, "rules": self.rules.value,
                "T_t": self.T_t, "label": self.label}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Design:
        """Inverse of :meth:`as_dict` (ParameterError on a malformed record)."""
        try:
            g, w = d["gains"], d["dwell"]
            return cls(Gains(*(_num(k, g[k]) for k in ("k_eta", "k_zeta", "k_d", "k_g"))),
                       DwellTimes(_num("T_D1", w["T_D1"]), _num("T_D2", w["T_D2"])),
                       d["rules"], d.get("T_t", paper.T_T), str(d.get("label", "")))
        except (KeyError, TypeError) as exc:
            raise ParameterError(f"a design record needs gains{{k_eta, k_zeta, k_d, k_g}}, "
                                 f"dwell{{T_D1, T_D2}} and rules: {exc!r}") from None


@dataclass(frozen=True)
class ScenarioClass:
    """Target and obstacles fixed, starts in the box ``[lo, hi]`` of ``(x, y, vx, vy)``.

    Parameters
    ----------
    scenario : Scenario
        Target and obstacles (its start is ignored).
    lo, hi : 4-tuples
        The start box, m and m/s (``lo == hi`` on a side is allowed: at rest).
    geometry : Geometry
    radius : float
        Minimum distance to keep, m (mu = 0.05 m, Section V).
    horizon : float
        Simulated and certified time, s.
    name : str
    """

    scenario: Scenario
    lo: tuple[float, float, float, float]
    hi: tuple[float, float, float, float]
    geometry: Geometry = paper.GEOMETRY
    radius: float = paper.MU_MIN
    horizon: float = 60.0
    name: str = "region"

    def __post_init__(self) -> None:
        lo = tuple(_num("lo", v) for v in self.lo)
        hi = tuple(_num("hi", v) for v in self.hi)
        if len(lo) != 4 or len(hi) != 4 or any(a > b for a, b in zip(lo, hi, strict=True)):
            raise ParameterError(f"the start box needs lo <= hi, 4 coordinates each, got "
                                 f"{self.lo} .. {self.hi}")
        object.__setattr__(self, "lo", lo)
        object.__setattr__(self, "hi", hi)
        if not 0 < _num("radius", self.radius) < self.geometry.r_m:
            raise ParameterError(f"radius must lie in (0, r_m), got {self.radius!r}")
        if not _num("horizon", self.horizon) > 0:
            raise ParameterError(f"horizon must be > 0 s, got {self.horizon!r}")

    @classmethod
    def preset(cls, name: str = "scenario2") -> ScenarioClass:
        """The start region of a falsifier preset (:func:`~mapof_hybrid.safety.space.preset_space`)
        with its target and obstacles fixed (ParameterError if they are not fixed)."""
        from ..safety.space import preset_space

        sp = preset_space(name)
        boxes = [sp.target, *sp.obstacles]
        n_obs = sp.n_obstacles or (len(sp.obstacles), len(sp.obstacles))
        if any(any(b.free) for b in boxes) or n_obs[0] != n_obs[1]:
            raise ParameterError(f"preset {name!r} varies target or obstacles; a design "
                                 "scenario class fixes them")
        sc = Scenario(start=sp.start.centre, target=sp.target.centre,
                      obstacles=tuple(b.centre for b in sp.obstacles), name=name)
        s, v = sp.start, sp.start_velocity
        return cls(sc, (s.x[0], s.y[0], v.x[0], v.y[0]), (s.x[1], s.y[1], v.x[1], v.y[1]),
                   name=name)

    def sample(self, n: int) -> tuple[tuple[float, float, float, float], ...]:
        """A fixed grid of about ``n`` starts of the box (``ceil(sqrt n)`` per free side
        of the position; velocities at the box centre): the same for every design."""
        if not isinstance(n, int) or isinstance(n, bool) or n < 1:
            raise ParameterError(f"the sample size must be an integer >= 1, got {n!r}")
        k = max(1, math.ceil(math.sqrt(n)))
        axes = [np.linspace(a, b, k) if b > a else np.array([a])
                for a, b in zip(self.lo[:2], self.hi[:2], strict=True)]
        v = tuple(0.5 * (a + b) for a, b in zip(self.lo[2:], self.hi[2:], strict=True))
        return tuple((float(x), float(y), v[0], v[1]) for x in axes[0] for y in axes[1])

    def scenario_at(self, s: Sequence[float], name: str = "start") -> Scenario:
        return Scenario(start=(s[0], s[1]), target=self.scenario.target,
                        obstacles=self.scenario.obstacles, start_velocity=(s[2], s[3]),
                        name=name)

    def as_dict(self) -> dict[str, Any]:
        g = self.geometry
        return {"name": self.name, "target": list(self.scenario.target),
                "obstacles": [list(z) for z in self.scenario.obstacles],
                "start_lo": list(self.lo), "start_hi": list(self.hi),
                "geometry": {"r_m": g.r_m, "r_d": g.r_d, "goal_offset": g.goal_offset},
                "radius": self.radius, "horizon": self.horizon}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> ScenarioClass:
        try:
            sc = Scenario(start=tuple(d["start_lo"][:2]), target=tuple(d["target"]),
                          obstacles=tuple(tuple(z) for z in d["obstacles"]), name=d["name"])
            return cls(sc, tuple(d["start_lo"]), tuple(d["start_hi"]),
                       Geometry(**d["geometry"]), d["radius"], d["horizon"], d["name"])
        except (KeyError, TypeError) as exc:
            raise ParameterError(f"malformed scenario class record: {exc!r}") from None


# --------------------------------------------------------------------------- screening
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


# --------------------------------------------------------------------------- grid
@dataclass(frozen=True)
class DesignBudget:
    """How much the search spends (``quick`` for CI and the notebook)."""

    n_sample: int = 64
    falsify_budget: int = 60
    refine: int = 1
    max_certify: int = 4
    k_eta: tuple[float, ...] = (2.4, 3.0, 3.77)
    k_d: tuple[float, ...] = (4.37, 5.5)
    T_D2: tuple[float, ...] = (4.5, 6.25)
    T_D1: tuple[float, ...] = (paper.DWELL.T_D1,)
    rules: tuple[Rules, ...] = (Rules.COROLLARY, Rules.PROMPT)
    T_t: float = paper.T_T
    #: Values ``T_t`` may be raised to when a sampled mode-4 stay exceeds it.
    T_t_ladder: tuple[float, ...] = (0.75, 1.0)

    @classmethod
    def quick(cls) -> DesignBudget:
        return cls(n_sample=9, falsify_budget=10, refine=0, max_certify=1,
                   k_eta=(2.4, 3.77), k_d=(4.37,), T_D2=(6.25,))


def coarse_grid(budget: DesignBudget, base: Gains = paper.GAINS) -> list[Design]:
    """The grid ``rules x k_eta x k_d x T_D1 x T_D2`` (``k_zeta``, ``k_g`` of ``base``;
    ``T_D2 < T_D1`` is raised to ``T_D1``)."""
    return [Design(replace(base, k_eta=ke, k_d=kd), DwellTimes(T1, max(T2, T1)), r,
                   budget.T_t)
            for r in budget.rules for ke in budget.k_eta for kd in budget.k_d
            for T1 in budget.T_D1 for T2 in budget.T_D2]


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
                            **({"progress": progress} if progress is not None else {}),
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
                           "refine": self.budget.refine, "max_certify": self.budget.max_certify}}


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
        The region certifier (signature of ``safety.region.certify_region``); None skips
        the safety certificate (then the front is empty).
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
    survivors = sorted((s for s in screened if s["passed"]),
                       key=lambda s: s["sample"]["median"])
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
                                    region_options=region_options, stability=rec["stability"])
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
