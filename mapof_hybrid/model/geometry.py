"""Partition of the plane around one obstacle (Eq. 2-10) and the virtual goals.

Two readings of the paper are implemented (see ``docs/interpretation.md``):

``Reading.LITERAL``
    The equations exactly as printed: ``mu = arctan(dy/dx)`` (Eq. 2),
    ``theta = arctan(r_m / ||eta - zeta||)`` (Eq. 3), row vector times
    ``R(phi)`` in Eq. (4)-(7), and the distance condition of Eq. (10) on
    ``||eta - zeta||``. Under the paper's own assumption
    ``||eta - zeta|| >= r_d`` (Section II) that condition is never true, so
    zones 2 and 3 are empty: only zones 1 and 4 occur.
``Reading.CORRECTED`` (default)
    ``mu`` from ``atan2`` (the quadrant the text asks for, ``mu in [0, 2 pi)``),
    column-vector rotations, ``p_c1``, ``p_c2`` the true tangent points of the
    lines from ``eta`` to the security circle (what the text says they are), the
    distance condition on the UAV, ``r_m <= ||xi - zeta|| < r_d`` (the detection
    rule of Section II), and each virtual goal on the side of the zone that
    uses it, so the UAV goes round the obstacle on its own side.
``Reading.MINIMAL``
    The equations as printed except the distance condition of Eq. (10), which
    is put on the UAV as in CORRECTED: the smallest change that gives zones 2
    and 3 any area. Its wedges (literal ``p_c``) are narrower than the tangent
    cone and, through the literal ``mu`` and row-vector rotations, not
    rotation-covariant (they point away from the target when
    ``eta_x < zeta_x``). Offered to study the paper, whose Scenario 1 narrative it
    follows more closely (``docs/scenarios.md``); not the default.

Every function that takes ``reading`` also takes a
:class:`~mapof_hybrid.model.partition.Partition`, which makes each quantity the paper
leaves open (goal placement, cone points, rotation and angle conventions, distance
condition) an explicit field; the three readings are its presets
(``Partition.preset(reading)``, same zones, boundaries and goals).

Positions are in metres. All functions are pure; ``zones`` is vectorised over
many positions.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (2)-(10), Section III-A/B, IV-D.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum, IntEnum
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import GeometryError, ParameterError
from .params import Geometry, as_point, as_points, as_real_array

if TYPE_CHECKING:
    from .partition import Partition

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


class Reading(str, Enum):
    """Which reading of the partition equations to use (see module docstring)."""

    LITERAL = "literal"
    CORRECTED = "corrected"
    MINIMAL = "minimal"


class Zone(IntEnum):
    """Subregions of Fig. 1; zone ``p`` applies force ``F_p`` of Eq. (8)."""

    ATTRACTION = 1
    AVOID_1 = 2
    AVOID_2 = 3
    REPULSION = 4


def _reading(reading: Reading | Partition | str) -> Reading:
    try:
        return Reading(reading)
    except ValueError:
        raise ParameterError(
            f"reading must be 'literal', 'corrected' or 'minimal', got {reading!r}"
        ) from None


def as_reading(reading: Reading | Partition | str) -> Reading | Partition:
    """``reading`` as a :class:`Reading`, or unchanged if it is a ``Partition``."""
    from .partition import Partition  # partition builds on this module's primitives

    return reading if isinstance(reading, Partition) else _reading(reading)


def _partition(reading: Reading | Partition | str) -> Partition | None:
    from .partition import Partition

    return reading if isinstance(reading, Partition) else None


def _printed(reading: Reading | str) -> bool:
    """Whether the points and angles of Eq. (2)-(7) are taken as printed."""
    return _reading(reading) in (Reading.LITERAL, Reading.MINIMAL)


def _pt(name: str, p: ArrayLike) -> Array:
    return as_point(name, p)


def rotation(phi: float) -> Array:
    """The 2-D rotation matrix ``R(phi)`` printed after Eq. (5)."""
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[c, -s], [s, c]])


def _separation(zeta: Array, eta: Array) -> float:
    d = float(np.hypot(*(eta - zeta)))
    if d == 0.0:
        raise GeometryError("target and obstacle coincide: the partition (Eq. 2-7) is undefined")
    return d


def mu_angle(zeta: ArrayLike, eta: ArrayLike, reading: Reading | str = Reading.CORRECTED) -> float:
    """Angle ``mu`` of the obstacle-to-target direction (Eq. 2), in ``[0, 2 pi)``.

    Notes
    -----
    LITERAL: ``arctan((eta_y - zeta_y) / (eta_x - zeta_x))`` as printed (``+-pi/2``
    when the denominator is zero), then taken modulo ``2 pi``. It has range
    ``(-pi/2, pi/2]`` before the modulo, so it points *away* from the target
    whenever ``eta_x < zeta_x``. CORRECTED: ``atan2``, the angle the text
    describes.
    """
    z, e = _pt("zeta", zeta), _pt("eta", eta)
    _separation(z, e)
    dx, dy = e - z
    if _printed(reading):
        raw = math.copysign(math.pi / 2, dy) if dx == 0.0 else math.atan(dy / dx)
    else:
        raw = math.atan2(dy, dx)
    return raw % (2.0 * math.pi)


def theta_angle(
    zeta: ArrayLike, eta: ArrayLike, r_m: float, reading: Reading | str = Reading.CORRECTED
) -> float:
    """Half-angle at the target of the cone towards the security circle (Eq. 3).

    Notes
    -----
    LITERAL: ``arctan(r_m / ||eta - zeta||)`` as printed: the angle at ``eta``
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
    z, e = _pt("zeta", zeta), _pt("eta", eta)
    d = _separation(z, e)
    if _printed(reading):
        return math.atan(r_m / d)
    if d <= r_m:
        raise GeometryError(
            f"target is {d:g} m from the obstacle, inside the security radius r_m = {r_m:g} m: "
            "no tangent from the target to the security circle"
        )
    return math.asin(r_m / d)


