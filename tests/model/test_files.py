"""Issue 21, item 3: scenario and search-space files are read strictly.

Each case was a raw traceback or silently ignored before: a number of more than 4300
digits (ValueError), deep nesting (RecursionError), an unknown key (``"horizon": 1e9``
changed nothing and said nothing), ``start_velocity`` 1e300 (numpy warnings, then "a
non-finite state").
"""

from __future__ import annotations

import json
import math

import pytest

from mapof_hybrid.cli import main
from mapof_hybrid.cli._common import read_scenario
from mapof_hybrid.errors import ParameterError
from mapof_hybrid.model import paper
from mapof_hybrid.model.files import MAX_DEPTH, SCENARIO_KEYS, load_json, scenario_from_dict
from mapof_hybrid.model.params import START_SPEED_MAX, Scenario
from mapof_hybrid.safety.evaluate import scenario_record
from mapof_hybrid.safety.space import load_space, space_from_dict

S1 = {"start": [-5.0, 2.0], "target": [18.0, -1.0], "obstacles": [[6.0, 0.0]]}
SPACE = {"start": [[-6, -4], [1, 3]], "target": [18, -1], "obstacles": [[6, 0]]}


def _file(tmp_path, text: str, name: str = "f.json"):  # type: ignore[no-untyped-def]
    f = tmp_path / name
    f.write_text(text)
    return f


BAD_TEXTS = {
    "int_5000_digits": ('{"start": [' + "1" * 5000 + ', 0], "target": [30, 0]}',
                        "5000 characters"),
    "float_5000_digits": ('{"start": [0.' + "1" * 5000 + ', 0], "target": [30, 0]}',
                          "5002 characters"),
    "nan": ('{"start": [NaN, 0], "target": [30, 0]}', "NaN is not a JSON number"),
    "infinity": ('{"start": [-Infinity, 0], "target": [30, 0]}', "-Infinity is not"),
    "deep_100000": ('{"start": ' + "[" * 100000 + "]" * 100000 + ', "target": [30, 0]}',
                    "nested deeper than"),
    "deep_40": ('{"start": ' + "[" * 40 + "]" * 40 + ', "target": [30, 0]}',
                "nested deeper than"),
}


@pytest.mark.parametrize("case", sorted(BAD_TEXTS))
def test_malformed_numbers_and_nesting(case, tmp_path, capsys) -> None:
    text, msg = BAD_TEXTS[case]
    f = _file(tmp_path, text)
    with pytest.raises(ParameterError, match=msg) as e:
        read_scenario(f)
    assert str(f) in str(e.value) and "scenario file" in str(e.value)
    with pytest.raises(ParameterError, match=msg):
        load_space(f)
    assert main(["simulate", "--scenario", str(f)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_unknown_keys_are_named_with_the_allowed_ones(tmp_path, capsys) -> None:
    f = _file(tmp_path, json.dumps({**S1, "horizon": 1e9}))
    with pytest.raises(ParameterError, match=r"unknown key\(s\) \['horizon'\]; allowed: "
                       r"start, target, obstacles, start_velocity, name .*--horizon"):
        read_scenario(f)
    assert main(["simulate", "--scenario", str(f)]) == 2
    assert "horizon" in capsys.readouterr().err
    for extra in ({"obstacle": [[6, 0]]}, {"gains": {}}, {"scenario": S1}):
        with pytest.raises(ParameterError, match="unknown key"):
            scenario_from_dict({**S1, **extra})
    with pytest.raises(ParameterError, match=r"missing key\(s\) \['target'\]"):
        scenario_from_dict({"start": [0, 0]})
    with pytest.raises(ParameterError, match="must be a JSON object"):
        scenario_from_dict([1, 2])
    with pytest.raises(ParameterError, match="name must be a string"):
        scenario_from_dict({**S1, "name": 3})


def test_files_the_package_writes_read_back(tmp_path) -> None:
    sc = Scenario(start=(-4.740403244765578, 0.9122261131619078), target=(40.0, 2.0),
                  obstacles=[(10.0, 0.0)], start_velocity=(0.25, -1.5), name="ce")
    rec = scenario_record(sc)
    assert set(rec) == set(SCENARIO_KEYS)
    assert read_scenario(_file(tmp_path, json.dumps(rec))) == sc


def test_start_velocity_range(tmp_path, capsys) -> None:
    ok = Scenario(start=(0, 0), target=(30, 0), obstacles=[], start_velocity=(START_SPEED_MAX, 0))
    assert ok.start_velocity == (1e5, 0.0)
    for v in [(1e300, 0.0), (0.8e5, 0.8e5), (-1e6, 0.0)]:
        with pytest.raises(ParameterError, match=r"start_velocity .* outside the supported "
                           r"range \[0, 100000\] m/s"):
            Scenario(start=(0, 0), target=(30, 0), obstacles=[], start_velocity=v)
    f = _file(tmp_path, json.dumps({**S1, "start_velocity": [1e300, 0]}))
    assert main(["simulate", "--scenario", str(f)]) == 2
    err = capsys.readouterr().err
    assert "start_velocity" in err and len(err.strip().splitlines()) == 1
    with pytest.raises(ParameterError, match="start_velocity box .* outside"):
        space_from_dict({**SPACE, "start_velocity": [[0, 1e300], [0, 0]]})


def test_start_velocity_counts_in_the_resolution_check() -> None:
    # an excursion |v0| / sqrt(k) of 1e7 m puts the scene out of tol_pos = 1e-9 m's reach
    from mapof_hybrid.model.params import Gains
    from mapof_hybrid.sim.exact import simulate

    sc = Scenario(start=(0, 0), target=(30, 0), obstacles=[], start_velocity=(1e3, 0))
    slow = Gains(1e-4, 1.0, 1.0, 1e-4)
    with pytest.raises(ParameterError, match="resolved only to"):
        simulate(sc, slow, paper.GEOMETRY, paper.DWELL, tol_pos=1e-9, horizon=1.0)


def test_search_space_counts() -> None:
    for n in ([1, math.inf], [1.5, 1], [True, 1], ["1", 1]):
        with pytest.raises(ParameterError, match="n_obstacles"):
            space_from_dict({**SPACE, "n_obstacles": n})
    assert space_from_dict({**SPACE, "n_obstacles": [1.0, 1]}).n_obstacles == (1, 1)


def test_depth_limit_allows_real_files(tmp_path) -> None:
    f = _file(tmp_path, json.dumps(SPACE))
    assert load_space(f).name == "space"
    nested: object = 0
    for _ in range(MAX_DEPTH):
        nested = [nested]
    assert load_json(_file(tmp_path, json.dumps(nested), "d.json"), "x") == nested
