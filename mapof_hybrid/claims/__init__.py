"""Claims: every numerical claim of the paper, recomputed, with a verdict.

:func:`check_claims` runs the registry (:mod:`~mapof_hybrid.claims.registry`) and its
plugins (:mod:`~mapof_hybrid.claims.scenarios`: the Section V narrative) and returns one
:class:`ClaimResult` per claim. A study: it uses the engines.
"""

from __future__ import annotations

from .registry import (
    PLUGIN_MODULES,
    ClaimResult,
    Status,
    check_claims,
    claim_ids,
    implied_constants,
    printed_tolerance,
    register,
    status_from_readings,
)

__all__ = [
    "check_claims",
    "claim_ids",
    "ClaimResult",
    "implied_constants",
    "PLUGIN_MODULES",
    "printed_tolerance",
    "register",
    "Status",
    "status_from_readings",
]
