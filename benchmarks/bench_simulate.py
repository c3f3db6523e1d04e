"""Exact hybrid simulator against the solve_ivp baseline (prints; no assertions).

Run: ``python benchmarks/bench_simulate.py``. Target: the exact simulator at least
10x faster than ``solve_ivp`` on Scenario 2 (all eight starts) at matched accuracy of
the switch times.

Baseline: what a user would write with scipy: DOP853 on the original closed loop
``xi'' = F_sigma(xi) - k_d xi'`` (Eq. 12), one terminal event per boundary, restarted
at every crossing (``simulate(..., method="solve_ivp")``). Accuracy: the exact
simulator locates crossings to 1e-13 s on the closed form; the baseline's switch
times are compared with it at each ``rtol`` (= ``atol``), and the ratio is reported
at the loosest ``rtol`` whose switch times agree with it to 1e-10 s.
"""

from __future__ import annotations

import time

import numpy as np

from mapof_hybrid import paper
from mapof_hybrid.sim.exact import simulate


def _runs(method: str, rtol: float = 1e-12):
    return [simulate(paper.SCENARIO_2.with_start(s), paper.GAINS, paper.GEOMETRY, paper.DWELL,
                     method=method, rtol=rtol) for s in paper.SCENARIO_2_STARTS]


def _best(fn, repeat: int = 3) -> tuple[float, object]:
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _max_dt(a, b) -> float:
    worst = 0.0
    for x, y in zip(a, b, strict=True):
        if [(e.from_mode, e.to_mode) for e in x.events] != [
            (e.from_mode, e.to_mode) for e in y.events
        ]:
            return float("inf")
        if x.events:
            worst = max(worst, float(np.max(np.abs(
                np.array([e.t for e in x.events]) - np.array([e.t for e in y.events])))))
    return worst


def main() -> None:
    _runs("exact")  # warm-up: imports, caches
    t_exact, exact = _best(lambda: _runs("exact"))
    print(f"Scenario 2, 8 starts, exact:            {t_exact * 1e3:8.1f} ms (best of 3)")
    chosen = None
    for rtol in (1e-8, 1e-9, 1e-10, 1e-12):
        t_ivp, ivp = _best(lambda rtol=rtol: _runs("solve_ivp", rtol), repeat=2)
        dt = _max_dt(exact, ivp)
        print(f"Scenario 2, 8 starts, solve_ivp rtol={rtol:.0e}: {t_ivp * 1e3:8.1f} ms, "
              f"max |switch time - exact| = {dt:.1e} s, ratio {t_ivp / t_exact:5.1f}x")
        if chosen is None and dt < 1e-10:
            chosen = (rtol, t_ivp)
    if chosen is not None:
        print(f"matched accuracy (switch times to 1e-10 s): solve_ivp rtol={chosen[0]:.0e}, "
              f"ratio {chosen[1] / t_exact:.1f}x (target >= 10x)")
    else:
        print("no solve_ivp tolerance matched the switch times to 1e-10 s")
    t1, _ = _best(lambda: simulate(paper.SCENARIO_1, paper.GAINS, paper.GEOMETRY, paper.DWELL),
                  repeat=5)
    print(f"Scenario 1, one run, exact:             {t1 * 1e3:8.2f} ms (best of 5)")


if __name__ == "__main__":
    main()
