"""The falsifier: budgets, seeds, rejection of infeasible samples, exact replay."""

import json
import math

import pytest

from mapof_hybrid import paper
from mapof_hybrid.cli._common import read_scenario
from mapof_hybrid.errors import ParameterError
from mapof_hybrid.safety.evaluate import SimSettings, evaluate_scenarios, scenario_record
from mapof_hybrid.safety.falsify import falsify
from mapof_hybrid.safety.space import Box, SearchSpace, preset_space
from mapof_hybrid.sim.clearance import trajectory_clearance
from mapof_hybrid.sim.exact import simulate

S2 = preset_space("scenario2")


@pytest.fixture(scope="module")
def random6():
    return falsify(S2, optimizer="random", budget=6, seed=3)


def test_budget_history_and_ranking(random6):
    r = random6
    assert r.evaluations == 6 == len(r.history) and r.rejected == 0
    assert [c.robustness for c in r.best] == sorted(c.robustness for c in r.best)
    assert r.best[0].robustness == min(r.history)
    assert r.best_so_far[-1] == min(r.history)
    fv = r.first_violation
    neg = [i + 1 for i, h in enumerate(r.history) if h < 0]
    assert fv == (neg[0] if neg else None)


def test_seeded(random6):
    again = falsify(S2, optimizer="random", budget=6, seed=3)
    assert again.history == random6.history
    assert falsify(S2, optimizer="random", budget=2, seed=4).history != random6.history[:2]


def test_robustness_is_exact_clearance_minus_radius(random6):
    # recompute the best one through the public simulator and clearance, independently
    c = random6.best[0]
    tr = simulate(c.scenario, paper.GAINS, paper.GEOMETRY, paper.DWELL)
    assert c.clearance == trajectory_clearance(tr).distance
    assert c.robustness == pytest.approx(c.clearance - 0.05, abs=1e-15)


def test_counterexample_replays_exactly_from_its_file(random6, tmp_path):
    c = random6.best[0]
    f = tmp_path / "ce.json"
    f.write_text(json.dumps(scenario_record(c.scenario)))
    sc = read_scenario(str(f))
    assert sc.start == c.scenario.start and sc.obstacles == c.scenario.obstacles
    tr = simulate(sc, paper.GAINS, paper.GEOMETRY, paper.DWELL)
    assert abs(trajectory_clearance(tr).distance - c.clearance) <= 1e-9


def test_known_near_collision_is_a_violation():
    # docs/scenarios.md: start (-5, 0) of Scenario 2 passes 0.043 m from obstacle 1; the
    # DOP853 baseline on the original closed loop Eq. (12) gives the independent value
    sc = paper.SCENARIO_2.with_start((-5.0, 0.0))
    (o,) = evaluate_scenarios([sc], SimSettings())
    ivp = simulate(sc, paper.GAINS, paper.GEOMETRY, paper.DWELL, method="solve_ivp")
    assert o.obstacle == 1
    assert o.clearance == pytest.approx(ivp.min_distance[1][0], abs=1e-5)
    assert o.robustness(0.05) < 0


def test_de_and_cmaes_respect_the_budget():
    de = falsify(S2, optimizer="de", budget=7, seed=0)
    assert 0 < de.evaluations <= 7
    cm = falsify(S2, optimizer="cmaes", budget=5, seed=0)
    assert cm.evaluations == 5
    assert falsify(S2, optimizer="cmaes", budget=5, seed=0).history == cm.history


def test_infeasible_samples_are_rejected_not_simulated():
    # the start box covers obstacle (6, 0): part of it is inside the security disk
    sp = SearchSpace(start=Box((2.0, 10.0), (-4.0, 4.0)), target=Box.point((40.0, 2.0)),
                     obstacles=(Box.point((6.0, 0.0)),))
    r = falsify(sp, optimizer="random", budget=5, seed=0)
    assert r.evaluations == 5 and r.rejected > 0
    assert "security radius" in r.rejection_example
    for c in r.best:
        assert math.hypot(c.scenario.start[0] - 6.0, c.scenario.start[1]) >= 3.0


def test_all_infeasible_space_simulates_nothing():
    sp = SearchSpace(start=Box((5.0, 7.0), (-1.0, 1.0)), target=Box.point((40.0, 2.0)),
                     obstacles=(Box.point((6.0, 0.0)),))
    r = falsify(sp, optimizer="random", budget=2, seed=0)
    assert r.evaluations == 0 and r.rejected > 0 and r.best == ()


