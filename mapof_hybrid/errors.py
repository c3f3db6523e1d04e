"""Exception family of :mod:`mapof_hybrid`.

Every error raised on purpose by the package derives from :class:`MapofError`.
Errors about values also derive from the matching builtin (``ValueError``,
``RuntimeError``) so that generic handlers keep working, as python-control does
with ``ControlDimension(ValueError)``.

A paper claim that does not reproduce is *not* an error: it is a result
(``ClaimResult.status``).
"""

from __future__ import annotations

__all__ = [
    "CertificateError",
    "GeometryError",
    "MapofError",
    "ParameterError",
    "SimulationError",
]


class MapofError(Exception):
    """Base class of every exception raised on purpose by ``mapof_hybrid``."""


class ParameterError(MapofError, ValueError):
    """A gain, radius, position, time or matrix is not admissible.

    The message names the offending value and states the rule it breaks.
    """


class GeometryError(MapofError, ValueError):
    """A configuration the state-space partition (Eq. 2-10) cannot handle."""


class CertificateError(MapofError, RuntimeError):
    """A solver failed, or its answer did not survive independent re-verification.

    Attributes
    ----------
    status : str or None
        The solver status, when a solver was involved.
    condition : str or None
        The condition that failed (for instance ``"P_1 > 0"``), when known.
    """

    def __init__(
        self, message: str, *, status: str | None = None, condition: str | None = None
    ) -> None:
        super().__init__(message)
        self.status = status
        self.condition = condition


class SimulationError(MapofError, RuntimeError):
    """A simulation that cannot continue (step limits, numerical breakdown)."""
