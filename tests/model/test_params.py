"""Parameter validation: every ParameterError path, with its message."""

import math

import numpy as np
import pytest

from mapof_hybrid import (
    DwellTimes,
    Gains,
    Geometry,
    MapofError,
    ParameterError,
    Scenario,
    check_scenario,
    paper,
)


def test_parameter_error_is_value_error_and_mapof_error():
    assert issubclass(ParameterError, ValueError)
    assert issubclass(ParameterError, MapofError)


def test_paper_values_are_the_printed_ones():
    # Section V, typed from the paper
    assert (paper.GAINS.k_eta, paper.GAINS.k_zeta, paper.GAINS.k_d, paper.GAINS.k_g) == (
        3.77, 20.0, 4.37, 1.90)
    assert (paper.GEOMETRY.r_m, paper.GEOMETRY.r_d, paper.GEOMETRY.goal_offset) == (3.0, 8.0, 4.5)
    assert (paper.DWELL.T_D1, paper.DWELL.T_D2) == (1.60, 6.25)
    assert paper.SCENARIO_1.obstacles == ((6.0, 0.0),)
    assert paper.SCENARIO_1.target == (18.0, -1.0) and paper.SCENARIO_1.start == (-5.0, 2.0)
    assert paper.SCENARIO_2.obstacles == ((6.0, 0.0), (18.5, 3.5), (30.0, -1.0))
    assert paper.SCENARIO_2.target == (40.0, 2.0)
    assert len(paper.SCENARIO_2_STARTS) == 8
    # "on the left side of the obstacles"
    leftmost = min(o[0] for o in paper.SCENARIO_2.obstacles)
    assert all(x < leftmost for x, _ in paper.SCENARIO_2_STARTS)


def test_paper_scenarios_satisfy_section_ii():
    check_scenario(paper.SCENARIO_1, paper.GEOMETRY)
    for s in paper.SCENARIO_2_STARTS:
        check_scenario(paper.SCENARIO_2.with_start(s), paper.GEOMETRY)


@pytest.mark.parametrize("field", ["k_eta", "k_zeta", "k_d", "k_g"])
@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf, "x"])
def test_gains_rejects(field, bad):
    kw = dict(k_eta=1.0, k_zeta=1.0, k_d=1.0, k_g=1.0)
    kw[field] = bad
    with pytest.raises(ParameterError, match=field):
        Gains(**kw)


def test_gains_are_frozen():
    g = Gains(1, 2, 3, 4)
    with pytest.raises(AttributeError):
        g.k_d = 5.0  # type: ignore[misc]


@pytest.mark.parametrize(
    "kw, msg",
    [
        (dict(r_m=0.0, r_d=8.0, goal_offset=4.5), "r_m must be > 0"),
        (dict(r_m=3.0, r_d=math.inf, goal_offset=4.5), "r_d must be finite"),
        (dict(r_m=3.0, r_d=3.0, goal_offset=4.5), "r_d must be greater than r_m"),
        (dict(r_m=3.0, r_d=2.0, goal_offset=4.5), "r_d must be greater than r_m"),
        (dict(r_m=3.0, r_d=8.0, goal_offset=3.0), "goal_offset must be greater than r_m"),
        (dict(r_m=3.0, r_d=8.0, goal_offset=-1.0), "goal_offset must be > 0"),
    ],
)
def test_geometry_rejects(kw, msg):
    with pytest.raises(ParameterError, match=msg):
        Geometry(**kw)


@pytest.mark.parametrize(
    "kw, msg",
    [
        (dict(T_D1=-1.0, T_D2=1.0), "T_D1 must be >= 0"),
        (dict(T_D1=1.0, T_D2=math.nan), "T_D2 must be finite"),
        (dict(T_D1=2.0, T_D2=1.0), "T_D2 must be >= T_D1"),
    ],
)
def test_dwell_rejects(kw, msg):
    with pytest.raises(ParameterError, match=msg):
        DwellTimes(**kw)


@pytest.mark.parametrize(
    "kw, msg",
    [
        (dict(start=(0.0,), target=(1, 1), obstacles=()), r"start must be a point of shape \(2,\)"),
        (dict(start=(0, math.nan), target=(1, 1), obstacles=()), "start must be finite"),
        (dict(start=(0, 0), target=(1, 1, 1), obstacles=()), "target must be a point"),
        (dict(start=(0, 0), target=(1, 1), obstacles=((1, 2, 3),)), r"obstacles must have shape"),
        (dict(start=(0, 0), target=(1, 1), obstacles=((1, math.inf),)), "obstacles must be finite"),
        (dict(start=(0, 0), target=(1, 1), obstacles=(), start_velocity=(1,)), "start_velocity"),
    ],
)
def test_scenario_rejects(kw, msg):
    with pytest.raises(ParameterError, match=msg):
        Scenario(**kw)


def test_scenario_empty_obstacles_and_arrays():
    s = Scenario(start=[0, 0], target=np.array([3.0, 4.0]), obstacles=[])
    assert s.zetas.shape == (0, 2)
    assert s.eta.tolist() == [3.0, 4.0]
    check_scenario(s, paper.GEOMETRY)


def test_check_scenario_target_in_detection_radius():
    s = Scenario(start=(-10, 0), target=(5, 0), obstacles=((0, 0),))
    with pytest.raises(ParameterError, match=r"\|\|eta - zeta\|\| >= r_d"):
        check_scenario(s, paper.GEOMETRY)


def test_check_scenario_start_in_security_radius():
    s = Scenario(start=(1, 1), target=(20, 0), obstacles=((0, 0),))
    with pytest.raises(ParameterError, match="inside the security radius"):
        check_scenario(s, paper.GEOMETRY)


def test_check_scenario_close_obstacles_error_or_opt_in():
    s = Scenario(start=(-20, 0), target=(30, 0), obstacles=((0, 0), (5, 0)))
    with pytest.raises(ParameterError, match="allow_close_obstacles"):
        check_scenario(s, paper.GEOMETRY)
    check_scenario(s, paper.GEOMETRY, allow_close_obstacles=True)
