"""Partition geometry (Eq. 2-10): hand-computed points, properties, both readings.

Expected zones come from an independent classifier written here with angles
(shadow cone of half-angle arcsin(r_m/D) at the target, polar angle at the
obstacle beyond the tangent point, side of the obstacle-target line), not from
the Gamma tests of the code under test.
"""

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from mapof_hybrid import GeometryError, ParameterError, paper
from mapof_hybrid.model.geometry import (
    Reading,
    Zone,
    active_obstacle,
    boundaries,
    gamma,
    merge_close_obstacles,
    mu_angle,
    perpendicular_points,
    tangent_points,
    theta_angle,
    virtual_goals,
    zone_of,
    zones,
    zones_multi,
)
from mapof_hybrid.model.params import Geometry

G = paper.GEOMETRY  # r_m = 3, r_d = 8, goal offset 4.5
Z0 = np.array([0.0, 0.0])
E0 = np.array([10.0, 0.0])
TAN = math.tan(math.asin(0.3))  # half-width slope of the shadow cone for D = 10, r_m = 3


def classify(xi, zeta, eta, r_m, r_d, margin=1e-7):
    """Independent classifier (corrected reading); None when too close to a boundary."""
    xi, zeta, eta = (np.asarray(v, float) for v in (xi, zeta, eta))
    w = xi - zeta
    d = math.hypot(*w)
    if abs(d - r_m) < margin or abs(d - r_d) < margin:
        return None
    if d < r_m:
        return 4
    if d >= r_d:
        return 1
    D = math.hypot(*(eta - zeta))
    e = (eta - zeta) / D
    n = np.array([-e[1], e[0]])
    a, b = eta - xi, eta - zeta  # shadow cone test at the target
    phi = math.atan2(abs(a[0] * b[1] - a[1] * b[0]), a @ b)
    half = math.asin(r_m / D)
    polar = math.atan2(abs(w @ n), w @ e)  # unsigned angle at the obstacle from e
    beta = math.acos(r_m / D)
    side = w @ n
    if min(abs(phi - half), abs(polar - beta)) < margin:
        return None
    if phi < half and polar > beta:
        if abs(side) < margin:
            return None
        return 3 if side > 0 else 2
    return 1


# ----------------------------------------------------------------- hand-computed points
@pytest.mark.parametrize(
    "xi, expected",
    [
        ((-5.0, 1.0), 3),  # behind, left of the axis, inside the shadow (|y| <= 15 tan = 4.72)
        ((-5.0, -1.0), 2),
        ((-5.0, 4.6), 3),  # just inside the shadow edge 4.717
        ((-5.0, 4.8), 1),  # just outside
        ((-5.0, -4.6), 2),
        ((-5.0, -4.8), 1),
        ((0.0, 3.1), 3),  # beside the obstacle, shadow edge at 10 tan = 3.145
        ((0.0, 3.2), 1),
        ((2.0, 2.3), 1),  # inside the shadow but in front of the tangent points (polar 49 deg)
        ((1.0, 1.0), 4),
        ((2.9, 0.0), 4),
        ((3.01, 0.0), 1),  # in front of the obstacle, outside r_m
        ((-2.9, 0.0), 4),
        ((-3.1, 0.01), 3),
        ((-3.1, -0.01), 2),
        ((-7.9, 0.5), 3),  # d = 7.92 < r_d
        ((-8.1, 0.5), 1),  # d = 8.12 > r_d: not detected
        ((20.0, 0.0), 1),  # beyond the target
    ],
)
def test_corrected_hand_points(xi, expected):
    assert zone_of(xi, Z0, E0, G) == expected
    assert classify(xi, Z0, E0, 3.0, 8.0) == expected


def test_hand_points_shadow_edge_numbers():
    # the numbers used above: shadow half-width at x = -5 and x = 0
    assert 15 * TAN == pytest.approx(4.7173, abs=1e-4)
    assert 10 * TAN == pytest.approx(3.1449, abs=1e-4)


@pytest.mark.parametrize("xi", [(-5.0, 1.0), (-5.0, -1.0), (0.0, 3.1), (-7.9, 0.5)])
def test_literal_has_no_avoidance_zone_under_the_papers_assumption(xi):
    # Eq. (10) as printed asks r_m < ||eta - zeta|| < r_d; Section II assumes
    # ||eta - zeta|| >= r_d (here 10 >= 8), so zones 2 and 3 are empty.
    assert zone_of(xi, Z0, E0, G, Reading.LITERAL) == Zone.ATTRACTION


def test_literal_zone_4_agrees():
    assert zone_of((1.0, 1.0), Z0, E0, G, "literal") == Zone.REPULSION


