"""``safety falsify``: JSON keys, the saved scenario replays, errors are one line."""

import argparse
import json

import pytest

from mapof_hybrid import paper
from mapof_hybrid.cli import main
from mapof_hybrid.cli._common import read_scenario
from mapof_hybrid.cli.safety_falsify import _add_falsify, _cmd_falsify
from mapof_hybrid.errors import MapofError
from mapof_hybrid.sim.clearance import trajectory_clearance
from mapof_hybrid.sim.exact import simulate


def _run(argv):
    p = argparse.ArgumentParser()
    _add_falsify(p.add_subparsers(dest="sub"))
    return _cmd_falsify(p.parse_args(["falsify", *argv]))


def test_registered_in_the_safety_group(tmp_path, capsys):
    ce = tmp_path / "ce.json"
    assert main(["safety", "falsify", "--budget", "2", "--quiet", "--save", str(ce)]) == 0
    assert ce.exists()
    # bad input: a one-line error and exit code 2, never a traceback
    assert main(["safety", "falsify", "--space", str(tmp_path / "none.json")]) == 2
    assert main(["safety", "falsify", "--budget", "0"]) == 2
    err = capsys.readouterr().err
    assert "does not exist" in err and "Traceback" not in err


def test_json_and_save_replay(tmp_path, capsys):
    js, ce = tmp_path / "r.json", tmp_path / "ce.json"
    assert _run(["--budget", "3", "--seed", "2", "--quiet", "--json", str(js),
                 "--save", str(ce)]) == 0
    out = capsys.readouterr().out
    assert "best clearance" in out and "m from obstacle" in out
    d = json.loads(js.read_text())
    assert {"best", "evaluations", "first_violation", "radius", "history"} <= set(d)
    assert {"clearance", "scenario"} <= set(d["best"])
    assert d["evaluations"] == 3 and d["radius"] == 0.05
    assert len(d["history"]["robustness"]) == 3
    sc = read_scenario(str(ce))
    tr = simulate(sc, paper.GAINS, paper.GEOMETRY, paper.DWELL)
    assert abs(trajectory_clearance(tr).distance - d["best"]["clearance"]) <= 1e-9
    assert json.loads(ce.read_text()) == d["best"]["scenario"]


def test_space_file_and_plot(tmp_path):
    sp = tmp_path / "space.json"
    sp.write_text(json.dumps({"start": [[-5.5, -4.5], [-0.5, 0.5]], "target": [40, 2],
                              "obstacles": [[6, 0], [18.5, 3.5], [30, -1]]}))
    png = tmp_path / "f.png"
    assert _run(["--space", str(sp), "--budget", "2", "--quiet", "--plot", str(png)]) == 0
    assert png.stat().st_size > 10_000


def test_errors(tmp_path):
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(MapofError, match="cannot read"):
        _run(["--space", str(tmp_path / "bad.json"), "--quiet"])
    with pytest.raises(MapofError, match="unknown preset"):
        _run(["--preset", "nowhere", "--quiet"])
    sp = tmp_path / "inside.json"
    sp.write_text(json.dumps({"start": [[5, 7], [-1, 1]], "target": [40, 2],
                              "obstacles": [[6, 0]]}))
    with pytest.raises(MapofError, match="no feasible sample"):
        _run(["--space", str(sp), "--budget", "1", "--quiet"])
