"""The exact hybrid simulator (mapof_hybrid.sim.exact).

Independent references: the closed-form damped oscillator (mode 1 alone), the
solve_ivp DOP853 integration of the *original* closed loop xi'' = F_sigma - k_d xi'
(Eq. 12, forces.control) and the dwell rules as printed in Section III-C.
"""

import dataclasses
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mapof_hybrid import paper
from mapof_hybrid.errors import ParameterError
from mapof_hybrid.model.params import DwellTimes, Mode, Scenario
from mapof_hybrid.sim.exact import HybridTrajectory, Termination, simulate

P = (paper.GAINS, paper.GEOMETRY, paper.DWELL)
HEAD_ON = Scenario(start=(0.0, 0.0), target=(18.0, 0.0), obstacles=((6.0, 0.0),), name="head-on")


def _agree(a: HybridTrajectory, b: HybridTrajectory) -> None:
    seq_a = [(e.from_mode, e.to_mode, e.obstacle) for e in a.events]
    seq_b = [(e.from_mode, e.to_mode, e.obstacle) for e in b.events]
    assert seq_a == seq_b
    assert a.termination is b.termination
    ta, tb = np.array([e.t for e in a.events]), np.array([e.t for e in b.events])
    assert np.all(np.abs(ta - tb) < 1e-6)
    if len(ta):
        xa, va = a.state(ta)
        xb, vb = b.state(tb)
        assert np.max(np.abs(xa - xb)) < 1e-6 and np.max(np.abs(va - vb)) < 1e-6
    assert abs(a.t_end - b.t_end) < 1e-6
    assert np.max(np.abs(a.final_position - b.final_position)) < 1e-6


def test_attraction_only_is_the_damped_oscillator():
    """No obstacle: mode 1 only; xi - eta = (xi0 - eta)(l1 e^{l2 t} - l2 e^{l1 t})/(l1 - l2)."""
    sc = Scenario(start=(-5.0, 2.0), target=(18.0, -1.0), obstacles=(), name="free")
    tr = simulate(sc, *P)
    assert tr.switches == 0 and tr.reached_target and tr.modes_visited == (Mode.ATTRACTION,)
    kd, ke = paper.GAINS.k_d, paper.GAINS.k_eta
    l1, l2 = -kd / 2 + math.sqrt(kd**2 / 4 - ke), -kd / 2 - math.sqrt(kd**2 / 4 - ke)
    t = np.linspace(0.0, tr.t_end, 7)
    phi0 = (l1 * np.exp(l2 * t) - l2 * np.exp(l1 * t)) / (l1 - l2)
    want = sc.eta + np.outer(phi0, sc.xi0 - sc.eta)
    assert np.allclose(tr.state(t)[0], want, atol=1e-11)
    # the target test holds at t_end and not before (ellipse |e|^2/tp^2 + |v|^2/tv^2 = 1)
    xi, v = tr.state(np.array([tr.t_end - 1e-6, tr.t_end + 0.0]))
    q = np.sum((xi - sc.eta) ** 2, axis=1) / 0.05**2 + np.sum(v**2, axis=1) / 0.05**2
    assert q[0] > 1.0 and abs(q[1] - 1.0) < 1e-6


@pytest.mark.parametrize("reading", ["corrected", "literal"])
@pytest.mark.parametrize("rules", ["corollary", "theorem"])
def test_exact_matches_solve_ivp_scenario1(reading, rules):
    kw = {"reading": reading, "rules": rules}
    _agree(simulate(paper.SCENARIO_1, *P, **kw),
           simulate(paper.SCENARIO_1, *P, method="solve_ivp", **kw))


@pytest.mark.slow
@pytest.mark.parametrize("reading", ["corrected", "literal"])
def test_exact_matches_solve_ivp_scenario2(reading):
    for s in paper.SCENARIO_2_STARTS:
        sc = paper.SCENARIO_2.with_start(s)
        _agree(simulate(sc, *P, reading=reading),
               simulate(sc, *P, reading=reading, method="solve_ivp"))