def perpendicular_points(
    zeta: ArrayLike, eta: ArrayLike, r_m: float, reading: Reading | str = Reading.CORRECTED
) -> tuple[Array, Array]:
    """Points ``p_1``, ``p_2`` of Eq. (4)-(5) on the security circle.

    Notes
    -----
    LITERAL: ``[r_m, 0] R(mu +- pi/2) + zeta`` with the row vector on the left,
    which rotates by ``-(mu +- pi/2)``: the points are perpendicular to the
    obstacle-target line only when ``sin(2 mu) = 0``. CORRECTED:
    ``zeta + R(mu +- pi/2) [r_m, 0]^T``, always perpendicular; ``p_1`` lies to the
    left of the direction ``zeta -> eta``.
    """
    rd = _reading(reading)
    z = _pt("zeta", zeta)
    mu = mu_angle(z, eta, rd)
    v = np.array([r_m, 0.0])
    if _printed(rd):
        return v @ rotation(mu + math.pi / 2) + z, v @ rotation(mu - math.pi / 2) + z
    return rotation(mu + math.pi / 2) @ v + z, rotation(mu - math.pi / 2) @ v + z


def tangent_points(
    zeta: ArrayLike, eta: ArrayLike, r_m: float, reading: Reading | str = Reading.CORRECTED
) -> tuple[Array, Array]:
    """Points ``p_c1``, ``p_c2`` of Eq. (6)-(7) on the security circle.

    Notes
    -----
    LITERAL: ``[r_m cos theta, +-r_m sin theta] R(-mu) + zeta`` with Eq. (3)'s
    ``theta = arctan(r_m / d)``. The row-vector product equals
    ``R(mu) [r_m cos theta, +-r_m sin theta]^T``, so these points sit on the
    circle at angle ``+-theta`` from ``zeta -> eta``: on the side facing the
    target, not where the lines from ``eta`` touch the circle.
    CORRECTED: the tangent points, at angle ``+-beta`` with
    ``beta = arccos(r_m / d) = pi/2 - arcsin(r_m / d)`` from ``zeta -> eta``;
    ``p_c1`` lies to the left of ``zeta -> eta``.
    """
    rd = _reading(reading)
    z, e = _pt("zeta", zeta), _pt("eta", eta)
    mu = mu_angle(z, e, rd)
    if _printed(rd):
        th = theta_angle(z, e, r_m, rd)
        R = rotation(-mu)
        return (
            np.array([r_m * math.cos(th), r_m * math.sin(th)]) @ R + z,
            np.array([r_m * math.cos(th), -r_m * math.sin(th)]) @ R + z,
        )
    beta = math.pi / 2 - theta_angle(z, e, r_m, rd)
    R = rotation(mu)
    return (
        R @ np.array([r_m * math.cos(beta), r_m * math.sin(beta)]) + z,
        R @ np.array([r_m * math.cos(beta), -r_m * math.sin(beta)]) + z,
    )


