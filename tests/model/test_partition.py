"""Partition (the open quantities of Eq. 2-10 as fields): presets, coverage, covariance.

The three presets are checked, bit for bit, against reference_partition.py beside this
file: a transcription of Eq. (2)-(10) under each reading that shares no code with
mapof_hybrid.
"""

import itertools
import math

import numpy as np
import pytest
import reference_partition as ref
from hypothesis import given, settings
from hypothesis import strategies as st

from mapof_hybrid import GeometryError, ParameterError, paper
from mapof_hybrid.model.geometry import (
    Reading,
    Zone,
    as_reading,
    boundaries,
    gamma,
    mu_angle,
    perpendicular_points,
    tangent_points,
    theta_angle,
    virtual_goals,
    zone_of,
    zones,
)
from mapof_hybrid.model.partition import (
    CHOICES,
    PRESETS,
    Partition,
    partition_cone_points,
    partition_goals,
    partition_perpendicular_points,
)

G = paper.GEOMETRY
coord = st.floats(-30, 30, allow_nan=False)
angle = st.floats(0, 2 * math.pi, allow_nan=False)
COMBOS = [
    Partition(cone=c, rotation=r, angle=a, goal_direction=d, goal_side=s)
    for c, r, a, d, s in itertools.product(
        CHOICES["cone"], CHOICES["rotation"], CHOICES["angle"], CHOICES["goal_direction"],
        CHOICES["goal_side"])
]


@st.composite
def configs(draw, d_min=3.01):
    zeta = np.array([draw(coord), draw(coord)])
    D = draw(st.floats(d_min, 40.0))  # below r_d too: the printed condition is then true
    phi = draw(angle)
    eta = zeta + D * np.array([math.cos(phi), math.sin(phi)])
    pts = [zeta + draw(st.floats(0.0, 12.0)) * np.array([math.cos(a), math.sin(a)])
           for a in draw(st.lists(angle, min_size=1, max_size=20))]
    return zeta, eta, np.array(pts)


def _same_points(got, want):
    return all(np.array_equal(a, b) for a, b in zip(got, want, strict=True))


@pytest.mark.parametrize("reading", list(Reading))
@settings(max_examples=100)
@given(cfg=configs())
def test_presets_equal_the_reference(reading, cfg):
    zeta, eta, xi = cfg
    r = reading.value
    want = ref.zones(xi, zeta, eta, G.r_m, G.r_d, r)
    for spec in (reading, r, Partition.preset(reading), reading.preset):
        assert np.array_equal(zones(xi, zeta, eta, G, spec), want)
        assert zone_of(xi[0], zeta, eta, G, spec) == want[0]
        assert _same_points(virtual_goals(zeta, eta, G, spec),
                            ref.goals(zeta, eta, G.r_m, G.goal_offset, r))
        b = boundaries(zeta, eta, G, spec)
        assert np.array_equal(b.circles, [[*zeta, G.r_m], [*zeta, G.r_d]])
        assert np.array_equal(b.lines, ref.boundary_lines(zeta, eta, G.r_m, G.r_d, r))
    assert mu_angle(zeta, eta, reading) == ref.mu(zeta, eta, r)
    assert theta_angle(zeta, eta, G.r_m, reading) == ref.theta(zeta, eta, G.r_m, r)
    assert _same_points(perpendicular_points(zeta, eta, G.r_m, reading),
                        ref.p12(zeta, eta, G.r_m, r))
    assert _same_points(tangent_points(zeta, eta, G.r_m, reading),
                        ref.pc12(zeta, eta, G.r_m, r))


def test_reference_reproduces_printed_examples():
    # the doctest values of zone_of (Scenario 1's obstacle and target), from the reference
    z, e = [6.0, 0.0], [18.0, -1.0]
    assert ref.zones([[-1.5, 1.6], [-1.5, -1.6]], z, e, G.r_m, G.r_d, "corrected").tolist() \
        == [3, 2]
    assert ref.zones([[-1.5, 1.6]], z, e, G.r_m, G.r_d, "literal").tolist() == [1]


def test_reading_names_its_preset():
    for rd in Reading:
        assert rd.preset is PRESETS[rd] is Partition.preset(rd) is Partition.preset(rd.value)
        assert rd.preset.value == rd.value
    assert set(PRESETS) == set(Reading)


