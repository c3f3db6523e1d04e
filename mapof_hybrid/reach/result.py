"""The verdict of a set-based method on one box of starts: :class:`BoxBound`.

The contract between a leaf method (the set-based engine of this subpackage, or the
exact tube of :mod:`mapof_hybrid.safety.tube`) and the region certifier of
:mod:`mapof_hybrid.safety`, which labels leaves ``safe`` / ``unsafe`` / ``mixed`` /
``unknown`` from it. Every number is a promise about *every* start of the box.

Units: m, s.

References
----------
Archila, Vande Wouwer, Schiffer, Section V (minimum distance mu = 5 cm).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ParameterError, SimulationError

__all__ = ["BoxBound", "GrazingError"]


@dataclass(frozen=True)
class BoxBound:
    """Sound bounds on the clearance of every start of one box.

    Attributes
    ----------
    clearance_lower_bound : float | None
        Every start's exact clearance (minimum distance to every obstacle over its run,
        up to ``t_claim``) is at least this, m; None when the method could not bound it.
    clearance_upper_bound : float | None
        Every start's clearance is at most this, m (for example: at some time every
        start of the box is provably within this distance of an obstacle); None when
        not bounded. ``upper < radius`` proves that every start violates.
    reaches_target : bool
        Every start provably reaches the target (the run's target test, Eq. 13 mode 1
        tail included), so the lower bound covers the whole run.
    t_claim : float
        Time up to which ``clearance_lower_bound`` holds for every start; ``inf`` when
        it covers the whole run (tail after the target included), s.
    branches : int
        Number of switching sequences (branches at a fork of the zone) the method
        followed for this box (1 when every start provably takes the same one).
    split_hint : int | None
        Index (0..3 for x, y, vx, vy) of the start coordinate that contributes most to
        the remainder: the direction to split along, or None.
    reason : str
        Why a bound is missing or weak ("" when the box is decided).
    """

    clearance_lower_bound: float | None
    clearance_upper_bound: float | None
    reaches_target: bool
    t_claim: float
    branches: int = 1
    split_hint: int | None = None
    reason: str = ""

    def __post_init__(self) -> None:
        lo, hi = self.clearance_lower_bound, self.clearance_upper_bound
        for name, v in (("clearance_lower_bound", lo), ("clearance_upper_bound", hi)):
            if v is not None and not (isinstance(v, (int, float)) and math.isfinite(v)):
                raise ParameterError(f"{name} must be a finite number or None, got {v!r}")
        if lo is not None and hi is not None and lo > hi:
            raise ParameterError(
                f"clearance_lower_bound {lo!r} exceeds clearance_upper_bound {hi!r}")
        if not (isinstance(self.t_claim, (int, float)) and self.t_claim >= 0):
            raise ParameterError(f"t_claim must be a number >= 0, got {self.t_claim!r}")
        if self.split_hint is not None and self.split_hint not in (0, 1, 2, 3):
            raise ParameterError(f"split_hint must be 0..3 or None, got {self.split_hint!r}")
        if not (isinstance(self.branches, int) and self.branches >= 1):
            raise ParameterError(f"branches must be an integer >= 1, got {self.branches!r}")


class GrazingError(SimulationError):
    """A switch at which the guard is tangential to the flow: the switch time is not
    differentiable (and the switching sequence forks) there."""