def _cross(a: Array, b: Array) -> Array:
    return np.asarray(a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0])


def gamma(z_c: ArrayLike, z_1: ArrayLike, z_2: ArrayLike, z_3: ArrayLike) -> NDArray[np.bool_]:
    """The wedge test ``Gamma`` of Eq. (9), read as a closed convex cone.

    ``Gamma = 1`` iff ``z_c - z_3 = l_1 (z_1 - z_3) + l_2 (z_2 - z_3)`` with
    ``l_1, l_2 >= 0``: ``z_c`` lies in the cone with apex ``z_3`` spanned by the
    rays through ``z_1`` and ``z_2``.

    Parameters
    ----------
    z_c : (2,) or (N, 2) array_like
        Point(s) to test.
    z_1, z_2, z_3 : (2,) array_like
        Points on the two rays and the apex.

    Returns
    -------
    bool or (N,) ndarray of bool

    Raises
    ------
    GeometryError
        If the two rays are parallel (the cone is a ray or a line, not a wedge).

    Examples
    --------
    >>> bool(gamma([1.0, 1.0], [1.0, 0.0], [0.0, 1.0], [0.0, 0.0]))
    True
    >>> bool(gamma([-1.0, 1.0], [1.0, 0.0], [0.0, 1.0], [0.0, 0.0]))
    False
    """
    w = np.asarray(z_c, dtype=float) - np.asarray(z_3, dtype=float)
    u = np.asarray(z_1, dtype=float) - np.asarray(z_3, dtype=float)
    v = np.asarray(z_2, dtype=float) - np.asarray(z_3, dtype=float)
    det = float(_cross(u, v))
    scale = float(np.hypot(*u) * np.hypot(*v))
    if scale == 0.0 or abs(det) <= 1e-14 * scale:
        raise GeometryError(
            f"Gamma (Eq. 9) needs two non-parallel rays, got directions {u.tolist()} and "
            f"{v.tolist()}"
        )
    l1 = _cross(w, v) / det
    l2 = _cross(u, w) / det
    return np.asarray((l1 >= 0.0) & (l2 >= 0.0))


