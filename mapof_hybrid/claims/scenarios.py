"""The Section V narrative registered as claims (imported by :func:`claims.check_claims`).

Each narrative claim is simulated under both partition readings and both dwell
rule sets (:func:`mapof_hybrid.sim.scenarios.narrative_comparison`). Status:
``reproduced`` if the default reading and rules (corrected, Corollary 1) match
within the printed precision (0.005 s for times), ``ambiguous`` if only another
reading or rule set does, ``not_reproduced`` if none does.

References
----------
Archila, Vande Wouwer, Schiffer, Section V-A (Scenario 1), V-B (Scenario 2).
"""

from __future__ import annotations

from functools import lru_cache

from ..model.partition import Partition
from ..sim.scenarios import NarrativeRow, narrative_comparison
from .registry import ClaimResult, Status, register

__all__ = ["scenario_claims_under"]

_WHERE = {
    "scenario1_t_avoid": ("Section V-A", "obstacle detected, avoidance mode entered at 0.33 s"),
    "scenario1_t_zone1": ("Section V-A", "state back in the attraction zone at 1.71 s"),
    "scenario1_t_attract": ("Section V-A, Eq. (11)",
                            "dwell time holds avoidance until 1.93 s, then attraction"),
    "scenario1_stable_only": ("Section V-A", "only stable modes are visited"),
    "scenario2_all_reach": ("Section V-B", "every start reaches the target"),
    "scenario2_all_avoid": ("Section V-B", "every start avoids every obstacle"),
    "scenario2_eight_switches": ("Section V-B, Fig. 7",
                                 "the highlighted run switches eight times and uses T_D2"),
}
_DEFAULT = ("corrected", "corollary")


@lru_cache(maxsize=1)
def _rows() -> tuple[NarrativeRow, ...]:
    return tuple(narrative_comparison())


def _claim(cid: str, all_rows: tuple[NarrativeRow, ...] | None = None,
           default_key: str = "/".join(_DEFAULT)) -> ClaimResult:
    where, text = _WHERE[cid]
    rows = [r for r in (_rows() if all_rows is None else all_rows) if r.claim_id == cid]
    by = {f"{r.reading}/{r.rules}": r for r in rows}
    default = by.get(default_key)
    matching = [k for k, r in by.items() if r.status == "match"]
    if default is not None and default.status == "match":
        status = Status.REPRODUCED
    elif matching:
        status = Status.AMBIGUOUS
    else:
        status = Status.NOT_REPRODUCED
    detail = "; ".join(
        f"{k}: {r.simulated} ({r.status}{', ' + r.note if r.note else ''})" for k, r in by.items()
    )
    paper_value = rows[0].paper if rows else None
    return ClaimResult(
        cid, where, f"{text} ({paper_value})",
        {k: r.simulated for k, r in by.items()},
        status,
        f"Exact hybrid simulation with the paper's gains and printed dwell times, per "
        f"reading/rules: {detail}. Default: {default_key}. Matching: "
        f"{', '.join(matching) or 'none'}. Scenario 2 starts are ours (paper.SCENARIO_2_STARTS): "
        "the paper prints none. See docs/scenarios.md.",
    )


def scenario_claims_under(partition: Partition) -> list[ClaimResult]:
    """The Section V claims with ``partition`` as the default reading (Corollary 1 rules).

    The rows of the three readings are kept, and ``partition``'s rows (both rule sets)
    are added: a claim is ``reproduced`` if ``partition``/corollary matches,
    ``ambiguous`` if only another reading or rule set does. The same rule as
    :func:`check_claims` applies to the default reading, so the two lists compare
    claim by claim.
    """
    rows = _rows() + tuple(narrative_comparison(readings=(partition,)))
    return [_claim(cid, rows, f"{partition.value}/{_DEFAULT[1]}") for cid in _WHERE]


def _make(cid: str) -> None:
    where = _WHERE[cid][0]

    @register(cid, where)
    def _check() -> ClaimResult:
        return _claim(cid)


for _cid in _WHERE:
    _make(_cid)
