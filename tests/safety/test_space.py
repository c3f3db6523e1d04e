"""Search spaces: decoding, the JSON schema, feasibility per Section II."""

import json

import numpy as np
import pytest

from mapof_hybrid import paper
from mapof_hybrid.errors import ParameterError
from mapof_hybrid.safety.space import (
    Box,
    SearchSpace,
    load_space,
    preset_space,
    space_from_dict,
)


def test_scenario2_preset_spans_the_start_line():
    sp = preset_space("scenario2")
    assert sp.free_names == ("start x", "start y")
    lo, hi = sp.decode([0.0, 0.0]), sp.decode([1.0, 1.0])
    xs = [s[0] for s in paper.SCENARIO_2_STARTS]
    ys = [s[1] for s in paper.SCENARIO_2_STARTS]
    # every one of our Section V-B starts lies inside the box
    assert lo.start[0] < min(xs) and hi.start[0] > max(xs)
    assert lo.start[1] < min(ys) and hi.start[1] > max(ys)
    assert lo.target == paper.SCENARIO_2.target
    assert lo.obstacles == paper.SCENARIO_2.obstacles
    assert lo.start_velocity == (0.0, 0.0)


def test_decode_is_affine_in_each_free_coordinate():
    sp = SearchSpace(start=Box((-2.0, 2.0), (1.0, 1.0)), target=Box.point((40.0, 0.0)),
                     obstacles=(Box((5.0, 7.0), (0.0, 0.0)),),
                     start_velocity=Box((0.0, 1.0), (-1.0, 1.0)))
    assert sp.free_names == ("start x", "start_velocity x", "start_velocity y", "obstacle 0 x")
    s = sp.decode([0.25, 0.5, 0.75, 1.0])
    assert s.start == (-1.0, 1.0)
    assert s.start_velocity == (0.5, 0.5)
    assert s.obstacles == ((7.0, 0.0),)
    with pytest.raises(ParameterError, match="length 4"):
        sp.decode([0.5, 0.5])


def test_number_of_obstacles_is_a_coordinate():
    sp = preset_space("scenario2-layouts")
    assert sp.free_names[-1] == "n_obstacles"
    u = np.full(sp.dim, 0.5)
    u[-1] = 0.0
    assert len(sp.decode(u).obstacles) == 1
    u[-1] = 1.0
    assert len(sp.decode(u).obstacles) == 3
    u[-1] = 0.5
    assert len(sp.decode(u).obstacles) == 2


def test_feasibility_follows_section_ii():
    sp = preset_space("scenario2")
    s = sp.decode([0.5, 0.5])
    assert sp.feasible(s, paper.GEOMETRY) is None
    # start 1 m from obstacle (6, 0): inside r_m = 3 m
    bad = s.with_start((6.0, 1.0))
    assert "security radius" in sp.feasible(bad, paper.GEOMETRY)


def test_json_round_trip(tmp_path):
    sp = preset_space("scenario2-layouts")
    f = tmp_path / "space.json"
    f.write_text(json.dumps(sp.as_json()))
    assert load_space(f) == sp


def test_json_points_and_numbers():
    sp = space_from_dict({"start": [[-1, 1], 2.0], "target": [40, 0],
                          "obstacles": [[6, 0], [[17, 19], 3]]})
    assert sp.free_names == ("start x", "obstacle 1 x")
    assert sp.n_obstacles == (2, 2)


@pytest.mark.parametrize("raw, match", [
    ({"target": [0, 0]}, "needs key"),
    ({"start": [0, 0], "target": [0, 0], "speed": 3}, "unknown key"),
    ({"start": [[1, 0], [0, 0]], "target": [0, 0]}, "exceeds"),
    ({"start": [0, 0], "target": [0, "x"]}, "number or an interval"),
    ({"start": [0, 0, 0], "target": [0, 0]}, "point"),
    ({"start": [0, 0], "target": [0, 0], "obstacles": [[6, 0]], "n_obstacles": [0, 2]},
     "n_obstacles"),
    ([1, 2], "JSON object"),
])
def test_bad_space(raw, match):
    with pytest.raises(ParameterError, match=match):
        space_from_dict(raw)


def test_bad_files(tmp_path):
    with pytest.raises(ParameterError, match="cannot read"):
        load_space(tmp_path / "missing.json")
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(ParameterError, match="cannot read"):
        load_space(tmp_path / "bad.json")
    (tmp_path / "binary.json").write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(ParameterError, match="cannot read"):
        load_space(tmp_path / "binary.json")
    with pytest.raises(ParameterError, match="unknown preset"):
        preset_space("scenario3")