def test_exact_matches_solve_ivp_random_scenarios():
    rng = np.random.default_rng(20261212)
    done = 0
    while done < 4:
        zeta = rng.uniform(-2, 2, 2) + np.array([8.0, 0.0])
        start = rng.uniform([-6, -6], [0, 6])
        sc = Scenario(start=tuple(start), target=(20.0, rng.uniform(-3, 3)),
                      obstacles=(tuple(zeta),), name="random")
        rules = ("corollary", "theorem")[done % 2]
        a = simulate(sc, *P, rules=rules, horizon=30.0)
        b = simulate(sc, *P, rules=rules, horizon=30.0, method="solve_ivp")
        _agree(a, b)
        done += 1


def _check_dwell(tr: HybridTrajectory, tol: float = 1e-9) -> None:
    """Section III-C bullets: out of a stable mode >= T_D1 (T_D2 stable->stable after 4).

    COROLLARY sets T_D1 = 0 for a switch into 4. The first switch is free (the
    paper's Scenario 1 leaves mode 1 at 0.33 s < T_D1).
    """
    d = tr.dwell
    for prev, cur in zip(tr.events, tr.events[1:], strict=False):
        gap = cur.t - prev.t
        if cur.from_mode is Mode.REPULSION:
            continue
        if cur.to_mode is Mode.REPULSION:
            need = 0.0 if tr.rules.value == "corollary" else d.T_D1
        else:
            need = d.T_D2 if prev.from_mode is Mode.REPULSION else d.T_D1
        assert gap >= need - tol, (tr.scenario.name, prev, cur)


@pytest.mark.parametrize("reading", ["corrected", "literal"])
@pytest.mark.parametrize("rules", ["corollary", "theorem"])
def test_dwell_times_respected(reading, rules):
    runs = [simulate(paper.SCENARIO_1, *P, reading=reading, rules=rules)]
    runs += [simulate(paper.SCENARIO_2.with_start(s), *P, reading=reading, rules=rules)
             for s in paper.SCENARIO_2_STARTS]
    for tr in runs:
        _check_dwell(tr)
        # the switching sequence alternates: every event leaves the mode entered before it
        modes = [tr.initial_mode] + [e.to_mode for e in tr.events]
        assert all(e.from_mode is modes[i] for i, e in enumerate(tr.events))
        assert all(m1 is not m2 for m1, m2 in zip(modes, modes[1:], strict=False))


def test_zeno_detected_on_head_on_chattering():
    """Literal reading, COROLLARY rules: 1 <-> 4 at once on the r_m circle behind the obstacle."""
    tr = simulate(HEAD_ON, *P, reading="literal", rules="corollary")
    assert tr.termination is Termination.ZENO
    last = tr.events[-20:]
    assert last[-1].t - last[0].t < 0.1
    assert {e.to_mode for e in last} == {Mode.ATTRACTION, Mode.REPULSION}
    # chattering on the circle: the UAV stays close to r_m
    assert abs(tr.min_distance[0][0] - paper.GEOMETRY.r_m) < 1.0
    capped = simulate(HEAD_ON, *P, reading="literal", rules="corollary", max_switches=10,
                      zeno_switches=50)
    assert capped.termination is Termination.SWITCH_LIMIT and capped.switches == 10


def test_min_distance_and_derived_facts_against_dense_sampling():
    tr = simulate(paper.SCENARIO_2.with_start((-5.0, 0.0)), *P)
    t = np.linspace(0.0, tr.t_end, 200_001)
    xi = tr.state(t)[0]
    for (d, td), z in zip(tr.min_distance, paper.SCENARIO_2.zetas, strict=True):
        dense = np.hypot(*(xi - z).T)
        assert d <= dense.min() + 1e-12 and d > dense.min() - 1e-6
        assert abs(np.hypot(*(tr.state(td)[0][0] - z)) - d) < 1e-12
    iv = tr.mode_intervals()
    assert tr.shortest_dwell == pytest.approx(min(b - a for _, a, b in iv[1:-1]))
    assert np.all(tr.mode_at([(a + b) / 2 for _, a, b in iv]) == [int(m) for m, _, _ in iv])
    with pytest.raises(dataclasses.FrozenInstanceError):
        tr.t_end = 0.0  # type: ignore[misc]


