"""Tests for validate / validate_campaign: bounds, premises, certificates, safety, campaigns.

Expected values come from outside the code under test: the sums the proofs of
Theorem 1 / Corollary 1 close in Eq. (33), (40) (summed term by term here), the
simulator's own closed-form flows (Eq. 30 is exact algebra on them), the
independent closed form of ``dwell.mode4_passage`` for the disk passages, and
the mathematics of a verified certificate (V cannot increase under its rules).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from mapof_hybrid import paper
from mapof_hybrid.errors import ParameterError
from mapof_hybrid.model.geometry import virtual_goals
from mapof_hybrid.model.modes import closed_loop_modes, state_from_position
from mapof_hybrid.model.params import DwellTimes, Mode, check_scenario
from mapof_hybrid.sim.exact import simulate
from mapof_hybrid.validate.campaigns import (
    campaign,
    random_scenario,
    scenario_reports,
    summarize,
    validate_run,
)
from mapof_hybrid.validate.checks import (
    _groups,
    bound_rows,
    corollary1_rhs,
    eq30_residuals,
    lyapunov_trace,
    run_from_signal,
    run_from_trajectory,
    theorem1_rhs,
)


@pytest.fixture(scope="module")
def tight_constants():
    from mapof_hybrid.bounds.dwell import dwell_report

    return dwell_report(paper.GAINS, paper.GEOMETRY, paper.RHO, paper.MU_MIN, T_t=paper.T_T,
                        labels=("paper", "tight", "lognorm")).by_label


def _eqs_scenario1():
    sc = paper.SCENARIO_1
    zeta = sc.zetas[0]
    g1, g2 = virtual_goals(zeta, sc.eta, paper.GEOMETRY)
    return closed_loop_modes(paper.GAINS, sc.eta, zeta, g1, g2), state_from_position(
        sc.xi0, sc.v0, sc.eta)


# ----------------------------------------------------------------- Eq. 36, 41 closed forms
@pytest.mark.parametrize("rho", [0.1, 0.5, 1e-3])
@pytest.mark.parametrize("k", [1, 2, 5, 17])
def test_theorem1_rhs_is_the_sum_it_closes(k, rho):
    # Eq. (33): sum_{i=1}^{k-1} e^{-(k-i) rho / 2}, then Eq. (36) adds e^{-k rho/2}|z0| + delta
    s = sum(math.exp(-(k - i) * rho / 2) for i in range(1, k))
    assert theorem1_rhs(k, rho, 2.0, 3.0) == pytest.approx(
        math.exp(-k * rho / 2) * 2.0 + (s + 1) * 3.0, rel=1e-10)


@pytest.mark.parametrize("rho", [0.1, 0.5])
@pytest.mark.parametrize("k", [3, 4, 9])
def test_corollary1_rhs_is_the_sum_it_closes(k, rho):
    # Eq. (40): sum_{i=1}^{k-3} e^{-(k-i) rho/3}; Eq. (41) adds c + 1, c = e^{-2rho} + e^{-rho}
    s = sum(math.exp(-(k - i) * rho / 3) for i in range(1, k - 2))
    c = math.exp(-2 * rho) + math.exp(-rho)
    assert corollary1_rhs(k, rho, 2.0, 3.0) == pytest.approx(
        math.exp(-k * rho / 3) * 2.0 + (s + c + 1) * 3.0, rel=1e-10)


def test_groups_count_stable_unstable_stable_sequences():
    M = [Mode(m) for m in (1, 2, 4, 2, 1)]
    assert _groups(M, 0, 5) == (2, 1, True)  # 1 | 2 4 2 | 1: k = v + 3q = 5
    M = [Mode(m) for m in (1, 4, 1, 4, 2)]
    assert _groups(M, 0, 5)[2] is False  # 1 4 1 | 4 2: the second visit has no triple


# ----------------------------------------------------------------- Eq. 30 on simulated runs
def test_eq30_identity_holds_on_simulated_runs():
    for start in paper.SCENARIO_2_STARTS[:4]:
        tr = simulate(paper.SCENARIO_2.with_start(start), paper.GAINS, paper.GEOMETRY,
                      paper.DWELL)
        run = run_from_trajectory(tr)
        assert run.K == tr.switches >= 2
        assert np.max(eq30_residuals(run)) < 1e-9


def test_eq30_detects_a_wrong_equilibrium():
    tr = simulate(paper.SCENARIO_1, paper.GAINS, paper.GEOMETRY, paper.DWELL)
    run = run_from_trajectory(tr)
    bad = run.x_eq.copy()
    bad[1, 2] += 0.5  # the velocity block of mode 3's equilibrium is not zero
    from dataclasses import replace

    assert np.max(eq30_residuals(replace(run, x_eq=bad))) > 1e-3


# ----------------------------------------------------------------- hand-built runs
def test_bound_fails_when_mode4_lasts_too_long(tight_constants):
    modes, x0 = _eqs_scenario1()
    seq = [1, 3, 4, 3, 1]
    dur = [2.0, 2.0, 3.0, 7.0, 1.0]  # 3 s in mode 4: T_t = 0.5 s violated on purpose
    run = run_from_signal(paper.GAINS, seq, dur, x0, [modes[Mode(m)].x_eq for m in seq],
                          dwell=paper.DWELL, name="too long in 4")
    rep = validate_run(None, run=run, constants=tight_constants, T_t=paper.T_T)
    by = {}
    for c in rep.checks:
        by.setdefault(c.id, []).append(c)
    assert not by["mode4_time"][0].holds
    th = [c for c in by["theorem1_bound"] if "rho=0.1" in c.detail]
    assert any(not c.holds for c in th)
    assert all(c.premises_hold is False for c in th if not c.holds)
    assert any(not c.holds for c in by["theorem1_premises"])
    assert all(c.holds for c in by["proof_chain_bound"])  # Eq. (31)/(34) hold regardless
    assert all(c.holds for c in by["eq30_identity"])


def test_bounds_hold_when_premises_hold(tight_constants):
    modes, x0 = _eqs_scenario1()
    seq = [1, 2, 1, 3, 1, 2, 1]
    dur = [1.7, 2.5, 1.65, 3.0, 1.8, 2.0, 5.0]  # every stable stay >= T_D1, no mode 4
    run = run_from_signal(paper.GAINS, seq, dur, x0, [modes[Mode(m)].x_eq for m in seq],
                          dwell=paper.DWELL)
    rows = bound_rows(run, tight_constants, T_t=paper.T_T)
    ok = [r for r in rows if not r.premises and r.rho > 0]
    assert ok  # tight constants give rho > 0 for these dwell times
    assert all(r.margin >= 0 for r in ok)
    assert all(r.chain_bound >= r.norm_z for r in rows)


def test_run_from_signal_rejects_bad_input():
    with pytest.raises(ParameterError, match="same non-zero length"):
        run_from_signal(paper.GAINS, [1, 2], [1.0], np.zeros(4), [np.zeros(4)] * 2,
                        dwell=paper.DWELL)
    with pytest.raises(ParameterError, match="durations"):
        run_from_signal(paper.GAINS, [1], [-1.0], np.zeros(4), [np.zeros(4)],
                        dwell=paper.DWELL)
    with pytest.raises(ParameterError, match="modes must be 1..4"):
        run_from_signal(paper.GAINS, [5], [1.0], np.zeros(4), [np.zeros(4)],
                        dwell=paper.DWELL)


# ----------------------------------------------------------------- certificates
PAIRS = {
    "pair1": ({1: [[0, 1], [-2, -1]], 2: [[0, 1], [-9, -1]]}, 0.7),
    "pair2": ({1: [[0, 1], [-10, -1]], 2: [[0, 1], [-0.1, -0.5]]}, 3.3),
}


def _cert(As, T, method, segments=16):
    from mapof_hybrid.certify.lmi import certify
    from mapof_hybrid.certify.switching_graph import SwitchingGraph, dwell_automaton

    return certify(As, dwell_automaton(SwitchingGraph.complete(sorted(As)), T),
                   method=method, segments=segments)


@pytest.mark.parametrize("pair", sorted(PAIRS))
@pytest.mark.parametrize("method", ["expm", "pwl"])
def test_certificates_hold_under_random_admissible_signals(pair, method):
    As, T = PAIRS[pair]
    cert = _cert(As, T, method)
    rng = np.random.default_rng(11)
    for _ in range(5):
        n = 12
        modes = [1 + (j + int(rng.integers(2))) % 2 for j in range(1)]
        for _j in range(n - 1):
            modes.append(3 - modes[-1])
        dur = T + rng.exponential(0.5 * T, size=n)
        y0 = rng.normal(size=2)
        tr = lyapunov_trace(cert, pair, As, modes, dur, y0, grid=60)
        assert not tr.uncovered
        assert tr.n_flow == n and tr.n_jump == n - 1
        assert tr.flow_margin >= -1e-9
        assert tr.jump_margin >= -1e-9


def test_certificate_violations_are_detected():
    As, T = PAIRS["pair2"]
    cert = _cert(As, T, "pwl")
    # 0.5 s in mode 1, 3.0 s in mode 2: spectral radius of the period 3.24 (grid search),
    # and the 0.5 s stays break the certificate's dwell of 3.3 s
    modes = [1, 2] * 10
    dur = [0.5, 3.0] * 10
    tr = lyapunov_trace(cert, "violating", As, modes, dur, np.array([1.0, 0.0]))
    assert tr.uncovered  # and it says so
    V = tr.V[np.isfinite(tr.V)]
    assert V[-1] > 1e3 * V[0]  # the signal diverges: no positive V can decrease along it
    # a flow matrix the certificate was not made for: V increases along the flow
    bad = {1: np.array([[0.2, 1.0], [-10.0, 0.1]]), 2: np.array(As[2], dtype=float)}
    tr = lyapunov_trace(cert, "wrong A", bad, [1, 2], [4.0, 4.0], np.array([1.0, 1.0]))
    assert tr.flow_margin < 0


# ----------------------------------------------------------------- safety predictions
def test_mode4_passages_agree_with_the_simulator(tight_constants):
    tr = simulate(paper.SCENARIO_2.with_start((-5.0, -6.0)), paper.GAINS, paper.GEOMETRY,
                  paper.DWELL)
    assert Mode.REPULSION in tr.modes_visited
    rep = validate_run(tr, constants=tight_constants, T_t=paper.T_T)
    ex = [c for c in rep.checks if c.id == "mode4_exit_prediction"]
    md = [c for c in rep.checks if c.id == "mode4_min_distance_prediction"]
    assert ex and md and all(c.holds for c in ex + md)
    # independent of validate: the stay in mode 4 is the passage time of dwell.mode4_passage
    from mapof_hybrid.bounds.dwell import mode4_passage

    (m, a, b), = [iv for iv in tr.mode_intervals() if iv[0] is Mode.REPULSION]
    xi, v = tr.state(a)
    r = xi[0] - tr.scenario.zetas[tr.events[1].obstacle]
    ang = math.acos(-(v[0] @ r) / (np.linalg.norm(v) * np.linalg.norm(r)))
    assert mode4_passage(paper.GAINS, 3.0, float(np.linalg.norm(v)), ang).exit_time == (
        pytest.approx(b - a, abs=1e-7))


# ----------------------------------------------------------------- campaigns
def test_random_scenarios_satisfy_the_assumptions():
    rng = np.random.default_rng(3)
    for _ in range(30):
        check_scenario(random_scenario(rng, paper.GEOMETRY), paper.GEOMETRY)


def test_campaign_is_reproducible_from_its_seed():
    a = campaign(4, seed=7, use_certificates=False, horizon=20.0)
    b = campaign(4, seed=7, use_certificates=False, horizon=20.0)
    c = campaign(4, seed=8, use_certificates=False, horizon=20.0)
    key = [(x.id, x.run, x.holds, x.margin) for x in a.checks]
    assert key == [(x.id, x.run, x.holds, x.margin) for x in b.checks]
    assert a.summary == b.summary and a.violations == b.violations
    assert [r.run.times.tolist() for r in a.reports] != [r.run.times.tolist()
                                                          for r in c.reports]
    s = summarize(a.checks)
    assert sum(d["checks"] for d in s.values()) == len(a.checks)


def test_campaign_rejects_bad_input():
    with pytest.raises(ParameterError, match="runs"):
        campaign(0, seed=1)
    with pytest.raises(ParameterError, match="which"):
        scenario_reports("scenario3")


def test_a_saved_record_reproduces_its_run(tight_constants):
    from mapof_hybrid.model.params import Gains, Geometry, Scenario

    rep = campaign(3, seed=2, use_certificates=False, horizon=20.0)
    for r in rep.reports:
        rec = json.loads(json.dumps(r.record))  # what the CLI writes
        sc = Scenario(**{k: (tuple(map(tuple, v)) if k == "obstacles" else v)
                         for k, v in rec["scenario"].items()})
        tr = simulate(sc, Gains(**rec["gains"]), paper.GEOMETRY if rec["geometry"] == vars(
            paper.GEOMETRY) else Geometry(**rec["geometry"]), DwellTimes(**rec["dwell"]),
            horizon=rec["horizon"])
        assert np.allclose(run_from_trajectory(tr).times, r.run.times, rtol=0, atol=1e-12)


# ----------------------------------------------------------------- CLI
def test_cli_validate_scenario1_writes_json_and_plot(tmp_path):
    from mapof_hybrid.cli import main

    out, png = tmp_path / "v.json", tmp_path / "v.png"
    assert main(["validate", "scenario1", "--json", str(out), "--plot", str(png)]) == 0
    d = json.loads(out.read_text())
    ids = {c["id"] for c in d["checks"]}
    need = {"theorem1_bound", "corollary1_bound", "dwell_achieved", "lyapunov_decrease",
            "lyapunov_jump"}
    assert need <= ids
    assert set(d["checks"][0]) >= {"id", "run", "holds", "margin", "detail"}
    assert set(d["summary"]) == ids
    assert png.stat().st_size > 1000


def test_printed_closed_form_of_eq40_is_negative_below_k3():
    # the sum of Eq. (40) is empty for k = 1, 2; the printed closed form is not zero there
    rho = 0.1
    for k in (1, 2):
        assert corollary1_rhs(k, rho, 0.0, 1.0) < corollary1_rhs(k, rho, 0.0, 1.0,
                                                                 closed_form=False)
    for k in (3, 4, 8):
        assert corollary1_rhs(k, rho, 1.0, 1.0) == pytest.approx(
            corollary1_rhs(k, rho, 1.0, 1.0, closed_form=False), rel=1e-12)


def test_a_simulation_that_overruns_its_time_limit_is_reported_and_saved():
    from mapof_hybrid.validate.campaigns import _run_cases

    sc = paper.SCENARIO_2.with_start((-5.0, -2.0))
    rep = _run_cases([("slow", sc, paper.GAINS, {})], geometry=paper.GEOMETRY,
                     dwell=paper.DWELL, T_t=0.5, horizon=60.0, use_certificates=False,
                     time_limit=1e-4)
    (c,) = rep.checks
    assert c.id == "simulation" and not c.holds and "wall-clock" in c.detail
    assert rep.violations[0]["failed"] == ["simulation"]
    assert rep.violations[0]["scenario"]["start"] == [-5.0, -2.0]


def test_switch_records_jump_by_the_difference_of_equilibria():
    modes, x0 = _eqs_scenario1()
    seq = [1, 3, 4, 3, 1]
    run = run_from_signal(paper.GAINS, seq, [2.0, 1.0, 0.3, 7.0, 1.0], x0,
                          [modes[Mode(m)].x_eq for m in seq], dwell=paper.DWELL)
    from mapof_hybrid.validate.checks import switch_records

    rec = switch_records(run)
    # Eq. (29): z(t_k) = z(t_k^-) + x_{0,sigma(t_k^-)} - x_{0,sigma(t_k)}; mode 3's
    # equilibrium is g_2* in the position block (x_1 = eta - xi), zero velocity
    g2 = virtual_goals(paper.SCENARIO_1.zetas[0], paper.SCENARIO_1.eta, paper.GEOMETRY)[1]
    assert np.allclose(rec[0]["delta"], -np.r_[paper.SCENARIO_1.eta - g2, 0, 0])
    assert [r["m_k0"] for r in rec] == [0, 0, 1, 1]
    assert [(r["v_k0"], r["q_k0"], r["k_equals_v_plus_3q"]) for r in rec][3] == (1, 1, True)


def test_dwell_check_follows_the_prompt_rules():
    """Rules.PROMPT leaves mode 1 for avoidance at once (model.supervisor): a mode-1 stay
    shorter than T_D1 before 1 -> 2|3 is within its rules, and the check must say so."""
    from dataclasses import replace

    from mapof_hybrid.model.params import Mode
    from mapof_hybrid.model.supervisor import Rules
    from mapof_hybrid.sim import simulate
    from mapof_hybrid.validate.campaigns import _context, validate_run

    tr = simulate(replace(paper.SCENARIO_2, start=(-5.0, 0.0)), paper.GAINS, paper.GEOMETRY,
                  paper.DWELL, rules=Rules.PROMPT)
    short = [(m, b - a) for (m, a, b), nxt in zip(tr.mode_intervals()[1:-1],
                                                    tr.mode_intervals()[2:], strict=False)
             if m is Mode.ATTRACTION and nxt[0] in (Mode.AVOID_1, Mode.AVOID_2)]
    assert any(d < paper.DWELL.T_D1 for _, d in short), "the run must exercise the rule"
    consts, certs, _ = _context(paper.GAINS, paper.GEOMETRY, paper.DWELL, paper.T_T, False, {})
    rep = validate_run(tr, constants=consts, certificates=certs, T_t=paper.T_T, name="p")
    (dwell,) = [c for c in rep.checks if c.id == "dwell_achieved"]
    assert dwell.holds, dwell.detail
