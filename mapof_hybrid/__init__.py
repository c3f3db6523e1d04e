"""mapof_hybrid: the MAPOF collision-avoidance scheme as a switched affine system.

Model, exact analysis, LMI dwell-time certificates and a hybrid simulator for
Archila, Vande Wouwer, Schiffer, "A Multiple Artificial Potential Functions
Approach for Collision Avoidance in UAV Systems".

Importing this package loads numpy only: sympy, cvxpy, python-control and
matplotlib are imported by the modules that need them.
"""

from __future__ import annotations

from .errors import (
    CertificateError,
    GeometryError,
    MapofError,
    ParameterError,
    SimulationError,
)
from .model import paper
from .model.params import DwellTimes, Gains, Geometry, Mode, Scenario, check_scenario

__version__ = "0.3.6"

__all__ = [
    "CertificateError",
    "DwellTimes",
    "Gains",
    "Geometry",
    "GeometryError",
    "MapofError",
    "Mode",
    "ParameterError",
    "Scenario",
    "SimulationError",
    "__version__",
    "check_scenario",
    "paper",
]
