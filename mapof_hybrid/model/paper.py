"""The paper's published constants and scenarios, each with where it is printed.

Everything here is *input as printed* (Section V unless stated). Whether the
derived numbers (T_t, T_D1, T_D2) follow from the formulas is checked in
:mod:`mapof_hybrid.claims.registry`, not assumed.

References
----------
Archila, Vande Wouwer, Schiffer, "A Multiple Artificial Potential Functions
Approach for Collision Avoidance in UAV Systems", Section V.
"""

from __future__ import annotations

from .params import DwellTimes, Gains, Geometry, Scenario

__all__ = [
    "DWELL",
    "GAINS",
    "GEOMETRY",
    "MU_MIN",
    "RHO",
    "SCENARIO_1",
    "SCENARIO_2",
    "SCENARIO_2_STARTS",
    "SCENARIO_1_NARRATIVE",
    "T_T",
]

#: Section V: "k_eta = 3.77, k_zeta = 20, k_d = 4.37, and k_g = 1.90".
GAINS = Gains(k_eta=3.77, k_zeta=20.0, k_d=4.37, k_g=1.90)

#: Section V: r_m = 3 m, r_d = 8 m, virtual goals "at 4.5 m of the obstacles".
GEOMETRY = Geometry(r_m=3.0, r_d=8.0, goal_offset=4.5)

#: Section V: "the dwell-times are T_D1 = 1.60 s, T_D2 = 6.25 s" (claimed to follow
#: from Eq. (27) and Eq. (28)/(37) with the values below).
DWELL = DwellTimes(T_D1=1.60, T_D2=6.25)

#: Section V: "selecting rho = 0.1".
RHO = 0.1

#: Section V: "the minimum distance between the UAV and the obstacle is mu = 5 cm"
#: (the mu of Eq. (25)-(26), not the angle of Eq. (2)), in metres.
MU_MIN = 0.05

#: Section V: "the time for the UAV to go outside of the repulsion area is T_t = 0.5 s".
T_T = 0.5

#: Section V-A: obstacle (6, 0), target (18, -1), start (-5, 2); at rest (not stated,
#: the usual reading of a start position).
SCENARIO_1 = Scenario(
    start=(-5.0, 2.0), target=(18.0, -1.0), obstacles=((6.0, 0.0),), name="scenario1"
)

#: Section V-A narrative, in seconds: obstacle detected / avoidance entered, back in
#: the attraction zone, attraction mode resumed after T_D1.
SCENARIO_1_NARRATIVE = {"t_avoid": 0.33, "t_zone1": 1.71, "t_attract": 1.93}

#: Section V-B says only "eight initial positions are selected on the left side of
#: the obstacles" and prints none. Our choice: x = -5 m (the x of Scenario 1's
#: start, 11 m left of the first obstacle) and y = -6, -4, ..., 8 m, evenly spaced
#: over the corridor the three obstacles span (y in [-1, 3.5]) plus margin. The
#: set contains Scenario 1's start (-5, 2). This choice is ours, not the paper's.
SCENARIO_2_STARTS: tuple[tuple[float, float], ...] = tuple(
    (-5.0, float(y)) for y in (-6, -4, -2, 0, 2, 4, 6, 8)
)

#: Section V-B: obstacles (6, 0), (18.5, 3.5), (30, -1); target (40, 2). The start
#: stored here is the first of :data:`SCENARIO_2_STARTS`; use
#: ``SCENARIO_2.with_start(s)`` for the others.
SCENARIO_2 = Scenario(
    start=SCENARIO_2_STARTS[0],
    target=(40.0, 2.0),
    obstacles=((6.0, 0.0), (18.5, 3.5), (30.0, -1.0)),
    name="scenario2",
)
