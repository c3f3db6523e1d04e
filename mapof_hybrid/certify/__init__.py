"""Certificates: LMI dwell-time certificates and their solver-free verification.

Multiple-Lyapunov-function certificates of the minimum dwell times (cvxpy + Clarabel,
:mod:`~mapof_hybrid.certify.lmi`), re-verified in exact rational / interval arithmetic
without the solver (:mod:`~mapof_hybrid.certify.verify`), the switching rules of Eq. (11)
as clock automata (:mod:`~mapof_hybrid.certify.switching_graph`) and bounds for the
affine system (:mod:`~mapof_hybrid.certify.affine`). An engine: it uses the model.
"""

from __future__ import annotations

from .affine import (
    TargetBasin,
    UltimateBound,
    target_basin,
    ultimate_bound,
)
from .lmi import (
    certify,
    max_unstable_dwell,
    min_dwell_time,
    min_recovery_dwell,
    recovery_certificate,
)
from .switching_graph import (
    MAPOF_AUTOMATON_RULES,
    ClockAutomaton,
    Edge,
    Location,
    SwitchingGraph,
    Witness,
    closed_walks,
    critical_dwell,
    destabilizing_witness,
    dwell_automaton,
    mapof_automaton,
    mapof_graph,
    unstable_dwell_automaton,
)
from .verify import (
    DwellCertificate,
    VerificationReport,
    expm_enclosure,
    is_positive_definite,
    to_fractions,
    verify_witness,
)

__all__ = [
    "MAPOF_AUTOMATON_RULES",
    "recovery_certificate",
    "certify",
    "ClockAutomaton",
    "closed_walks",
    "critical_dwell",
    "destabilizing_witness",
    "dwell_automaton",
    "DwellCertificate",
    "Edge",
    "expm_enclosure",
    "is_positive_definite",
    "Location",
    "mapof_automaton",
    "mapof_graph",
    "max_unstable_dwell",
    "min_dwell_time",
    "min_recovery_dwell",
    "SwitchingGraph",
    "target_basin",
    "TargetBasin",
    "to_fractions",
    "ultimate_bound",
    "UltimateBound",
    "unstable_dwell_automaton",
    "VerificationReport",
    "verify_witness",
    "Witness",
]
