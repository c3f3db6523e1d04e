"""Batch simulator against the loop over the reference and against solve_ivp (prints only).

Run: ``python benchmarks/bench_batch.py [--runs N] [--ivp-runs M] [--cold]``. Target
(issue 12): ``simulate_batch`` at least 20x the runs per second of the loop over
``simulate`` on the same random Scenario-2-like layouts, in the same process.

Layouts: 1-3 obstacles between a start on the left (x in [-8, -2] m) and a target on the
right (x in [38, 46] m), as in Scenario 2; half of the runs with Section V's gains, half
with gains drawn +-30 % around them; horizon 40 s. Three engines on the same layouts:

* loop: ``[simulate(sc, ...) for sc in layouts]`` (closed form + numpy, the reference);
* batch: ``simulate_batch(layouts, ...)`` (numba kernel, warm: compiled or loaded from
  numba's cache by a first call that is timed on its own);
* solve_ivp: ``simulate(..., method="solve_ivp", rtol=1e-10)`` (DOP853 with one terminal
  event per boundary, what a user would write with scipy), on the first ``--ivp-runs``.

The agreement of the batch with the loop (same switch sequences, terminations, largest
switch-time difference) is printed beside the timings, with the machine load. ``--cold``
also times the first call in a fresh process with an empty numba cache (compilation).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from mapof_hybrid import paper
from mapof_hybrid.errors import ParameterError
from mapof_hybrid.model.params import Scenario, check_scenario
from mapof_hybrid.sim.batch import simulate_batch
from mapof_hybrid.sim.exact import simulate
from mapof_hybrid.validate.campaigns import random_gains

G = paper.GEOMETRY
OPTS = dict(horizon=40.0, allow_close_obstacles=True)


def layouts(rng: np.random.Generator, n: int) -> list[Scenario]:
    out: list[Scenario] = []
    while len(out) < n:
        k = int(rng.integers(1, 4))
        xs = np.sort(rng.uniform(3.0, 32.0, size=k))
        sc = Scenario(start=(float(rng.uniform(-8, -2)), float(rng.uniform(-7, 9))),
                      target=(float(rng.uniform(38, 46)), float(rng.uniform(-3, 5))),
                      obstacles=tuple((float(x), float(rng.uniform(-3, 5))) for x in xs))
        try:
            check_scenario(sc, G, allow_close_obstacles=True)
        except ParameterError:
            continue
        out.append(sc)
    return out


def _first_call_in_fresh_process(cache_dir: str | None) -> float:
    code = ("import time; t = time.perf_counter(); from mapof_hybrid import paper; "
            "from mapof_hybrid.sim.batch import simulate_batch; "
            "simulate_batch([paper.SCENARIO_1], paper.GAINS, paper.GEOMETRY, paper.DWELL); "
            "print(time.perf_counter() - t)")
    env = dict(os.environ)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = cache_dir
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=300)
    p.add_argument("--ivp-runs", type=int, default=20)
    p.add_argument("--seed", type=int, default=12)
    p.add_argument("--cold", action="store_true",
                   help="also time a first call that compiles (empty numba cache)")
    a = p.parse_args()
    rng = np.random.default_rng(a.seed)
    scs = layouts(rng, a.runs)
    gains = [paper.GAINS if rng.random() < 0.5 else random_gains(rng) for _ in scs]
    print(f"load average at start: {os.getloadavg()[0]:.2f} (2 cores shared)")
    if a.cold:
        with tempfile.TemporaryDirectory() as d:
            print(f"first call, fresh process, empty numba cache (compile): "
                  f"{_first_call_in_fresh_process(d):8.1f} s")
    print(f"first call, fresh process, numba cache filled (load):  "
          f"{_first_call_in_fresh_process(None):8.2f} s")
    t0 = time.perf_counter()
    simulate_batch(scs[:1], gains[:1], G, paper.DWELL, **OPTS)
    print(f"first call in this process:                             "
          f"{time.perf_counter() - t0:8.2f} s")

    t0 = time.perf_counter()
    ref = [simulate(sc, g, G, paper.DWELL, **OPTS) for sc, g in zip(scs, gains, strict=True)]
    t_loop = time.perf_counter() - t0
    t_batch = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        res = simulate_batch(scs, gains, G, paper.DWELL, **OPTS)
        t_batch = min(t_batch, time.perf_counter() - t0)
    m = min(a.ivp_runs, len(scs))
    t0 = time.perf_counter()
    ivp = [simulate(sc, g, G, paper.DWELL, method="solve_ivp", rtol=1e-10, **OPTS)
           for sc, g in zip(scs[:m], gains[:m], strict=True)]
    t_ivp = time.perf_counter() - t0

    same = sum([e.to_mode for e in r.events] == [e.to_mode for e in tr.events]
               and r.termination is tr.termination for r, tr in zip(res, ref, strict=True))
    dt = max((abs(x.t - y.t) for r, tr in zip(res, ref, strict=True)
              for x, y in zip(r.events, tr.events, strict=False)), default=0.0)
    same_ivp = sum([e.to_mode for e in x.events] == [e.to_mode for e in y.events]
                   for x, y in zip(ivp, ref[:m], strict=True))
    r_loop, r_batch, r_ivp = len(scs) / t_loop, len(scs) / t_batch, m / t_ivp
    print(f"{len(scs)} layouts, {sum(len(s.obstacles) for s in scs) / len(scs):.2f} obstacles "
          f"and {np.mean([len(r.events) for r in res]):.2f} switches per run on average")
    print(f"loop over simulate:      {r_loop:9.1f} runs/s  ({1e3 / r_loop:7.2f} ms/run)")
    print(f"simulate_batch (warm):   {r_batch:9.1f} runs/s  ({1e3 / r_batch:7.3f} ms/run), "
          f"{sum(r.fallback for r in res)} runs handed to the reference")
    print(f"solve_ivp rtol=1e-10:    {r_ivp:9.1f} runs/s  ({1e3 / r_ivp:7.2f} ms/run, "
          f"first {m} layouts; same switch sequence as the reference in {same_ivp}/{m})")
    print(f"batch vs loop: same sequences and terminations in {same}/{len(scs)}, "
          f"max |switch time difference| {dt:.1e} s")
    print(f"ratio batch / loop:      {r_batch / r_loop:6.1f}x (target >= 20x)")
    print(f"ratio batch / solve_ivp: {r_batch / r_ivp:6.1f}x")
    print(f"load average at end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
