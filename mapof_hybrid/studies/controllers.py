"""MAPOF against the controllers a user would pick instead, on the same random layouts.

:func:`compare_controllers` runs every controller of
:mod:`mapof_hybrid.baselines.registry` on ``runs`` random admissible scenarios drawn
one after another by :func:`mapof_hybrid.validate.campaigns.random_scenario` from
``numpy.random.default_rng(seed)`` (the generator of the other campaigns), with the
paper's gains, geometry and dwell times, and summarises the metrics of
:class:`mapof_hybrid.baselines.metrics.RunMetrics` per controller.
:func:`noise_study` repeats it over measurement-noise levels for the sampled-data
controllers. Each (run, controller) is one task of a top-level, picklable function
(:func:`controller_task`) run by :func:`mapof_hybrid.runtime.run_tasks` (in process, on
a local pool or on dask.distributed; resumable with a JSONL ``out`` file).

Reproducibility: the layouts depend only on ``seed``; the noise of run ``i`` comes from
the ``i``-th child of ``numpy.random.SeedSequence(seed)``
(:func:`mapof_hybrid.runtime.task_seeds`) and is the same stream for every controller.
The per-step cost (:func:`step_costs`) is a wall-clock timing and
the only non-deterministic number; ``timing=False`` leaves it out.

Units: m, s, microseconds for step costs.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..baselines.metrics import MU_COLLISION, RunMetrics
from ..baselines.registry import CONTROLLERS, make_controller, run_controller
from ..errors import ParameterError
from ..model import paper
from ..model.params import Scenario
from ..runtime import run_tasks, task_seeds

__all__ = [
    "DEFAULT_CONTROLLERS",
    "NOISY_CONTROLLERS",
    "ControllerComparison",
    "NoiseStudy",
    "compare_controllers",
    "controller_task",
    "example_paths",
    "noise_study",
    "random_layouts",
    "step_costs",
    "summarize_metrics",
]

#: Controllers of ``compare-controllers`` without noise.
DEFAULT_CONTROLLERS: tuple[str, ...] = ("mapof", "apf", "cbf", "cbf-qp")
#: Controllers that can see noisy measurements (``mapof`` is the exact simulator).
NOISY_CONTROLLERS: tuple[str, ...] = ("mapof-zoh", "mapof-nodwell", "apf", "cbf", "cbf-qp")


def random_layouts(runs: int, seed: int) -> list[Scenario]:
    """``runs`` admissible scenarios from ``default_rng(seed)``, drawn one after another."""
    from ..validate.campaigns import random_scenario

    rng = np.random.default_rng(seed)
    return [random_scenario(rng, paper.GEOMETRY, name=f"random {seed}/{i}") for i in range(runs)]


def _scenario_record(sc: Scenario) -> dict[str, Any]:
    return {"start": list(sc.start), "target": list(sc.target),
            "obstacles": [list(o) for o in sc.obstacles], "name": sc.name}


def controller_task(task: dict[str, Any]) -> dict[str, Any]:
    """One (run, controller): a JSON-able task in, the run's metrics out (picklable).

    Task keys: ``key``, ``controller``, ``scenario`` (start, target, obstacles, name),
    ``noise``, ``noise_seed``, ``rate``, ``horizon``, ``mu``, optionally ``sim``.
    """
    sc = Scenario(**task["scenario"])
    noise = float(task["noise"])
    rng = np.random.default_rng(int(task["noise_seed"])) if noise > 0 else None
    m, _ = run_controller(task["controller"], sc, paper.GAINS, paper.GEOMETRY, paper.DWELL,
                          rate=float(task["rate"]), horizon=float(task["horizon"]),
                          noise=noise, rng=rng, mu=float(task["mu"]),
                          sim=str(task.get("sim", "zoh")))
    return m.as_dict()


def _pct(x: Sequence[float], q: float) -> float | None:
    a = np.asarray([v for v in x if math.isfinite(v)], dtype=float)
    return float(np.percentile(a, q)) if len(a) else None


def summarize_metrics(ms: Sequence[RunMetrics], r_m: float) -> dict[str, Any]:
    """Per controller: the rates, percentiles and medians of the JSON ``controllers`` map."""
    n = len(ms)
    clear = [m.clearance for m in ms]
    ttt = [m.time_to_target for m in ms if m.time_to_target is not None]
    return {
        "collision_rate": sum(m.collision for m in ms) / n,
        "security_entry_rate": sum(m.clearance < r_m for m in ms) / n,
        "clearance_p5": _pct(clear, 5.0),
        "clearance_min": min(clear),
        "clearance_median": _pct(clear, 50.0),
        "reached_rate": sum(m.reached for m in ms) / n,
        "time_to_target_median": float(np.median(ttt)) if ttt else None,
        "path_length_median": float(np.median([m.path_length for m in ms])),
        "deadlock_rate": sum(m.deadlock for m in ms) / n,
        "switches_per_s": float(np.mean([m.switches_per_s for m in ms])),
        "control_tv_median": float(np.median([m.control_tv for m in ms])),
        "flagged_steps": int(sum(m.flagged_steps for m in ms)),
        "terminations": {t: sum(m.termination == t for m in ms)
                         for t in sorted({m.termination for m in ms})},
    }


@dataclass(frozen=True, eq=False)
class ControllerComparison:
    """Result of :func:`compare_controllers`.

    Attributes
    ----------
    runs, seed, noise, rate, horizon, mu, sim
        The campaign (``rate`` in Hz of the sampled controllers; ``mapof`` is exact).
    controllers : tuple of str
    metrics : dict name -> tuple of RunMetrics
        In run order.
    step_cost_us : dict name -> float, or None
        Mean wall-clock cost of one control step (:func:`step_costs`).
    scenarios : tuple of Scenario
    """

    runs: int
    seed: int
    noise: float
    rate: float
    horizon: float
    mu: float
    sim: str
    controllers: tuple[str, ...]
    metrics: dict[str, tuple[RunMetrics, ...]] = field(repr=False)
    step_cost_us: dict[str, float] | None
    scenarios: tuple[Scenario, ...] = field(repr=False)

    def summary(self) -> dict[str, dict[str, Any]]:
        out = {}
        for name in self.controllers:
            d = summarize_metrics(self.metrics[name], paper.GEOMETRY.r_m)
            d["step_cost_us"] = None if self.step_cost_us is None else self.step_cost_us[name]
            out[name] = d
        return out

    def as_dict(self, *, include_runs: bool = False) -> dict[str, Any]:
        """The JSON of ``compare-controllers --json``."""
        d: dict[str, Any] = {
            "runs": self.runs, "seed": self.seed, "noise": self.noise, "rate_hz": self.rate,
            "horizon": self.horizon, "mu": self.mu, "sim": self.sim,
            "controllers": self.summary(),
            "timing_note": "step_cost_us is a wall-clock timing (the only non-deterministic "
                           "field); null with --no-timing",
        }
        if include_runs:
            d["per_run"] = {n: [m.as_dict() for m in self.metrics[n]] for n in self.controllers}
        return d


def _check_names(controllers: Sequence[str], noise: float) -> tuple[str, ...]:
    names = tuple(controllers)
    if not names:
        raise ParameterError("controllers must name at least one controller")
    bad = [c for c in names if c not in CONTROLLERS]
    if bad:
        raise ParameterError(f"unknown controller(s) {bad}; choose from {', '.join(CONTROLLERS)}")
    if noise > 0 and "mapof" in names:
        raise ParameterError("'mapof' is the exact simulator (exact measurements); with "
                             "noise > 0 use mapof-zoh and mapof-nodwell")
    return names


def compare_controllers(
    runs: int = 200, seed: int = 0, *, noise: float = 0.0,
    controllers: Sequence[str] | None = None, rate: float = 100.0, horizon: float = 40.0,
    mu: float = MU_COLLISION, workers: int = 1, timing: bool = True, sim: str = "zoh",
    progress: Callable[[int], None] | None = None, executor: Mapping[str, Any] | None = None,
) -> ControllerComparison:
    """Every controller on the same ``runs`` random layouts (module docstring).

    Parameters
    ----------
    runs : int
        >= 1.
    seed : int
    noise : float, default 0
        Standard deviation of the position and obstacle measurement noise, m.
    controllers : sequence of str, optional
        Default :data:`DEFAULT_CONTROLLERS` (``NOISY_CONTROLLERS`` with noise).
    rate : float
        Control rate of the sampled controllers, Hz.
    horizon : float
        s per run.
    mu : float
        Collision radius, m.
    workers : int
        Parallel processes (:func:`mapof_hybrid.runtime.run_tasks`).
    timing : bool
        Measure :func:`step_costs` (a timing: not reproducible).
    sim : {"zoh", "continuous"}
        How the baselines run (``mapof`` is always the exact simulator): at ``rate``
        Hz, or with ``solve_ivp`` (noise-free; ``mapof-zoh``, ``mapof-nodwell`` refused;
        about 1 s per run).
    progress : callable, optional
        Called with 1 after each task.
    executor : mapping, optional
        Further keyword arguments of :func:`~mapof_hybrid.runtime.run_tasks`
        (``scheduler``, ``dask``, ``out``: a JSONL file that makes the campaign resumable).

    Raises
    ------
    ParameterError
        ``runs < 1``, ``workers < 1``, negative noise, unknown controller, ``mapof``
        with noise.
    """
    if not (isinstance(runs, int | np.integer) and runs >= 1):
        raise ParameterError(f"runs must be an integer >= 1, got {runs!r}")
    if not (isinstance(workers, int | np.integer) and workers >= 1):
        raise ParameterError(f"workers must be an integer >= 1, got {workers!r}")
    if not (math.isfinite(noise) and noise >= 0):
        raise ParameterError(f"noise must be finite and >= 0, got {noise!r}")
    names = _check_names(controllers or (NOISY_CONTROLLERS if noise > 0
                                         else DEFAULT_CONTROLLERS), noise)
    if sim not in ("zoh", "continuous"):
        raise ParameterError(f"sim must be 'zoh' or 'continuous', got {sim!r}")
    if sim == "continuous" and (noise > 0 or {"mapof-zoh", "mapof-nodwell"} & set(names)):
        raise ParameterError("sim='continuous' runs without noise and without the "
                             "sampled-data MAPOF variants (mapof-zoh, mapof-nodwell)")
    scs = random_layouts(int(runs), seed)
    seeds = task_seeds(seed, int(runs))
    tasks = [{"key": f"seed {seed} noise {noise:g} sim {sim} run {i} {c}", "controller": c,
              "scenario": _scenario_record(sc),
              "noise": float(noise), "noise_seed": seeds[i], "rate": float(rate),
              "horizon": float(horizon), "mu": float(mu), "sim": sim}
             for i, sc in enumerate(scs) for c in names]
    kw: dict[str, Any] = {"chunk": 4, **(executor or {})}
    res = run_tasks(controller_task, tasks, workers=int(workers), progress=progress, **kw)
    per: dict[str, list[RunMetrics]] = {c: [] for c in names}
    for t, r in zip(tasks, res, strict=True):
        r = dict(r)
        r["clearance_per_obstacle"] = tuple(r["clearance_per_obstacle"])
        per[str(t["controller"])].append(RunMetrics(**r))
    costs = step_costs(names, scs[0], rate=rate) if timing else None
    return ControllerComparison(
        runs=int(runs), seed=int(seed), noise=float(noise), rate=float(rate),
        horizon=float(horizon), mu=float(mu), sim=sim, controllers=names,
        metrics={c: tuple(v) for c, v in per.items()}, step_cost_us=costs,
        scenarios=tuple(scs))


def step_costs(controllers: Sequence[str], scenario: Scenario, *, rate: float = 100.0,
               steps: int = 200) -> dict[str, float]:
    """Mean wall-clock cost of one control step, microseconds (a timing, not a result).

    Each controller's sampled version is run on ``scenario`` (``mapof``: the
    sampled-data MAPOF, its on-board law) and then its ``step`` is timed over the
    first ``steps`` recorded states. ``cbf-qp`` is timed with ``shortcut=False``: one
    cvxpy + Clarabel solve per step, what the QP costs when it is solved every step.
    """
    from dataclasses import replace

    from ..baselines.cbf import CbfQp
    from ..baselines.zoh import simulate_zoh

    out: dict[str, float] = {}
    for name in controllers:
        ctrl = make_controller(name, paper.GAINS, paper.GEOMETRY, paper.DWELL)
        run = simulate_zoh(scenario, ctrl, rate=rate, horizon=min(10.0, 40.0))
        if isinstance(ctrl, CbfQp):
            ctrl = replace(ctrl, shortcut=False)
        n = min(steps, len(run.u))
        eta, zetas = scenario.eta, scenario.zetas
        mem = ctrl.initial_memory()
        for k in range(min(5, n)):  # warm-up (cvxpy compiles its problem on first use)
            ctrl.step(ctrl.initial_memory(), run.t[k], run.xi[k], run.v[k], eta, zetas)
        t0 = time.perf_counter()
        for k in range(n):
            _, _, _, mem = ctrl.step(mem, run.t[k], run.xi[k], run.v[k], eta, zetas)
        out[name] = (time.perf_counter() - t0) / max(n, 1) * 1e6
    return out


def example_paths(scenario: Scenario, controllers: Sequence[str], *, noise: float = 0.0,
                  seed: int = 0, rate: float = 100.0, horizon: float = 40.0,
                  ) -> dict[str, np.ndarray]:
    """Positions ``(N, 2)`` of each controller on one scenario, for figures."""
    out = {}
    for name in controllers:
        rng = np.random.default_rng(seed) if noise > 0 else None
        _, tr = run_controller(name, scenario, paper.GAINS, paper.GEOMETRY, paper.DWELL,
                               rate=rate, horizon=horizon, noise=noise, rng=rng)
        out[name] = tr.sample(0.01)[1] if name == "mapof" else tr.xi
    return out


@dataclass(frozen=True, eq=False)
class NoiseStudy:
    """Collisions and chattering against the noise level (:func:`noise_study`).

    ``rows``: one dict per (level, controller) with ``noise``, ``controller`` and the
    keys of :func:`summarize_metrics` (``step_cost_us`` left out).
    """

    runs: int
    seed: int
    levels: tuple[float, ...]
    controllers: tuple[str, ...]
    rows: tuple[dict[str, Any], ...]

    def as_dict(self) -> dict[str, Any]:
        return {"runs": self.runs, "seed": self.seed, "levels": list(self.levels),
                "controllers": list(self.controllers), "rows": list(self.rows)}

    def curve(self, controller: str, key: str) -> tuple[list[float], list[Any]]:
        """``(levels, values of key)`` for one controller."""
        rows = [r for r in self.rows if r["controller"] == controller]
        return [r["noise"] for r in rows], [r[key] for r in rows]


def noise_study(levels: Sequence[float], runs: int = 50, seed: int = 0, *,
                controllers: Sequence[str] = NOISY_CONTROLLERS, rate: float = 100.0,
                horizon: float = 40.0, workers: int = 1,
                progress: Callable[[int], None] | None = None,
                executor: Mapping[str, Any] | None = None) -> NoiseStudy:
    """:func:`compare_controllers` at each noise level (same layouts and noise seeds)."""
    lv = tuple(float(x) for x in levels)
    if not lv or any(not (math.isfinite(x) and x >= 0) for x in lv):
        raise ParameterError(f"levels must be finite and >= 0, got {list(levels)!r}")
    rows: list[dict[str, Any]] = []
    for s in lv:
        cmp_ = compare_controllers(runs, seed, noise=s, controllers=controllers, rate=rate,
                                   horizon=horizon, workers=workers, timing=False,
                                   progress=progress, executor=executor)
        for name, d in cmp_.summary().items():
            d.pop("step_cost_us")
            rows.append({"noise": s, "controller": name, **d})
    return NoiseStudy(int(runs), int(seed), lv, tuple(controllers), tuple(rows))
