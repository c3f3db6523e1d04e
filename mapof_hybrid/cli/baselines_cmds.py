"""Subcommand ``compare-controllers``: MAPOF against APF and CBF filters (docs/baselines.md)."""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from ..errors import MapofError
from ._common import write_json
from ._progress import add_quiet_argument, progress_bar
from ._runtime import add_executor_arguments, executor_kwargs


def _floats(text: str, what: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise MapofError(f"{what} must be comma-separated numbers, got {text!r}") from None


def _add_compare(sub: Any) -> None:
    p = sub.add_parser(
        "compare-controllers",
        help="MAPOF vs classical APF and CBF safety filters on the same random layouts: "
             "collisions, clearance, time, deadlock, chattering, step cost",
    )
    p.add_argument("--runs", type=int, default=200, help="random layouts (200)")
    p.add_argument("--seed", type=int, default=0, help="seed of the layouts and noise (0)")
    p.add_argument("--noise", type=float, default=0.0, metavar="SIGMA",
                   help="std of the position / obstacle measurement noise, m (0)")
    p.add_argument("--controllers", default=None,
                   help="comma-separated from mapof, mapof-zoh, mapof-nodwell, apf, cbf, "
                        "cbf-qp (default mapof,apf,cbf,cbf-qp; with noise "
                        "mapof-zoh,mapof-nodwell,apf,cbf,cbf-qp)")
    p.add_argument("--rate", type=float, default=100.0, help="control rate, Hz (100)")
    p.add_argument("--horizon", type=float, default=40.0, help="s per run (40)")
    p.add_argument("--sim", choices=["zoh", "continuous"], default="zoh",
                   help="baselines at the control rate (zoh, default) or with solve_ivp "
                        "(continuous: noise-free, ~1 s per run); mapof is always exact")
    p.add_argument("--noise-levels", default=None, metavar="S1,S2,...",
                   help="also run the noise study at these levels (sampled controllers)")
    p.add_argument("--noise-runs", type=int, default=None,
                   help="layouts per noise level (default min(runs, 50))")
    p.add_argument("--no-timing", action="store_true",
                   help="leave step_cost_us out (null): the JSON is then byte-identical "
                        "for the same seed")
    p.add_argument("--json", metavar="FILE", help="write the summary as JSON")
    p.add_argument("--plot", metavar="FILE.png",
                   help="clearance distributions, example trajectories, noise curves")
    add_executor_arguments(p)
    add_quiet_argument(p)


def _fmt(x: Any, spec: str = "8.3f") -> str:
    width = int(spec.split(".")[0])
    return f"{'-':>{width}}" if x is None else f"{x:{spec}}"


def _table(summary: dict[str, dict[str, Any]]) -> str:
    head = (f"{'controller':14s} {'collide':>7s} {'in r_m':>6s} {'clr p5':>8s} {'clr min':>8s} "
            f"{'reached':>7s} {'t_tgt':>7s} {'path':>7s} {'deadlk':>6s} {'sw/s':>6s} "
            f"{'TV med':>8s} {'flag':>5s} {'step us':>8s}")
    lines = [head, "-" * len(head)]
    for name, d in summary.items():
        lines.append(
            f"{name:14s} {d['collision_rate']:7.3f} {d['security_entry_rate']:6.3f} "
            f"{_fmt(d['clearance_p5'])} {_fmt(d['clearance_min'])} {d['reached_rate']:7.3f} "
            f"{_fmt(d['time_to_target_median'], '7.2f')} {_fmt(d['path_length_median'], '7.2f')} "
            f"{d['deadlock_rate']:6.3f} {d['switches_per_s']:6.3f} "
            f"{_fmt(d['control_tv_median'], '8.1f')} {d['flagged_steps']:5d} "
            f"{_fmt(d['step_cost_us'], '8.1f')}")
    return "\n".join(lines)


def _cmd_compare(args: argparse.Namespace) -> int:
    from ..studies.controllers import compare_controllers, noise_study

    names = None if args.controllers is None else [
        c.strip() for c in args.controllers.split(",") if c.strip()]
    levels = None if args.noise_levels is None else _floats(args.noise_levels, "--noise-levels")
    n_ctrl = len(names) if names else (5 if args.noise > 0 else 4)
    ex = executor_kwargs(args)
    workers = ex.pop("workers")
    t0 = time.perf_counter()
    with progress_bar(args, args.runs * n_ctrl, "compare-controllers") as advance:
        cmp_ = compare_controllers(args.runs, args.seed, noise=args.noise, controllers=names,
                                   rate=args.rate, horizon=args.horizon, workers=workers,
                                   timing=not args.no_timing, sim=args.sim,
                                   progress=advance, executor=ex)
    wall = time.perf_counter() - t0
    how = f"sampled at {cmp_.rate:g} Hz" if cmp_.sim == "zoh" else "solve_ivp"
    print(f"compare-controllers: {cmp_.runs} random layouts (seed {cmp_.seed}), paper gains, "
          f"noise {cmp_.noise:g} m, baselines {how} "
          f"(mapof: exact hybrid simulator), collision = clearance < {cmp_.mu:g} m")
    summary = cmp_.summary()
    print(_table(summary))
    print(f"({wall:.1f} s wall; step us is a timing: see docs/baselines.md)")
    payload: dict[str, Any] = cmp_.as_dict()
    study = None
    if levels:
        n = args.noise_runs or min(args.runs, 50)
        with progress_bar(args, n * 5 * len(levels), "noise study") as advance:
            study = noise_study(levels, n, args.seed, rate=args.rate, horizon=args.horizon,
                                workers=workers, progress=advance, executor=ex)
        print(f"noise study: {n} layouts per level")
        print(f"{'noise m':>8s} {'controller':14s} {'collide':>7s} {'clr p5':>8s} "
              f"{'reached':>7s} {'sw/s':>7s} {'TV med':>9s}")
        for r in study.rows:
            print(f"{r['noise']:8.3f} {r['controller']:14s} {r['collision_rate']:7.3f} "
                  f"{_fmt(r['clearance_p5'])} {r['reached_rate']:7.3f} "
                  f"{r['switches_per_s']:7.3f} {r['control_tv_median']:9.1f}")
        payload["noise_study"] = study.as_dict()
    if args.json:
        write_json(args.json, payload)
        print(f"JSON written to {args.json}")
    if args.plot:
        _plot(cmp_, study, args.plot)
        print(f"figure written to {args.plot}")
    return 0


def _plot(cmp_: Any, study: Any, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from ..studies.controllers import example_paths

    ncol = 4 if study is not None else 2
    fig, axes = plt.subplots(1, ncol, figsize=(5.5 * ncol, 5))
    ax = axes[0]
    names = list(cmp_.controllers)
    data = [[m.clearance for m in cmp_.metrics[n]] for n in names]
    ax.boxplot(data, whis=(5, 95))
    ax.set_xticks(range(1, len(names) + 1), names)
    ax.axhline(3.0, ls="--", c="grey", lw=0.8, label="r_m")
    ax.axhline(cmp_.mu, ls=":", c="red", lw=0.8, label="mu (collision)")
    ax.set_ylabel("minimum clearance, m")
    ax.set_title(f"clearance over {cmp_.runs} layouts (whiskers p5-p95)")
    ax.legend()
    # the layout on which MAPOF (or the first controller) comes closest to an obstacle
    first = cmp_.metrics[names[0]]
    i = int(np.argmin([m.clearance for m in first]))
    sc = cmp_.scenarios[i]
    paths = example_paths(sc, names, noise=cmp_.noise, seed=cmp_.seed, rate=cmp_.rate,
                          horizon=cmp_.horizon)
    ax = axes[1]
    for n, xy in paths.items():
        ax.plot(xy[:, 0], xy[:, 1], lw=1.2, label=n)
    for z in sc.obstacles:
        ax.add_patch(plt.Circle(z, 3.0, fill=False, ls="--", color="grey"))
        ax.plot(*z, "kx")
    ax.plot(*sc.start, "go")
    ax.plot(*sc.target, "r*", ms=10)
    ax.set_aspect("equal")
    ax.set_title(f"layout {i}: closest approach of {names[0]}")
    ax.legend(fontsize=8)
    if study is not None:
        worst = max(r["collision_rate"] for r in study.rows)
        for n in study.controllers:
            axes[2].plot(*study.curve(n, "clearance_p5"), "o-", label=n)
            axes[3].plot(*study.curve(n, "switches_per_s"), "o-", label=n)
        axes[2].axhline(cmp_.mu, ls=":", c="red", lw=0.8)
        axes[2].set(xlabel="noise std, m", ylabel="clearance p5, m",
                    title=f"clearance vs noise (collision rate <= {worst:.3f})")
        axes[3].set(xlabel="noise std, m", ylabel="switches per second",
                    title="switching (modes / CBF active set) vs noise")
        axes[3].legend(fontsize=8)
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


COMMANDS = {"compare-controllers": (_add_compare, _cmd_compare)}
