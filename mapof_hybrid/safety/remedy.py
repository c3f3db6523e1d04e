"""Remedies for the counterexamples, checked by the same falsifier, with their cost.

A remedy is a change of :class:`~mapof_hybrid.safety.evaluate.SimSettings` (rules of the
supervisor, gains, dwell times); the paper's settings are the baseline. The comparison
(:func:`compare_remedy`) runs the falsifier with the *same* optimizer, budget and seed on
each search space under both settings (effect: the best clearance found), re-simulates
the baseline's counterexamples under the remedy, and measures the time to target on the
paper's scenarios (Scenario 1 and our eight Scenario 2 starts) and on those layouts
(cost). :func:`certify_remedy` runs the certifier of :mod:`mapof_hybrid.safety.certify`
on a start box under both settings.

Registered remedies (:data:`REMEDIES`):

``prompt``
    :attr:`~mapof_hybrid.model.supervisor.Rules.PROMPT`: the Corollary-1 rules, except
    that the switch out of the attraction mode into an avoidance mode is immediate
    (the ``T_D1`` hold that ignores a newly detected obstacle is dropped). It targets the
    mechanism found by :mod:`mapof_hybrid.safety.mechanism`: mode 1, released by a dwell
    expiry, accelerates towards the target while the next obstacle's avoidance request is
    held by ``T_D1``, and mode 4 alone cannot stop a 20 m/s radial entry.

:func:`gain_limited` (a function of the search space, not in the table)
    the paper's rules with ``k_eta`` lowered until the peak speed of mode 1 from rest at
    the largest start-target distance of the space
    (:func:`~mapof_hybrid.bounds.dwell.mode1_max_speed_from_rest`, linear in the
    distance) equals the radial entry speed whose mode-4 passage keeps the radius
    (:func:`~mapof_hybrid.bounds.dwell.radial_speed_for_min_distance`). A heuristic, not
    a guarantee: a run is not always at rest when mode 1 starts, nor radial when it
    enters. The dwell times stay the printed ones (Eq. 27-28 would give others for the
    new ``k_eta``; safety, not stability, is evaluated here).

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (11), Theorem 1, Corollary 1, Section V.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from ..errors import ParameterError
from ..model import paper
from ..model.params import GAIN_RANGE, Scenario
from ..model.supervisor import Rules
from .certify import SafetyCertificate, certify_start_set
from .evaluate import SimSettings, evaluate_scenarios, scenario_record
from .falsify import FalsificationResult, falsify
from .space import SearchSpace

__all__ = [
    "REMEDIES",
    "RemedyComparison",
    "RunCost",
    "certify_remedy",
    "compare_remedy",
    "gain_limited",
    "paper_scenarios",
]

#: Named remedies (module docstring): name -> settings.
REMEDIES: dict[str, SimSettings] = {"prompt": SimSettings(rules=Rules.PROMPT)}


def _farthest(space: SearchSpace) -> float:
    """Largest start-target distance over the space's boxes, m."""
    best = 0.0
    for sx in space.start.x:
        for sy in space.start.y:
            for tx in space.target.x:
                for ty in space.target.y:
                    best = max(best, math.hypot(tx - sx, ty - sy))
    return best


