"""run_tasks: backends agree, resume after SIGKILL, store refuses another study."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import rt_tasks

from mapof_hybrid.errors import MapofError, ParameterError
from mapof_hybrid.runtime import run_tasks, task_seeds

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]


def _lines(path: Path) -> list[dict]:
    return [json.loads(s) for s in path.read_text().splitlines()]


def test_task_seeds_are_the_spawned_seed_sequences():
    import numpy as np

    s = task_seeds(5, 4)
    want = [int(c.generate_state(1, dtype=np.uint64)[0])
            for c in np.random.SeedSequence(5).spawn(4)]
    assert s == want and len(set(s)) == 4
    with pytest.raises(ParameterError, match="n must be an integer"):
        task_seeds(5, -1)


def test_one_and_two_workers_give_identical_results(tmp_path):
    tasks = rt_tasks.study(12, 0.0)
    one = run_tasks(rt_tasks.draw, tasks)
    two = run_tasks(rt_tasks.draw, tasks, workers=2, chunk=3, out=tmp_path / "s.jsonl")
    assert one == two
    # numpy values arrive as JSON values; results in task order whatever the completion order
    assert [r["first"] for r in one] == [
        rt_tasks.draw(t)["first"].tolist() for t in tasks]
    lines = _lines(tmp_path / "s.jsonl")
    assert lines[0]["mapof_hybrid_study"] == 1 and lines[0]["tasks"] == 12
    assert sorted(r["key"] for r in lines[1:]) == [t["key"] for t in tasks]


def test_resume_after_sigkill_loses_nothing_and_repeats_nothing(tmp_path):
    out = tmp_path / "killed.jsonl"
    n = 40
    env = {**os.environ, "PYTHONPATH": f"{ROOT}{os.pathsep}{HERE}"}
    code = ("import rt_tasks; from mapof_hybrid.runtime import run_tasks; "
            f"run_tasks(rt_tasks.draw, rt_tasks.study({n}, 0.15), workers=2, out={str(out)!r})")
    proc = subprocess.Popen([sys.executable, "-c", code], env=env, start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            if out.exists() and out.read_text().count("\n") >= 6:
                break
            time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGKILL)  # the run and its pool workers, mid-study
    finally:
        proc.wait(timeout=30)
    partial = len(out.read_text().splitlines()) - 1
    assert 5 <= partial < n, "the kill should land mid-study"
    tasks = rt_tasks.study(n, 0.15)
    calls = []
    got = run_tasks(rt_tasks.draw, tasks, out=out, progress=calls.append, workers=2, chunk=4)
    assert calls[0] >= 5 and sum(calls) == n  # the stored ones were not run again
    lines = _lines(out)
    keys = [r["key"] for r in lines[1:]]
    assert len(keys) == n and len(set(keys)) == n
    # identical to an uninterrupted run (the sleep does not enter the results)
    assert got == run_tasks(rt_tasks.draw, [dict(t, sleep=0.0) for t in tasks])


def test_a_torn_last_line_is_dropped_and_rerun(tmp_path):
    out = tmp_path / "torn.jsonl"
    tasks = rt_tasks.study(5, 0.0)
    run_tasks(rt_tasks.draw, tasks[:3] + tasks[3:], out=out)
    text = out.read_text().splitlines(keepends=True)
    out.write_text("".join(text[:-1]) + text[-1][: len(text[-1]) // 2])  # kill mid-write
    again = run_tasks(rt_tasks.draw, tasks, out=out)
    assert again == run_tasks(rt_tasks.draw, tasks)
    assert [r["key"] for r in _lines(out)[1:]] == [t["key"] for t in tasks]


def test_a_store_of_another_study_is_refused(tmp_path):
    out = tmp_path / "a.jsonl"
    run_tasks(rt_tasks.draw, rt_tasks.study(3, 0.0), out=out)
    before = out.read_text()
    other = [dict(t, n=51) for t in rt_tasks.study(3, 0.0)]  # same keys, other parameters
    with pytest.raises(MapofError, match="different study"):
        run_tasks(rt_tasks.draw, other, out=out)
    with pytest.raises(MapofError, match="different study"):
        run_tasks(rt_tasks.fails_on_b, rt_tasks.study(3, 0.0), out=out)  # other function
    assert out.read_text() == before
    notes = tmp_path / "notes.txt"
    notes.write_text("my notes")
    with pytest.raises(MapofError, match="not a mapof_hybrid study file"):
        run_tasks(rt_tasks.draw, rt_tasks.study(3, 0.0), out=notes)
    assert notes.read_text() == "my notes"


def test_a_failing_task_keeps_what_finished(tmp_path):
    out = tmp_path / "f.jsonl"
    tasks = [{"key": "a"}, {"key": "b"}, {"key": "c"}]
    with pytest.raises(ValueError, match="task b is broken"):
        run_tasks(rt_tasks.fails_on_b, tasks, out=out)
    assert [r["key"] for r in _lines(out)[1:]] == ["a"]


def test_bad_input_is_refused():
    with pytest.raises(ParameterError, match="appears twice"):
        run_tasks(dict, [{"key": "a"}, {"key": "a"}])
    with pytest.raises(ParameterError, match="str 'key'"):
        run_tasks(dict, [{"name": "a"}])
    with pytest.raises(ParameterError, match="workers must be"):
        run_tasks(dict, [{"key": "a"}], workers=0)
    with pytest.raises(ParameterError, match="cannot be sent to worker"):
        run_tasks(lambda t: t, [{"key": "a"}, {"key": "b"}], workers=2)
    with pytest.raises(MapofError, match="not JSON-serialisable"):
        run_tasks(lambda t: {"x": object()}, [{"key": "a"}])
    with pytest.raises(ParameterError, match="dask must be"):
        run_tasks(dict, [{"key": "a"}], dask="yes")


def test_two_worker_dask_local_cluster_gives_the_same_results(tmp_path):
    pytest.importorskip("distributed")
    tasks = rt_tasks.study(8, 0.0)
    got = run_tasks(rt_tasks.draw, tasks, workers=2, dask=True, chunk=2,
                    out=tmp_path / "d.jsonl")
    assert got == run_tasks(rt_tasks.draw, tasks)
    assert len(_lines(tmp_path / "d.jsonl")) == 1 + len(tasks)


def test_an_unreachable_scheduler_is_a_clear_error():
    pytest.importorskip("distributed")
    import dask

    with dask.config.set({"distributed.comm.timeouts.connect": "1s"}), \
            pytest.raises(MapofError, match="cannot reach the dask scheduler"):
        run_tasks(rt_tasks.draw, rt_tasks.study(2, 0.0), scheduler="tcp://127.0.0.1:9")


def test_missing_dask_is_a_clear_error(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    with pytest.raises(MapofError, match=r"pip install 'mapof_hybrid\[distributed\]'"):
        run_tasks(rt_tasks.draw, rt_tasks.study(2, 0.0), workers=2, dask=True)


def _children(pid: int) -> dict[int, str]:
    """``{pid: cmdline}`` of the live (non-zombie) children of ``pid`` (Linux /proc)."""
    out = {}
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            stat = (d / "stat").read_text()
            cmd = (d / "cmdline").read_bytes().replace(b"\0", b" ").decode()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[1].split()
        if int(fields[1]) == pid and fields[0] != "Z":
            out[int(d.name)] = cmd
    return out


def _alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux /proc")
def test_pool_workers_exit_when_their_parent_is_killed():
    # issue 21: kill -9 of `sweep --workers 2` left both pool workers alive and idle
    env = {**os.environ, "PYTHONPATH": f"{ROOT}{os.pathsep}{HERE}"}
    code = ("import rt_tasks; from mapof_hybrid.runtime import run_tasks; "
            "run_tasks(rt_tasks.draw, rt_tasks.study(40, 0.5), workers=2)")
    proc = subprocess.Popen([sys.executable, "-c", code], env=env, start_new_session=True)
    workers: dict[int, str] = {}
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and len(workers) < 2:
            workers = {p: c for p, c in _children(proc.pid).items() if "spawn_main" in c}
            time.sleep(0.1)
        assert len(workers) == 2, f"expected two pool workers, found {workers}"
        time.sleep(1.0)  # both busy with tasks or waiting on the queue
        os.kill(proc.pid, signal.SIGKILL)  # the parent only, not its process group
        proc.wait(timeout=30)
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and any(_alive(p) for p in workers):
            time.sleep(0.1)
        left = [p for p in workers if _alive(p)]
        assert not left, f"pool workers {left} outlived their parent"
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)  # whatever is left (the test then failed)
        except ProcessLookupError:
            pass


def test_a_worker_pool_is_kept_across_calls_and_stopped_on_close():
    from mapof_hybrid.runtime import WorkerPool

    tasks = rt_tasks.study(6, 0.0)
    with WorkerPool(2) as pool:
        a = run_tasks(rt_tasks.pid, [{"key": f"a{i}"} for i in range(6)], workers=2,
                      pool=pool)
        b = run_tasks(rt_tasks.pid, [{"key": f"b{i}"} for i in range(6)], workers=2,
                      pool=pool)
        same = run_tasks(rt_tasks.draw, tasks, workers=2, pool=pool)
        ex = pool.executor()
    pids_a, pids_b = {r["pid"] for r in a}, {r["pid"] for r in b}
    # two processes served both calls (a pool per call would have started four)
    assert len(pids_a | pids_b) <= 2 and os.getpid() not in pids_a
    assert same == run_tasks(rt_tasks.draw, tasks)  # results as in process
    with pytest.raises(RuntimeError):  # stopped on leaving the block
        ex.submit(int, 1)
    with pytest.raises(ParameterError, match="workers >= 2"):
        WorkerPool(1)
