"""The paper's collision-avoidance claim, checked by the falsifier (Section V).

Section V: "the UAV successfully avoids the obstacles", with the minimum distance
``mu = 5 cm`` between the UAV and an obstacle. The claim is checked by
:func:`mapof_hybrid.safety.falsify.falsify` on the preset ``scenario2`` (starts at rest
around Section V-B's start line, Scenario 2's target and obstacles; the paper's gains,
dwell times and the default reading and rules) with a fixed optimizer, seed and budget.

Status: ``not_reproduced`` if the falsifier finds a start whose exact run comes closer
than mu to an obstacle (the counterexample and its mechanism are in ``recomputed``);
``ambiguous`` if it finds none: a falsifier that finds nothing within its budget has not
proved the claim.

References
----------
Archila, Vande Wouwer, Schiffer, Section V, V-B.
"""

from __future__ import annotations

from functools import lru_cache

from ..model import paper
from ..safety.evaluate import scenario_record
from ..safety.falsify import FalsificationResult, falsify
from ..safety.mechanism import explain
from ..safety.space import preset_space
from .registry import ClaimResult, Status, register

__all__: list[str] = []

#: Fixed falsifier settings of the claim (kept small: check-paper and reproduce run it).
CLAIM_OPTIMIZER = "cmaes"
CLAIM_SEED = 1
CLAIM_BUDGET = 40


@lru_cache(maxsize=1)
def _result() -> FalsificationResult:
    return falsify(preset_space("scenario2"), optimizer=CLAIM_OPTIMIZER, budget=CLAIM_BUDGET,
                   seed=CLAIM_SEED, radius=paper.MU_MIN)


@register("collision_avoidance", "Section V")
def _collision_avoidance() -> ClaimResult:
    r = _result()
    best = r.best[0]
    mech = explain(best.scenario, r.settings, r.radius)
    status = Status.NOT_REPRODUCED if r.violated else Status.AMBIGUOUS
    how = (f"falsifier {r.optimizer}, seed {r.seed}, budget {r.budget} simulations on the "
           f"preset 'scenario2' (starts at rest in x {r.space.start.x}, y {r.space.start.y} "
           f"m; Scenario 2 target and obstacles; paper gains and dwell times; corrected "
           f"reading, Corollary 1 rules)")
    if r.violated:
        verdict = (f"counterexample after {r.first_violation} simulations: start "
                   f"{best.scenario.start} passes {best.clearance:.3g} m from an obstacle, "
                   f"below mu = {paper.MU_MIN:g} m. Mechanism: {mech.explanation}")
    else:
        verdict = (f"no start closer than mu found; best clearance {best.clearance:.4g} m. "
                   "Falsification within a budget proves nothing")
    return ClaimResult(
        "collision_avoidance", "Section V",
        f"the UAV avoids the obstacles with minimum distance mu = {paper.MU_MIN:g} m",
        {"best_clearance": best.clearance, "first_violation": r.first_violation,
         "evaluations": r.evaluations, "counterexample": scenario_record(best.scenario)
         if r.violated else None, "mechanism": mech.explanation},
        status,
        f"{how}: {verdict}. Reproduce: mapof-hybrid safety falsify --preset scenario2 "
        f"--optimizer {r.optimizer} --budget {r.budget} --seed {r.seed}. See docs/safety.md.",
    )