def virtual_goals(
    zeta: ArrayLike,
    eta: ArrayLike,
    geometry: Geometry,
    reading: Reading | Partition | str = Reading.CORRECTED,
) -> tuple[Array, Array]:
    """Virtual goals ``g_1*``, ``g_2*`` of Eq. (8) at ``goal_offset`` from the obstacle.

    Section III-B only says they lie on the line through ``p_1`` and ``p_2``,
    outside zones 2 and 3; Section V puts them 4.5 m from the obstacle.

    Notes
    -----
    LITERAL: ``g_i* = zeta + goal_offset (p_i - zeta) / r_m`` with the literal
    ``p_i`` (the index match). In both of the paper's scenarios (``mu`` near 0)
    this puts ``g_2*`` on the left of ``zeta -> eta``, the side of zone 3, which
    uses ``F_3`` and so ``g_2*``: each zone's goal on its own side. For other
    directions of the target it does not (the literal ``p_i`` are not even
    perpendicular).
    CORRECTED: the choice the literal formulas make near ``mu = 0``, made for
    every direction: ``g_1*`` on the side of zone 2 (right of ``zeta -> eta``,
    beside ``p_c2``), ``g_2*`` on the side of zone 3 (left, beside ``p_c1``).
    A Partition: :func:`mapof_hybrid.model.partition.partition_goals`.
    """
    if (part := _partition(reading)) is not None:
        from .partition import partition_goals

        return partition_goals(zeta, eta, geometry, part)
    rd = _reading(reading)
    z = _pt("zeta", zeta)
    p1, p2 = perpendicular_points(z, eta, geometry.r_m, rd)
    s = geometry.goal_offset / geometry.r_m
    if _printed(rd):
        return z + s * (p1 - z), z + s * (p2 - z)
    # corrected p_1 is on the left (zone 3's side), p_2 on the right (zone 2's side)
    return z + s * (p2 - z), z + s * (p1 - z)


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
    reading : Reading, default CORRECTED

    Returns
    -------
    (N,) ndarray of int
        Values of :class:`Zone`. The cases of Eq. (10) are tested in the order
        printed (4, then 3, then 2, else 1), so every point gets exactly one zone.

    Notes
    -----
    Zone 4: ``||xi - zeta|| < r_m``. Zone 3: ``Gamma(xi, p_c1, zeta, eta)`` and
    ``Gamma(xi - zeta, -(eta - zeta), p_c1 - zeta, 0)`` and the distance
    condition; zone 2 likewise with ``p_c2``. Distance condition, LITERAL:
    ``r_m < ||eta - zeta|| < r_d`` as printed; CORRECTED:
    ``r_m <= ||xi - zeta|| < r_d`` (the obstacle is detected, Section II).
    A Partition: :func:`mapof_hybrid.model.partition.partition_zones`.
    """
    if (part := _partition(reading)) is not None:
        from .partition import partition_zones

        return partition_zones(xi, zeta, eta, geometry, part)
    rd = _reading(reading)
    z, e = _pt("zeta", zeta), _pt("eta", eta)
    pts = as_real_array("xi", xi)
    single = pts.ndim == 1
    pts = np.atleast_2d(pts)
    if pts.shape[-1] != 2 or pts.ndim != 2:
        raise ParameterError(f"xi must have shape (2,) or (N, 2), got {np.shape(xi)}")
    if not np.all(np.isfinite(pts)):
        raise ParameterError("xi must be finite")
    d_obs = np.hypot(*(pts - z).T)
    d_te = _separation(z, e)
    if rd is Reading.LITERAL:
        near = np.full(len(pts), geometry.r_m < d_te < geometry.r_d)
    else:
        near = (d_obs >= geometry.r_m) & (d_obs < geometry.r_d)
    out = np.ones(len(pts), dtype=np.int64)
    if np.any(near):
        pc1, pc2 = tangent_points(z, e, geometry.r_m, rd)
        back = -(e - z)
        origin = np.zeros(2)
        in3 = gamma(pts, pc1, z, e) & gamma(pts - z, back, pc1 - z, origin) & near
        in2 = gamma(pts, pc2, z, e) & gamma(pts - z, back, pc2 - z, origin) & near
        out[in2] = Zone.AVOID_1
        out[in3] = Zone.AVOID_2
    out[d_obs < geometry.r_m] = Zone.REPULSION
    return out[:1] if single else out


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
    p = _pt("xi", xi)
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


@dataclass(frozen=True)
class Boundaries:
    """Curves on which the zone of Eq. (10) can change, for one obstacle.

    The zone is constant on each cell of the arrangement of these curves, so a
    simulator only needs sign changes of ``circle`` and ``line`` functions.

    Attributes
    ----------
    circles : (K, 3) ndarray
        Rows ``(c_x, c_y, r)``: the function ``||xi - c||^2 - r^2``.
    lines : (L, 3) ndarray
        Rows ``(n_x, n_y, c)``: the function ``n . xi - c`` (``||n|| = 1``).
    """

    circles: Array
    lines: Array


def boundaries(
    zeta: ArrayLike,
    eta: ArrayLike,
    geometry: Geometry,
    reading: Reading | Partition | str = Reading.CORRECTED,
) -> Boundaries:
    """Circles ``r_m``, ``r_d`` and the lines carrying the wedge edges of Eq. (10).

    Every wedge edge of the two ``Gamma`` tests is a ray; the full line
    carrying it is returned (extra sign changes do not change the zone).
    A Partition: :func:`mapof_hybrid.model.partition.partition_boundaries`.
    """
    from .partition import Partition, partition_boundaries

    part = _partition(reading)
    # a Reading is the preset Partition whose cone points are its tangent_points; one
    # construction of the lines serves both (tests/studies check zones against them)
    return partition_boundaries(zeta, eta, geometry,
                                part if part is not None else Partition.preset(_reading(reading)))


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
