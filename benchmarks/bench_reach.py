"""reach.box_bound: time per call and the box widths it certifies (prints only).

Run: ``python benchmarks/bench_reach.py [--budget S]``. Two parts, in one process:

* single calls on square start boxes at rest around Scenario 1's start (-5, 2) and
  around Scenario 2 starts (-5, 6), (-5, -6) (widths 0.05, 0.125, 0.25, 0.5, 1 m; rules
  COROLLARY and PROMPT): the verdict, the bounds and the time per call;
* a naive bisection of Scenario 2's start region x in [-7, -3], y in [-7, 9] at rest
  (0.5 m tiles, a box that is undecided is halved along ``split_hint`` down to 1/64 m),
  stopped after ``--budget`` seconds: boxes decided, area fractions decided / undecided /
  not reached. This is a stand-in for the region driver of safety/ (issue 19), to see
  what the leaf method alone gives; no parallelism.

The machine load (``os.getloadavg``) is printed beside the timings.
"""

from __future__ import annotations

import argparse
import os
import time
from collections import deque

from mapof_hybrid.model import paper
from mapof_hybrid.reach import box_bound

P = (paper.GAINS, paper.GEOMETRY, paper.DWELL)


def _call(sc, x, y, w, rules):
    lo, hi = (x - w / 2, y - w / 2, 0.0, 0.0), (x + w / 2, y + w / 2, 0.0, 0.0)
    t = time.perf_counter()
    b = box_bound(sc, *P, lo, hi, rules=rules)
    return b, time.perf_counter() - t


def singles() -> None:
    box_bound(paper.SCENARIO_2, *P, (-5, 6, 0, 0), (-5, 6, 0, 0), rules="corollary")  # warm
    box_bound(paper.SCENARIO_1, *P, (-5, 2, 0, 0), (-5, 2, 0, 0), rules="corollary")
    print(f"load {os.getloadavg()[0]:.2f}")
    for name, sc, (x, y) in (("S1", paper.SCENARIO_1, (-5.0, 2.0)),
                             ("S2", paper.SCENARIO_2, (-5.0, 6.0)),
                             ("S2", paper.SCENARIO_2, (-5.0, -6.0))):
        for rules in ("corollary", "prompt"):
            for w in (0.05, 0.125, 0.25, 0.5, 1.0):
                b, dt = _call(sc, x, y, w, rules)
                lb = "-" if b.clearance_lower_bound is None else f"{b.clearance_lower_bound:.4f}"
                ok = "certified" if b.reaches_target else "undecided"
                print(f"{name} ({x:g},{y:g}) {rules:9s} w={w:<5g} {ok:9s} lb={lb:7s} "
                      f"{dt * 1e3:7.1f} ms  {b.reason[:60]}")


def region(budget: float) -> None:
    sc = paper.SCENARIO_2
    q: deque[tuple[float, float, float, float]] = deque()
    x = -7.0
    while x < -3.0:
        y = -7.0
        while y < 9.0:
            q.append((x, y, x + 0.5, y + 0.5))
            y += 0.5
        x += 0.5
    total = 64.0
    area = {"safe": 0.0, "unsafe": 0.0, "undecided": 0.0}
    calls, t0 = 0, time.perf_counter()
    while q and time.perf_counter() - t0 < budget:
        x0, y0, x1, y1 = q.popleft()
        b = box_bound(sc, *P, (x0, y0, 0, 0), (x1, y1, 0, 0), rules="corollary")
        calls += 1
        a = (x1 - x0) * (y1 - y0)
        if b.reaches_target and b.clearance_lower_bound is not None:
            area["safe" if b.clearance_lower_bound > 0.05 else "undecided"] += a
            continue
        if b.clearance_upper_bound is not None and b.clearance_upper_bound < 0.05:
            area["unsafe"] += a
            continue
        if max(x1 - x0, y1 - y0) <= 1 / 64:
            area["undecided"] += a
            continue
        axis = b.split_hint if b.split_hint in (0, 1) else (0 if x1 - x0 >= y1 - y0 else 1)
        if axis == 0:
            xm = 0.5 * (x0 + x1)
            q.extend([(x0, y0, xm, y1), (xm, y0, x1, y1)])
        else:
            ym = 0.5 * (y0 + y1)
            q.extend([(x0, y0, x1, ym), (x0, ym, x1, y1)])
    dt = time.perf_counter() - t0
    left = sum((b[2] - b[0]) * (b[3] - b[1]) for b in q)
    print(f"region scenario2 corollary: {calls} calls in {dt:.1f} s "
          f"({dt / max(calls, 1) * 1e3:.1f} ms/call), load {os.getloadavg()[0]:.2f}")
    for k, v in area.items():
        print(f"  {k:9s} {v / total:7.2%}")
    print(f"  not reached {left / total:7.2%} (budget)")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--budget", type=float, default=120.0)
    args = ap.parse_args()
    singles()
    region(args.budget)


if __name__ == "__main__":
    main()
