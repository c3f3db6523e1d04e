"""Timings of the LMI dwell-time certificates (prints; no assertions).

Run: ``python benchmarks/bench_lmi.py`` (targets on a 2-core machine: ``min_dwell_time``
for a 2-mode 2x2 pair to tol 1e-4 under 2 s; ``mapof-hybrid certify --gains paper``
under 20 s).

Baseline: the bisection a user would write with cvxpy, building a new problem at every
step (no parameters) and trusting the solver's status (no re-verification).
"""

from __future__ import annotations

import subprocess
import sys
import time

import numpy as np
from scipy.linalg import expm

PAIR = [np.array([[0.0, 1.0], [-10.0, -1.0]]), np.array([[0.0, 1.0], [-0.1, -0.5]])]


def naive_min_dwell(As, tol=1e-4, T_max=20.0, eps=1e-6):
    """Geromel-Colaneri bisection rebuilding the cvxpy problem each step."""
    import cvxpy as cp

    def feasible(T):
        n = As[0].shape[0]
        P = [cp.Variable((n, n), symmetric=True) for _ in As]
        cons = []
        for i, A in enumerate(As):
            cons += [P[i] >> np.eye(n), A.T @ P[i] + P[i] @ A << -eps * np.eye(n)]
            E = expm(A * T)
            for j in range(len(As)):
                if j != i:
                    cons.append(E.T @ P[j] @ E - P[i] << -eps * np.eye(n))
        prob = cp.Problem(cp.Minimize(0), cons)
        prob.solve(solver=cp.CLARABEL)
        return prob.status == "optimal"

    lo, hi = 0.0, T_max
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if feasible(mid) else (mid, hi)
    return hi


def timed(f, repeat=3):
    best = np.inf
    out = None
    for _ in range(repeat):
        t = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t)
    return best, out


def main() -> None:
    from mapof_hybrid.certify.lmi import min_dwell_time

    min_dwell_time(PAIR, tol=1e-2, lower_bound=False)  # warm-up: imports, cvxpy caches
    t_naive, v_naive = timed(lambda: naive_min_dwell(PAIR))
    t_ours, c = timed(lambda: min_dwell_time(PAIR, tol=1e-4, lower_bound=False))
    t_full, c_full = timed(lambda: min_dwell_time(PAIR, tol=1e-4))
    t_pwl, c_pwl = timed(lambda: min_dwell_time(PAIR, method="pwl", segments=8, tol=1e-4,
                                                lower_bound=False))
    print("min_dwell_time, pair A_1=[[0,1],[-10,-1]], A_2=[[0,1],[-0.1,-0.5]], tol 1e-4")
    print(f"  naive cvxpy bisection (rebuild, no verification): {t_naive:7.3f} s  "
          f"T = {v_naive:.5f}")
    print(f"  expm, parametrised + verified                   : {t_ours:7.3f} s  "
          f"T = {c.value:.5f}  (x{t_naive / t_ours:.1f} vs naive)")
    print(f"  expm + lower-bound search                       : {t_full:7.3f} s  "
          f"[{c_full.lower_bound:.5f}, {c_full.value:.5f}]")
    print(f"  pwl, 8 segments, verified                       : {t_pwl:7.3f} s  "
          f"T = {c_pwl.value:.5f}")
    t = time.perf_counter()
    subprocess.run([sys.executable, "-m", "mapof_hybrid", "certify", "--gains", "paper"],
                   check=True, capture_output=True)
    print(f"mapof-hybrid certify --gains paper (fresh process): {time.perf_counter() - t:7.3f} s")


if __name__ == "__main__":
    main()
