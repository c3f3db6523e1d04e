"""The controller campaign and its CLI: same seed -> same JSON (timing left out), the
JSON keys of issue 14, layouts from validate.campaigns.random_scenario, input errors."""

import json

import numpy as np
import pytest

from mapof_hybrid.cli import main
from mapof_hybrid.errors import ParameterError
from mapof_hybrid.model import paper
from mapof_hybrid.studies.controllers import (
    compare_controllers,
    controller_task,
    noise_study,
    random_layouts,
)
from mapof_hybrid.validate.campaigns import random_scenario

KEYS = {"collision_rate", "clearance_p5", "clearance_min", "reached_rate",
        "time_to_target_median", "path_length_median", "deadlock_rate", "switches_per_s",
        "step_cost_us"}


def test_layouts_are_the_campaign_generator():
    rng = np.random.default_rng(7)
    ref = [random_scenario(rng, paper.GEOMETRY) for _ in range(3)]
    assert [s.obstacles for s in random_layouts(3, 7)] == [s.obstacles for s in ref]


def test_same_seed_same_json_and_keys():
    a = compare_controllers(2, 3, controllers=["mapof", "apf", "cbf"], timing=False)
    b = compare_controllers(2, 3, controllers=["mapof", "apf", "cbf"], timing=False)
    ja, jb = json.dumps(a.as_dict(include_runs=True)), json.dumps(b.as_dict(include_runs=True))
    assert ja == jb
    d = a.as_dict()
    assert {"runs", "seed", "noise", "controllers"} <= set(d)
    for name in ("mapof", "apf", "cbf"):
        assert KEYS <= set(d["controllers"][name])
        assert d["controllers"][name]["step_cost_us"] is None
    # the summary is computed from the per-run metrics
    m = a.metrics["apf"]
    assert d["controllers"]["apf"]["clearance_min"] == min(x.clearance for x in m)


def test_noise_uses_the_same_stream_for_every_controller_and_is_reproducible():
    t = {"key": "0:apf", "controller": "apf", "noise": 0.1, "noise_seed": 11, "rate": 100.0,
         "horizon": 5.0, "mu": 0.05,
         "scenario": {"start": [-5.0, 2.0], "target": [18.0, -1.0], "obstacles": [[6.0, 0.0]],
                      "name": "s1"}}
    assert controller_task(t) == controller_task(dict(t))
    s = noise_study([0.0, 0.2], runs=1, seed=0, controllers=["apf", "mapof-nodwell"],
                    horizon=10.0)
    assert len(s.rows) == 4 and s.curve("apf", "collision_rate")[0] == [0.0, 0.2]


def test_bad_input():
    with pytest.raises(ParameterError, match="runs"):
        compare_controllers(0, 0)
    with pytest.raises(ParameterError, match="unknown controller"):
        compare_controllers(1, 0, controllers=["pid"], timing=False)
    with pytest.raises(ParameterError, match="mapof-zoh"):
        compare_controllers(1, 0, noise=0.1, controllers=["mapof"], timing=False)
    with pytest.raises(ParameterError, match="noise"):
        compare_controllers(1, 0, noise=-1.0, timing=False)
    with pytest.raises(ParameterError, match="levels"):
        noise_study([], runs=1)


def test_cli_compare_controllers(tmp_path, capsys):
    out = tmp_path / "c.json"
    rc = main(["compare-controllers", "--runs", "2", "--seed", "1", "--controllers",
               "mapof,apf", "--no-timing", "--quiet", "--json", str(out)])
    assert rc == 0
    text = capsys.readouterr().out
    assert "mapof" in text and "apf" in text and "collide" in text
    d = json.loads(out.read_text())
    assert d["runs"] == 2 and d["seed"] == 1 and set(d["controllers"]) == {"mapof", "apf"}
    assert main(["compare-controllers", "--runs", "1", "--controllers", "pid", "--quiet"]) == 2
    assert main(["compare-controllers", "--runs", "1", "--noise-levels", "a,b",
                 "--quiet", "--no-timing", "--controllers", "apf"]) == 2


def test_workers_give_the_same_metrics():
    a = compare_controllers(2, 5, controllers=["apf", "cbf"], timing=False, horizon=15.0)
    b = compare_controllers(2, 5, controllers=["apf", "cbf"], timing=False, horizon=15.0,
                            workers=2)
    assert a.as_dict(include_runs=True) == b.as_dict(include_runs=True)


def test_continuous_sim_option():
    c = compare_controllers(1, 0, controllers=["mapof", "apf"], timing=False, sim="continuous",
                            horizon=15.0)
    assert c.metrics["apf"][0].method == "solve_ivp" and c.metrics["mapof"][0].method == "exact"
    z = compare_controllers(1, 0, controllers=["apf"], timing=False, horizon=15.0)
    # 100 Hz ZOH against solve_ivp: the held repulsion shifts the APF clearance by ~5 cm
    assert c.metrics["apf"][0].clearance == pytest.approx(z.metrics["apf"][0].clearance, abs=0.1)
    with pytest.raises(ParameterError, match="continuous"):
        compare_controllers(1, 0, controllers=["mapof-zoh"], timing=False, sim="continuous")
