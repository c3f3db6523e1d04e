"""`mapof-hybrid safety certify`: region sources, JSON keys, figure, resume, bad input."""

from __future__ import annotations

import json

import pytest

from mapof_hybrid import paper
from mapof_hybrid.cli import build_parser, main
from mapof_hybrid.sim.clearance import trajectory_clearance
from mapof_hybrid.sim.exact import simulate

KEYS = {"verdict", "clearance_lower_bound", "counterexample", "boxes", "t_claim",
        "area_fractions", "leaves"}
LEAF_KEYS = {"lo", "hi", "label", "clearance_lower_bound", "clearance_upper_bound"}


def _scenario_file(tmp_path, sc):
    p = tmp_path / "s.json"
    p.write_text(json.dumps({"start": list(sc.start), "target": list(sc.target),
                             "obstacles": [list(o) for o in sc.obstacles], "name": sc.name}))
    return str(p)


def test_json_keys_plot_and_resume(tmp_path, capsys):
    f = _scenario_file(tmp_path, paper.SCENARIO_1)
    out, png, store = tmp_path / "m.json", tmp_path / "m.png", tmp_path / "m.jsonl"
    argv = ["safety", "certify", "--scenario", f, "--start-box", "-5.01", "-4.99", "1.99",
            "2.01", "--method", "tube", "--json", str(out), "--plot", str(png), "--out",
            str(store), "--quiet"]
    assert main(argv) == 0
    data = json.loads(out.read_text())
    assert set(data) >= KEYS
    assert all(set(lf) >= LEAF_KEYS for lf in data["leaves"])
    assert set(data["area_fractions"]) == {"safe", "unsafe", "mixed", "unknown"}
    assert data["verdict"] == "proved" and data["t_claim"] is None  # inf: the whole run
    assert sum(data["area_fractions"].values()) == pytest.approx(1.0, abs=1e-12)
    assert all(len(lf["lo"]) == 4 and lf["label"] == "safe" for lf in data["leaves"])
    assert png.stat().st_size > 0
    assert "verdict proved" in capsys.readouterr().out
    n = len(store.read_text().splitlines())
    assert main(argv) == 0  # resumed from the store: the same map, no new lines
    assert json.loads(out.read_text()) == data
    assert len(store.read_text().splitlines()) == n


def test_preset_with_a_narrower_region_finds_the_paper_start_violation(tmp_path):
    # (-5, 0) is one of the paper's Scenario 2 starts; it passes 0.0429 m from obstacle 1
    out = tmp_path / "m.json"
    assert main(["safety", "certify", "--preset", "scenario2", "--start-box", "-5.001",
                 "-4.999", "-0.001", "0.001", "--method", "tube", "--max-boxes", "1",
                 "--json", str(out), "--quiet"]) == 0
    data = json.loads(out.read_text())
    assert data["verdict"] == "violated"
    ce = data["counterexample"]
    assert ce["target"] == list(paper.SCENARIO_2.target)
    sc = paper.SCENARIO_2.with_start(ce["start"])
    assert trajectory_clearance(simulate(sc, paper.GAINS, paper.GEOMETRY, paper.DWELL)
                                ).distance == pytest.approx(data["sampled_min"], abs=1e-12)
    assert data["sampled_min"] < 0.05


def test_space_file_with_velocity_box(tmp_path):
    sp = tmp_path / "space.json"
    sp.write_text(json.dumps({"start": [[-5.005, -4.995], [1.995, 2.005]],
                              "start_velocity": [[0.0, 0.001], [0.0, 0.0]],
                              "target": [18, -1], "obstacles": [[6, 0]]}))
    out = tmp_path / "m.json"
    assert main(["safety", "certify", "--space", str(sp), "--method", "tube", "--json",
                 str(out), "--quiet", "--T-D1", "1.6", "--T-D2", "6.25", "--k-eta", "3.77"]) == 0
    data = json.loads(out.read_text())
    assert data["region"] == {"lo": [-5.005, 1.995, 0.0, 0.0], "hi": [-4.995, 2.005, 0.001, 0.0]}
    assert data["verdict"] in ("proved", "unknown")


def test_negative_numbers_after_start_box_parse():
    args = build_parser().parse_args(["safety", "certify", "--preset", "scenario2",
                                      "--start-box", "-1e6", "1e6", "-1e6", "-1.5E-3"])
    assert args.start_box == [-1e6, 1e6, -1e6, -1.5e-3]


@pytest.mark.parametrize("extra, match", [
    ([], "give the region"),
    (["--scenario", "S"], "needs --start-box"),
    (["--scenario", "S", "--start-box", "1", "0", "0", "1"], "start_box"),
    (["--preset", "scenario2", "--velocity-box", "0", "0", "nan", "0"], "velocity_box"),
    (["--space", "LAYOUT"], "varies the target or the obstacles"),
    (["--preset", "scenario2", "--radius", "-1"], "radius"),
    (["--preset", "scenario2", "--T-D1", "-1"], "T_D1"),
    (["--preset", "scenario2", "--min-width", "0"], "min_width"),
    (["--preset", "scenario2", "--rules", "nope"], "rules"),
    (["--preset", "scenario2", "--scenario", "S", "--start-box", "0", "1", "0", "1"],
     "not allowed with"),
])
def test_bad_input_is_one_line_exit_2(tmp_path, capsys, extra, match):
    f = _scenario_file(tmp_path, paper.SCENARIO_1)
    lay = tmp_path / "layout.json"
    lay.write_text(json.dumps({"start": [[-7, -3], [-7, 9]], "target": [[38, 42], [0, 4]],
                               "obstacles": [[6, 0]]}))
    argv = [{"S": f, "LAYOUT": str(lay)}.get(a, a) for a in extra]
    assert main(["safety", "certify", *argv, "--method", "tube", "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert match in err and len(err.splitlines()) == 1


