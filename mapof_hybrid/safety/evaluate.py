"""The falsifier's objective: simulate scenarios and measure their clearance.

One function, :func:`evaluate_scenarios`, turns scenarios into :class:`Outcome` values
(clearance to the nearest obstacle, which obstacle, when, how the run ended); every
optimizer of :mod:`mapof_hybrid.safety.falsify` goes through it, so the simulation
backend (reference :func:`~mapof_hybrid.sim.exact.simulate` loop, a process pool) is
chosen in one place. :func:`trajectory_min_clearance` is the one place that measures a
trajectory (the exact clearance of :mod:`mapof_hybrid.sim.clearance`). Robustness is
``clearance - radius`` (smaller is worse; negative is a violation of the minimum
distance mu = 5 cm of Section V).

References
----------
Archila, Vande Wouwer, Schiffer, Section V ("the minimum distance between the UAV and
the obstacle is mu = 5 cm").
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..model import paper
from ..model.geometry import Reading
from ..model.params import DwellTimes, Gains, Geometry, Scenario
from ..model.supervisor import Rules
from ..sim.clearance import trajectory_clearance
from ..sim.exact import HybridTrajectory, simulate

#: Smallest batch per worker sent to a process pool (see :func:`evaluate_scenarios`).
MIN_POOL_BATCH = 16

#: A batch simulator with the signature of ``mapof_hybrid.sim.batch.simulate_batch``.
BatchFn = Callable[..., Sequence[Any]]

__all__ = [
    "BatchFn",
    "Objective",
    "Outcome",
    "batch_backend",
    "SimSettings",
    "evaluate_scenarios",
    "scenario_record",
    "trajectory_min_clearance",
]


@dataclass(frozen=True)
class SimSettings:
    """What is held fixed while scenarios vary: the controller and the simulator options.

    Defaults are the paper's (Section V) and those of ``mapof-hybrid simulate``, so a
    counterexample saved by the falsifier replays with ``simulate --scenario FILE``.
    """

    gains: Gains = paper.GAINS
    geometry: Geometry = paper.GEOMETRY
    dwell: DwellTimes = paper.DWELL
    reading: Reading = Reading.CORRECTED
    rules: Rules = Rules.COROLLARY
    horizon: float = 60.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "reading", Reading(self.reading))
        object.__setattr__(self, "rules", Rules(self.rules))
        h = float(self.horizon)
        if not (math.isfinite(h) and h > 0):
            raise ParameterError(f"horizon must be finite and > 0, got {self.horizon!r}")
        object.__setattr__(self, "horizon", h)

    def simulate(self, scenario: Scenario) -> HybridTrajectory:
        """The exact hybrid run of ``scenario`` under these settings."""
        return simulate(scenario, self.gains, self.geometry, self.dwell,
                        reading=self.reading, rules=self.rules, horizon=self.horizon)

    def as_dict(self) -> dict[str, Any]:
        g, ge, d = self.gains, self.geometry, self.dwell
        return {
            "gains": {"k_eta": g.k_eta, "k_zeta": g.k_zeta, "k_d": g.k_d, "k_g": g.k_g},
            "geometry": {"r_m": ge.r_m, "r_d": ge.r_d, "goal_offset": ge.goal_offset},
            "dwell": {"T_D1": d.T_D1, "T_D2": d.T_D2},
            "reading": self.reading.value, "rules": self.rules.value,
            "horizon": self.horizon,
        }


@dataclass(frozen=True)
class Outcome:
    """Clearance of one simulated scenario.

    Attributes
    ----------
    clearance : float
        ``min_t min_j ||xi(t) - zeta_j||`` over the run, m (``inf`` without obstacles).
    obstacle : int
        Index of the closest obstacle (-1 if none).
    time : float
        When the minimum is reached, s.
    termination : str
        :class:`~mapof_hybrid.sim.trajectory.Termination` value of the run.
    time_to_target : float or None
        s, None if the target was not reached.
    """

    clearance: float
    obstacle: int
    time: float
    termination: str
    time_to_target: float | None = field(default=None)
    spec_robustness: float | None = field(default=None)
    spec_exact: bool = field(default=True)

    def robustness(self, radius: float) -> float:
        """``clearance - radius``, m (negative: the minimum distance is violated);
        with a specification (:class:`Objective`), its robustness instead."""
        if self.spec_robustness is not None:
            return self.spec_robustness
        return self.clearance - radius


@functools.lru_cache(maxsize=64)
def _parsed(text: str) -> Any:
    from ..spec import parse

    return parse(text)


@dataclass(frozen=True)
class Objective:
    """What the falsifier minimises: the clearance, or the robustness of an STL formula.

    Parameters
    ----------
    text : str or None
        An STL formula (:func:`mapof_hybrid.spec.parse`); None: the built-in clearance.
    name : str or None
        The requirement's name (:func:`mapof_hybrid.spec.requirements`), if any.

    Notes
    -----
    A formula ``G (dist_obstacle >= c)`` (or ``>``) is the clearance with radius ``c``:
    it is measured by the same exact clearance (the batch simulator's or
    :func:`~mapof_hybrid.sim.clearance.trajectory_clearance`), so its robustness is the
    built-in objective's. Any other formula needs the run's signals: each run's
    :class:`~mapof_hybrid.sim.trajectory.HybridTrajectory` (closed-form arcs, from
    ``simulate_batch(..., full=True)`` or the reference) is handed to the exact
    robustness :func:`mapof_hybrid.spec.robustness`.
    """

    text: str | None = None
    name: str | None = None

    def __post_init__(self) -> None:
        if self.text is not None:
            from ..spec import parse

            parse(self.text)  # a syntax error is the caller's, now

    @property
    def clearance_radius(self) -> float | None:
        """``c`` if the formula is ``G (dist_obstacle >= c)``, else None."""
        if self.text is None:
            return None
        from ..spec import Always, Atom, parse

        f = parse(self.text)
        if (isinstance(f, Always) and f.lo == 0.0 and math.isinf(f.hi)
                and isinstance(f.arg, Atom) and f.arg.signal == "dist_obstacle"
                and f.arg.index is None and f.arg.op in (">=", ">")):
            return float(f.arg.value)
        return None

    @property
    def needs_signals(self) -> bool:
        return self.text is not None and self.clearance_radius is None

    def measure(self, tr: HybridTrajectory | None, outcome: Outcome) -> Outcome:
        """``outcome`` with the formula's robustness on ``tr`` (exact fragment: exact)."""
        if self.text is None:
            return outcome
        r = self.clearance_radius
        if r is not None:
            return replace(outcome, spec_robustness=outcome.clearance - r)
        if tr is None:
            raise ParameterError(f"the formula {self.text!r} needs the run's trajectory")
        from ..spec import robustness

        rob = robustness(_parsed(self.text), tr)
        return replace(outcome, spec_robustness=rob.value, spec_exact=rob.exact)


