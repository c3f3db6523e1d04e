"""Safety: collision avoidance, the paper's main claim, falsified and certified.

The paper claims that the UAV keeps at least mu = 5 cm from every obstacle (Section V).
Closed-form limits of the mode-4 passage through the security disk
(:mod:`~mapof_hybrid.safety.limits`: critical entry speed for a clearance, the
stable-manifold speed, the mode-1 speed peak and the largest safe head-on start
distance); falsification (:mod:`~mapof_hybrid.safety.space` the scenarios to search,
:mod:`~mapof_hybrid.safety.evaluate` the objective, exact clearance minus radius,
:mod:`~mapof_hybrid.safety.falsify` seeded uniform sampling, differential evolution and
CMA-ES), what let each counterexample happen (:mod:`~mapof_hybrid.safety.mechanism`) and
remedies measured with the same falsifier (:mod:`~mapof_hybrid.safety.remedy`); and a
sound certification of the clearance over a set of starts
(:mod:`~mapof_hybrid.safety.certify`, :mod:`~mapof_hybrid.safety.tube`: exact simulation
of box centres plus an exact deviation bound of the affine flows, with the switching
sequence certified common to the box; "proved", "violated" with a concrete
counterexample, or "unknown"); and region maps (:mod:`~mapof_hybrid.safety.region`:
every leaf of a region of starts safe, unsafe, mixed or unknown, by a set-based or the
tube leaf method, on the runtime executor). A study layer: it uses the simulator (sim), the
closed-form bounds (bounds) and the model.
"""

from __future__ import annotations

from .certify import (
    BoxResult,
    SafetyCertificate,
    StartBox,
    certify_start_set,
)
from .evaluate import Outcome, SimSettings, evaluate_scenarios, scenario_record
from .falsify import OPTIMIZERS, Counterexample, FalsificationResult, falsify
from .limits import (
    SafetyLimits,
    head_on_safe_distance,
    mode1_profile,
    passage_from_state,
    safety_limits,
)
from .region import Label, Leaf, RegionMap, certify_leaf, certify_region, label_of
from .space import PRESETS, Box, SearchSpace, load_space, preset_space, space_from_dict
from .tube import TubeResult, boundary_functions, log_norm, tube_certificate

__all__ = [
    "boundary_functions",
    "Box",
    "BoxResult",
    "certify_leaf",
    "certify_region",
    "certify_start_set",
    "Counterexample",
    "evaluate_scenarios",
    "FalsificationResult",
    "falsify",
    "head_on_safe_distance",
    "Label",
    "label_of",
    "Leaf",
    "load_space",
    "log_norm",
    "mode1_profile",
    "OPTIMIZERS",
    "Outcome",
    "passage_from_state",
    "preset_space",
    "PRESETS",
    "RegionMap",
    "SafetyCertificate",
    "SafetyLimits",
    "safety_limits",
    "scenario_record",
    "SearchSpace",
    "SimSettings",
    "space_from_dict",
    "StartBox",
    "tube_certificate",
    "TubeResult",
]
