"""A reference transcription of Eq. (2)-(10) under the three readings, for the tests only.

Written from the paper and docs/interpretation.md, one function per equation, with no
code of mapof_hybrid: the package's Partition presets are checked against it, bit for
bit (the floating-point operations are the same, in the same order). ``reading`` is
``"literal"``, ``"corrected"`` or ``"minimal"``; LITERAL and MINIMAL take every point
and angle as printed and differ only in the distance condition of Eq. (10).

No input checking: the tests call it on valid configurations only.
"""

import math

import numpy as np


def printed(reading):
    """Whether the points and angles of Eq. (2)-(7) are taken as printed."""
    return reading in ("literal", "minimal")


def R(phi):
    """The rotation matrix printed after Eq. (5)."""
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[c, -s], [s, c]])


def mu(zeta, eta, reading):
    """Eq. (2): arctan(dy/dx) as printed (+-pi/2 if dx = 0) or atan2; then mod 2 pi."""
    dx, dy = np.asarray(eta, float) - np.asarray(zeta, float)
    if printed(reading):
        raw = math.copysign(math.pi / 2, dy) if dx == 0.0 else math.atan(dy / dx)
    else:
        raw = math.atan2(dy, dx)
    return raw % (2.0 * math.pi)


def theta(zeta, eta, r_m, reading):
    """Eq. (3): arctan(r_m / d) as printed, or arcsin(r_m / d) (half-angle of the tangent cone)."""
    d = float(np.hypot(*(np.asarray(eta, float) - np.asarray(zeta, float))))
    return math.atan(r_m / d) if printed(reading) else math.asin(r_m / d)


def p12(zeta, eta, r_m, reading):
    """Eq. (4)-(5): p_1,2 = [r_m, 0] R(mu +- pi/2) + zeta (row vector as printed), or the
    column-vector rotation zeta + R(mu +- pi/2) [r_m, 0]^T."""
    z = np.asarray(zeta, float)
    m = mu(zeta, eta, reading)
    v = np.array([r_m, 0.0])
    if printed(reading):
        return v @ R(m + math.pi / 2) + z, v @ R(m - math.pi / 2) + z
    return R(m + math.pi / 2) @ v + z, R(m - math.pi / 2) @ v + z


def pc12(zeta, eta, r_m, reading):
    """Eq. (6)-(7): p_c1,2 = [r_m cos theta, +-r_m sin theta] R(-mu) + zeta as printed; or
    the true tangent points, at angle +-beta = +-(pi/2 - theta) from zeta -> eta."""
    z = np.asarray(zeta, float)
    m = mu(zeta, eta, reading)
    th = theta(zeta, eta, r_m, reading)
    if printed(reading):
        return (np.array([r_m * math.cos(th), r_m * math.sin(th)]) @ R(-m) + z,
                np.array([r_m * math.cos(th), -r_m * math.sin(th)]) @ R(-m) + z)
    beta = math.pi / 2 - th
    return (R(m) @ np.array([r_m * math.cos(beta), r_m * math.sin(beta)]) + z,
            R(m) @ np.array([r_m * math.cos(beta), -r_m * math.sin(beta)]) + z)


def cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def Gamma(z_c, z_1, z_2, z_3):
    """Eq. (9): z_c - z_3 = l_1 (z_1 - z_3) + l_2 (z_2 - z_3) with l_1, l_2 >= 0 (Cramer)."""
    w = np.asarray(z_c, float) - np.asarray(z_3, float)
    u = np.asarray(z_1, float) - np.asarray(z_3, float)
    v = np.asarray(z_2, float) - np.asarray(z_3, float)
    det = float(cross(u, v))
    return (cross(w, v) / det >= 0.0) & (cross(u, w) / det >= 0.0)


def goals(zeta, eta, r_m, goal_offset, reading):
    """Section III-B, V: g_i* at goal_offset from zeta along p_i - zeta. As printed the
    index match (g_1* beside p_1); corrected, g_1* on zone 2's side (beside p_2, right of
    zeta -> eta) and g_2* on zone 3's side."""
    z = np.asarray(zeta, float)
    p1, p2 = p12(zeta, eta, r_m, reading)
    s = goal_offset / r_m
    if printed(reading):
        return z + s * (p1 - z), z + s * (p2 - z)
    return z + s * (p2 - z), z + s * (p1 - z)


def zones(xi, zeta, eta, r_m, r_d, reading):
    """Eq. (10), cases in the printed order (4, 3, 2, else 1), for an (N, 2) array xi."""
    xi = np.atleast_2d(np.asarray(xi, float))
    z, e = np.asarray(zeta, float), np.asarray(eta, float)
    d_obs = np.hypot(*(xi - z).T)
    d_te = float(np.hypot(*(e - z)))
    if reading == "literal":  # r_m < ||eta - zeta|| < r_d, as printed
        near = np.full(len(xi), r_m < d_te < r_d)
    else:  # the UAV is in the detection disk
        near = (d_obs >= r_m) & (d_obs < r_d)
    out = np.ones(len(xi), dtype=np.int64)
    if np.any(near):
        pc1, pc2 = pc12(z, e, r_m, reading)
        o = np.zeros(2)
        in3 = Gamma(xi, pc1, z, e) & Gamma(xi - z, -(e - z), pc1 - z, o) & near
        in2 = Gamma(xi, pc2, z, e) & Gamma(xi - z, -(e - z), pc2 - z, o) & near
        out[in2] = 2
        out[in3] = 3
    out[d_obs < r_m] = 4
    return out


def line(a, b):
    """The line through a and b as (n_x, n_y, c), n . xi = c, ||n|| = 1."""
    t = b - a
    n = np.array([-t[1], t[0]]) / np.hypot(*t)
    return (float(n[0]), float(n[1]), float(n @ a))


def boundary_lines(zeta, eta, r_m, r_d, reading):
    """The lines carrying the wedge edges of the two Gamma tests of zones 3 and 2: the
    axis eta -> zeta and, for each p_c, the lines eta -> p_c and zeta -> p_c (none when
    the printed distance condition on the target is false)."""
    z, e = np.asarray(zeta, float), np.asarray(eta, float)
    if reading == "literal" and not r_m < float(np.hypot(*(e - z))) < r_d:
        return np.zeros((0, 3))
    out = [line(e, z)]
    for c in pc12(z, e, r_m, reading):
        out += [line(e, c), line(z, c)]
    return np.array(out)
