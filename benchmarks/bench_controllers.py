"""Per-step cost of each controller in one run (prints; no assertions).

Run: ``python benchmarks/bench_controllers.py``. One ZOH run (100 Hz) of each
controller on the paper's Scenario 2 from (-5, 2); its ``step`` is then timed over the
recorded states (best of 3 passes), in microseconds per control step. The CBF QP is
timed three ways on the same states: through cvxpy + Clarabel at every step (the
parametrised problem built once, re-solved), with the exact shortcuts of
``CbfQp`` (cvxpy only where the box and a row bind), and the closed form
(``cbf_filter``, no box). Ratios are against the closed-form CBF. State the load
(``uptime``) next to the numbers: the machine is shared.
"""

from __future__ import annotations

import os
import time
from dataclasses import replace

import numpy as np

from mapof_hybrid.baselines import CbfQp, cbf_filter, make_controller, simulate_zoh
from mapof_hybrid.baselines.cbf import _rows, qp_solve_cvxpy
from mapof_hybrid.model import paper

SC = paper.SCENARIO_2.with_start((-5.0, 2.0))


def _time_steps(ctrl, run, n: int, repeat: int = 3) -> float:
    eta, zetas = SC.eta, SC.zetas
    best = float("inf")
    for _ in range(repeat):
        mem = ctrl.initial_memory()
        t0 = time.perf_counter()
        for k in range(n):
            _, _, _, mem = ctrl.step(mem, run.t[k], run.xi[k], run.v[k], eta, zetas)
        best = min(best, (time.perf_counter() - t0) / n)
    return best * 1e6


def main() -> None:
    print(f"load: {os.getloadavg()[0]:.2f} (1-min average, {os.cpu_count()} cores)")
    names = ("mapof-zoh", "mapof-nodwell", "apf", "cbf", "cbf-qp")
    cost = {}
    runs = {}
    for name in names:
        ctrl = make_controller(name, paper.GAINS, paper.GEOMETRY, paper.DWELL)
        run = simulate_zoh(SC, ctrl, rate=100.0)
        runs[name] = run
        n = min(len(run.u), 600 if name != "cbf-qp" else 200)
        cost[name] = _time_steps(ctrl, run, n)
        print(f"{name:14s} {cost[name]:9.1f} us/step over {n} steps of one run "
              f"({run.termination}, {len(run.u)} steps)")
    # the CBF QP three ways, on the same states (those of the closed-form CBF run)
    run = runs["cbf"]
    q = CbfQp.matched(paper.GAINS, paper.GEOMETRY)
    n = min(len(run.u), 200)
    t_full = _time_steps(replace(q, shortcut=False), run, n, repeat=2)
    t_short = _time_steps(q, run, n)
    A_b = [(_rows(q, run.xi[k], run.v[k], SC.zetas), q.nominal(run.xi[k], run.v[k], SC.eta))
           for k in range(n)]
    t0 = time.perf_counter()
    for _ in range(3):
        for (A, b, _), un in A_b:
            cbf_filter(un, A, b)
    t_cf = (time.perf_counter() - t0) / (3 * n) * 1e6
    err = max(float(np.max(np.abs(cbf_filter(un, A, b)[0] - qp_solve_cvxpy(un, A, b)[0])))
              for (A, b, _), un in A_b[:50])
    print(f"CBF QP, cvxpy + Clarabel every step: {t_full:9.1f} us/step")
    print(f"CBF QP, exact shortcuts (CbfQp):     {t_short:9.1f} us/step")
    print(f"CBF, closed form (solver only):      {t_cf:9.1f} us/step; max |closed form - cvxpy| "
          f"(no box) over 50 steps: {err:.1e} m/s^2")
    ref = cost["cbf"]
    print("ratios against the closed-form CBF step: " + ", ".join(
        f"{k} {v / ref:.2f}x" for k, v in cost.items()) + f", cvxpy QP {t_full / ref:.1f}x")
    print(f"load after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