def test_goals_need_no_tangent_when_the_target_is_inside_the_circle():
    # corrected goals come from p_1, p_2 alone (Eq. 4-5): a target inside the security
    # circle has no tangent points, but its goals exist; its zones near the obstacle do not
    zeta, eta = np.zeros(2), np.array([2.0, 0.0])
    assert _same_points(virtual_goals(zeta, eta, G),
                        ref.goals(zeta, eta, G.r_m, G.goal_offset, "corrected"))
    with pytest.raises(GeometryError, match="no tangent"):
        zones([4.0, 0.0], zeta, eta, G)


def test_preset_fields_and_labels():
    assert Partition.preset("corrected") == Partition()
    assert Partition.preset(Reading.LITERAL).distance_condition == "target"
    assert Partition.preset("minimal") == Partition.preset("literal").with_(
        distance_condition="uav")
    assert Partition.preset("minimal").value == "minimal"
    assert as_reading("minimal") is Reading.MINIMAL
    p = Partition(cone="p12_printed")
    assert as_reading(p) is p
    assert Partition().with_(goal_distance=4.5).goal_distance == 4.5


def test_goal_radius_reference():
    assert Partition().goal_radius(G) == G.goal_offset
    assert Partition(goal_distance=6.0).goal_radius(G) == 6.0
    assert Partition(goal_reference="circle", goal_distance=4.5).goal_radius(G) == 7.5
    g1, g2 = partition_goals([6.0, 0.0], [18.0, -1.0], G,
                             Partition(goal_reference="circle", goal_distance=4.5))
    assert math.hypot(*(g1 - [6.0, 0.0])) == pytest.approx(7.5, abs=1e-12)
    assert math.hypot(*(g2 - [6.0, 0.0])) == pytest.approx(7.5, abs=1e-12)


def test_bad_partitions():
    with pytest.raises(ParameterError, match="cone must be one of"):
        Partition(cone="wedge")
    with pytest.raises(ParameterError, match="rotation"):
        Partition(rotation="left")
    for bad in (0.0, -1.0, math.nan, math.inf, "4.5"):
        with pytest.raises(ParameterError, match="goal_distance"):
            Partition(goal_distance=bad)  # type: ignore[arg-type]
    with pytest.raises(GeometryError, match="inside the security radius"):
        partition_goals([0.0, 0.0], [10.0, 0.0], G, Partition(goal_distance=2.0))
    with pytest.raises(ParameterError, match="reading must be"):
        zones([0.0, 0.0], [0.0, 0.0], [10.0, 0.0], G, "tangent")


def _raw(xi, zeta, eta, p):
    """Conditions of zone 3 and zone 2 of Eq. (10) without the printed order."""
    c3, c2 = partition_cone_points(zeta, eta, G.r_m, p)
    o, back = np.zeros(2), zeta - eta
    d = np.hypot(*(xi - zeta).T)
    near = (d >= G.r_m) & (d < G.r_d)
    in3 = gamma(xi, c3, zeta, eta) & gamma(xi - zeta, back, c3 - zeta, o) & near
    in2 = gamma(xi, c2, zeta, eta) & gamma(xi - zeta, back, c2 - zeta, o) & near
    return in3, in2


@settings(max_examples=100)
@given(p=st.sampled_from(COMBOS), cfg=configs(d_min=8.0))
def test_every_partition_gives_exactly_one_zone(p, cfg):
    zeta, eta, xi = cfg
    z = zones(xi, zeta, eta, G, p)
    assert z.shape == (len(xi),) and set(z.tolist()) <= {1, 2, 3, 4}
    assert [zone_of(x, zeta, eta, G, p) for x in xi] == [Zone(int(v)) for v in z]
    in3, in2 = _raw(xi, zeta, eta, p)
    d = np.hypot(*(xi - zeta).T)
    assert np.all((z == 4) == (d < G.r_m))
    assert np.all(z[(d >= G.r_m) & in3] == 3)
    assert np.all(z[(d >= G.r_m) & in2 & ~in3] == 2)
    if not (p.cone == "pc_printed" and p.rotation == "column"):
        assert not np.any(in3 & in2)  # the two avoidance wedges are disjoint


def test_printed_pc_under_column_rotation_overlap():
    # R(-mu) on a column vector rotates by -mu: for mu = 30 deg both printed p_c sit
    # right of zeta -> eta and the two wedges overlap; the printed order (3 first)
    # gives the overlap to zone 3.
    p = Partition(cone="pc_printed")
    zeta, eta = np.zeros(2), 12.0 * np.array([math.cos(math.pi / 6), math.sin(math.pi / 6)])
    xs = np.array([[a, b] for a in np.linspace(-8, 8, 41) for b in np.linspace(-8, 8, 41)])
    in3, in2 = _raw(xs, zeta, eta, p)
    assert np.any(in3 & in2)
    assert np.all(zones(xs[in3 & in2], zeta, eta, G, p) == 3)


