"""Studies: sweeps and comparisons built on the engines.

Gain sweeps on the executor of :mod:`mapof_hybrid.runtime` (:mod:`~mapof_hybrid.studies.sweep`;
what one gain point computes: :mod:`~mapof_hybrid.studies.sweep_point`), the comparison
of the paper's dwell times with certified ones (:mod:`~mapof_hybrid.studies.compare`) and
Scenario 1's narrative against the open quantities of the partition
(:mod:`~mapof_hybrid.studies.narrative`), and the certified design search with its
bundles (:mod:`~mapof_hybrid.studies.design`, :mod:`~mapof_hybrid.studies.bundle`).
"""

from __future__ import annotations

from .bundle import (
    BundleError,
    BundleReport,
    bundle_files,
    verify_bundle,
)
from .compare import (
    DwellComparison,
    compare_dwell_times,
)
from .design import (
    CertifierUnavailableError,
    Design,
    DesignBudget,
    DesignResult,
    ScenarioClass,
    design_search,
    pareto_front,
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
    GAIN_NAMES,
    GainSweep,
    SweepResult,
    run_sweep,
    sweep_gains,
    sweep_tasks,
)
from .sweep_point import (
    FALSIFIERS,
    sweep_point,
    worst_clearance_sampled,
)

__all__ = [
    "bundle_files",
    "BundleError",
    "BundleReport",
    "CertifierUnavailableError",
    "Design",
    "DesignBudget",
    "DesignResult",
    "design_search",
    "pareto_front",
    "ScenarioClass",
    "verify_bundle",
    "claim_changes",
    "compare_dwell_times",
    "DwellComparison",
    "FALSIFIERS",
    "GAIN_NAMES",
    "GainSweep",
    "run_sweep",
    "NarrativeCase",
    "narrative_grid",
    "narrative_matches",
    "narrative_study",
    "NarrativeStudy",
    "sweep_gains",
    "sweep_point",
    "sweep_tasks",
    "SweepResult",
    "worst_clearance_sampled",
]
