"""Safety: collision avoidance, the paper's main claim, checked three ways.

Closed-form limits of the mode-4 passage through the security disk
(:mod:`~mapof_hybrid.safety.limits`: critical entry speed for a clearance, the
stable-manifold speed, the mode-1 speed peak and the largest safe head-on start
distance) and a sound certification of the clearance over a set of starts
(:mod:`~mapof_hybrid.safety.certify`: exact simulation of box centres plus an exact
deviation bound of the affine flows, with the switching sequence certified common to
the box; "proved", "violated" with a concrete counterexample, or "unknown"). A study
layer: it uses the simulator (sim), the closed-form bounds (bounds) and the model.
"""

from __future__ import annotations

from .certify import (
    BoxResult,
    SafetyCertificate,
    StartBox,
    certify_start_set,
)
from .limits import (
    SafetyLimits,
    head_on_safe_distance,
    mode1_profile,
    passage_from_state,
    safety_limits,
)
from .tube import TubeResult, boundary_functions, log_norm, tube_certificate

__all__ = [
    "boundary_functions",
    "BoxResult",
    "certify_start_set",
    "head_on_safe_distance",
    "log_norm",
    "mode1_profile",
    "passage_from_state",
    "SafetyCertificate",
    "SafetyLimits",
    "safety_limits",
    "StartBox",
    "tube_certificate",
    "TubeResult",
]