def gain_limited(space: SearchSpace, radius: float = paper.MU_MIN,
                 base: SimSettings | None = None) -> SimSettings:
    """``base`` with ``k_eta`` limited so that mode 1 from rest cannot outrun mode 4.

    Parameters
    ----------
    space : SearchSpace
        Gives the largest start-target distance ``D`` (box corners).
    radius : float
        Clearance to keep, m (``0 < radius < r_m``).
    base : SimSettings, optional
        The paper's settings by default.

    Returns
    -------
    SimSettings
        ``k_eta`` solving ``v_peak(k_eta, k_d; D) = v_c(k_zeta, k_d, r_m, radius)``,
        or ``base`` itself if its ``k_eta`` already satisfies the inequality.

    Raises
    ------
    ParameterError
        ``radius`` outside ``(0, r_m)``.
    """
    from scipy.optimize import brentq

    from ..bounds.dwell import mode1_max_speed_from_rest, radial_speed_for_min_distance

    st = SimSettings() if base is None else base
    g, r_m = st.gains, st.geometry.r_m
    v_c = radial_speed_for_min_distance(g, r_m, radius)
    D = _farthest(space)

    def excess(k: float) -> float:
        return mode1_max_speed_from_rest(replace(g, k_eta=k), D) - v_c

    if D == 0.0 or excess(g.k_eta) <= 0:
        return st
    lo = GAIN_RANGE[0]
    if excess(lo) > 0:
        raise ParameterError(f"no k_eta >= {lo:g} keeps the mode-1 peak speed over "
                             f"{D:.4g} m below {v_c:.4g} m/s")
    k = float(brentq(excess, lo, g.k_eta, xtol=1e-12))
    return replace(st, gains=replace(g, k_eta=k))


def paper_scenarios() -> tuple[Scenario, ...]:
    """Scenario 1 and Scenario 2 from each of our eight starts (Section V)."""
    s2 = tuple(paper.SCENARIO_2.with_start(s, name=f"scenario2 start {s}")
               for s in paper.SCENARIO_2_STARTS)
    return (paper.SCENARIO_1, *s2)


@dataclass(frozen=True)
class RunCost:
    """One scenario under the baseline and the remedy: clearance (m), time to target (s)."""

    scenario: Scenario
    clearance: float
    clearance_remedy: float
    time_to_target: float | None
    time_to_target_remedy: float | None

    def as_dict(self) -> dict[str, Any]:
        return {"scenario": scenario_record(self.scenario), "clearance": self.clearance,
                "clearance_remedy": self.clearance_remedy,
                "time_to_target": self.time_to_target,
                "time_to_target_remedy": self.time_to_target_remedy}


def _mean_ratio(rows: Sequence[RunCost]) -> float | None:
    r = [c.time_to_target_remedy / c.time_to_target for c in rows
         if c.time_to_target and c.time_to_target_remedy is not None]
    return sum(r) / len(r) if r else None


@dataclass(frozen=True)
class RemedyComparison:
    """Effect and cost of one remedy against the paper's settings.

    Attributes
    ----------
    name : str
    baseline, remedy : tuple of FalsificationResult
        One per search space, same optimizer, budget and seed.
    paper_runs : tuple of RunCost
        The paper's scenarios.
    layout_runs : tuple of RunCost
        The baseline's best scenarios (its counterexamples) re-run under the remedy.
    """

    name: str
    baseline: tuple[FalsificationResult, ...]
    remedy: tuple[FalsificationResult, ...]
    paper_runs: tuple[RunCost, ...]
    layout_runs: tuple[RunCost, ...]
    settings: SimSettings = field(repr=False)

    @property
    def paper_time_ratio(self) -> float | None:
        """Mean of time-to-target remedy / baseline over the paper's scenarios."""
        return _mean_ratio(self.paper_runs)

    @property
    def layout_time_ratio(self) -> float | None:
        return _mean_ratio(self.layout_runs)

    @property
    def reached_all(self) -> bool:
        """Whether every remedied run of both tables reaches the target."""
        return all(c.time_to_target_remedy is not None
                   for c in self.paper_runs + self.layout_runs)

    def as_dict(self) -> dict[str, Any]:
        return {
            "name": self.name, "settings": self.settings.as_dict(),
            "spaces": [
                {"space": b.space.name, "optimizer": b.optimizer, "budget": b.budget,
                 "seed": b.seed, "baseline_best_clearance": b.best_clearance,
                 "remedy_best_clearance": r.best_clearance,
                 "baseline_first_violation": b.first_violation,
                 "remedy_first_violation": r.first_violation}
                for b, r in zip(self.baseline, self.remedy, strict=True)],
            "paper_runs": [c.as_dict() for c in self.paper_runs],
            "layout_runs": [c.as_dict() for c in self.layout_runs],
            "paper_time_ratio": self.paper_time_ratio,
            "layout_time_ratio": self.layout_time_ratio,
            "reached_all": self.reached_all,
        }


