"""Simulation: the exact hybrid simulator of the closed loop (Eq. 11-16).

Closed-form affine flows and certified crossing search (:mod:`~mapof_hybrid.sim.flow`),
the exact minimum distance to the obstacles (:mod:`~mapof_hybrid.sim.clearance`), the
simulator (:func:`simulate`, :mod:`~mapof_hybrid.sim.exact`), its immutable result types
(:mod:`~mapof_hybrid.sim.trajectory`) and the paper's Section V scenarios
(:mod:`~mapof_hybrid.sim.scenarios`). An engine: it uses the model.
"""

from __future__ import annotations

from .batch import BatchResult, simulate_batch
from .clearance import (
    DEFAULT_RADIUS,
    Clearance,
    arc_clearance,
    segment_clearance,
    trajectory_clearance,
)
from .exact import (
    OPTION_RANGES,
    HybridTrajectory,
    Segment,
    SwitchEvent,
    Termination,
    simulate,
)
from .flow import (
    Arc,
    EventFunctions,
    ModeFlow,
    first_crossing,
    flow_from_affine,
    leaving_time,
    mode_flow,
)
from .scenarios import (
    ChatterRow,
    NarrativeRow,
    chattering_study,
    dwell_binding,
    narrative_comparison,
    narrative_markdown,
    run_scenario1,
    run_scenario2,
    scenario1_facts,
    zeno_free,
)

__all__ = [
    "BatchResult",
    "arc_clearance",
    "Arc",
    "Clearance",
    "DEFAULT_RADIUS",
    "chattering_study",
    "ChatterRow",
    "dwell_binding",
    "EventFunctions",
    "first_crossing",
    "flow_from_affine",
    "HybridTrajectory",
    "leaving_time",
    "mode_flow",
    "ModeFlow",
    "narrative_comparison",
    "narrative_markdown",
    "NarrativeRow",
    "OPTION_RANGES",
    "run_scenario1",
    "run_scenario2",
    "scenario1_facts",
    "Segment",
    "segment_clearance",
    "simulate",
    "simulate_batch",
    "SwitchEvent",
    "Termination",
    "trajectory_clearance",
    "zeno_free",
]
