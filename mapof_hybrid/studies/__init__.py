"""Studies: sweeps and comparisons built on the engines.

Gain sweeps (:mod:`~mapof_hybrid.studies.sweep`), the comparison of the paper's dwell
times with certified ones (:mod:`~mapof_hybrid.studies.compare`) and Scenario 1's
narrative against the open quantities of the partition
(:mod:`~mapof_hybrid.studies.narrative`).
"""

from __future__ import annotations

from .compare import (
    DwellComparison,
    compare_dwell_times,
)
from .narrative import (
    NarrativeCase,
    NarrativeStudy,
    claim_changes,
    narrative_grid,
    narrative_matches,
    narrative_study,
)
from .sweep import (
    GainSweep,
    sweep_gains,
)

__all__ = [
    "claim_changes",
    "compare_dwell_times",
    "DwellComparison",
    "GainSweep",
    "NarrativeCase",
    "narrative_grid",
    "narrative_matches",
    "narrative_study",
    "NarrativeStudy",
    "sweep_gains",
]