def trajectory_min_clearance(tr: HybridTrajectory) -> tuple[float, int, float]:
    """``(distance, obstacle, time)`` of the closest approach to any obstacle.

    The single place the falsifier measures a run: the exact clearance of
    :func:`mapof_hybrid.sim.clearance.trajectory_clearance` (certified bracketing on the
    closed-form flow, never sampling). ``(inf, -1, 0)`` without obstacles.
    """
    c = trajectory_clearance(tr)
    return float(c.distance), int(c.obstacle), float(c.time)


def _outcome(tr: HybridTrajectory) -> Outcome:
    d, j, t = trajectory_min_clearance(tr)
    return Outcome(d, j, t, tr.termination.value, tr.time_to_target)


def batch_backend(settings: SimSettings) -> BatchFn | None:
    """``simulate_batch`` if :mod:`mapof_hybrid.sim.batch` is installed and can run
    ``settings``, else None (then the reference loop runs).

    The batch kernel codes all three rule sets (THEOREM, COROLLARY and the PROMPT
    remedy), so every setting runs there.
    """
    try:
        from ..sim.batch import simulate_batch  # type: ignore[import-not-found,unused-ignore]
    except ImportError:
        return None
    return simulate_batch  # type: ignore[no-any-return,unused-ignore]


def _outcome_from_batch(r: Any) -> Outcome:
    per = tuple(float(c) for c in r.clearance)
    if not per:
        return Outcome(math.inf, -1, math.nan, r.termination.value, r.time_to_target)
    j = min(range(len(per)), key=per.__getitem__)
    # the batch result carries no argmin time: nan until the reference re-runs it
    return Outcome(per[j], j, math.nan, r.termination.value, r.time_to_target)


def scenario_record(scenario: Scenario) -> dict[str, Any]:
    """The scenario-file JSON of ``scenario`` (read by ``simulate --scenario``).

    Floats are kept as Python floats, which :mod:`json` writes with ``repr``: the
    file reads back to the identical scenario, so the run replays exactly.
    """
    return {
        "name": scenario.name,
        "start": list(scenario.start),
        "start_velocity": list(scenario.start_velocity),
        "target": list(scenario.target),
        "obstacles": [list(z) for z in scenario.obstacles],
    }