def test_literal_avoidance_at_any_distance_when_target_is_near():
    # Target inside r_d (violates Section II): the printed condition is then true
    # everywhere, and the literal wedge switches on 20 m away, beyond r_d.
    eta = np.array([6.0, 0.0])
    assert zone_of((-20.0, 2.0), Z0, eta, G, Reading.LITERAL) == Zone.AVOID_2
    assert zone_of((-20.0, -2.0), Z0, eta, G, Reading.LITERAL) == Zone.AVOID_1
    assert zone_of((-20.0, 2.0), Z0, eta, G, Reading.CORRECTED) == Zone.ATTRACTION


# ----------------------------------------------------------------- intermediate quantities
def test_mu_quadrant():
    # target to the left of the obstacle
    assert mu_angle(Z0, (-10.0, 0.0)) == pytest.approx(math.pi)
    assert mu_angle(Z0, (-10.0, 0.0), Reading.LITERAL) == pytest.approx(0.0)
    assert mu_angle(Z0, (-1.0, -1.0)) == pytest.approx(5 * math.pi / 4)
    assert mu_angle(Z0, (-1.0, -1.0), Reading.LITERAL) == pytest.approx(math.pi / 4)
    assert mu_angle(Z0, (0.0, -2.0), Reading.LITERAL) == pytest.approx(3 * math.pi / 2)


def test_theta_readings():
    assert theta_angle(Z0, E0, 3.0, Reading.LITERAL) == pytest.approx(math.atan(0.3))
    assert theta_angle(Z0, E0, 3.0) == pytest.approx(math.asin(0.3))
    with pytest.raises(GeometryError, match="inside the security radius"):
        theta_angle(Z0, (2.0, 0.0), 3.0)


def test_perpendicular_points():
    p1, p2 = perpendicular_points(Z0, E0, 3.0)
    np.testing.assert_allclose(p1, [0.0, 3.0], atol=1e-12)
    np.testing.assert_allclose(p2, [0.0, -3.0], atol=1e-12)
    # literal row-vector convention: [r, 0] R(phi) = r (cos phi, -sin phi)
    q1, q2 = perpendicular_points(Z0, E0, 3.0, Reading.LITERAL)
    np.testing.assert_allclose(q1, [0.0, -3.0], atol=1e-12)
    np.testing.assert_allclose(q2, [0.0, 3.0], atol=1e-12)
    # at mu = pi/4 the literal points lie ON the obstacle-target line, not perpendicular
    q1, q2 = perpendicular_points(Z0, (5.0, 5.0), 3.0, Reading.LITERAL)
    s = 3 / math.sqrt(2)
    np.testing.assert_allclose(q1, [-s, -s], atol=1e-12)
    np.testing.assert_allclose(q2, [s, s], atol=1e-12)


def test_tangent_points_are_tangent_in_corrected_reading():
    pc1, pc2 = tangent_points(Z0, E0, 3.0)
    np.testing.assert_allclose(pc1, [0.9, math.sqrt(9 - 0.81)], atol=1e-12)
    np.testing.assert_allclose(pc2, [0.9, -math.sqrt(9 - 0.81)], atol=1e-12)
    for pc in (pc1, pc2):
        assert np.hypot(*pc) == pytest.approx(3.0)
        assert (pc - Z0) @ (E0 - pc) == pytest.approx(0.0, abs=1e-12)  # radius _|_ tangent


def test_tangent_points_literal_are_not_tangent():
    pc1, pc2 = tangent_points(Z0, E0, 3.0, Reading.LITERAL)
    th = math.atan(0.3)
    np.testing.assert_allclose(pc1, [3 * math.cos(th), 3 * math.sin(th)], atol=1e-12)
    np.testing.assert_allclose(pc2, [3 * math.cos(th), -3 * math.sin(th)], atol=1e-12)
    assert abs((pc1 - Z0) @ (E0 - pc1)) > 1.0


def test_gamma_cone():
    assert gamma([1, 1], [1, 0], [0, 1], [0, 0])
    assert gamma([1, 0], [1, 0], [0, 1], [0, 0])  # closed
    assert not gamma([-1, -1], [1, 0], [0, 1], [0, 0])  # convex cone, not the double cone
    pts = np.array([[2.0, 1.0], [0.0, -1.0], [5.0, 5.0]])
    assert gamma(pts, [3, 0], [2, 2], [1, 0]).tolist() == [True, False, True]
    with pytest.raises(GeometryError, match="non-parallel"):
        gamma([1, 1], [1, 0], [2, 0], [0, 0])