def test_segments_are_continuous():
    tr = simulate(paper.SCENARIO_2.with_start((-5.0, -2.0)), *P)
    for s1, s2 in zip(tr.segments, tr.segments[1:], strict=False):
        assert s1.t1 == s2.t0
        x1, v1 = s1.state(s1.t1)
        x2, v2 = s2.state(s2.t0)
        assert np.allclose(x1, x2, atol=1e-12) and np.allclose(v1, v2, atol=1e-12)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"horizon": 0.0}, "horizon"),
        ({"horizon": -1.0}, "horizon"),
        ({"horizon": float("nan")}, "horizon"),
        ({"tol_pos": 0.0}, "tol_pos"),
        ({"method": "rk4"}, "method"),
        ({"reading": "other"}, "reading"),
        ({"rules": "other"}, "rules"),
        ({"zeno_switches": 1}, "zeno_switches"),
    ],
)
def test_bad_arguments(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        simulate(paper.SCENARIO_1, *P, **kwargs)


def test_bad_scenarios():
    inside = Scenario(start=(6.5, 0.5), target=(18.0, -1.0), obstacles=((6.0, 0.0),))
    with pytest.raises(ParameterError, match="security radius"):
        simulate(inside, *P)
    with pytest.raises(ParameterError, match="finite"):
        Scenario(start=(float("nan"), 0.0), target=(18.0, -1.0), obstacles=())


def test_dwell_from_start_holds_the_first_switch():
    tr = simulate(paper.SCENARIO_1, *P, rules="theorem", dwell_from_start=True)
    assert any(int(z) != 1 for t, z, _ in tr.zone_changes if t < paper.DWELL.T_D1)
    assert all(e.t >= paper.DWELL.T_D1 - 1e-12 for e in tr.events)
    # COROLLARY lets mode 4 in at once even then (T_D1 = 0 for switches into 4)
    tc = simulate(paper.SCENARIO_1, *P, rules="corollary", dwell_from_start=True)
    assert tc.events[0].to_mode is Mode.REPULSION and tc.events[0].t < paper.DWELL.T_D1


def test_cli_simulate_writes_json_and_png(tmp_path):
    from mapof_hybrid.cli import main

    out, png = tmp_path / "out.json", tmp_path / "fig.png"
    assert main(["simulate", "scenario1", "--json", str(out), "--plot", str(png)]) == 0
    rec = json.loads(out.read_text())
    for key in ("events", "final_position", "min_distance", "reached_target",
                "time_to_target", "switches", "termination"):
        assert key in rec
    assert set(rec["events"][0]) == {"t", "from", "to", "zone", "obstacle"}
    assert png.stat().st_size > 10_000
    assert main(["simulate", "scenario1", "--horizon", "-1"]) == 2


def test_dwell_zero_allowed():
    tr = simulate(paper.SCENARIO_1, paper.GAINS, paper.GEOMETRY, DwellTimes(0.0, 0.0))
    assert tr.termination in (Termination.TARGET_REACHED, Termination.ZENO)


@settings(max_examples=25, deadline=None)
@given(
    y0=st.floats(-8.0, 10.0),
    x0=st.floats(-8.0, -2.0),
    rules=st.sampled_from(["corollary", "theorem"]),
    reading=st.sampled_from(["corrected", "literal"]),
)
def test_property_dwell_and_termination_on_random_starts(y0, x0, rules, reading):
    """Any start left of the obstacles: dwell rules hold, the run ends for a stated cause."""
    tr = simulate(paper.SCENARIO_2.with_start((x0, y0)), *P, rules=rules, reading=reading)
    _check_dwell(tr)
    assert tr.termination in (Termination.TARGET_REACHED, Termination.ZENO,
                              Termination.HORIZON)
    assert tr.segments[0].t0 == 0.0 and tr.segments[-1].t1 == pytest.approx(tr.t_end)


def test_error_termination_keeps_the_valid_part(monkeypatch):
    import mapof_hybrid.sim.exact as sim
    from mapof_hybrid.errors import SimulationError

    orig, calls = sim.first_crossing, [0]

    def failing(*args, **kwargs):
        calls[0] += 1
        if calls[0] == 3:
            raise SimulationError("forced breakdown")
        return orig(*args, **kwargs)

    monkeypatch.setattr(sim, "first_crossing", failing)
    tr = simulate(paper.SCENARIO_1, *P)
    assert tr.termination is Termination.ERROR and "forced" in tr.message
    assert tr.segments[-1].t1 == tr.t_end and np.all(np.isfinite(tr.final_position))
