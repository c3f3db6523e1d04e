"""The partition of Eq. (2)-(10) for a ``Reading`` or a ``Partition``, and several obstacles.

Every function that takes ``reading`` accepts a :class:`Reading` (or its name,
``"literal"``, ``"corrected"``, ``"minimal"``), which stands for its preset
:class:`~mapof_hybrid.model.partition.Partition` (``Reading.X.preset``), or any
``Partition``; the zones, goals and boundaries are computed once, in
:mod:`~mapof_hybrid.model.partition`, from the constructions of
:mod:`~mapof_hybrid.model.primitives`. The readings (``docs/interpretation.md``):

``Reading.LITERAL``
    The equations exactly as printed. Under the paper's own assumption
    ``||eta - zeta|| >= r_d`` (Section II) the printed distance condition of Eq. (10)
    is never true, so zones 2 and 3 are empty: only zones 1 and 4 occur.
``Reading.CORRECTED`` (default)
    ``mu`` from ``atan2``, column-vector rotations, ``p_c1``, ``p_c2`` the true tangent
    points, the distance condition on the UAV (``r_m <= ||xi - zeta|| < r_d``), and each
    virtual goal on the side of the zone that uses it.
``Reading.MINIMAL``
    LITERAL except the distance condition, put on the UAV: the smallest change that
    gives zones 2 and 3 any area. Not rotation-covariant; offered to study the paper,
    whose Scenario 1 narrative it follows more closely (``docs/scenarios.md``).

This module adds what concerns several obstacles (the active one, Section II; the
merge of close ones, Section IV-D). Names of the lower modules (``Reading``, ``Zone``,
``Boundaries``, ``gamma``, ``rotation``, ``as_reading``) are re-exported here, where
they have always been imported from.

Positions are in metres. All functions are pure; ``zones`` is vectorised over
many positions.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (2)-(10), Section III-A/B, IV-D.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import GeometryError as GeometryError  # noqa: F401 - the 0.2 import path
from ..errors import ParameterError
from . import primitives
from .params import Geometry, as_points, as_real_array
from .params import as_point as as_point  # noqa: F401 - the 0.2 import path
from .partition import (
    Boundaries,
    Partition,
    Reading,
    Zone,
    as_partition,
    as_reading,
    partition_boundaries,
    partition_cone_points,
    partition_goals,
    partition_perpendicular_points,
    partition_zones,
)
from .primitives import gamma, rotation

__all__ = [
    "Boundaries",
    "Reading",
    "Zone",
    "active_obstacle",
    "as_reading",
    "boundaries",
    "gamma",
    "merge_close_obstacles",
    "mu_angle",
    "perpendicular_points",
    "rotation",
    "tangent_points",
    "theta_angle",
    "virtual_goals",
    "zone_of",
    "zones",
    "zones_multi",
]

Array = NDArray[np.float64]


def _preset(reading: Reading | str) -> Partition:
    return as_partition(reading)


def mu_angle(zeta: ArrayLike, eta: ArrayLike, reading: Reading | str = Reading.CORRECTED) -> float:
    """Angle ``mu`` of the obstacle-to-target direction (Eq. 2), in ``[0, 2 pi)``.

    Notes
    -----
    LITERAL, MINIMAL: ``arctan((eta_y - zeta_y) / (eta_x - zeta_x))`` as printed
    (``+-pi/2`` when the denominator is zero), then taken modulo ``2 pi``. It has range
    ``(-pi/2, pi/2]`` before the modulo, so it points *away* from the target
    whenever ``eta_x < zeta_x``. CORRECTED: ``atan2``, the angle the text
    describes.
    """
    return primitives.mu(zeta, eta, _preset(reading).angle)


def theta_angle(
    zeta: ArrayLike, eta: ArrayLike, r_m: float, reading: Reading | str = Reading.CORRECTED
) -> float:
    """Half-angle at the target of the cone towards the security circle (Eq. 3).

    Notes
    -----
    LITERAL, MINIMAL: ``arctan(r_m / ||eta - zeta||)`` as printed: the angle at ``eta``
    subtended by the radius perpendicular to the line, not by the tangent.
    CORRECTED: ``arcsin(r_m / ||eta - zeta||)``, the angle between the line
    ``eta -> zeta`` and a tangent from ``eta`` to the circle (what the text calls
    "the line that is projected from the target to the edge of the security
    region").

    Raises
    ------
    GeometryError
        CORRECTED reading with ``||eta - zeta|| <= r_m`` (no tangent exists).
    """
    return primitives.theta(zeta, eta, r_m, printed=_preset(reading).cone != "tangent")


def perpendicular_points(
    zeta: ArrayLike, eta: ArrayLike, r_m: float, reading: Reading | str = Reading.CORRECTED
) -> tuple[Array, Array]:
    """Points ``p_1``, ``p_2`` of Eq. (4)-(5) on the security circle.

    Notes
    -----
    LITERAL, MINIMAL: ``[r_m, 0] R(mu +- pi/2) + zeta`` with the row vector on the left,
    which rotates by ``-(mu +- pi/2)``: the points are perpendicular to the
    obstacle-target line only when ``sin(2 mu) = 0``. CORRECTED:
    ``zeta + R(mu +- pi/2) [r_m, 0]^T``, always perpendicular; ``p_1`` lies to the
    left of the direction ``zeta -> eta``.
    """
    return partition_perpendicular_points(zeta, eta, r_m, _preset(reading))


def tangent_points(
    zeta: ArrayLike, eta: ArrayLike, r_m: float, reading: Reading | str = Reading.CORRECTED
) -> tuple[Array, Array]:
    """Points ``p_c1``, ``p_c2`` of Eq. (6)-(7) on the security circle.

    Notes
    -----
    LITERAL, MINIMAL: ``[r_m cos theta, +-r_m sin theta] R(-mu) + zeta`` with Eq. (3)'s
    ``theta = arctan(r_m / d)``. The row-vector product equals
    ``R(mu) [r_m cos theta, +-r_m sin theta]^T``, so these points sit on the
    circle at angle ``+-theta`` from ``zeta -> eta``: on the side facing the
    target, not where the lines from ``eta`` touch the circle.
    CORRECTED: the tangent points, at angle ``+-beta`` with
    ``beta = arccos(r_m / d) = pi/2 - arcsin(r_m / d)`` from ``zeta -> eta``;
    ``p_c1`` lies to the left of ``zeta -> eta``.
    """
    return partition_cone_points(zeta, eta, r_m, _preset(reading))


def virtual_goals(
    zeta: ArrayLike,
    eta: ArrayLike,
    geometry: Geometry,
    reading: Reading | Partition | str = Reading.CORRECTED,
) -> tuple[Array, Array]:
    """Virtual goals ``g_1*``, ``g_2*`` of Eq. (8) at ``goal_offset`` from the obstacle.

    Section III-B only says they lie on the line through ``p_1`` and ``p_2``,
    outside zones 2 and 3; Section V puts them 4.5 m from the obstacle.
    :func:`mapof_hybrid.model.partition.partition_goals` of the reading's Partition.

    Notes
    -----
    LITERAL, MINIMAL: ``g_i* = zeta + goal_offset (p_i - zeta) / r_m`` with the literal
    ``p_i`` (the index match). In both of the paper's scenarios (``mu`` near 0)
    this puts ``g_2*`` on the left of ``zeta -> eta``, the side of zone 3, which
    uses ``F_3`` and so ``g_2*``: each zone's goal on its own side. For other
    directions of the target it does not (the literal ``p_i`` are not even
    perpendicular).
    CORRECTED: the choice the literal formulas make near ``mu = 0``, made for
    every direction: ``g_1*`` on the side of zone 2 (right of ``zeta -> eta``,
    beside ``p_c2``), ``g_2*`` on the side of zone 3 (left, beside ``p_c1``).
    """
    return partition_goals(zeta, eta, geometry, as_partition(reading))


def zones(
    xi: ArrayLike,
    zeta: ArrayLike,
    eta: ArrayLike,
    geometry: Geometry,
    reading: Reading | Partition | str = Reading.CORRECTED,
) -> NDArray[np.int64]:
    """Zone (1..4) of each position for one obstacle: the state switching rule Eq. (10).

    Parameters
    ----------
    xi : (N, 2) or (2,) array_like
        UAV positions, m.
    zeta, eta : (2,) array_like
        Obstacle and target, m.
    geometry : Geometry
    reading : Reading, Partition or str, default CORRECTED

    Returns
    -------
    (N,) ndarray of int
        Values of :class:`Zone`. The cases of Eq. (10) are tested in the order
        printed (4, then 3, then 2, else 1), so every point gets exactly one zone.

    Notes
    -----
    :func:`mapof_hybrid.model.partition.partition_zones` of the reading's Partition.
    Zone 4: ``||xi - zeta|| < r_m``. Zone 3: ``Gamma(xi, p_c1, zeta, eta)`` and
    ``Gamma(xi - zeta, -(eta - zeta), p_c1 - zeta, 0)`` and the distance
    condition; zone 2 likewise with ``p_c2``. Distance condition, LITERAL:
    ``r_m < ||eta - zeta|| < r_d`` as printed; CORRECTED, MINIMAL:
    ``r_m <= ||xi - zeta|| < r_d`` (the obstacle is detected, Section II).
    """
    return partition_zones(xi, zeta, eta, geometry, as_partition(reading))


def zone_of(
    xi: ArrayLike,
    zeta: ArrayLike,
    eta: ArrayLike,
    geometry: Geometry,
    reading: Reading | Partition | str = Reading.CORRECTED,
) -> Zone:
    """Zone of one position (see :func:`zones`).

    Examples
    --------
    >>> from mapof_hybrid.model.paper import GEOMETRY
    >>> zone_of([-1.5, 1.6], [6.0, 0.0], [18.0, -1.0], GEOMETRY)
    <Zone.AVOID_2: 3>
    >>> zone_of([-1.5, -1.6], [6.0, 0.0], [18.0, -1.0], GEOMETRY)
    <Zone.AVOID_1: 2>
    >>> zone_of([-1.5, 1.6], [6.0, 0.0], [18.0, -1.0], GEOMETRY, reading="literal")
    <Zone.ATTRACTION: 1>
    """
    p = primitives.point("xi", xi)
    return Zone(int(zones(p, zeta, eta, geometry, reading)[0]))


def active_obstacle(xi: ArrayLike, zetas: ArrayLike, r_d: float) -> NDArray[np.int64]:
    """Index of the nearest obstacle within ``r_d`` of each position, or -1.

    The paper assumes one obstacle in view at a time (Section II); where
    detection disks overlap, the nearest obstacle is the active one.

    Parameters
    ----------
    xi : (N, 2) or (2,) array_like
    zetas : (M, 2) array_like
    r_d : float

    Returns
    -------
    (N,) ndarray of int
    """
    pts = np.atleast_2d(np.asarray(xi, dtype=float))
    obs = np.asarray(zetas, dtype=float).reshape(-1, 2)
    if len(obs) == 0:
        return np.full(len(pts), -1, dtype=np.int64)
    d = np.hypot(pts[:, None, 0] - obs[None, :, 0], pts[:, None, 1] - obs[None, :, 1])
    idx = np.argmin(d, axis=1).astype(np.int64)
    idx[d[np.arange(len(pts)), idx] >= r_d] = -1
    return idx


def zones_multi(
    xi: ArrayLike,
    zetas: ArrayLike,
    eta: ArrayLike,
    geometry: Geometry,
    reading: Reading | Partition | str = Reading.CORRECTED,
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Zone and active obstacle of each position among several obstacles.

    Returns
    -------
    zone : (N,) ndarray of int
        Eq. (10) for the active obstacle; zone 1 where no obstacle is within ``r_d``.
    obstacle : (N,) ndarray of int
        Index of the active obstacle, -1 where none.
    """
    pts = np.atleast_2d(as_real_array("xi", xi))
    obs = as_points("zetas", zetas)
    act = active_obstacle(pts, obs, geometry.r_d)
    out = np.ones(len(pts), dtype=np.int64)
    for j in np.unique(act[act >= 0]):
        sel = act == j
        out[sel] = zones(pts[sel], obs[j], eta, geometry, reading)
    return out, act


def boundaries(
    zeta: ArrayLike,
    eta: ArrayLike,
    geometry: Geometry,
    reading: Reading | Partition | str = Reading.CORRECTED,
) -> Boundaries:
    """Circles ``r_m``, ``r_d`` and the lines carrying the wedge edges of Eq. (10).

    Every wedge edge of the two ``Gamma`` tests is a ray; the full line
    carrying it is returned (extra sign changes do not change the zone).
    :func:`mapof_hybrid.model.partition.partition_boundaries` of the reading's Partition.
    """
    return partition_boundaries(zeta, eta, geometry, as_partition(reading))


def merge_close_obstacles(zetas: ArrayLike, min_distance: float) -> Array:
    """Replace clusters of obstacles closer than ``min_distance`` by their centre.

    The remedy of Section IV-D for obstacles too close to each other ("calculate
    the center position and use this point as a unique obstacle position");
    the paper suggests ``min_distance = r_m + r_d``. Clusters are the connected
    components of the "closer than ``min_distance``" graph.

    Parameters
    ----------
    zetas : (M, 2) array_like
    min_distance : float

    Returns
    -------
    (M', 2) ndarray
        One row per cluster (mean of its members), in order of first member.
    """
    obs = np.asarray(zetas, dtype=float).reshape(-1, 2)
    if not (math.isfinite(min_distance) and min_distance > 0):
        raise ParameterError(f"min_distance must be finite and > 0, got {min_distance!r}")
    parent = list(range(len(obs)))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i in range(len(obs)):
        for j in range(i + 1, len(obs)):
            if np.hypot(*(obs[i] - obs[j])) < min_distance:
                parent[find(j)] = find(i)
    roots: dict[int, list[int]] = {}
    for i in range(len(obs)):
        roots.setdefault(find(i), []).append(i)
    return np.array([obs[m].mean(axis=0) for m in roots.values()]).reshape(-1, 2)
