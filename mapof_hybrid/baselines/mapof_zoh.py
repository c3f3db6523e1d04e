"""MAPOF as an on-board, sampled-data controller: supervisor + forces at each sample.

At each sample ``t_k`` the controller reads the (possibly noisy) measured position
and obstacle positions, computes the zone ``sigma_s`` and active obstacle of Eq. (10)
(:func:`mapof_hybrid.model.geometry.zones_multi`), applies the dwell-time law of
Eq. (11) (:func:`mapof_hybrid.model.supervisor.step`) and holds
``u = F_sigma(xi) - k_d xi'`` of Eq. (12) (:func:`mapof_hybrid.model.forces.control`)
until the next sample. As in :mod:`mapof_hybrid.sim.exact`, a held mode 2, 3 or 4 keeps
the obstacle it was entered with; its virtual goals (Eq. 4-7) are recomputed at each
sample from that obstacle's measured position. With ``DwellTimes(0, 0)`` every zone
change is followed at once: this is what the dwell times are compared against.

The exact simulator (:func:`mapof_hybrid.sim.exact.simulate`) switches at the exact
boundary crossing; this one switches at the first sample after it, so the two agree
as the control rate grows (tested).

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (4)-(12), Table I.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from ..errors import SimulationError
from ..model.geometry import Reading, virtual_goals, zones
from ..model.params import DwellTimes, Gains, Geometry, Mode
from ..model.supervisor import Rules, SupervisorState, initial_state, step

__all__ = ["MapofSampled"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class MapofSampled:
    """Sampled-data MAPOF (module docstring).

    Parameters
    ----------
    gains : Gains
    geometry : Geometry
    dwell : DwellTimes
        ``DwellTimes(0, 0)`` for the no-dwell variant.
    reading : Reading, default CORRECTED
    rules : Rules, default COROLLARY
    name : str
    """

    gains: Gains
    geometry: Geometry
    dwell: DwellTimes
    reading: Reading = Reading.CORRECTED
    rules: Rules = Rules.COROLLARY
    name: str = "mapof-zoh"
    #: Whether ``step`` ignores its memory (runs in continuous time).
    memoryless: ClassVar[bool] = False

    def initial_memory(self) -> Any:
        """``None``: the supervisor starts at the first sample in the zone seen there."""
        return None

    def _zone(self, xi: Array, eta: Array, zetas: Array) -> tuple[int, int]:
        """Zone and active obstacle as :func:`~mapof_hybrid.model.geometry.zones_multi`
        gives them (nearest obstacle within ``r_d``), with a fast path when none is."""
        if len(zetas) == 0:
            return 1, -1
        d = np.hypot(zetas[:, 0] - xi[0], zetas[:, 1] - xi[1])
        j = int(np.argmin(d))
        if not d[j] < self.geometry.r_d:
            return 1, -1
        return int(zones(xi, zetas[j], eta, self.geometry, self.reading)[0]), j

    def step(self, memory: Any, t: float, xi: Array, v: Array, eta: Array,
             zetas: Array) -> tuple[Array, Any, bool, Any]:
        """One sample: ``(u, mode, False, (supervisor state, obstacle of the mode))``."""
        zone, act = self._zone(xi, eta, zetas)
        if memory is None:
            sup: SupervisorState = initial_state(zone, t)
            obs = act
        else:
            sup, obs = memory
            new = step(sup, zone, t, self.dwell, self.rules)
            while new is not sup:  # a switch out of mode 4 may cascade at the same instant
                sup, obs = new, act
                new = step(sup, zone, t, self.dwell, self.rules)
        mode = sup.mode
        return self.control(mode, obs, xi, v, eta, zetas), int(mode), False, (sup, obs)

    def control(self, mode: Mode, obs: int, xi: Array, v: Array, eta: Array,
                zetas: Array) -> Array:
        """``u = F_mode(xi) - k_d xi'`` (Eq. 8, 12) for one UAV: the scalar path of
        :func:`mapof_hybrid.model.forces.control` (equal to it, tested), 10x cheaper."""
        g = self.gains
        if mode is Mode.ATTRACTION:
            return g.k_eta * (eta - xi) - g.k_d * v
        if obs < 0:  # pragma: no cover - zones 2-4 always have an active obstacle
            raise SimulationError(f"mode {int(mode)} without an obstacle")
        zeta = zetas[obs]
        if mode is Mode.REPULSION:
            return -g.k_zeta * (zeta - xi) - g.k_d * v
        g1, g2 = virtual_goals(zeta, eta, self.geometry, self.reading)
        goal = g1 if mode is Mode.AVOID_1 else g2
        return g.k_g * (goal - xi) - g.k_d * v