def test_virtual_goals_sides():
    g1, g2 = virtual_goals(Z0, E0, G)
    np.testing.assert_allclose(g1, [0.0, -4.5], atol=1e-12)  # zone 2's side (right)
    np.testing.assert_allclose(g2, [0.0, 4.5], atol=1e-12)  # zone 3's side (left)
    l1, l2 = virtual_goals(Z0, E0, G, Reading.LITERAL)
    np.testing.assert_allclose(l1, [0.0, -4.5], atol=1e-12)
    np.testing.assert_allclose(l2, [0.0, 4.5], atol=1e-12)
    # goals are outside zones 2 and 3 (Section III-B)
    for g in (g1, g2):
        assert zone_of(g, Z0, E0, G) == Zone.ATTRACTION


def test_virtual_goals_paper_scenario_1():
    zeta, eta = np.array([6.0, 0.0]), np.array([18.0, -1.0])
    g1, g2 = virtual_goals(zeta, eta, G)
    mu = math.atan2(-1, 12)
    n = np.array([-math.sin(mu), math.cos(mu)])
    np.testing.assert_allclose(g2, zeta + 4.5 * n, atol=1e-12)
    np.testing.assert_allclose(g1, zeta - 4.5 * n, atol=1e-12)


def test_literal_goals_not_rotation_covariant():
    # rotating the configuration by 90 deg must rotate g_1* the same way; literal does not
    R = np.array([[0.0, -1.0], [1.0, 0.0]])
    g1, _ = virtual_goals(Z0, E0, G, Reading.LITERAL)
    h1, _ = virtual_goals(Z0, R @ E0, G, Reading.LITERAL)
    assert np.linalg.norm(h1 - R @ g1) > 1.0
    c1, _ = virtual_goals(Z0, E0, G)
    k1, _ = virtual_goals(Z0, R @ E0, G)
    np.testing.assert_allclose(k1, R @ c1, atol=1e-12)


def test_degenerate_and_bad_input():
    with pytest.raises(GeometryError, match="coincide"):
        zone_of((1, 1), Z0, Z0, G)
    with pytest.raises(ParameterError, match="reading"):
        zone_of((1, 1), Z0, E0, G, "fancy")
    with pytest.raises(ParameterError, match=r"shape \(2,\)"):
        zone_of((1, 1, 1), Z0, E0, G)
    with pytest.raises(ParameterError, match="finite"):
        zones(np.array([[np.nan, 0.0]]), Z0, E0, G)


# ----------------------------------------------------------------- properties
coord = st.floats(-30, 30, allow_nan=False)
angle = st.floats(0, 2 * math.pi, allow_nan=False)


@st.composite
def configs(draw):
    zeta = np.array([draw(coord), draw(coord)])
    D = draw(st.floats(8.01, 40.0))  # >= r_d with room for rounding under rigid motions
    phi = draw(angle)
    eta = zeta + D * np.array([math.cos(phi), math.sin(phi)])
    r = draw(st.floats(0.0, 10.0))
    a = draw(angle)
    xi = zeta + r * np.array([math.cos(a), math.sin(a)])
    return zeta, eta, xi


def _near_boundary(xi, zeta, eta, tol=1e-6):
    b = boundaries(zeta, eta, G)
    circ = [abs(math.hypot(*(xi - c[:2])) - c[2]) for c in b.circles]
    lin = [abs(line[:2] @ xi - line[2]) for line in b.lines]
    return min(circ + lin) < tol


@given(configs())
def test_zones_match_independent_classifier(cfg):
    zeta, eta, xi = cfg
    expected = classify(xi, zeta, eta, G.r_m, G.r_d)
    assume(expected is not None)
    assert zone_of(xi, zeta, eta, G) == expected


@given(configs())
def test_mirror_symmetry_corrected(cfg):
    zeta, eta, xi = cfg
    assume(not _near_boundary(xi, zeta, eta))
    e = (eta - zeta) / np.linalg.norm(eta - zeta)
    w = xi - zeta
    mirrored = zeta + 2 * (w @ e) * e - w
    z, zm = zone_of(xi, zeta, eta, G), zone_of(mirrored, zeta, eta, G)
    swap = {1: 1, 2: 3, 3: 2, 4: 4}
    assert zm == swap[int(z)]


@given(configs(), angle, coord, coord)
def test_rigid_motion_invariance(cfg, rot, tx, ty):
    zeta, eta, xi = cfg
    assume(not _near_boundary(xi, zeta, eta))
    R = np.array([[math.cos(rot), -math.sin(rot)], [math.sin(rot), math.cos(rot)]])
    t = np.array([tx, ty])
    for reading in (Reading.CORRECTED, Reading.LITERAL):
        z1 = zone_of(xi, zeta, eta, G, reading)
        z2 = zone_of(R @ xi + t, R @ zeta + t, R @ eta + t, G, reading)
        # LITERAL: invariant too, but only because zones 2/3 are empty here (D >= r_d)
        assert z1 == z2


