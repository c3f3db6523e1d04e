"""The paper's behavioural claims decided by their STL requirements (Section V, Eq. 11, 25-26).

Each claim below takes its verdict from a named requirement of
:func:`mapof_hybrid.spec.requirements`:

* a requirement about *every* run (``mode4_time``, ``reach``, ``clearance``,
  ``dwell_T_D1`` / ``dwell_T_D2``) is falsified on the preset ``scenario2`` (CMA-ES on
  the batch simulator, fixed seed and small budget: check-paper runs in ``reproduce``
  and CI). A run with negative robustness is a counterexample: ``not_reproduced``, with
  the scenario file (``recomputed["counterexample"]``, the JSON ``simulate --scenario``
  replays), its exact robustness and the command that finds it again. No violation is
  "no violation found within budget B", never ``reproduced`` on the falsifier alone;
* ``scenario2_all_reach`` is also evaluated exactly on the eight starts of
  ``paper.SCENARIO_2_STARTS`` (ours: the paper prints none): ``reproduced`` needs every
  one of them to satisfy it *and* no counterexample from the falsifier;
* ``scenario1_narrative`` is about one run (Scenario 1): its robustness on that exact
  run decides it, clause by clause.

The claims ``T_t_bounded``, ``scenario2_all_reach`` and ``collision_avoidance`` are
re-registered here (``register(..., replace=True)``), keeping the earlier explanation
(the theory of ``T_t_bounded``, the per-reading runs of ``scenario2_all_reach``);
``dwell_held`` and ``scenario1_narrative`` are new.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (11), (25)-(26); Section V, V-A, V-B.
"""

from __future__ import annotations

import math
from functools import cache, lru_cache
from typing import Any

from ..model import paper
from ..safety.evaluate import SimSettings, scenario_record
from ..safety.falsify import FalsificationResult, falsify
from ..safety.space import preset_space
from ..spec import And, get_requirement, requirements, robustness
from . import safety as _safety  # registers the claims replaced below first
from . import scenarios as _scenarios  # noqa: F401
from .registry import ClaimResult, Status, register

__all__ = ["REQUIREMENT_BUDGET", "REQUIREMENT_OPTIMIZER", "REQUIREMENT_SEED",
           "requirement_verdict"]

#: Fixed falsifier settings of the requirement claims (small: check-paper runs them).
REQUIREMENT_OPTIMIZER = "cmaes"
REQUIREMENT_SEED = 1
REQUIREMENT_BUDGET = 20


@cache
def _falsified(name: str, budget: int = REQUIREMENT_BUDGET) -> FalsificationResult:
    return falsify(preset_space("scenario2"), optimizer=REQUIREMENT_OPTIMIZER, budget=budget,
                   seed=REQUIREMENT_SEED, requirement=name, keep=1)


def _fmt(v: float) -> float | str:
    return v if math.isfinite(v) else str(v)


def requirement_verdict(name: str, budget: int = REQUIREMENT_BUDGET) -> dict[str, Any]:
    """The falsifier's answer for requirement ``name`` on the preset ``scenario2``.

    Returns
    -------
    dict
        ``requirement``, ``formula``, ``violated``, ``robustness`` (best found),
        ``exact``, ``counterexample`` (scenario record or None), ``budget``,
        ``first_violation``, ``command`` (the CLI line that repeats the search).
    """
    return _verdict(name, _falsified(name, budget))


def _verdict(name: str, r: FalsificationResult) -> dict[str, Any]:
    b = r.best[0]
    formula = r.objective.text or requirements(mu=r.radius)[name].text
    return {
        "requirement": name, "formula": formula, "violated": r.violated,
        "robustness": _fmt(b.robustness), "exact": b.outcome.spec_exact,
        "counterexample": scenario_record(b.scenario) if r.violated else None,
        "budget": r.budget, "first_violation": r.first_violation,
        "command": (f"mapof-hybrid safety falsify --requirement {name} --preset scenario2 "
                    f"--optimizer {r.optimizer} --budget {r.budget} --seed {r.seed} "
                    "--save ce.json"),
    }


def _sentence(v: dict[str, Any]) -> str:
    if v["violated"]:
        return (f"counterexample: requirement {v['requirement']} ({v['formula']}) has "
                f"robustness {v['robustness']:+.6g} "
                f"({'exact' if v['exact'] else 'approximated'}) at start "
                f"{tuple(v['counterexample']['start'])}, found after {v['first_violation']} "
                f"simulations. Replay: {v['command']}; mapof-hybrid simulate --scenario "
                "ce.json")
    return (f"no violation of {v['requirement']} ({v['formula']}) found within budget "
            f"{v['budget']} (best robustness {v['robustness']}); a falsifier that finds "
            f"nothing proves nothing. Search: {v['command']}")


