"""What a gain sweep computes at one gain point: the task function of :mod:`.sweep`.

:func:`sweep_point` takes a JSON task (gains, geometry, scenario, options) and returns
a JSON record with

* always: ``T_D2_tight``, Eq. (37) with the tight constants of
  :func:`~mapof_hybrid.bounds.dwell.dwell_report`, and ``nominal``: one simulation of
  the task's scenario (clearance, target reached, time to target);
* ``"certify"``: the LMI certificates of :mod:`mapof_hybrid.certify.lmi`: ``T_D1``
  (Geromel-Colaneri, modes 1-3) and the bracket ``[T_D2_lower, T_D2]`` of
  :func:`~mapof_hybrid.certify.lmi.min_recovery_dwell` (Corollary 1 rules). A sweep
  uses few segments of the piecewise-linear ``P(tau)`` (default 4) and a coarse
  bisection tolerance (1e-2 s) so that a grid stays affordable: the certified value
  is then larger (more conservative) than :func:`~mapof_hybrid.studies.compare_dwell_times`
  with 16 segments gives, never smaller than the truth;
* ``"falsify"``: the worst clearance *found*: the minimum over a seeded random sample of
  starts (common to every gain point, so cells differ by their gains, not their draw)
  of the minimum distance to the obstacles. It is an upper bound on the true worst
  clearance over all starts, not a proof of safety. ``method`` names the search
  (:data:`FALSIFIERS`: ``"sampled"``; a falsifier that searches, such as the one of
  :mod:`mapof_hybrid.safety`, is added there under its own name);
* ``"validate"``: the checks of :mod:`mapof_hybrid.validate.campaigns` on a seeded
  random campaign at these gains (no LMI certificates, for speed).

References: Archila, Vande Wouwer, Schiffer, Eq. (27), (37), Corollary 1, Section V.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ..errors import CertificateError, ParameterError, SimulationError
from ..model.params import DwellTimes, Gains, Geometry, Scenario, check_scenario

__all__ = ["FALSIFIERS", "WHAT", "clearance_of", "scenario_from_dict", "scenario_to_dict",
           "sweep_point", "worst_clearance_sampled"]

#: Evaluations a sweep can ask for at each gain point.
WHAT = ("certify", "falsify", "validate")


def scenario_to_dict(sc: Scenario) -> dict[str, Any]:
    """JSON form of a :class:`Scenario` (inverse of :func:`scenario_from_dict`)."""
    return {"start": list(sc.start), "target": list(sc.target),
            "obstacles": [list(o) for o in sc.obstacles],
            "start_velocity": list(sc.start_velocity), "name": sc.name}


def scenario_from_dict(d: dict[str, Any]) -> Scenario:
    return Scenario(start=tuple(d["start"]), target=tuple(d["target"]),
                    obstacles=tuple(tuple(o) for o in d["obstacles"]),
                    start_velocity=tuple(d.get("start_velocity", (0.0, 0.0))),
                    name=d.get("name", "sweep"))


def clearance_of(tr: Any) -> tuple[float, str]:
    """Minimum distance of an exact trajectory to its obstacles (m) and how it was computed:
    :func:`mapof_hybrid.sim.clearance.trajectory_clearance` (zeros of
    ``(xi - zeta) . xi'`` on the closed-form arcs, never sampled)."""
    from ..sim.clearance import trajectory_clearance

    return float(trajectory_clearance(tr).distance), "exact (sim.clearance)"


def _simulate(sc: Scenario, gains: Gains, geometry: Geometry, dwell: DwellTimes,
              horizon: float) -> Any:
    from ..sim.exact import simulate

    return simulate(sc, gains, geometry, dwell, horizon=horizon)


def _starts(rng: np.random.Generator, base: Scenario, geometry: Geometry,
            n: int) -> list[Scenario]:
    """``n`` admissible starts around the target at 0.5-1.5x the base start's distance,
    outside every detection disk (so the clearance measures the controller, not a start
    drawn next to an obstacle)."""
    eta = np.asarray(base.target, dtype=float)
    L = float(np.hypot(*(np.asarray(base.start, dtype=float) - eta)))
    out: list[Scenario] = []
    for _ in range(100 * n):
        if len(out) == n:
            break
        r, phi = rng.uniform(0.5 * L, 1.5 * L), rng.uniform(0.0, 2 * math.pi)
        sc = base.with_start((float(eta[0] + r * math.cos(phi)),
                              float(eta[1] + r * math.sin(phi))), name=f"start {len(out)}")
        if any(math.dist(sc.start, z) < geometry.r_d for z in base.obstacles):
            continue
        try:
            check_scenario(sc, geometry)
        except ParameterError:
            continue
        out.append(sc)
    if len(out) < n:
        raise ParameterError(f"only {len(out)} of {n} admissible starts drawn around the "
                             f"target {base.target}")
    return out


def worst_clearance_sampled(gains: Gains, geometry: Geometry, dwell: DwellTimes,
                            scenario: Scenario, *, samples: int, seed: int,
                            horizon: float) -> dict[str, Any]:
    """Minimum clearance over ``samples`` seeded random starts (``"sampled"`` falsifier).

    Returns
    -------
    dict
        ``worst_clearance`` (m; an upper bound on the true worst over all starts),
        ``worst_start``, ``samples``, ``failed`` (runs the simulator could not finish),
        ``clearance`` (how distances were computed).
    """
    rng = np.random.default_rng(seed)
    worst, where, how, failed = math.inf, None, "", 0
    for sc in _starts(rng, scenario, geometry, samples):
        try:
            tr = _simulate(sc, gains, geometry, dwell, horizon)
        except SimulationError:
            failed += 1
            continue
        d, how = clearance_of(tr)
        if d < worst:
            worst, where = d, list(sc.start)
    return {"worst_clearance": worst, "worst_start": where, "samples": samples,
            "failed": failed, "clearance": how, "method": "sampled"}


#: Falsifiers by name: ``f(gains, geometry, dwell, scenario, *, samples, seed, horizon)``
#: returning at least ``worst_clearance`` (m) and ``worst_start``. The extension point for
#: a search-based falsifier.
FALSIFIERS: dict[str, Callable[..., dict[str, Any]]] = {"sampled": worst_clearance_sampled}


def _certify(gains: Gains, dwell: DwellTimes, T_t: float, segments: int, tol: float,
             bracket: bool) -> dict[str, Any]:
    from ..certify.lmi import min_dwell_time, min_recovery_dwell
    from ..model.modes import block_matrix

    stable = {m: block_matrix(gains, m) for m in (1, 2, 3)}
    t1 = min_dwell_time(stable, method="expm", tol=1e-3, lower_bound=False).value
    out: dict[str, Any] = {"T_D1": t1, "T_D2": math.inf, "T_D2_lower": None,
                           "segments": segments, "tol": tol, "error": None}
    try:
        c = min_recovery_dwell(gains, T_D1=dwell.T_D1, T_t=T_t, segments=segments,
                               lower_bound=bracket, tol=tol)
        out["T_D2"], out["T_D2_lower"] = c.value, c.lower_bound
    except CertificateError as exc:
        out["error"] = str(exc)
    return out


def _validate(gains: Gains, geometry: Geometry, dwell: DwellTimes, T_t: float, runs: int,
              seed: int, horizon: float) -> dict[str, Any]:
    from ..validate.campaigns import PREMISE_IDS, _run_cases, random_scenario

    rng = np.random.default_rng(seed)
    cases: list[tuple[str, Scenario, Gains, dict[str, Any]]] = []
    for i in range(runs):
        sc = random_scenario(rng, geometry, name=f"random {i}")
        cases.append((sc.name, sc, gains, {"index": i}))
    rep = _run_cases(cases, geometry=geometry, dwell=dwell, T_t=T_t, horizon=horizon,
                     use_certificates=False, time_limit=10.0)
    bad = len(rep.violations)
    fails = {cid: d["violations_premises_hold"] for cid, d in rep.summary.items()
             if cid not in PREMISE_IDS and d["violations_premises_hold"]}
    return {"runs": runs, "validated": len(rep.reports), "violating_runs": bad,
            "failures_premises_hold": fails, "summary": rep.summary}


def sweep_point(task: dict[str, Any]) -> dict[str, Any]:
    """Evaluate one gain point (the task function of a sweep; see the module docstring)."""
    from ..bounds.dwell import dwell_report
    from ..model import paper

    gains = Gains(**task["gains"])
    geometry = Geometry(**task["geometry"])
    dwell = DwellTimes(**task["dwell"])
    scenario = scenario_from_dict(task["scenario"])
    T_t, horizon = float(task["T_t"]), float(task["horizon"])
    rep = dwell_report(gains, geometry, paper.RHO, paper.MU_MIN, T_t=T_t, labels=("tight",))
    out: dict[str, Any] = {"gains": task["gains"],
                           "T_D2_tight": rep.by_label["tight"].T_D2_corollary}
    try:
        tr = _simulate(scenario, gains, geometry, dwell, horizon)
        d, how = clearance_of(tr)
        out["nominal"] = {"min_clearance": d, "clearance": how, "reached": tr.reached_target,
                          "time_to_target": tr.time_to_target,
                          "termination": tr.termination.value}
    except SimulationError as exc:
        out["nominal"] = {"min_clearance": None, "reached": False, "time_to_target": None,
                          "termination": "error", "error": str(exc)}
    what = task["what"]
    if "certify" in what:
        c = task["certify"]
        out["certify"] = _certify(gains, dwell, T_t, c["segments"], c["tol"], c["bracket"])
    if "falsify" in what:
        f = task["falsify"]
        out["falsify"] = FALSIFIERS[f["method"]](gains, geometry, dwell, scenario,
                                                 samples=f["samples"], seed=f["seed"],
                                                 horizon=horizon)
    if "validate" in what:
        v = task["validate"]
        out["validate"] = _validate(gains, geometry, dwell, T_t, v["runs"], v["seed"], horizon)
    return out
