"""Classical artificial potential field (Khatib 1986) on the double integrator of Eq. (1).

One potential for the whole plane, the sum of a quadratic attraction and, for every
obstacle within the influence distance ``d_0``, the FIRAS repulsion:

``U(xi) = (1/2) k_eta ||eta - xi||^2 + sum_j (1/2) k_rep (1/d_j - 1/d_0)^2 [d_j < d_0]``,
``d_j = ||xi - zeta_j||``, and the control ``u = -grad U(xi) - k_d xi'``::

    u = k_eta (eta - xi) + sum_j k_rep (1/d_j - 1/d_0) (xi - zeta_j) / d_j^3 - k_d xi'

with the same ``k_eta`` and ``k_d`` as MAPOF's attraction mode (Eq. 8, 12), so that
far from every obstacle the two schemes apply the same control.

Units: m, s; gains ``k_eta`` in s^-2, ``k_d`` in s^-1, ``k_rep`` in m^3 s^-2.

References
----------
O. Khatib, "Real-time obstacle avoidance for manipulators and mobile robots",
IJRR 5(1), 1986. Archila, Vande Wouwer, Schiffer, Eq. (1), (8), (12).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import ParameterError
from ..model.params import Gains, Geometry, _positive

__all__ = ["Apf", "apf_control", "apf_head_on_equilibrium"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Apf:
    """APF controller parameters.

    Parameters
    ----------
    k_eta : float
        Attraction gain, s^-2.
    k_d : float
        Damping gain, s^-1.
    k_rep : float
        Repulsion gain, m^3 s^-2.
    d_0 : float
        Influence distance, m: obstacles farther than ``d_0`` exert no force.

    Raises
    ------
    ParameterError
        A parameter that is not finite and > 0.
    """

    k_eta: float
    k_d: float
    k_rep: float
    d_0: float
    name: str = "apf"
    #: Whether ``step`` ignores its memory (runs in continuous time).
    memoryless: ClassVar[bool] = True

    def __post_init__(self) -> None:
        for n in ("k_eta", "k_d", "k_rep", "d_0"):
            object.__setattr__(self, n, _positive(n, getattr(self, n)))

    @classmethod
    def matched(cls, gains: Gains, geometry: Geometry) -> Apf:
        """Parameters by the stated rule of ``docs/baselines.md`` (nothing tuned).

        ``k_eta``, ``k_d`` from MAPOF; ``d_0 = r_d`` (MAPOF's detection radius);
        ``k_rep`` such that the repulsion at ``d = r_m`` has the magnitude of MAPOF's
        ``F_4`` there, ``k_zeta r_m`` (Eq. 8): ``k_rep (1/r_m - 1/r_d) / r_m^2 =
        k_zeta r_m``.

        Examples
        --------
        >>> from mapof_hybrid.model import paper
        >>> round(Apf.matched(paper.GAINS, paper.GEOMETRY).k_rep, 3)
        2592.0
        """
        r_m, r_d = geometry.r_m, geometry.r_d
        k_rep = gains.k_zeta * r_m**3 / (1.0 / r_m - 1.0 / r_d)
        return cls(k_eta=gains.k_eta, k_d=gains.k_d, k_rep=k_rep, d_0=r_d)

    def initial_memory(self) -> Any:
        """The APF has no memory."""
        return None

    def step(self, memory: Any, t: float, xi: Array, v: Array, eta: Array,
             zetas: Array) -> tuple[Array, Any, bool, Any]:
        """One control step from measurements: ``(u, tag, flagged, memory)`` (tag 0)."""
        return apf_control(xi, v, eta, zetas, self), 0, False, None


def apf_control(xi: ArrayLike, v: ArrayLike, eta: ArrayLike, zetas: ArrayLike,
                p: Apf) -> Array:
    """The APF control ``u = -grad U(xi) - k_d xi'`` (module docstring), m/s^2.

    Parameters
    ----------
    xi, v, eta : (2,) array_like
        Position, velocity, target.
    zetas : (M, 2) array_like
        Obstacles.
    p : Apf

    Returns
    -------
    (2,) ndarray

    Raises
    ------
    ParameterError
        ``xi`` on an obstacle (the repulsion is infinite there).

    Examples
    --------
    >>> p = Apf(k_eta=1.0, k_d=1.0, k_rep=1.0, d_0=2.0)
    >>> apf_control([0, 0], [0, 0], [1, 0], [[5, 5]], p).tolist()  # out of range
    [1.0, 0.0]
    >>> apf_control([0, 0], [0, 0], [0, 0], [[1, 0]], p).tolist()  # 1 (1 - 1/2) / 1
    [-0.5, 0.0]
    """
    x = np.asarray(xi, dtype=float)
    u = p.k_eta * (np.asarray(eta, dtype=float) - x) - p.k_d * np.asarray(v, dtype=float)
    obs = np.asarray(zetas, dtype=float).reshape(-1, 2)
    if len(obs):
        r = x[None, :] - obs
        d = np.hypot(r[:, 0], r[:, 1])
        if np.any(d == 0.0):
            raise ParameterError(f"xi = {x.tolist()} is on an obstacle: the APF repulsion "
                                 "is infinite there")
        near = d < p.d_0
        if np.any(near):
            dn = d[near]
            w = p.k_rep * (1.0 / dn - 1.0 / p.d_0) / dn**3
            u = u + (w[:, None] * r[near]).sum(axis=0)
    return u


def apf_head_on_equilibrium(p: Apf, D: float) -> float:
    """Distance ``d`` from the obstacle of the APF's stable equilibrium on a head-on line.

    Start, obstacle and target on one line, the target ``D`` m beyond the obstacle.
    On that line the attraction ``k_eta (D + d)`` and the repulsion
    ``k_rep (1/d - 1/d_0) / d^2`` balance where

    ``k_eta d_0 d^4 + k_eta d_0 D d^3 + k_rep d - k_rep d_0 = 0``,

    the quartic whose root in ``(0, d_0)`` is returned (unique: the left side
    increases on ``(0, d_0)``, from ``-k_rep d_0`` to a positive value). This
    is the local minimum of the single potential in which the APF stalls.

    Raises
    ------
    ParameterError
        ``D`` not finite and > 0.

    Examples
    --------
    >>> p = Apf(k_eta=3.77, k_d=4.37, k_rep=2592.0, d_0=8.0)
    >>> round(apf_head_on_equilibrium(p, 20.0), 4)
    2.7144
    """
    D = _positive("D", D)
    roots = np.roots([p.k_eta * p.d_0, p.k_eta * p.d_0 * D, 0.0, p.k_rep, -p.k_rep * p.d_0])
    real = [float(r.real) for r in roots if abs(r.imag) < 1e-9 * max(1.0, abs(r))]
    inside = [r for r in real if 0.0 < r < p.d_0]
    if len(inside) != 1 or not math.isfinite(inside[0]):  # pragma: no cover - see docstring
        raise ParameterError(f"no unique equilibrium in (0, d_0): roots {roots.tolist()}")
    return inside[0]
