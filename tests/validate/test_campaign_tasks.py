"""Random campaigns as executor tasks: same merged result on any worker count, resumable."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mapof_hybrid import paper
from mapof_hybrid.errors import ParameterError
from mapof_hybrid.validate.campaign_tasks import (
    campaign_tasks,
    merge_campaign,
    run_campaign,
    run_campaign_task,
)
from mapof_hybrid.validate.campaigns import _run_cases, random_scenario, summarize


def test_chunks_merge_to_the_summary_of_one_sequential_pass():
    tasks = campaign_tasks(5, seed=4, chunk_runs=2, use_certificates=False, horizon=20.0)
    assert [t["key"] for t in tasks] == ["runs 0-1", "runs 2-3", "runs 4-4"]
    merged = merge_campaign([run_campaign_task(t) for t in tasks])
    # the same runs drawn by hand from the chunk seeds, checked in one pass
    cases = []
    for t in tasks:
        rng = np.random.default_rng(t["chunk_seed"])
        for i in range(t["start"], t["stop"]):
            sc = random_scenario(rng, paper.GEOMETRY, name=f"random 4/{i}")
            gi = int(rng.integers(0, 3))
            cases.append((sc.name, sc, paper.GAINS.__class__(**t["gains"][gi]), {}))
    one = _run_cases(cases, geometry=paper.GEOMETRY, dwell=paper.DWELL, T_t=0.5,
                     horizon=20.0, use_certificates=False, time_limit=10.0, batch=True)
    want = json.loads(json.dumps(summarize(one.checks)))
    assert merged.summary == want
    assert merged.runs == 5 and merged.validated == len(one.reports)
    assert merged.checks == len(one.checks)


def test_one_and_two_workers_agree_and_a_rerun_resumes(tmp_path):
    out = tmp_path / "c.jsonl"
    kw = {"chunk_runs": 2, "use_certificates": False, "horizon": 20.0}
    seen: list[int] = []
    a = run_campaign(4, 9, **kw, progress=seen.append)
    assert sum(seen) == 4
    b = run_campaign(4, 9, **kw, workers=2, out=out)
    assert a == b
    seen.clear()
    c = run_campaign(4, 9, **kw, out=out, progress=seen.append)  # all stored: nothing rerun
    assert c == a and sum(seen) == 4 and len(out.read_text().splitlines()) == 1 + 2


def test_campaign_tasks_rejects_bad_input():
    with pytest.raises(ParameterError, match="runs must be an integer >= 1"):
        campaign_tasks(0, 1)
    with pytest.raises(ParameterError, match="chunk_runs must be an integer >= 1"):
        campaign_tasks(3, 1, chunk_runs=0)


def test_cli_validate_random_on_two_workers_resumes(tmp_path, capsys):
    from mapof_hybrid.cli import main

    out, js = tmp_path / "v.jsonl", tmp_path / "v.json"
    argv = ["validate", "random", "--runs", "3", "--chunk-runs", "2", "--no-certificates",
            "--horizon", "20", "--workers", "2", "--out", str(out), "--json", str(js),
            "--quiet"]
    assert main(argv) == 0
    first = capsys.readouterr()
    assert "validate random: 3 runs" in first.out and first.err == ""
    assert main(argv) == 0  # resumed from the store: same report
    assert capsys.readouterr().out == first.out
    rec = json.loads(js.read_text())
    assert rec["runs"] == 3 and rec["chunk_runs"] == 2 and "summary" in rec
    bad = ["validate", "random", "--runs", "2", "--scheduler", "tcp://x:1", "--dask"]
    assert main(bad) == 2 and "not both" in capsys.readouterr().err


def test_batch_simulation_gives_the_checks_of_one_by_one_runs():
    """simulate_batch (a second engine) against the reference loop: same checks per run."""
    rng = np.random.default_rng(7)
    cases = [(f"r{i}", random_scenario(rng, paper.GEOMETRY, name=f"r{i}"), paper.GAINS, {})
             for i in range(12)]
    kw = dict(geometry=paper.GEOMETRY, dwell=paper.DWELL, T_t=paper.T_T, horizon=40.0,
              use_certificates=False, time_limit=None)
    ref = _run_cases(cases, batch=False, **kw)
    bat = _run_cases(cases, batch=True, **kw)
    assert [(c.id, c.run, c.holds) for c in ref.checks] == [
        (c.id, c.run, c.holds) for c in bat.checks]
    for a, b in zip(ref.checks, bat.checks, strict=True):
        assert b.margin == pytest.approx(a.margin, rel=1e-6, abs=1e-6)
