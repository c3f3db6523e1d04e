"""One piece of a hybrid arc: the flow in one mode on ``[t0, t1]``, evaluable at any time.

The bottom of the simulator's data: :class:`~mapof_hybrid.sim.trajectory.HybridTrajectory`
is a sequence of these, and the engines that read a run piece by piece (the exact
clearance of :mod:`~mapof_hybrid.sim.clearance`) need only this module, not the
trajectory. Produced by :func:`mapof_hybrid.sim.exact.simulate`.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (13), (16).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..model.params import Mode

__all__ = ["Segment"]

Array = NDArray[np.float64]


class _Evaluator(Protocol):
    def state(self, t: ArrayLike) -> tuple[Array, Array]: ...


@dataclass(frozen=True, eq=False)
class Segment:
    """A piece of flow in one affine mode on ``[t0, t1]``.

    ``state(t)`` evaluates it exactly (closed form, ``method="exact"``) or by the
    integrator's dense output (``method="solve_ivp"``, one segment per restart).
    """

    t0: float
    t1: float
    mode: Mode
    obstacle: int
    evaluator: _Evaluator = field(repr=False)

    def state(self, t: ArrayLike) -> tuple[Array, Array]:
        """Position and velocity at times ``t`` in ``[t0, t1]``, each ``(N, 2)``."""
        return self.evaluator.state(t)