def _scenario_from_record(rec: dict[str, Any]) -> Scenario:
    return Scenario(start=rec["start"], target=rec["target"], obstacles=rec["obstacles"],
                    start_velocity=rec["start_velocity"], name=rec["name"])


def _settings_from_dict(d: dict[str, Any]) -> SimSettings:
    return SimSettings(Gains(**d["gains"]), Geometry(**d["geometry"]), DwellTimes(**d["dwell"]),
                       Reading(d["reading"]), Rules(d["rules"]), d["horizon"])


def evaluate_task(task: dict[str, Any]) -> dict[str, Any]:
    """Picklable task function of the parallel path: one scenario -> its outcome record."""
    tr = _settings_from_dict(task["settings"]).simulate(_scenario_from_record(task["scenario"]))
    o = Objective(task.get("spec")).measure(tr, _outcome(tr))
    return {"clearance": o.clearance if math.isfinite(o.clearance) else None,
            "obstacle": o.obstacle, "time": o.time, "termination": o.termination,
            "time_to_target": o.time_to_target,
            "spec_robustness": None if o.spec_robustness is None else repr(o.spec_robustness),
            "spec_exact": o.spec_exact}


def evaluate_scenarios(
    scenarios: Sequence[Scenario],
    settings: SimSettings,
    *,
    workers: int = 1,
    progress: Callable[[int], None] | None = None,
    batch: BatchFn | None = None,
    objective: Objective | None = None,
) -> list[Outcome]:
    """Simulate every scenario and return its :class:`Outcome`, in order.

    Parameters
    ----------
    scenarios : sequence of Scenario
        Already checked with :func:`~mapof_hybrid.model.params.check_scenario`.
    settings : SimSettings
    workers : int, default 1
        1: in this process (reference simulator loop). > 1: a local process pool
        through :func:`mapof_hybrid.runtime.run_tasks`, for batches of at least
        :data:`MIN_POOL_BATCH` runs per worker (each call starts its pool, which costs
        a process start and an import; smaller batches run in this process).
    progress : callable, optional
        Called with the number of runs finished.
    batch : callable, optional
        A batch simulator (:func:`batch_backend`); with ``workers == 1`` the whole list
        is handed to it in one call. Its outcomes have ``time = nan``.
    objective : Objective, optional
        Also measure each run's robustness of an STL formula (``Outcome.spec_robustness``);
        a formula that needs the run's signals asks the batch simulator for the full
        trajectories (``full=True``).

    Raises
    ------
    ParameterError
        ``workers < 1``.
    """
    if not isinstance(workers, int | np.integer) or workers < 1:
        raise ParameterError(f"workers must be an integer >= 1, got {workers!r}")
    obj = Objective() if objective is None else objective
    if batch is not None and workers == 1 and scenarios:
        full = obj.needs_signals
        kw: dict[str, Any] = {"full": True} if full else {}
        res = batch(list(scenarios), settings.gains, settings.geometry, settings.dwell,
                    reading=settings.reading, rules=settings.rules, horizon=settings.horizon,
                    **kw)
        if progress is not None:
            progress(len(scenarios))
        return [obj.measure(r.trajectory if full else None, _outcome_from_batch(r)) for r in res]
    if workers == 1 or len(scenarios) < MIN_POOL_BATCH * workers:
        out = []
        for sc in scenarios:
            tr = settings.simulate(sc)
            out.append(obj.measure(tr, _outcome(tr)))
            if progress is not None:
                progress(1)
        return out
    from ..runtime import run_tasks

    sd = settings.as_dict()
    tasks = [{"key": str(i), "scenario": scenario_record(sc), "settings": sd, "spec": obj.text}
             for i, sc in enumerate(scenarios)]
    chunk = max(1, len(tasks) // (4 * workers))
    recs = run_tasks(evaluate_task, tasks, workers=int(workers), progress=progress,
                     chunk=chunk)
    return [Outcome(math.inf if r["clearance"] is None else float(r["clearance"]),
                    int(r["obstacle"]), float(r["time"]), str(r["termination"]),
                    r["time_to_target"],
                    None if r.get("spec_robustness") is None else float(r["spec_robustness"]),
                    bool(r.get("spec_exact", True))) for r in recs]
