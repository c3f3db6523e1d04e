"""ARCH-COMP-style falsification table: every named requirement x every optimizer.

Run: ``python benchmarks/bench_requirements.py [--budget N] [--seeds K] [--speed]``.

For each requirement of :func:`mapof_hybrid.spec.requirements` and each optimizer
(random, DE, CMA-ES), ``K`` trials (seeds 0..K-1) at a fixed budget of ``N``
simulations, as in the ARCH-COMP falsification category: success rate (trials that
found a run with negative robustness), mean and median number of simulations to the
first violation (over the successful trials), best robustness (the lowest over the
trials; the median of the trials' best beside it). The search space is the preset
``scenario2`` (starts at rest around Section V-B's start line), except for the Scenario
1 narrative, which is about Scenario 1: its space is Scenario 1's start +-1 m.

``--speed`` also times DE and CMA-ES at budget 300 (seed 1) on the batch simulator and on
the loop over the reference simulator, in this process, with their best robustness
(issue 22: at least 10x, same best). Prints a markdown table and the load; asserts
nothing.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time

from mapof_hybrid import paper
from mapof_hybrid.safety.falsify import OPTIMIZERS, falsify
from mapof_hybrid.safety.space import Box, SearchSpace, preset_space
from mapof_hybrid.spec import requirements


def scenario1_space() -> SearchSpace:
    x, y = paper.SCENARIO_1.start
    return SearchSpace(start=Box((x - 1.0, x + 1.0), (y - 1.0, y + 1.0)),
                       target=Box.point(paper.SCENARIO_1.target),
                       obstacles=tuple(Box.point(z) for z in paper.SCENARIO_1.obstacles),
                       name="scenario1+-1m")


def _fmt(v: float) -> str:
    if math.isinf(v):
        return "+inf" if v > 0 else "-inf"
    return f"{v:+.4g}"


def table(budget: int, seeds: int) -> list[str]:
    rows = ["| requirement | space | optimizer | success | mean sims to 1st "
            "violation | median | best robustness (min / median) | CPU s |",
            "|---|---|---|---|---|---|---|---|"]
    for name, req in requirements().items():
        space = scenario1_space() if req.scenario == "scenario1" else preset_space("scenario2")
        for opt in OPTIMIZERS:
            firsts, bests = [], []
            t0 = time.process_time()
            for seed in range(seeds):
                r = falsify(space, optimizer=opt, budget=budget, seed=seed, requirement=name,
                            keep=1)
                bests.append(r.best[0].robustness)
                if r.first_violation is not None:
                    firsts.append(r.first_violation)
            cpu = time.process_time() - t0
            mean = f"{statistics.mean(firsts):.1f}" if firsts else "-"
            med = f"{statistics.median(firsts):g}" if firsts else "-"
            rows.append(f"| {name} ({req.unit}) | {space.name} | {opt} | "
                        f"{len(firsts)}/{seeds} | {mean} | {med} | {_fmt(min(bests))} / "
                        f"{_fmt(statistics.median(bests))} | {cpu:.1f} |")
            print(rows[-1], flush=True)
    return rows


def speed() -> list[str]:
    sp = preset_space("scenario2")
    rows = ["| optimizer | backend | CPU s | best robustness (m) | ratio |",
            "|---|---|---|---|---|"]
    falsify(sp, optimizer="random", budget=2, seed=0)  # load the numba kernel first
    for opt in ("de", "cmaes"):
        res = {}
        for be in ("reference", "auto"):
            t0 = time.process_time()
            r = falsify(sp, optimizer=opt, budget=300, seed=1, backend=be)
            res[be] = (time.process_time() - t0, r.best[0].robustness)
        ratio = res["reference"][0] / res["auto"][0]
        for be in ("reference", "auto"):
            label = "loop over simulate" if be == "reference" else "simulate_batch"
            rows.append(f"| {opt} | {label} | {res[be][0]:.2f} | {res[be][1]!r} | "
                        f"{'1' if be == 'reference' else f'{ratio:.1f}x'} |")
    return rows


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--budget", type=int, default=30)
    p.add_argument("--seeds", type=int, default=10)
    p.add_argument("--speed", action="store_true")
    args = p.parse_args()
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    falsify(preset_space("scenario2"), budget=2, seed=0)  # numba kernel loaded once
    t0 = time.perf_counter()
    rows = table(args.budget, args.seeds)
    print(f"\nbudget {args.budget} simulations per trial, {args.seeds} seeds, "
          f"{time.perf_counter() - t0:.0f} s wall, load average {os.getloadavg()[0]:.2f}\n")
    print("\n".join(rows))
    if args.speed:
        print()
        print("\n".join(speed()))
        print(f"\nload average after: {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
