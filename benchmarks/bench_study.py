"""A study on the executor: runs/s on 1 and 2 workers, local pool and dask LocalCluster.

Run: ``python benchmarks/bench_study.py [--runs 2000] [--chunk 100]`` (prints; no
assertions). The study: ``--runs`` exact simulations (:func:`mapof_hybrid.sim.exact.simulate`)
of random admissible scenarios (:func:`~mapof_hybrid.validate.campaigns.random_scenario`),
``--chunk`` per task, each task seeded by :func:`~mapof_hybrid.runtime.task_seeds`, run
by :func:`~mapof_hybrid.runtime.run_tasks` on

* 1 worker in process (the baseline a user writes: a loop in one process),
* a local process pool of 2 (spawned workers),
* a dask ``LocalCluster`` of 1 and of 2 single-threaded worker processes;

wall time includes starting the workers (what a user waits for). ``cpu`` is the CPU time
of this process and its reaped children (pool workers, dask nannies and their workers),
and ``cores used`` = cpu / wall shows how much of the 2 cores the study actually got.
Every configuration must return the same results (checked); the speed-up of 2 workers
over 1 is printed for the pool and for dask, all in one run so the machine load is the
same. The machine has 2 cores shared with other work: the load average is printed beside.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from mapof_hybrid import paper
from mapof_hybrid.runtime import run_tasks, task_seeds


def simulate_chunk(task: dict) -> dict:
    """Simulate ``task["n"]`` random scenarios; per run: switches, time to target, clearance."""
    from mapof_hybrid.sim.exact import simulate
    from mapof_hybrid.validate.campaigns import random_scenario

    rng = np.random.default_rng(task["seed"])
    out = []
    for _ in range(task["n"]):
        sc = random_scenario(rng, paper.GEOMETRY)
        tr = simulate(sc, paper.GAINS, paper.GEOMETRY, paper.DWELL, horizon=40.0)
        out.append([tr.switches, tr.time_to_target,
                    min((d for d, _ in tr.min_distance), default=float("inf"))])
    return {"runs": out}


def _cpu() -> float:
    """CPU seconds of this process and of its finished (reaped) child processes."""
    import resource

    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(
        resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def _load() -> str:
    try:
        return " ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:  # pragma: no cover
        return "?"


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=2000)
    p.add_argument("--chunk", type=int, default=100)
    args = p.parse_args()
    n_tasks = -(-args.runs // args.chunk)
    sizes = [min(args.chunk, args.runs - i * args.chunk) for i in range(n_tasks)]
    tasks = [{"key": f"chunk {i}", "seed": s, "n": n}
             for i, (s, n) in enumerate(zip(task_seeds(0, n_tasks), sizes, strict=True))]
    try:
        import distributed  # noqa: F401

        have_dask = True
    except ImportError:
        have_dask = False
    configs = [("in process, 1 worker", {"workers": 1}),
               ("process pool, 2 workers", {"workers": 2})]
    if have_dask:
        configs += [("dask LocalCluster, 1 worker", {"workers": 1, "dask": True}),
                    ("dask LocalCluster, 2 workers", {"workers": 2, "dask": True})]
    print(f"study: {args.runs} exact simulations of random scenarios, {n_tasks} tasks of "
          f"<= {args.chunk}; load average before: {_load()} (2 cores)")
    rates: dict[str, float] = {}
    ref = None
    for name, kw in configs:
        t0, c0 = time.perf_counter(), _cpu()
        res = run_tasks(simulate_chunk, tasks, **kw)
        dt, cpu = time.perf_counter() - t0, _cpu() - c0
        same = ref is None or res == ref
        ref = ref or res
        rates[name] = args.runs / dt
        print(f"  {name:30s} {dt:7.1f} s wall  {rates[name]:7.1f} runs/s  cpu {cpu:6.1f} s "
              f"(cores used {cpu / dt:.2f})  identical results: {same}  (load {_load()})")
    r = rates
    print(f"speed-up of 2 workers over 1: process pool "
          f"{r['process pool, 2 workers'] / r['in process, 1 worker']:.2f}x"
          + (f", dask {r['dask LocalCluster, 2 workers'] / r['dask LocalCluster, 1 worker']:.2f}x"
             if have_dask else " (dask not installed)"))
    if not have_dask:
        print("dask: pip install 'mapof_hybrid[distributed]' to time the LocalCluster")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
