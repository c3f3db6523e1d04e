"""Collision avoidance: falsification of the minimum-distance claim, its mechanism, remedies.

The paper's main claim is that the UAV keeps at least mu = 5 cm from every obstacle
(Section V). :mod:`~mapof_hybrid.safety.space` defines the scenarios to search,
:mod:`~mapof_hybrid.safety.evaluate` the objective (exact clearance of a simulated run,
robustness = clearance - radius), :mod:`~mapof_hybrid.safety.falsify` the seeded
optimizers (uniform sampling, differential evolution, CMA-ES) and their result.
A study layer: it uses the simulator and the closed-form bounds.
"""

from __future__ import annotations

from .evaluate import Outcome, SimSettings, evaluate_scenarios, scenario_record
from .falsify import OPTIMIZERS, Counterexample, FalsificationResult, falsify
from .space import PRESETS, Box, SearchSpace, load_space, preset_space, space_from_dict

__all__ = [
    "Box",
    "Counterexample",
    "evaluate_scenarios",
    "FalsificationResult",
    "falsify",
    "load_space",
    "OPTIMIZERS",
    "Outcome",
    "preset_space",
    "PRESETS",
    "scenario_record",
    "SearchSpace",
    "SimSettings",
    "space_from_dict",
]
