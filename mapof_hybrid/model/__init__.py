"""The model: what the paper defines, as frozen values and pure functions.

Parameters (:class:`Gains`, :class:`Geometry`, :class:`DwellTimes`, :class:`Scenario`),
the printed values of Section V (:mod:`~mapof_hybrid.model.paper`), the state-space
partition of Eq. (2)-(10) (:mod:`~mapof_hybrid.model.geometry`; the quantities it
leaves open as a :class:`Partition`, :mod:`~mapof_hybrid.model.partition`), the forces
and control law of Eq. (8), (12) (:mod:`~mapof_hybrid.model.forces`), the dwell-time supervisor of
Eq. (11) (:mod:`~mapof_hybrid.model.supervisor`) and the affine modes of Eq. (16)-(19)
(:mod:`~mapof_hybrid.model.modes`). Everything above this layer builds on these.
:mod:`~mapof_hybrid.model.symbolic` (the same model in sympy) is not re-exported here,
so that importing the model does not load sympy.
"""

from __future__ import annotations

from . import paper
from .forces import (
    control,
    force,
)
from .geometry import (
    Boundaries,
    Reading,
    Zone,
    active_obstacle,
    as_reading,
    boundaries,
    gamma,
    merge_close_obstacles,
    mu_angle,
    perpendicular_points,
    rotation,
    tangent_points,
    theta_angle,
    virtual_goals,
    zone_of,
    zones,
    zones_multi,
)
from .modes import (
    AffineMode,
    block_matrix,
    closed_loop_modes,
    equilibrium,
    is_hurwitz,
    mode_matrices,
    mode_offsets,
    position_from_state,
    state_from_position,
    to_statespace,
)
from .params import (
    DwellTimes,
    Gains,
    Geometry,
    Mode,
    Scenario,
    check_scenario,
)
from .partition import (
    Partition,
)
from .supervisor import (
    Rules,
    SupervisorState,
    earliest_switch_time,
    initial_state,
    required_dwell,
    step,
)

__all__ = [
    "active_obstacle",
    "as_reading",
    "AffineMode",
    "block_matrix",
    "Boundaries",
    "boundaries",
    "check_scenario",
    "closed_loop_modes",
    "control",
    "DwellTimes",
    "earliest_switch_time",
    "equilibrium",
    "force",
    "Gains",
    "gamma",
    "Geometry",
    "initial_state",
    "is_hurwitz",
    "merge_close_obstacles",
    "Mode",
    "mode_matrices",
    "mode_offsets",
    "mu_angle",
    "paper",
    "Partition",
    "perpendicular_points",
    "position_from_state",
    "Reading",
    "required_dwell",
    "rotation",
    "Rules",
    "Scenario",
    "state_from_position",
    "step",
    "SupervisorState",
    "tangent_points",
    "theta_angle",
    "to_statespace",
    "virtual_goals",
    "Zone",
    "zone_of",
    "zones",
    "zones_multi",
]
