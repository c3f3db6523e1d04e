"""Timings of the LMI dwell-time certificates: fast route against reference route, one run.

Run: ``python benchmarks/bench_lmi.py [--repeat N]`` (prints; no assertions).

1. ``mapof-hybrid certify --gains paper`` (16 segments) in fresh processes, the two
   solver routes alternated (``--route reference``: the cvxpy model, plain bisection,
   Fraction / mpmath verification, i.e. the code before issue 13; ``--route fast``:
   Clarabel's own API with second-order cones, python-flint verification, a first probe
   at ``tol`` for T_D1, T_D2 bracketed from the lower bound). Wall time (best of N) and
   CPU time of the child (user + sys, less sensitive to other load on the machine), and
   the brackets of both routes, which must agree within the bisection tolerances
   (1e-4 s for T_D1, 1e-3 s for T_D2).
2. ``min_dwell_time`` for a 2-mode 2x2 pair, in process, both routes, and the bisection
   a user would write with cvxpy (a new problem per step, no re-verification).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np
from scipy.linalg import expm

PAIR = [np.array([[0.0, 1.0], [-10.0, -1.0]]), np.array([[0.0, 1.0], [-0.1, -0.5]])]
TOL = {"T_D1": 1e-4, "T_D2": 1e-3}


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


def cli_run(route: str, path: str) -> tuple[float, float, dict]:
    """One fresh ``certify --gains paper`` process: (wall s, child CPU s, JSON record)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    subprocess.run([sys.executable, "-m", "mapof_hybrid", "certify", "--gains", "paper",
                    "--quiet", "--route", route, "--json", path], check=True,
                   capture_output=True)
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    with open(path) as fh:
        return wall, cpu, json.load(fh)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=2, help="CLI runs per route (default 2)")
    ap.add_argument("--no-naive", action="store_true", help="skip the naive cvxpy bisection")
    args = ap.parse_args()
    print(f"load average: {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} "
          f"{os.getloadavg()[2]:.2f} on {os.cpu_count()} cores")
    res: dict[str, dict] = {r: {"wall": [], "cpu": [], "out": None} for r in ("reference", "fast")}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.repeat):
            for route in ("reference", "fast"):  # alternated: both see the same load
                wall, cpu, out = cli_run(route, os.path.join(tmp, f"{route}.json"))
                res[route]["wall"].append(wall)
                res[route]["cpu"].append(cpu)
                res[route]["out"] = out
    print("mapof-hybrid certify --gains paper (16 segments), fresh processes, best of "
          f"{args.repeat}:")
    for route in ("reference", "fast"):
        r = res[route]
        print(f"  {route:9s}: wall {min(r['wall']):7.3f} s   CPU {min(r['cpu']):7.3f} s")
    ref, fast = res["reference"], res["fast"]
    print(f"  speed-up  : wall x{min(ref['wall']) / min(fast['wall']):.1f}   "
          f"CPU x{min(ref['cpu']) / min(fast['cpu']):.1f}")
    ok = True
    for key in ("T_D1", "T_D2"):
        a, b = ref["out"][key], fast["out"][key]
        d_cert = abs(a["certified"] - b["certified"])
        d_low = abs(a["lower_bound"] - b["lower_bound"])
        same = d_cert <= TOL[key] and d_low <= TOL[key]
        ok &= same
        print(f"  {key}: reference [{a['lower_bound']:.5f}, {a['certified']:.5f}]  fast "
              f"[{b['lower_bound']:.5f}, {b['certified']:.5f}]  |diff| {d_low:.1e}, "
              f"{d_cert:.1e} (tol {TOL[key]:g}: {'same' if same else 'MOVED'})")
    print(f"  brackets agree within the bisection tolerance: {ok}")

    from mapof_hybrid.certify.lmi import min_dwell_time

    for route in ("reference", "fast"):  # warm-up: imports, caches
        min_dwell_time(PAIR, tol=1e-2, lower_bound=False, route=route)
    print("min_dwell_time, pair A_1=[[0,1],[-10,-1]], A_2=[[0,1],[-0.1,-0.5]], tol 1e-4, "
          "in process")
    for method in ("expm", "pwl"):
        kw = dict(tol=1e-4, lower_bound=False, method=method, segments=8)
        t_ref, c_ref = timed(lambda kw=kw: min_dwell_time(PAIR, route="reference", **kw))
        t_fast, c_fast = timed(lambda kw=kw: min_dwell_time(PAIR, **kw))
        print(f"  {method} reference: {t_ref:7.3f} s T = {c_ref.value:.5f}   fast: "
              f"{t_fast:7.3f} s T = {c_fast.value:.5f}   x{t_ref / t_fast:.1f}")
    t_full, c_full = timed(lambda: min_dwell_time(PAIR, tol=1e-4))
    print(f"  expm fast + lower-bound search: {t_full:7.3f} s "
          f"[{c_full.lower_bound:.5f}, {c_full.value:.5f}]")
    if not args.no_naive:
        t_naive, v_naive = timed(lambda: naive_min_dwell(PAIR), repeat=1)
        print(f"  naive cvxpy bisection (rebuild, no verification): {t_naive:7.3f} s "
              f"T = {v_naive:.5f}")
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