def zones_covariant(p):
    return (p.cone == "tangent"
            or (p.cone == "p12_printed" and p.rotation == "column" and p.angle == "atan2")
            or (p.cone == "pc_printed" and p.rotation == "row" and p.angle == "atan2"))


def goals_covariant(p):
    side = zones_covariant(p) if p.goal_side == "zone" else (
        p.rotation == "column" and p.angle == "atan2")
    return side and (p.goal_direction == "normal" or p.rotation == "column")


def _rot(a):
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])


def _near_boundary(xi, zeta, eta, p, tol=1e-6):
    b = boundaries(zeta, eta, G, p)
    circ = [abs(math.hypot(*(xi - c[:2])) - c[2]) for c in b.circles]
    return min(circ + [abs(ln[:2] @ xi - ln[2]) for ln in b.lines]) < tol


@settings(max_examples=100)
@given(p=st.sampled_from([c for c in COMBOS if zones_covariant(c) or goals_covariant(c)]),
       cfg=configs(d_min=8.0), rot=angle)
def test_rotation_covariance_where_expected(p, cfg, rot):
    zeta, eta, xi = cfg
    R = _rot(rot)
    if zones_covariant(p):
        for x in xi:
            if not _near_boundary(x, zeta, eta, p):
                assert zone_of(x, zeta, eta, G, p) == zone_of(R @ x, R @ zeta, R @ eta, G, p)
    if goals_covariant(p):
        for a, b in zip(partition_goals(zeta, eta, G, p),
                        partition_goals(R @ zeta, R @ eta, G, p), strict=True):
            assert np.allclose(R @ a, b, atol=1e-9)


@pytest.mark.parametrize(
    "p", [c for c in COMBOS if not (zones_covariant(c) and goals_covariant(c))],
    ids=lambda p: p.value)
def test_not_covariant_where_expected(p):
    # the readings with the printed arctan, row rotations or R(-mu) on a column
    # vector: a counterexample among 100 seeded configurations (50 UAV positions each)
    rng = np.random.default_rng(16)
    zone_break = goal_break = False
    for _ in range(100):
        zeta = rng.uniform(-20, 20, 2)
        eta = zeta + rng.uniform(8.5, 30) * np.array([math.cos(u := rng.uniform(0, 7)),
                                                      math.sin(u)])
        R = _rot(rng.uniform(0, 2 * math.pi))
        v = rng.uniform(0, 2 * math.pi, 50)
        xi = zeta + rng.uniform(3.2, 7.8, (50, 1)) * np.column_stack([np.cos(v), np.sin(v)])
        zone_break |= not np.array_equal(zones(xi, zeta, eta, G, p),
                                         zones(xi @ R.T, R @ zeta, R @ eta, G, p))
        ga, gb = partition_goals(zeta, eta, G, p), partition_goals(R @ zeta, R @ eta, G, p)
        goal_break |= not all(np.allclose(R @ a, b, atol=1e-9) for a, b in zip(ga, gb,
                                                                                strict=True))
    assert zone_break == (not zones_covariant(p))
    assert goal_break == (not goals_covariant(p))


def test_scenario1_directions():
    # Scenario 1 (target right of the obstacle): arctan == atan2, and the row p_i lie
    # 9.5 deg off the normal; "zone" and "index" sides agree for the printed p_c.
    zeta, eta = paper.SCENARIO_1.zetas[0], paper.SCENARIO_1.eta
    for base in COMBOS:
        a = partition_cone_points(zeta, eta, G.r_m, base)
        b = partition_cone_points(zeta, eta, G.r_m, base.with_(
            angle="arctan" if base.angle == "atan2" else "atan2"))
        assert all(np.array_equal(u, v) for u, v in zip(a, b, strict=True))
    p1, _ = partition_perpendicular_points(zeta, eta, G.r_m, Partition(rotation="row"))
    e = (eta - zeta) / np.linalg.norm(eta - zeta)
    off = math.degrees(math.acos(abs(float((p1 - zeta) @ np.array([-e[1], e[0]]))) / G.r_m))
    assert off == pytest.approx(2 * math.degrees(math.atan(1 / 12)), abs=1e-9)
    for rot in ("row",):
        p = Partition(rotation=rot, cone="pc_printed", angle="arctan")
        z = partition_goals(zeta, eta, G, p)
        i = partition_goals(zeta, eta, G, p.with_(goal_side="index"))
        assert all(np.array_equal(u, v) for u, v in zip(z, i, strict=True))
