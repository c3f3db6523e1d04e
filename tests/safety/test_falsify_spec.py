"""Falsifying STL requirements: the objective, the batch populations and the CLI.

Independent values: the clearance objective of the same search (``G (dist_obstacle >=
c)`` must give it to 1e-9 m), the replayed run's own switching events (the longest stay
in mode 4), the reference simulator loop (DE and CMA-ES on the batch simulator must find
the same best robustness).
"""

import json

import pytest

from mapof_hybrid import paper
from mapof_hybrid.cli import main
from mapof_hybrid.cli._common import read_scenario
from mapof_hybrid.errors import ParameterError
from mapof_hybrid.model.params import Mode
from mapof_hybrid.safety.falsify import falsify
from mapof_hybrid.safety.space import preset_space
from mapof_hybrid.sim.exact import simulate

S2 = preset_space("scenario2")


def test_clearance_formula_equals_the_builtin_objective():
    a = falsify(S2, optimizer="cmaes", budget=24, seed=2)
    b = falsify(S2, optimizer="cmaes", budget=24, seed=2, spec="G (dist_obstacle >= 0.05)")
    assert abs(a.best[0].robustness - b.best[0].robustness) <= 1e-9
    assert a.history == pytest.approx(b.history, abs=1e-9)


def test_a_general_formula_is_measured_on_the_trajectory():
    # the same formula written with a redundant conjunct is no longer the clearance
    # shortcut: it is measured by spec.robustness on each run, and must agree
    a = falsify(S2, optimizer="random", budget=8, seed=4)
    b = falsify(S2, optimizer="random", budget=8, seed=4,
                spec="G (dist_obstacle >= 0.05 and t >= -1000)")
    assert b.history == pytest.approx(a.history, abs=1e-9)


def test_mode4_time_counterexample_replays():
    r = falsify(S2, optimizer="cmaes", budget=30, seed=1, requirement="mode4_time")
    best = r.best[0]
    assert best.violated and best.outcome.spec_exact
    tr = simulate(best.scenario, paper.GAINS, paper.GEOMETRY, paper.DWELL)
    m4 = max(b - a for m, a, b in tr.mode_intervals() if m is Mode.REPULSION)
    assert m4 > paper.T_T and abs(best.robustness - (paper.T_T - m4)) <= 1e-12
    assert r.as_dict()["objective"]["requirement"] == "mode4_time"


@pytest.mark.parametrize("opt", ["de", "cmaes"])
def test_populations_on_the_batch_simulator_match_the_reference_loop(opt):
    calls = []

    def spy(*a, **k):
        from mapof_hybrid.sim.batch import simulate_batch

        calls.append(len(a[0]))
        return simulate_batch(*a, **k)

    fast = falsify(S2, optimizer=opt, budget=30, seed=3, backend=spy)
    ref = falsify(S2, optimizer=opt, budget=30, seed=3, backend="reference")
    assert len(calls) >= 2 and max(calls) > 1  # whole populations per call
    assert fast.best[0].robustness == pytest.approx(ref.best[0].robustness, abs=1e-12)
    assert fast.history == pytest.approx(ref.history, abs=1e-9)


def test_bad_objectives():
    with pytest.raises(ParameterError, match="not both"):
        falsify(S2, budget=2, spec="G x > 0", requirement="clearance")
    with pytest.raises(ParameterError, match="unknown requirement"):
        falsify(S2, budget=2, requirement="nope")
    with pytest.raises(ParameterError, match="STL"):
        falsify(S2, budget=2, spec="G (x >")


def test_cli_requirement_json_save_and_replay(tmp_path, capsys):
    js, ce = tmp_path / "r.json", tmp_path / "ce.json"
    assert main(["safety", "falsify", "--requirement", "mode4_time", "--optimizer", "cmaes",
                 "--budget", "20", "--seed", "1", "--quiet", "--json", str(js),
                 "--save", str(ce)]) == 0
    out = capsys.readouterr().out
    assert "requirement mode4_time" in out and "best robustness" in out
    d = json.loads(js.read_text())
    assert {"clearance", "robustness", "scenario"} <= set(d["best"])
    sc = read_scenario(str(ce))
    tr = simulate(sc, paper.GAINS, paper.GEOMETRY, paper.DWELL)
    m4 = max((b - a for m, a, b in tr.mode_intervals() if m is Mode.REPULSION), default=0.0)
    assert abs(d["best"]["robustness"] - (paper.T_T - m4)) <= 1e-12
    js2 = tmp_path / "ref.json"
    assert main(["safety", "falsify", "--spec", "G (dist_obstacle >= 0.05)", "--backend",
                 "reference", "--optimizer", "de", "--budget", "10", "--quiet", "--json",
                 str(js2)]) == 0
    assert json.loads(js2.read_text())["objective"]["formula"] == "G (dist_obstacle >= 0.05)"
    assert main(["safety", "falsify", "--spec", "G (foo > 1)", "--budget", "2"]) == 2
    assert main(["safety", "falsify", "--spec", "G x > 0", "--requirement", "reach"]) == 2
    err = capsys.readouterr().err
    assert "unknown signal 'foo'" in err and "Traceback" not in err


@pytest.mark.slow
def test_process_pool_measures_the_same_requirement():
    # workers > 1: each task measures the formula in its process (evaluate_task)
    a = falsify(S2, optimizer="random", budget=40, seed=2, workers=2, requirement="mode4_time")
    b = falsify(S2, optimizer="random", budget=40, seed=2, requirement="mode4_time")
    assert a.history == pytest.approx(b.history, abs=1e-12)
