"""Region certification, both leaf methods in one run: sub-boxes and time, and their ratio.

Run: ``python benchmarks/bench_region.py [--region-boxes N] [--tube-boxes N] [--workers N]``
(prints; no assertions). Cases: Scenario 1's start boxes of half-width 0.1, 0.25 and
0.5 m (at rest, around (-5, 2); issue 19's table) and Section V-B's start region of
Scenario 2 (x in [-7, -3], y in [-7, 9] at rest), each with ``--method set`` and
``--method tube`` under the paper's rules (COROLLARY), same budget per case. For each:
verdict, boxes examined, the area fractions (safe / unknown), CPU-ish wall time, and the
ratio tube / set of boxes and of time. Each region map is audited against 5000 seeded
uniform exact runs (:func:`mapof_hybrid.safety.region_audit.audit_region`): violating
starts in safe leaves and safe starts in unsafe leaves must both be 0. ``--prompt`` also
maps the region under the remedy PROMPT. The set method is
:func:`mapof_hybrid.reach.box_bound`. ``--quick`` keeps the 0.1 m box and a small region
budget only.
"""

from __future__ import annotations

import argparse
import os
import time

from mapof_hybrid import paper
from mapof_hybrid.safety.region import certify_region
from mapof_hybrid.safety.region_audit import audit_region
from mapof_hybrid.safety.space import preset_space


def _cases(quick: bool) -> list[tuple[str, object, tuple, tuple]]:
    x, y = paper.SCENARIO_1.start
    out = []
    for hw in (0.1,) if quick else (0.1, 0.25, 0.5):
        out.append((f"scenario1 +-{hw:g} m", paper.SCENARIO_1, (x - hw, y - hw, 0.0, 0.0),
                    (x + hw, y + hw, 0.0, 0.0)))
    sp = preset_space("scenario2")
    sc = sp.decode([0.5] * sp.dim, name="scenario2")
    out.append(("scenario2 region", sc, (sp.start.x[0], sp.start.y[0], 0.0, 0.0),
                (sp.start.x[1], sp.start.y[1], 0.0, 0.0)))
    return out


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--box-boxes", type=int, default=2000, help="budget of the boxes (2000)")
    p.add_argument("--region-boxes", type=int, default=400,
                   help="budget of the region (400; the done-when run of issue 19 is "
                   "unlimited in practice: pass 100000 with the set method)")
    p.add_argument("--workers", type=int, default=1)
    p.add_argument("--quick", action="store_true")
    p.add_argument("--prompt", action="store_true", help="also the region under PROMPT")
    p.add_argument("--audit", type=int, default=5000, help="exact runs per region audit")
    args = p.parse_args()
    methods = ["set", "tube"]
    load = os.getloadavg()[0]
    print(f"load average {load:.2f}; rules corollary (prompt where named), radius 0.05 m, "
          f"workers {args.workers}")
    print(f"{'case':>20} {'method':>6} {'verdict':>12} {'boxes':>6} {'safe':>7} "
          f"{'unknown':>7} {'time (s)':>9}")
    # the first call of a process compiles (or loads from numba's cache) the batch kernel
    # and builds zone tables: done once here, before any timing, so neither method pays it
    t0 = time.perf_counter()
    x, y = paper.SCENARIO_1.start
    for method in methods:
        certify_region(paper.SCENARIO_1, paper.GAINS, paper.GEOMETRY, paper.DWELL,
                       (x, y, 0.0, 0.0), (x + 1e-3, y + 1e-3, 0.0, 0.0), rules="corollary",
                       method=method, max_boxes=1, executor={"workers": 1})
    print(f"warm-up (batch kernel, zone tables; not counted): "
          f"{time.perf_counter() - t0:.2f} s")
    cases = [(n, sc, lo, hi, "corollary") for n, sc, lo, hi in _cases(args.quick)]
    if args.prompt:
        cases += [(f"{n} prompt", sc, lo, hi, "prompt") for n, sc, lo, hi, _ in cases[-1:]]
    for name, sc, lo, hi, rules in cases:
        region = "region" in name
        budget = args.region_boxes if region else args.box_boxes
        if args.quick and region:
            budget = min(budget, 40)
        row = {}
        for method in methods:
            t0 = time.perf_counter()
            m = certify_region(sc, paper.GAINS, paper.GEOMETRY, paper.DWELL, lo, hi,
                               rules=rules, method=method, max_boxes=budget,
                               executor={"workers": args.workers})
            dt = time.perf_counter() - t0
            row[method] = (m.boxes, dt)
            fr = m.area_fractions
            print(f"{name:>20} {method:>6} {m.verdict:>12} {m.boxes:>6} {fr['safe']:>7.1%} "
                  f"{fr['unknown']:>7.1%} {dt:>9.2f}", flush=True)
            if region and args.audit > 0:
                a = audit_region(m, sc, paper.GAINS, paper.GEOMETRY, paper.DWELL, n=args.audit)
                print(f"{'':>20} audit: {a.runs} exact runs, {a.violating} violating; "
                      f"violating in safe leaves {len(a.violating_in_safe)}, safe in unsafe "
                      f"leaves {len(a.safe_in_unsafe)} ({'sound' if a.sound else 'UNSOUND'})",
                      flush=True)
        if len(row) == 2:
            (bs, ts), (bt, tt) = row["set"], row["tube"]
            print(f"{name:>20} ratio tube/set: boxes {bt / bs:.1f}x, time {tt / ts:.1f}x")
    print(f"load average at the end {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