def test_minimal_reading_is_not_rotation_invariant():
    # MINIMAL keeps the printed arctan for mu: with the target to the LEFT of the
    # obstacle, mu is off by pi and the two wedges swap sides (zone 3 <-> zone 2).
    xi = np.array([-5.0, 1.0])
    assert zone_of(xi, Z0, E0, G, Reading.MINIMAL) == Zone.AVOID_2  # behind, as intended
    R = np.array([[-1.0, 0.0], [0.0, -1.0]])  # rotation by pi
    assert zone_of(R @ xi, Z0, R @ E0, G, Reading.MINIMAL) == Zone.AVOID_1
    assert zone_of(R @ xi, Z0, R @ E0, G, Reading.CORRECTED) == Zone.AVOID_2


def test_minimal_reading_wedge_narrower_than_shadow():
    # literal p_c1 at theta = arctan(0.3) from zeta -> eta: the wedge at eta towards it
    # has half-angle atan(3 sin(th) / (10 - 3 cos(th))), narrower than asin(0.3)
    th = math.atan(0.3)
    half = math.atan(3 * math.sin(th) / (10 - 3 * math.cos(th)))
    assert half < math.asin(0.3)
    y_in, y_out = 14.0 * math.tan(half) * 0.9, 14.0 * math.tan(half) * 1.1  # at x = -4
    assert zone_of((-4.0, y_in), Z0, E0, G, Reading.MINIMAL) == Zone.AVOID_2
    assert zone_of((-4.0, y_out), Z0, E0, G, Reading.MINIMAL) == Zone.ATTRACTION
    assert zone_of((-4.0, y_out), Z0, E0, G, Reading.CORRECTED) == Zone.AVOID_2


@given(configs())
def test_literal_only_zones_1_and_4_under_assumption(cfg):
    zeta, eta, xi = cfg
    assert int(zone_of(xi, zeta, eta, G, Reading.LITERAL)) in (1, 4)


@given(configs())
def test_vectorised_equals_pointwise(cfg):
    zeta, eta, xi = cfg
    pts = np.stack([xi, xi + 0.5, xi - 1.0, zeta + [0.1, 0.0]])
    assert zones(pts, zeta, eta, G).tolist() == [int(zone_of(p, zeta, eta, G)) for p in pts]


@given(configs())
def test_goals_outside_avoidance_zones_when_offset_large_enough(cfg):
    # Section III-B: g* must lie outside zones 2 and 3. The shadow half-width at the
    # obstacle is r_m D / sqrt(D^2 - r_m^2) <= 3.24 m for D >= 8, below 4.5 m.
    zeta, eta, _ = cfg
    for g in virtual_goals(zeta, eta, G):
        assert zone_of(g, zeta, eta, G) == Zone.ATTRACTION


# ----------------------------------------------------------------- several obstacles
def test_active_obstacle_nearest_within_rd():
    obs = np.array([[0.0, 0.0], [10.0, 0.0]])
    idx = active_obstacle(np.array([[1.0, 0.0], [6.0, 0.0], [5.0, 20.0]]), obs, 8.0)
    assert idx.tolist() == [0, 1, -1]
    assert active_obstacle([1.0, 1.0], np.zeros((0, 2)), 8.0).tolist() == [-1]


def test_zones_multi_uses_active_obstacle():
    obs = np.array([[0.0, 0.0], [30.0, 0.0]])
    eta = np.array([50.0, 0.0])
    z, act = zones_multi(np.array([[-5.0, 1.0], [25.0, 1.0], [15.0, 0.0]]), obs, eta, G)
    assert act.tolist() == [0, 1, -1]
    assert z.tolist() == [3, 3, 1]


def test_merge_close_obstacles():
    obs = [[0.0, 0.0], [4.0, 0.0], [50.0, 0.0], [8.0, 0.0]]
    merged = merge_close_obstacles(obs, G.r_m + G.r_d)
    np.testing.assert_allclose(merged, [[4.0, 0.0], [50.0, 0.0]])
    with pytest.raises(ParameterError, match="min_distance"):
        merge_close_obstacles(obs, 0.0)


def test_geometry_reused_for_custom_radii():
    g = Geometry(r_m=1.0, r_d=2.0, goal_offset=1.5)
    assert zone_of((-1.5, 0.1), Z0, E0, g) == Zone.AVOID_2
    assert zone_of((-2.5, 0.1), Z0, E0, g) == Zone.ATTRACTION
