"""The constructions of Eq. (2)-(9): angles, points on the security circle, the wedge test.

Each quantity the paper leaves open is an explicit argument here (``angle``,
``rotation``, printed or true tangent); :class:`~mapof_hybrid.model.partition.Partition`
picks them, :mod:`~mapof_hybrid.model.geometry` offers them under a ``Reading``. This
module knows no reading, no zone and no partition: it is the bottom of the three.

``mu(zeta, eta, angle)`` (Eq. 2)
    ``"atan2"``: the angle of ``zeta -> eta`` in ``[0, 2 pi)``; ``"arctan"``:
    ``arctan(dy/dx)`` as printed (``+-pi/2`` when ``dx = 0``), then mod ``2 pi``.
``theta(zeta, eta, r_m, printed)`` (Eq. 3)
    printed: ``arctan(r_m / d)``; otherwise ``arcsin(r_m / d)``, the half-angle at
    ``eta`` of the tangent cone to the security circle.
``perpendicular(zeta, eta, r_m, angle, convention)`` (Eq. 4-5)
    ``p_1 = [r_m, 0] R(mu + pi/2) + zeta`` (``convention="row"``, as printed) or
    ``zeta + R(mu + pi/2) [r_m, 0]^T`` (``"column"``); ``p_2`` with ``mu - pi/2``.
``printed_cone(zeta, eta, r_m, angle, convention)`` (Eq. 6-7)
    ``p_c1,2 = [r_m cos theta, +-r_m sin theta] R(-mu) + zeta`` with the printed theta
    (or ``R(-mu)`` times the column vector).
``tangent(zeta, eta, r_m)``
    The true tangent points of the lines from ``eta`` to the security circle, at angle
    ``+-beta`` (``beta = pi/2 - arcsin(r_m / d)``) from ``zeta -> eta``; the first on
    the left.
``gamma`` (Eq. 9), ``line_through`` (the line carrying a wedge edge), ``rotation``
    (the matrix ``R(phi)`` printed after Eq. 5), ``separation`` (``||eta - zeta||``).

Positions in metres, angles in radians; all functions are pure.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (2)-(9), Section III-A.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import GeometryError
from .params import as_point

__all__ = [
    "gamma",
    "line_through",
    "mu",
    "perpendicular",
    "printed_cone",
    "rotation",
    "separation",
    "tangent",
    "theta",
]

Array = NDArray[np.float64]


def point(name: str, p: ArrayLike) -> Array:
    """``p`` as a finite point of shape (2,) (:func:`~mapof_hybrid.model.params.as_point`)."""
    return as_point(name, p)


def rotation(phi: float) -> Array:
    """The 2-D rotation matrix ``R(phi)`` printed after Eq. (5)."""
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[c, -s], [s, c]])


def separation(zeta: Array, eta: Array) -> float:
    """``||eta - zeta||``, m; :class:`GeometryError` if the two coincide."""
    d = float(np.hypot(*(eta - zeta)))
    if d == 0.0:
        raise GeometryError("target and obstacle coincide: the partition (Eq. 2-7) is undefined")
    return d


def mu(zeta: ArrayLike, eta: ArrayLike, angle: str) -> float:
    """``mu`` of Eq. (2) in ``[0, 2 pi)``: ``angle`` is ``"atan2"`` or ``"arctan"`` (printed)."""
    z, e = point("zeta", zeta), point("eta", eta)
    separation(z, e)
    dx, dy = e - z
    if angle == "arctan":
        raw = math.copysign(math.pi / 2, dy) if dx == 0.0 else math.atan(dy / dx)
    else:
        raw = math.atan2(dy, dx)
    return raw % (2.0 * math.pi)


def theta(zeta: ArrayLike, eta: ArrayLike, r_m: float, printed: bool) -> float:
    """``theta`` of Eq. (3): ``arctan(r_m / d)`` if ``printed``, else ``arcsin(r_m / d)``.

    Raises
    ------
    GeometryError
        ``printed=False`` with ``d = ||eta - zeta|| <= r_m`` (no tangent exists).
    """
    z, e = point("zeta", zeta), point("eta", eta)
    d = separation(z, e)
    if printed:
        return math.atan(r_m / d)
    if d <= r_m:
        raise GeometryError(
            f"target is {d:g} m from the obstacle, inside the security radius r_m = {r_m:g} m: "
            "no tangent from the target to the security circle"
        )
    return math.asin(r_m / d)


def perpendicular(
    zeta: ArrayLike, eta: ArrayLike, r_m: float, angle: str, convention: str
) -> tuple[Array, Array]:
    """``p_1``, ``p_2`` of Eq. (4)-(5) under ``angle`` and ``convention`` (row or column)."""
    z = point("zeta", zeta)
    m = mu(z, eta, angle)
    v = np.array([r_m, 0.0])
    if convention == "row":
        return v @ rotation(m + math.pi / 2) + z, v @ rotation(m - math.pi / 2) + z
    return rotation(m + math.pi / 2) @ v + z, rotation(m - math.pi / 2) @ v + z


def printed_cone(
    zeta: ArrayLike, eta: ArrayLike, r_m: float, angle: str, convention: str
) -> tuple[Array, Array]:
    """``p_c1``, ``p_c2`` of Eq. (6)-(7) with the printed ``theta`` of Eq. (3).

    With ``convention="row"`` the product ``[x, y] R(-mu)`` equals ``R(mu) [x, y]^T``: the
    points sit at angle ``+-theta`` from ``zeta -> eta`` on the side facing the target.
    """
    z, e = point("zeta", zeta), point("eta", eta)
    m = mu(z, e, angle)
    th = theta(z, e, r_m, printed=True)
    R = rotation(-m)
    a = np.array([r_m * math.cos(th), r_m * math.sin(th)])
    b = np.array([r_m * math.cos(th), -r_m * math.sin(th)])
    if convention == "row":
        return a @ R + z, b @ R + z
    return R @ a + z, R @ b + z


def tangent(zeta: ArrayLike, eta: ArrayLike, r_m: float) -> tuple[Array, Array]:
    """The tangent points of the lines from ``eta`` to the security circle (left, right).

    Raises
    ------
    GeometryError
        ``||eta - zeta|| <= r_m``.
    """
    z, e = point("zeta", zeta), point("eta", eta)
    m = mu(z, e, "atan2")
    beta = math.pi / 2 - theta(z, e, r_m, printed=False)
    R = rotation(m)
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


def line_through(a: Array, b: Array) -> tuple[float, float, float]:
    """The line through ``a`` and ``b`` as ``(n_x, n_y, c)``: ``n . xi = c``, ``||n|| = 1``."""
    t = b - a
    n = np.array([-t[1], t[0]]) / np.hypot(*t)
    return (float(n[0]), float(n[1]), float(n @ a))
