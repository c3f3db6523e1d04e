"""`mapof-hybrid safety limits | certify` and `simulate --scenario FILE.json`."""

import json

import pytest

from mapof_hybrid import paper
from mapof_hybrid.cli import main
from mapof_hybrid.cli.safety_cmds import SUBCOMMANDS
from mapof_hybrid.safety.limits import safety_limits


def _scenario_file(tmp_path, sc, name="s.json"):
    p = tmp_path / name
    p.write_text(json.dumps({"start": list(sc.start), "target": list(sc.target),
                             "obstacles": [list(o) for o in sc.obstacles], "name": sc.name}))
    return str(p)


def test_limits_json_keys_and_values(tmp_path, capsys):
    out = tmp_path / "lim.json"
    assert main(["safety", "limits", "--gains", "paper", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert set(data) == {"critical_entry_speed", "stable_manifold_speed",
                         "mode1_peak_speed_ratio", "head_on_safe_distance"}
    assert data == pytest.approx(safety_limits(paper.GAINS, paper.GEOMETRY, 0.05).as_dict())
    assert "head-on safe start distance" in capsys.readouterr().out


def test_limits_radius_and_gains(tmp_path):
    out = tmp_path / "lim.json"
    assert main(["safety", "limits", "--k-d", "6", "--radius", "0.5", "--json", str(out)]) == 0
    g = paper.GAINS.__class__(k_eta=3.77, k_zeta=20.0, k_d=6.0, k_g=1.9)
    assert json.loads(out.read_text()) == pytest.approx(
        safety_limits(g, paper.GEOMETRY, 0.5).as_dict())


def test_certify_proved_json_and_plot(tmp_path, capsys):
    f = _scenario_file(tmp_path, paper.SCENARIO_1)
    out, png = tmp_path / "c.json", tmp_path / "c.png"
    assert main(["safety", "certify", "--scenario", f, "--start-box", "-5.005", "-4.995",
                 "1.995", "2.005", "--method", "tube", "--json", str(out), "--plot", str(png),
                 "--quiet"]) == 0
    data = json.loads(out.read_text())
    assert set(data) >= {"verdict", "clearance_lower_bound", "counterexample", "boxes"}
    assert data["verdict"] == "proved" and data["counterexample"] is None
    assert 3.0 < data["clearance_lower_bound"] < 3.111
    assert png.stat().st_size > 0
    assert "verdict proved" in capsys.readouterr().out


def test_certify_counterexample_replays_with_simulate(tmp_path, capsys):
    f = _scenario_file(tmp_path, paper.SCENARIO_2)
    out = tmp_path / "c.json"
    assert main(["safety", "certify", "--scenario", f, "--start-box", "-5.05", "-4.95",
                 "-0.05", "0.05", "--method", "tube", "--max-boxes", "2", "--json", str(out),
                 "--quiet"]) == 0
    data = json.loads(out.read_text())
    assert data["verdict"] == "violated"
    ce = tmp_path / "ce.json"
    ce.write_text(json.dumps(data["counterexample"]))
    rec = tmp_path / "run.json"
    capsys.readouterr()
    assert main(["simulate", "--scenario", str(ce), "--json", str(rec)]) == 0
    run = json.loads(rec.read_text())
    assert min(run["min_distance"]) == pytest.approx(data["sampled_min"], abs=1e-12)
    assert min(run["min_distance"]) < 0.05


def test_simulate_runs_the_prompt_rule(tmp_path, capsys):
    # the remedy's runs replay from the shell: Scenario 2 from (-5, 2) passes 2.60 m from
    # the obstacles under prompt, 0.97 m under corollary (independent: the API's runs)
    from mapof_hybrid.sim import simulate

    sc = paper.SCENARIO_2.with_start((-5.0, 2.0))
    f = _scenario_file(tmp_path, sc)
    seen = []
    for rules in ("prompt", "corollary"):
        rec = tmp_path / f"{rules}.json"
        assert main(["simulate", "--scenario", f, "--rules", rules, "--json", str(rec)]) == 0
        run = json.loads(rec.read_text())
        tr = simulate(sc, paper.GAINS, paper.GEOMETRY, paper.DWELL, rules=rules)
        assert min(run["min_distance"]) == pytest.approx(
            min(d for d, _ in tr.min_distance), abs=1e-12)
        seen.append(min(run["min_distance"]))
    assert seen[0] > seen[1] + 1.0  # the rule was read


def test_errors_are_one_line(tmp_path, capsys):
    f = _scenario_file(tmp_path, paper.SCENARIO_1)
    assert main(["safety", "certify", "--scenario", f, "--start-box", "1", "0", "0", "1"]) == 2
    assert "start_box" in capsys.readouterr().err
    assert main(["safety", "limits", "--radius", "5"]) == 2
    assert main(["safety"]) == 2
    assert main(["simulate"]) == 2
    assert main(["simulate", "--scenario", str(tmp_path / "missing.json")]) == 2


def test_one_line_per_subcommand():
    assert set(SUBCOMMANDS) >= {"limits", "certify"}


def test_certify_says_when_the_box_budget_ran_out(capsys):
    assert main(["safety", "certify", "--preset", "scenario2", "--rules", "prompt",
                 "--max-boxes", "3", "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "verdict unknown" in out
    assert "the budget of 3 boxes ran out" in out and "--max-boxes" in out
