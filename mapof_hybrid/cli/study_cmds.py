"""Subcommands that run studies on the executor: ``sweep``."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from ..errors import MapofError
from ._common import write_json
from ._progress import add_quiet_argument, progress_bar
from ._runtime import add_executor_arguments, executor_kwargs


def parse_range(text: str) -> list[float]:
    """``LO:HI:N`` -> N values from LO to HI (linear, both included); ``V`` -> [V].

    Raises
    ------
    MapofError
        Not of that form, or N < 1.
    """
    parts = text.split(":")
    try:
        if len(parts) == 1:
            return [float(parts[0])]
        if len(parts) == 3:
            lo, hi, n = float(parts[0]), float(parts[1]), int(parts[2])
            if n >= 1 and math.isfinite(lo) and math.isfinite(hi):
                return [lo] if n == 1 else [lo + (hi - lo) * i / (n - 1) for i in range(n)]
    except ValueError:
        pass
    raise MapofError(f"expected a gain range LO:HI:N (N >= 1 values) or one value, got {text!r}")


def _add_sweep(sub: Any) -> None:
    p = sub.add_parser(
        "sweep",
        help="gain sweep on the executor: certified T_D2 bracket, worst clearance found, "
        "time to target and validation over a grid of gains (resumable with --out)",
    )
    for name in ("k-eta", "k-zeta", "k-d", "k-g"):
        p.add_argument(f"--{name}", default=None, metavar="LO:HI:N",
                       help=f"values of {name.replace('-', '_')} (N from LO to HI, or one "
                       "value); default the paper's")
    p.add_argument("--what", default="certify", metavar="LIST",
                   help="comma-separated subset of certify,falsify,validate (default certify)")
    p.add_argument("--segments", type=int, default=4,
                   help="certify: segments of P(tau) (4: coarse so a sweep is affordable; "
                   "the certified T_D2 is then conservative)")
    p.add_argument("--samples", type=int, default=16,
                   help="falsify: random starts per gain point (16)")
    p.add_argument("--runs", type=int, default=8,
                   help="validate: random scenarios per gain point (8)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random starts and runs")
    p.add_argument("--horizon", type=float, default=60.0, metavar="SECONDS")
    p.add_argument("--json", metavar="FILE", help="write the records of every point as JSON")
    p.add_argument("--plot", metavar="FILE.png", help="heat maps over the (at most two) "
                   "swept gains")
    add_executor_arguments(p)
    add_quiet_argument(p)


def _cmd_sweep(args: argparse.Namespace) -> int:
    from ..studies.sweep import run_sweep

    axes = {n: parse_range(getattr(args, n)) for n in ("k_eta", "k_zeta", "k_d", "k_g")
            if getattr(args, n) is not None}
    if not axes:
        raise MapofError("give at least one of --k-eta, --k-zeta, --k-d, --k-g as LO:HI:N")
    what = tuple(w.strip() for w in args.what.split(",") if w.strip())
    n = math.prod(len(v) for v in axes.values())
    with progress_bar(args, n, "sweep", unit="point") as advance:
        r = run_sweep(axes, what=what, segments=args.segments, samples=args.samples,
                      runs=args.runs, seed=args.seed, horizon=args.horizon,
                      progress=advance, **executor_kwargs(args))
    names = list(axes)
    head = "".join(f"{x:>9s}" for x in names)
    print(f"sweep over {' x '.join(f'{k} ({len(v)})' for k, v in axes.items())}: {n} points, "
          f"evaluations: {', '.join(r.what) or 'nominal run only'}")
    cols = [("T_D2 tight", "T_D2_tight")]
    if "certify" in r.what:
        cols += [("T_D2 lower", "certify.T_D2_lower"), ("T_D2 cert", "certify.T_D2")]
    cols.append(("clear nom", "nominal.min_clearance"))
    if "falsify" in r.what:
        cols.append(("worst clr", "falsify.worst_clearance"))
    cols.append(("t target", "nominal.time_to_target"))
    if "validate" in r.what:
        cols.append(("viol runs", "validate.violating_runs"))
    print(head + "".join(f"{c:>11s}" for c, _ in cols))
    fields = [r.field(path).ravel() for _, path in cols]
    for i, rec in enumerate(r.points):
        print("".join(f"{rec['gains'][x]:9.4g}" for x in names)
              + "".join(f"{f[i]:11.4g}" for f in fields))
    print("T_D2 in s (inf: none certified up to 60 s), clearances in m (worst clr: the worst "
          "found over random starts, an upper bound on the true worst), t target in s "
          "(nan: not reached)")
    if args.study_out:
        print(f"results in {args.study_out} (rerun the same command to resume)")
    if args.json:
        write_json(args.json, {"axes": {k: list(v) for k, v in axes.items()},
                               "what": list(r.what), "points": list(r.points)})
        print(f"JSON written to {args.json}")
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from ..report.heatmaps import plot_sweep_heatmaps

        fig = plot_sweep_heatmaps(r)
        Path(args.plot).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(args.plot, dpi=120)
        plt.close(fig)
        print(f"figure written to {args.plot}")
    return 0


COMMANDS = {
    "sweep": (_add_sweep, _cmd_sweep),
}
