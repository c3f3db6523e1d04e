"""Bad inputs to the model's values and the supported ranges (issue 15)."""

from __future__ import annotations

import itertools
import math

import mpmath
import numpy as np
import pytest

from mapof_hybrid.errors import ParameterError
from mapof_hybrid.model import paper
from mapof_hybrid.model.geometry import zone_of, zones, zones_multi
from mapof_hybrid.model.modes import is_hurwitz, mode_matrices
from mapof_hybrid.model.params import GAIN_RANGE, Gains, Geometry, Scenario, check_scenario

BAD_POINTS = [
    "ab",  # a string
    ("1", "2"),  # numeric strings: refused, not parsed
    (1j, 2.0),  # complex
    ((1.0, 2.0), 3.0),  # ragged
    (True, False),  # booleans
    (None, 1.0),
    (1.0, 2.0, 3.0),  # wrong shape
    (math.nan, 0.0),
]


@pytest.mark.parametrize("bad", BAD_POINTS, ids=repr)
@pytest.mark.parametrize("field", ["start", "target", "start_velocity"])
def test_scenario_rejects_non_points(field: str, bad: object) -> None:
    kw: dict[str, object] = {"start": (0.0, 0.0), "target": (30.0, 0.0), "obstacles": ()}
    kw[field] = bad
    with pytest.raises(ParameterError, match=field):
        Scenario(**kw)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "bad", [(("a", "b"),), ((1j, 2.0),), ((1.0, 2.0), (3.0,)), ((1.0, 2.0, 3.0),), "xy"],
    ids=repr,
)
def test_scenario_rejects_bad_obstacles(bad: object) -> None:
    with pytest.raises(ParameterError, match="obstacles"):
        Scenario(start=(0.0, 0.0), target=(30.0, 0.0), obstacles=bad)  # type: ignore[arg-type]


def test_scenario_accepts_numbers() -> None:
    s = Scenario(start=[1, 2], target=np.array([30.0, 0.0]), obstacles=[[10, 0]])
    assert s.start == (1.0, 2.0) and s.obstacles == ((10.0, 0.0),)
    assert Scenario(start=(0, 0), target=(9, 0), obstacles=[]).obstacles == ()


@pytest.mark.parametrize("bad", BAD_POINTS, ids=repr)
def test_zone_functions_reject_non_points(bad: object) -> None:
    g = paper.GEOMETRY
    with pytest.raises(ParameterError):
        zone_of(bad, (6.0, 0.0), (18.0, 0.0), g)  # type: ignore[arg-type]
    with pytest.raises(ParameterError):
        zone_of((0.0, 0.0), bad, (18.0, 0.0), g)  # type: ignore[arg-type]
    if bad != (1.0, 2.0, 3.0):  # (3,) is not a point list either, but zones says so itself
        with pytest.raises(ParameterError):
            zones([bad], (6.0, 0.0), (18.0, 0.0), g)
    with pytest.raises(ParameterError):
        zones_multi([(0.0, 0.0)], [bad], (18.0, 0.0), g)


@pytest.mark.parametrize("bad", [1e308, 5e-324, 1e-5, 1e5, 2e4])
@pytest.mark.parametrize("field", ["k_eta", "k_zeta", "k_d", "k_g"])
def test_gains_outside_the_supported_range(field: str, bad: float) -> None:
    kw = dict(k_eta=1.0, k_zeta=1.0, k_d=1.0, k_g=1.0)
    kw[field] = bad
    with pytest.raises(ParameterError, match=rf"{field} = .*supported range \[0.0001, 10000\]"):
        Gains(**kw)


def _mp_eigs(s: float, k_d: float) -> list[complex]:
    """Roots of lambda^2 + k_d lambda + s (the block of Eq. 17), 50 digits."""
    mpmath.mp.dps = 50
    r = mpmath.polyroots([1, mpmath.mpf(k_d), mpmath.mpf(s)], maxsteps=200, extraprec=200)
    return [complex(z) for z in r]


def test_modes_hurwitz_over_the_whole_supported_range() -> None:
    lo, hi = GAIN_RANGE
    for k_eta, k_zeta, k_d, k_g in itertools.product([lo, 1.0, hi], repeat=4):
        g = Gains(k_eta, k_zeta, k_d, k_g)
        As = mode_matrices(g)
        flags = [is_hurwitz(As[m]) for m in sorted(As)]
        assert flags == [True, True, True, False], (g, flags)
        for m, s in ((1, k_eta), (2, k_g), (4, -k_zeta)):
            got = sorted(np.linalg.eigvals(As[list(sorted(As))[m - 1]]), key=lambda z: z.real)
            ref = sorted(_mp_eigs(s, k_d), key=lambda z: z.real)
            # LAPACK's error is ~eps ||A|| <= 2.3e-12; the slowest eigenvalue in the range is
            # -1e-8, so every eigenvalue, the one that decides Hurwitz included, is right to
            # 1e-3 relative (sign certain with a margin of ~4000)
            for want in ref:
                assert min(abs(z - want) for z in got) <= 1e-3 * abs(want), (g, m, want)


def test_start_just_inside_r_m_names_enough_digits() -> None:
    # one ulp inside (8.9e-16 m) used to print "3 m from obstacle ... inside r_m = 3 m"
    sc = Scenario(start=(math.nextafter(7.0, 8.0), 0.0), target=(30.0, 0.0),
                  obstacles=((10.0, 0.0),))
    d = math.hypot(sc.start[0] - 10.0, 0.0)
    assert d < 3.0
    with pytest.raises(ParameterError) as exc:
        check_scenario(sc, paper.GEOMETRY)
    msg = str(exc.value)
    assert repr(d) in msg and "r_m = 3.0 m" in msg
    assert float(msg.split(" m from obstacle")[0].split()[-1]) < 3.0


@pytest.mark.parametrize("field", ["r_m", "r_d", "goal_offset"])
@pytest.mark.parametrize("bad", [1e308, 1e6, 1e-4])
def test_radii_outside_the_supported_range(field: str, bad: float) -> None:
    kw = dict(r_m=3.0, r_d=8.0, goal_offset=4.5)
    kw[field] = bad
    with pytest.raises(ParameterError, match=rf"{field} = .*supported range"):
        Geometry(**kw)
