"""Gain sweeps: certified dwell times and obstacle clearance over a grid of gains.

For each ``(k_g, k_d)`` of a grid (the other gains fixed), :func:`sweep_gains`
computes the LMI-certified ``T_D2`` (Corollary 1 rules, :mod:`mapof_hybrid.certify.lmi`),
the formula ``T_D2`` of Eq. (37) with tight constants, the certified ``T_D1``, and
simulates a scenario (:mod:`mapof_hybrid.sim.exact`) to measure the minimum
clearance to the obstacles and whether the target is reached.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (27), (37), Section V.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from ..errors import CertificateError, ParameterError
from ..model import paper
from ..model.params import DwellTimes, Gains, Geometry, Scenario

__all__ = ["GainSweep", "sweep_gains"]

Array = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class GainSweep:
    """Results on the grid ``k_g[i], k_d[j]``; every 2-D array has shape ``(len(k_g), len(k_d))``.

    Attributes
    ----------
    k_g, k_d : (n,), (m,) ndarray
    base : Gains
        The other gains (``k_eta``, ``k_zeta``).
    T_D1_certified : ndarray or None
        Minimum dwell among modes 1-3 certified by Geromel-Colaneri, s (None if
        ``certify=False``).
    T_D2_certified : ndarray or None
        Smallest ``T_D2`` certified (``+inf``: none found up to the search limit), s.
    T_D2_tight : ndarray
        Eq. (37) with the tight constants (``+inf`` where the formula has no finite value), s.
    min_clearance : ndarray
        ``min_t min_j ||xi(t) - zeta_j||`` in the simulation, m.
    reached : ndarray of bool
        Whether the simulation reached the target within the horizon.
    segments : int
    """

    k_g: Array
    k_d: Array
    base: Gains
    T_D1_certified: Array | None
    T_D2_certified: Array | None
    T_D2_tight: Array
    min_clearance: Array
    reached: NDArray[np.bool_]
    segments: int


def sweep_gains(
    k_g: Sequence[float],
    k_d: Sequence[float],
    *,
    base: Gains | None = None,
    geometry: Geometry | None = None,
    scenario: Scenario | None = None,
    dwell: DwellTimes | None = None,
    T_t: float | None = None,
    segments: int = 8,
    certify: bool = True,
    horizon: float = 60.0,
) -> GainSweep:
    """Sweep ``k_g`` x ``k_d``.

    Parameters
    ----------
    k_g, k_d : sequence of float
        Grid values (each > 0).
    base : Gains, optional
        Supplies ``k_eta`` and ``k_zeta``; default the paper's.
    geometry, scenario, dwell : optional
        Default the paper's geometry, Scenario 1 and printed dwell times; the
        simulations use ``dwell`` (not the certified values).
    T_t : float, optional
        Maximum time in mode 4 for the certificates; default 0.5 s.
    segments : int, default 8
        Pieces of the piecewise-linear Lyapunov matrices.
    certify : bool, default True
        False skips the LMIs (``T_D1_certified`` and ``T_D2_certified`` are then
        None); use it for quick clearance maps.
    horizon : float, default 60
        Simulation horizon, s.

    Returns
    -------
    GainSweep

    Raises
    ------
    ParameterError
        Empty grid or non-positive gains.
    """
    from ..bounds.dwell import dwell_report
    from ..certify.lmi import min_dwell_time, min_recovery_dwell
    from ..model.modes import block_matrix
    from ..sim.exact import simulate

    base = paper.GAINS if base is None else base
    geometry = paper.GEOMETRY if geometry is None else geometry
    scenario = paper.SCENARIO_1 if scenario is None else scenario
    dwell = paper.DWELL if dwell is None else dwell
    T_t = paper.T_T if T_t is None else T_t
    kg = np.asarray(k_g, dtype=float)
    kd = np.asarray(k_d, dtype=float)
    if kg.ndim != 1 or kd.ndim != 1 or kg.size == 0 or kd.size == 0:
        raise ParameterError("k_g and k_d must be non-empty 1-D sequences")
    shape = (kg.size, kd.size)
    t1 = np.full(shape, np.nan)
    t2 = np.full(shape, np.nan)
    t2_tight = np.full(shape, np.nan)
    clear = np.full(shape, np.nan)
    reached = np.zeros(shape, dtype=bool)
    for i, g in enumerate(kg):
        for j, d in enumerate(kd):
            gains = replace(base, k_g=float(g), k_d=float(d))  # validated by Gains
            rep = dwell_report(gains, geometry, paper.RHO, paper.MU_MIN, T_t=T_t)
            t2_tight[i, j] = rep.by_label["tight"].T_D2_corollary
            if certify:
                stable = {m: block_matrix(gains, m) for m in (1, 2, 3)}
                t1[i, j] = min_dwell_time(stable, method="expm", tol=1e-3,
                                          lower_bound=False).value
                try:
                    t2[i, j] = min_recovery_dwell(
                        gains, T_D1=dwell.T_D1, T_t=T_t, segments=segments,
                        lower_bound=False, tol=1e-2,
                    ).value
                except CertificateError:
                    t2[i, j] = math.inf
            tr = simulate(scenario, gains, geometry, dwell, horizon=horizon)
            clear[i, j] = min((dist for dist, _ in tr.min_distance), default=math.inf)
            reached[i, j] = tr.reached_target
    return GainSweep(kg, kd, base, t1 if certify else None, t2 if certify else None,
                     t2_tight, clear, reached, segments)