@pytest.mark.parametrize("kw, match", [
    ({"optimizer": "grid"}, "optimizer"),
    ({"budget": 0}, "budget"),
    ({"radius": -1.0}, "radius"),
    ({"keep": 0}, "keep"),
    ({"optimizer": "de", "budget": 4}, "population"),
])
def test_bad_arguments(kw, match):
    with pytest.raises(ParameterError, match=match):
        falsify(S2, **kw)


def test_spaces_the_optimizers_cannot_search():
    fixed = SearchSpace(start=Box.point((-5.0, 0.0)), target=Box.point((40.0, 2.0)),
                        obstacles=(Box.point((6.0, 0.0)),))
    with pytest.raises(ParameterError, match="nothing to search"):
        falsify(fixed)
    one = SearchSpace(start=Box((-6.0, -4.0), (0.0, 0.0)), target=Box.point((40.0, 2.0)),
                      obstacles=(Box.point((6.0, 0.0)),))
    with pytest.raises(ParameterError, match="at least 2"):
        falsify(one, optimizer="cmaes", budget=2)


def test_process_pool_gives_the_same_outcomes(monkeypatch):
    import mapof_hybrid.safety.evaluate as ev

    monkeypatch.setattr(ev, "MIN_POOL_BATCH", 1)
    scs = [paper.SCENARIO_1, paper.SCENARIO_2.with_start((-5.0, 0.0))]
    assert ev.evaluate_scenarios(scs, SimSettings(), workers=2) == ev.evaluate_scenarios(
        scs, SimSettings())


def test_inputs_decode_to_the_evaluated_scenarios(random6):
    for c in random6.best:
        sc = S2.decode(random6.inputs[c.evaluation - 1])
        assert sc.start == c.scenario.start


class _FakeBatch:
    """A stand-in for sim.batch.simulate_batch: the reference runs, clearance + 1 mm."""

    def __init__(self):
        self.calls = 0

    def __call__(self, scenarios, gains, geometry, dwell, **kw):
        from types import SimpleNamespace

        self.calls += 1
        out = []
        for sc in scenarios:
            tr = simulate(sc, gains, geometry, dwell, **kw)
            per = trajectory_clearance(tr).per_obstacle
            out.append(SimpleNamespace(clearance=tuple(c + 1e-3 for c in per),
                                       termination=tr.termination,
                                       time_to_target=tr.time_to_target))
        return out


def test_batch_backend_plumbing_and_reference_replay():
    fake = _FakeBatch()
    r = falsify(S2, optimizer="random", budget=4, seed=3, backend=fake, keep=2)
    assert fake.calls == 1  # one batch for the whole budget
    ref = falsify(S2, optimizer="random", budget=4, seed=3, backend="reference", keep=2)
    # the kept best are re-run on the reference simulator: identical to a reference run
    assert [c.clearance for c in r.best] == [c.clearance for c in ref.best]
    for c in r.best:
        assert r.history[c.evaluation - 1] == ref.history[c.evaluation - 1]
    others = [i for i in range(4) if i + 1 not in {c.evaluation for c in r.best}]
    for i in others:  # the rest keep the batch simulator's values
        assert r.history[i] == pytest.approx(ref.history[i] + 1e-3, abs=1e-12)


def test_batch_backend_selection():
    from mapof_hybrid.safety.evaluate import batch_backend

    assert batch_backend(SimSettings(rules="prompt")) is not None  # the kernel codes PROMPT
    with pytest.raises(ParameterError, match="backend"):
        falsify(S2, budget=2, backend="gpu")


def test_batch_simulator_runs_prompt_in_the_kernel():
    from mapof_hybrid.sim.batch import simulate_batch

    sc = paper.SCENARIO_2.with_start((-5.0, 0.0))
    (b,) = simulate_batch([sc], paper.GAINS, paper.GEOMETRY, paper.DWELL, rules="prompt")
    tr = simulate(sc, paper.GAINS, paper.GEOMETRY, paper.DWELL, rules="prompt")
    assert not b.fallback
    assert [(e.from_mode, e.to_mode, e.obstacle) for e in b.events] == [
        (e.from_mode, e.to_mode, e.obstacle) for e in tr.events]
    assert max(abs(e.t - f.t) for e, f in zip(b.events, tr.events, strict=True)) < 1e-9