def _costs(scenarios: Sequence[Scenario], base: SimSettings, rem: SimSettings,
           workers: int) -> tuple[RunCost, ...]:
    a = evaluate_scenarios(scenarios, base, workers=workers)
    b = evaluate_scenarios(scenarios, rem, workers=workers)
    return tuple(RunCost(s, x.clearance, y.clearance, x.time_to_target, y.time_to_target)
                 for s, x, y in zip(scenarios, a, b, strict=True))


def _remedy(remedy: str | SimSettings) -> tuple[str, SimSettings]:
    if isinstance(remedy, str):
        if remedy not in REMEDIES:
            raise ParameterError(f"unknown remedy {remedy!r}; available: "
                                 f"{', '.join(sorted(REMEDIES))}")
        return remedy, REMEDIES[remedy]
    return "custom", remedy


def compare_remedy(
    remedy: str | SimSettings,
    spaces: Sequence[SearchSpace],
    *,
    optimizer: str = "cmaes",
    budget: int = 200,
    seed: int = 0,
    radius: float = paper.MU_MIN,
    baseline: SimSettings | None = None,
    workers: int = 1,
    progress: Callable[[int], None] | None = None,
) -> RemedyComparison:
    """Falsify each space under the baseline and under ``remedy``; measure the cost.

    Parameters
    ----------
    remedy : str or SimSettings
        A name of :data:`REMEDIES` or settings.
    spaces : sequence of SearchSpace
    optimizer, budget, seed, radius, workers, progress
        As in :func:`~mapof_hybrid.safety.falsify.falsify`, the same for both settings.
    baseline : SimSettings, optional
        The paper's by default.

    Raises
    ------
    ParameterError
        Unknown remedy name, no space.
    """
    name, rem = _remedy(remedy)
    if not spaces:
        raise ParameterError("compare_remedy needs at least one search space")
    base = SimSettings() if baseline is None else baseline
    kw = dict(optimizer=optimizer, budget=budget, seed=seed, radius=radius, workers=workers,
              progress=progress)
    b = tuple(falsify(sp, settings=base, **kw) for sp in spaces)  # type: ignore[arg-type]
    r = tuple(falsify(sp, settings=rem, **kw) for sp in spaces)  # type: ignore[arg-type]
    layouts = [c.scenario for res in b for c in res.best]
    return RemedyComparison(name, b, r, _costs(paper_scenarios(), base, rem, workers),
                            _costs(layouts, base, rem, workers), rem)


def certify_remedy(
    remedy: str | SimSettings,
    scenario: Scenario,
    start_box: Sequence[float],
    *,
    baseline: SimSettings | None = None,
    radius: float = paper.MU_MIN,
    max_boxes: int = 60,
    max_depth: int = 12,
) -> tuple[SafetyCertificate, SafetyCertificate]:
    """The certifier on one start box under the baseline and under ``remedy``.

    Parameters
    ----------
    remedy : str or SimSettings
        A name of :data:`REMEDIES` or settings.
    scenario : Scenario
        Target and obstacles (its start is ignored).
    start_box : (xmin, xmax, ymin, ymax)
        m; for example a small box around a counterexample of the falsifier.
    baseline : SimSettings, optional
    radius, max_boxes, max_depth
        As in :func:`~mapof_hybrid.safety.certify.certify_start_set`.

    Returns
    -------
    (SafetyCertificate, SafetyCertificate)
        Baseline, remedy.
    """
    rem = _remedy(remedy)[1]
    base = SimSettings() if baseline is None else baseline

    def cert(st: SimSettings) -> SafetyCertificate:
        return certify_start_set(scenario, st.gains, st.geometry, st.dwell, start_box,
                                 radius=radius, reading=st.reading, rules=st.rules,
                                 horizon=st.horizon, max_boxes=max_boxes,
                                 max_depth=max_depth)

    return cert(base), cert(rem)
