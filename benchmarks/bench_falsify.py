"""Falsifiers side by side: uniform sampling (baseline), differential evolution, CMA-ES.

Run: ``python benchmarks/bench_falsify.py [--budget N] [--seeds K] [--space preset]``
(prints; no assertions). For each optimizer and each seed 0..K-1, on the same search
space and with the same simulation budget: the number of simulations to the first
violation of the minimum distance mu = 5 cm (Section V; "-" if none within the budget)
and the best (smallest) exact clearance found. The baseline is what a user would write
first: seeded uniform sampling of the space. Summary: median of each column over the
seeds, how many seeds found a violation, and the wall time per optimizer.
"""

from __future__ import annotations

import argparse
import statistics
import time

from mapof_hybrid.safety.falsify import OPTIMIZERS, falsify
from mapof_hybrid.safety.space import PRESETS, preset_space


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--budget", type=int, default=60, help="simulations per run (60)")
    p.add_argument("--seeds", type=int, default=5, help="seeds per optimizer (5)")
    p.add_argument("--space", default="scenario2", choices=sorted(PRESETS))
    p.add_argument("--workers", type=int, default=1)
    p.add_argument("--plot", metavar="FILE.png",
                   help="best robustness against simulations, one panel per optimizer")
    args = p.parse_args()
    space = preset_space(args.space)
    print(f"space {space.name!r} ({space.dim} free coordinates), budget {args.budget}, "
          f"seeds 0..{args.seeds - 1}, radius 0.05 m")
    print(f"{'optimizer':>9} {'seed':>4} {'first violation':>15} {'best clearance (m)':>19}"
          f" {'rejected':>8}")
    summary = []
    results = {}
    for opt in OPTIMIZERS:
        fvs, bests = [], []
        t0 = time.perf_counter()
        for seed in range(args.seeds):
            r = falsify(space, optimizer=opt, budget=args.budget, seed=seed,
                        workers=args.workers)
            results.setdefault(opt, []).append(r)
            fv = r.first_violation
            fvs.append(fv)
            bests.append(r.best_clearance)
            print(f"{opt:>9} {seed:>4} {('-' if fv is None else fv):>15} "
                  f"{r.best_clearance:>19.3e} {r.rejected:>8}", flush=True)
        wall = time.perf_counter() - t0
        found = [f for f in fvs if f is not None]
        summary.append((opt, found, bests, wall))
    print()
    print(f"{'optimizer':>9} {'violations':>10} {'median first violation':>22} "
          f"{'median best clearance (m)':>25} {'wall (s)':>8}")
    for opt, found, bests, wall in summary:
        med = f"{statistics.median(found):g}" if found else "-"
        print(f"{opt:>9} {len(found):>6}/{args.seeds:<3} {med:>22} "
              f"{statistics.median(bests):>25.3e} {wall:>8.1f}")
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from mapof_hybrid.report.safety_plots import plot_robustness_history

        fig, axes = plt.subplots(1, len(results), figsize=(5 * len(results), 4), sharey=True)
        for ax, (opt, rs) in zip(axes, results.items(), strict=True):
            plot_robustness_history(rs, ax)
            ax.set_title(f"{opt}, space {space.name!r}")
        fig.tight_layout()
        fig.savefig(args.plot, dpi=110)
        print(f"figure written to {args.plot}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