def _status(v: dict[str, Any]) -> Status:
    return Status.NOT_REPRODUCED if v["violated"] else Status.AMBIGUOUS


@register("T_t_bounded", "Eq. (25)-(26), proof of Theorem 1", replace=True)
def _T_t_bounded() -> ClaimResult:
    from .registry import _T_t_bounded as theory

    th = theory()
    v = requirement_verdict("mode4_time")
    return ClaimResult(
        th.id, th.equation, th.paper_value,
        {"theory": th.recomputed, "requirement": v},
        _status(v),
        f"Requirement (STL): {_sentence(v)}. Theory: {th.explanation}",
    )


@register("collision_avoidance", "Section V", replace=True)
def _collision_avoidance() -> ClaimResult:
    from .safety import _collision_avoidance as falsifier

    old = falsifier()
    # the built-in clearance objective *is* G (dist_obstacle >= mu) (same robustness, to
    # rounding: tests/safety/test_falsify_spec.py): reuse the falsification of claims.safety
    v = _verdict("clearance", _safety._result())
    return ClaimResult(
        old.id, old.equation, old.paper_value,
        {**(old.recomputed or {}), "requirement": v},
        _status(v),
        f"Requirement (STL): {_sentence(v)}. {old.explanation}",
    )


@lru_cache(maxsize=1)
def _eight_starts() -> list[tuple[tuple[float, ...], float]]:
    st = SimSettings()
    f = get_requirement("reach").formula
    return [(tuple(s), robustness(f, st.simulate(paper.SCENARIO_2.with_start(s))).value)
            for s in paper.SCENARIO_2_STARTS]


@register("scenario2_all_reach", "Section V-B", replace=True)
def _scenario2_all_reach() -> ClaimResult:
    from .scenarios import _claim

    old = _claim("scenario2_all_reach")
    v = requirement_verdict("reach")
    eight = _eight_starts()
    bad = [s for s, rho in eight if rho < 0]
    if v["violated"] or bad:
        status = Status.NOT_REPRODUCED
    else:
        status = Status.REPRODUCED
    rows = "; ".join(f"{s}: {rho:+.4g} m" for s, rho in eight)
    return ClaimResult(
        old.id, old.equation, old.paper_value,
        {"per_reading": old.recomputed, "requirement": v,
         "eight_starts_robustness": [_fmt(rho) for _, rho in eight]},
        status,
        f"Requirement reach evaluated exactly on the eight starts ({rows}): "
        f"{'all satisfy it' if not bad else f'{len(bad)} violate it'}; falsifier: "
        f"{_sentence(v)}. 'reproduced' means the eight starts and no counterexample "
        f"within the budget. {old.explanation}",
    )


@register("dwell_held", "Eq. (11), Corollary 1")
def _dwell_held() -> ClaimResult:
    vs = [requirement_verdict("dwell_T_D1"), requirement_verdict("dwell_T_D2")]
    status = Status.NOT_REPRODUCED if any(v["violated"] for v in vs) else Status.AMBIGUOUS
    return ClaimResult(
        "dwell_held", "Eq. (11), Corollary 1",
        f"a stable mode is held at least T_D1 = {paper.DWELL.T_D1:g} s (T_D2 = "
        f"{paper.DWELL.T_D2:g} s after mode 4)",
        {v["requirement"]: v for v in vs}, status,
        " ".join(_sentence(v) + "." for v in vs),
    )


@register("scenario1_narrative", "Section V-A")
def _scenario1_narrative() -> ClaimResult:
    req = requirements()["scenario1_narrative"]
    tr = SimSettings().simulate(paper.SCENARIO_1)
    total = robustness(req.formula, tr)
    f = req.formula
    clauses = f.args if isinstance(f, And) else (f,)
    each = {str(c): robustness(c, tr).value for c in clauses}
    failed = [c for c, v in each.items() if v < 0]
    return ClaimResult(
        "scenario1_narrative", "Section V-A", req.claim,
        {"formula": req.text, "robustness": _fmt(total.value),
         "clauses": {c: _fmt(v) for c, v in each.items()},
         "events": [e.as_dict() for e in tr.events]},
        Status.REPRODUCED if total.value >= 0 else Status.NOT_REPRODUCED,
        f"Requirement {req.text} evaluated exactly on the Scenario 1 run (corrected "
        f"reading, Corollary 1 rules): robustness {total.value}. "
        + ("Every clause holds." if not failed else
           f"Failing clauses: {'; '.join(failed)}.")
        + " Times within half a unit of the printed digit (+-0.005 s).",
    )
