"""Bounds: closed-form and numerical bounds on exp(A t) and the paper's dwell times.

The constants a_i, alpha_i of Eq. (20)-(24) under several labelled choices (the paper's
and tight ones, :mod:`~mapof_hybrid.bounds.expbounds`), and the dwell-time formulas of
Eq. (25)-(28), (37), (43) with the mode-4 passage in closed form
(:mod:`~mapof_hybrid.bounds.dwell`). An engine: it uses only the model.
"""

from __future__ import annotations

from .dwell import (
    DwellReport,
    DwellValues,
    Passage,
    T_D1_bound,
    T_D2_corollary,
    T_D2_theorem,
    T_in_bound,
    T_t_bound,
    critical_speed,
    dwell_report,
    dwell_values,
    energy_speed_bound,
    entry_speed_for_exit_time,
    mode1_max_speed_from_rest,
    mode4_passage,
    radial_speed_for_min_distance,
)
from .expbounds import (
    CONSTANT_LABELS,
    ModeConstants,
    TransientBound,
    eigenvector_bound,
    kronecker_factor,
    ln_norm_expm,
    lognorm_bound,
    lyapunov_bound,
    mode_constants,
    paper_rates,
    spectral_abscissa,
    transient_bound,
    transient_constant,
)

__all__ = [
    "CONSTANT_LABELS",
    "critical_speed",
    "dwell_report",
    "dwell_values",
    "DwellReport",
    "DwellValues",
    "eigenvector_bound",
    "energy_speed_bound",
    "entry_speed_for_exit_time",
    "kronecker_factor",
    "ln_norm_expm",
    "lognorm_bound",
    "lyapunov_bound",
    "mode1_max_speed_from_rest",
    "mode4_passage",
    "mode_constants",
    "ModeConstants",
    "paper_rates",
    "Passage",
    "radial_speed_for_min_distance",
    "spectral_abscissa",
    "T_D1_bound",
    "T_D2_corollary",
    "T_D2_theorem",
    "T_in_bound",
    "T_t_bound",
    "transient_bound",
    "transient_constant",
    "TransientBound",
]
