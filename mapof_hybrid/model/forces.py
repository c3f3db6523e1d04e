"""The four artificial potential forces and the control law (Eq. 8, 12).

Vectorised: positions and velocities may be arrays of shape (N, 2) (many UAVs)
or (2,). Units: positions m, velocities m/s, forces (accelerations) m/s^2.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (8), (12).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import ParameterError
from .params import Gains, Mode

__all__ = ["control", "force"]


def force(
    mode: Mode | int | ArrayLike,
    xi: ArrayLike,
    gains: Gains,
    eta: ArrayLike,
    zeta: ArrayLike,
    g_1: ArrayLike,
    g_2: ArrayLike,
) -> NDArray[np.float64]:
    """Force ``F_mode(xi)`` of Eq. (8).

    ``F_1 = k_eta (eta - xi)``, ``F_2 = k_g (g_1* - xi)``, ``F_3 = k_g (g_2* - xi)``,
    ``F_4 = -k_zeta (zeta - xi)``.

    Parameters
    ----------
    mode : int in 1..4, or (N,) array of them (one per UAV)
    xi : (2,) or (N, 2) array_like
        Positions, m.
    gains : Gains
    eta, zeta, g_1, g_2 : (2,) or (N, 2) array_like
        Target, obstacle and virtual goals (broadcast against ``xi``).

    Returns
    -------
    ndarray with the shape of ``xi``

    Examples
    --------
    >>> from mapof_hybrid.model.paper import GAINS
    >>> force(1, [0.0, 0.0], GAINS, [1.0, 0.0], [5, 5], [0, 0], [0, 0]).tolist()
    [3.77, 0.0]
    """
    x = np.asarray(xi, dtype=float)
    m = np.asarray(mode)
    if not np.all(np.isin(m, (1, 2, 3, 4))):
        raise ParameterError(f"mode must be in 1..4, got {np.unique(m).tolist()}")
    if x.shape[-1:] != (2,):
        raise ParameterError(f"xi must have shape (2,) or (N, 2), got {x.shape}")
    m = m[..., None] if m.ndim == x.ndim - 1 and m.ndim > 0 else m
    cand = np.stack(
        np.broadcast_arrays(
            gains.k_eta * (np.asarray(eta, dtype=float) - x),
            gains.k_g * (np.asarray(g_1, dtype=float) - x),
            gains.k_g * (np.asarray(g_2, dtype=float) - x),
            -gains.k_zeta * (np.asarray(zeta, dtype=float) - x),
        )
    )
    idx = np.broadcast_to(np.asarray(m, dtype=int) - 1, cand.shape[1:])
    return np.take_along_axis(cand, idx[None], axis=0)[0]


def control(
    mode: Mode | int | ArrayLike,
    xi: ArrayLike,
    xi_dot: ArrayLike,
    gains: Gains,
    eta: ArrayLike,
    zeta: ArrayLike,
    g_1: ArrayLike,
    g_2: ArrayLike,
) -> NDArray[np.float64]:
    """MAPOF control ``u = F_sigma(xi) - k_d xi'`` of Eq. (12) (the acceleration, m/s^2)."""
    return force(mode, xi, gains, eta, zeta, g_1, g_2) - gains.k_d * np.asarray(
        xi_dot, dtype=float
    )
