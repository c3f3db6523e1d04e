"""The model: what the paper defines, as frozen values and pure functions.

Parameters (:class:`Gains`, :class:`Geometry`, :class:`DwellTimes`, :class:`Scenario`),
the printed values of Section V (:mod:`~mapof_hybrid.model.paper`), the state-space
partition of Eq. (2)-(10) (one :class:`Partition` value, :mod:`~mapof_hybrid.model.partition`,
whose three readings are presets named by :class:`Reading`; its constructions in
:mod:`~mapof_hybrid.model.primitives`; zones and goals for a reading or several obstacles in
:mod:`~mapof_hybrid.model.geometry`), the forces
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
    GAIN_RANGE,
    RADIUS_RANGE,
    DwellTimes,
    Gains,
    Geometry,
    Mode,
    Scenario,
    as_point,
    as_points,
    as_real_array,
    check_scenario,
)
from .partition import (
    PRESETS,
    Partition,
    as_partition,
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
    "as_partition",
    "as_reading",
    "AffineMode",
    "as_point",
    "as_points",
    "as_real_array",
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
    "GAIN_RANGE",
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
    "PRESETS",
    "perpendicular_points",
    "position_from_state",
    "RADIUS_RANGE",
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
