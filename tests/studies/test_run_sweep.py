"""Gain sweeps on the executor: grid records, evaluations, resume of the CLI after a kill."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from mapof_hybrid import paper
from mapof_hybrid.errors import ParameterError
from mapof_hybrid.studies.sweep import run_sweep, sweep_tasks

ROOT = Path(__file__).resolve().parents[2]


def test_sweep_records_follow_the_grid_and_match_single_runs():
    from mapof_hybrid.sim.exact import simulate

    r = run_sweep({"k_eta": [3.0, 4.0], "k_g": [1.9]}, what=("falsify",), samples=2)
    assert r.shape == (2, 1) and [p["gains"]["k_eta"] for p in r.points] == [3.0, 4.0]
    for p in r.points:
        g = paper.GAINS.__class__(**p["gains"])
        tr = simulate(paper.SCENARIO_1, g, paper.GEOMETRY, paper.DWELL, horizon=60.0)
        assert p["nominal"]["time_to_target"] == pytest.approx(tr.time_to_target, abs=1e-12)
        f = p["falsify"]
        # worst found over the sampled starts: each start is outside the detection disk
        assert f["samples"] == 2 and math.dist(f["worst_start"],
                                               paper.SCENARIO_1.obstacles[0]) >= 8.0
        assert f["worst_clearance"] <= math.dist(f["worst_start"],
                                                 paper.SCENARIO_1.obstacles[0])
    # common random numbers: the same starts at every gain point
    t = sweep_tasks({"k_eta": [3.0, 4.0]}, what=("falsify",))
    assert t[0]["falsify"] == t[1]["falsify"]
    assert np.isnan(r.field("certify.T_D2")).all()  # not asked for


def test_sweep_validate_counts_the_campaign_at_each_point():
    r = run_sweep({"k_d": [4.37]}, what=("validate",), runs=2, horizon=20.0)
    v = r.points[0]["validate"]
    assert v["runs"] == 2 and v["validated"] <= 2 and "dwell_achieved" in v["summary"]


def test_sweep_rejects_bad_input():
    with pytest.raises(ParameterError, match="cannot sweep 'k_x'"):
        run_sweep({"k_x": [1.0]})
    with pytest.raises(ParameterError, match="unknown sweep evaluation"):
        run_sweep({"k_d": [1.0]}, what=("prove",))
    with pytest.raises(ParameterError, match="k_d must be > 0"):
        run_sweep({"k_d": [0.0]})
    with pytest.raises(ParameterError, match="at least one gain"):
        run_sweep({})


def test_heatmap_panels_and_figure():
    pytest.importorskip("matplotlib")
    from mapof_hybrid.report.heatmaps import plot_sweep_heatmaps, sweep_panels

    r = run_sweep({"k_eta": [3.0, 4.0], "k_zeta": [20.0], "k_g": [1.5, 1.9, 2.3]}, what=())
    panels = sweep_panels(r)
    assert [p[1].shape for p in panels] == [(2, 3), (2, 3)]
    assert panels[1][2][0, 0] == f"{r.points[0]['nominal']['time_to_target']:.3g}"
    fig = plot_sweep_heatmaps(r)
    assert len(fig.axes) == 4  # two panels and their colour bars
    r3 = run_sweep({"k_eta": [3.0, 4.0], "k_d": [4.0, 5.0], "k_g": [1.5, 1.9]}, what=())
    with pytest.raises(ParameterError, match="at most two gains"):
        sweep_panels(r3)


def test_cli_sweep_killed_halfway_resumes_with_one_line_per_task(tmp_path):
    out = tmp_path / "s.jsonl"
    argv = [sys.executable, "-m", "mapof_hybrid", "sweep", "--k-eta", "3:4.5:4",
            "--k-g", "1.5:2.3:3", "--what", "falsify", "--samples", "6", "--horizon", "40",
            "--workers", "2", "--out", str(out), "--quiet"]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen(argv, env=env, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline and proc.poll() is None:
            if out.exists() and out.read_text().count("\n") >= 1 + 3:
                break
            time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
    partial = len(out.read_text().splitlines()) - 1
    assert 3 <= partial < 12, "the kill should land mid-sweep"
    done = subprocess.run(argv + ["--json", str(tmp_path / "s.json")], env=env,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    lines = [json.loads(s) for s in out.read_text().splitlines()]
    keys = [rec["key"] for rec in lines[1:]]
    assert len(keys) == 12 and len(set(keys)) == 12
    # and the same records as one uninterrupted run in this process
    want = run_sweep({"k_eta": [3.0, 3.5, 4.0, 4.5], "k_g": [1.5, 1.9, 2.3]},
                     what=("falsify",), samples=6, horizon=40.0)
    got = json.loads((tmp_path / "s.json").read_text())["points"]
    assert [p["falsify"]["worst_clearance"] for p in got] == [
        p["falsify"]["worst_clearance"] for p in want.points]
