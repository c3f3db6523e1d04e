"""Studies: sweeps and comparisons built on the engines.

Gain sweeps (:mod:`~mapof_hybrid.studies.sweep`) and the comparison of the paper's dwell
times with certified ones (:mod:`~mapof_hybrid.studies.compare`).
"""

from __future__ import annotations

from .compare import (
    DwellComparison,
    compare_dwell_times,
)
from .sweep import (
    GainSweep,
    sweep_gains,
)

__all__ = [
    "compare_dwell_times",
    "DwellComparison",
    "GainSweep",
    "sweep_gains",
]
