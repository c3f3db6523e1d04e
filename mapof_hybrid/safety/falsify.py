"""Falsification of the minimum-distance claim: search scenarios for the worst clearance.

The question of Section V ("the UAV successfully avoids the obstacles", minimum distance
mu = 5 cm) is turned into an optimization problem in the style of S-TaLiRo / Breach:
minimize the robustness ``rho(s) = clearance(s) - radius`` of the exact hybrid run of
scenario ``s`` over a :class:`~mapof_hybrid.safety.space.SearchSpace`, with a budget of
simulations. Any ``s`` with ``rho(s) < 0`` is a counterexample; it is returned as a
:class:`~mapof_hybrid.model.params.Scenario` that replays exactly.

Optimizers (all seeded, all counted by one wrapper, all working on the unit cube of the
space's free coordinates):

``random``
    uniform sampling, the baseline;
``de``
    :func:`scipy.optimize.differential_evolution` (``popsize * d`` members, ``maxiter``
    chosen so that ``popsize * d * (maxiter + 1) <= budget``, no polishing);
``cmaes``
    CMA-ES (package ``cma``) with restarts from a random mean when it converges before
    the budget is spent.

Every optimizer hands whole batches (a ``random`` batch, a DE generation, a CMA-ES
population) to :func:`~mapof_hybrid.safety.evaluate.evaluate_scenarios`, so they all run
on the batch simulator ``simulate_batch`` when it is available (``backend="reference"``
keeps the loop over :func:`~mapof_hybrid.sim.exact.simulate`). The objective is the
clearance, or the robustness of an STL formula (``spec``, ``requirement``:
:mod:`mapof_hybrid.spec`).

Infeasible samples (:meth:`SearchSpace.feasible` fails: Section II's assumptions) are
never simulated: they are rejected, counted in :attr:`FalsificationResult.rejected`, do
not consume the budget, and are given a penalty value so that DE and CMA-ES move away.

References
----------
Archila, Vande Wouwer, Schiffer, Section V; Annpureddy et al., "S-TaLiRo", TACAS 2011
(robustness-guided falsification); Hansen, "The CMA Evolution Strategy: A Tutorial", 2016.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import ParameterError
from ..model import paper
from ..model.params import Scenario, check_types
from .evaluate import (
    BatchFn,
    Objective,
    Outcome,
    SimSettings,
    batch_backend,
    evaluate_scenarios,
    scenario_record,
)
from .space import SearchSpace

__all__ = ["OPTIMIZERS", "Counterexample", "FalsificationResult", "falsify"]

#: Optimizers of :func:`falsify`.
OPTIMIZERS = ("random", "de", "cmaes")

#: Objective value given to an infeasible sample (never simulated), m.
INFEASIBLE_PENALTY = 1.0e6
#: Cap of the objective seen by the optimizers (a run with no obstacle has clearance inf).
_CAP = 1.0e5

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Counterexample:
    """One evaluated scenario and its clearance (a counterexample if ``robustness < 0``).

    Attributes
    ----------
    evaluation : int
        1-based index of the simulation that produced it.
    scenario : Scenario
    outcome : Outcome
    robustness : float
        ``outcome.clearance - radius`` (m), or the robustness of the formula being
        falsified (:class:`~mapof_hybrid.safety.evaluate.Objective`; its unit).
    """

    evaluation: int
    scenario: Scenario
    outcome: Outcome
    robustness: float

    @property
    def clearance(self) -> float:
        return self.outcome.clearance

    @property
    def violated(self) -> bool:
        return self.robustness < 0

    def as_dict(self) -> dict[str, Any]:
        o = self.outcome
        return {"evaluation": self.evaluation, "clearance": o.clearance,
                "robustness": self.robustness, "obstacle": o.obstacle, "time": o.time,
                "termination": o.termination, "time_to_target": o.time_to_target,
                "scenario": scenario_record(self.scenario)}


@dataclass(frozen=True)
class FalsificationResult:
    """What a falsification run found.

    Attributes
    ----------
    optimizer : str
    seed : int
    budget : int
        Simulations allowed.
    radius : float
        Collision radius of the robustness, m.
    evaluations : int
        Simulations run (``<= budget``; fewer if too many samples were infeasible).
    rejected : int
        Infeasible samples rejected without simulation.
    rejection_example : str or None
        The reason of the first rejection.
    history : tuple of float
        Robustness of evaluation ``1..evaluations`` (index ``i - 1``), m.
    inputs : tuple of tuple of float
        The unit-cube point of each evaluation (``space.decode(inputs[i])`` is the
        scenario of evaluation ``i + 1``).
    best : tuple of Counterexample
        The lowest-robustness distinct scenarios found, best first.
    space : SearchSpace
    settings : SimSettings
    objective : Objective
        The clearance (default) or the STL formula / named requirement minimised.
    """

    optimizer: str
    seed: int
    budget: int
    radius: float
    evaluations: int
    rejected: int
    rejection_example: str | None
    history: tuple[float, ...]
    best: tuple[Counterexample, ...]
    inputs: tuple[tuple[float, ...], ...] = field(repr=False)
    space: SearchSpace = field(repr=False)
    settings: SimSettings = field(repr=False)
    objective: Objective = field(default=Objective(), repr=False)

    @property
    def first_violation(self) -> int | None:
        """Evaluations up to and including the first with robustness < 0 (None: none)."""
        for i, r in enumerate(self.history):
            if r < 0:
                return i + 1
        return None

    @property
    def best_so_far(self) -> tuple[float, ...]:
        """Smallest robustness among evaluations ``1..i``, for ``i = 1..evaluations``, m."""
        return tuple(float(v) for v in np.minimum.accumulate(np.asarray(self.history)))

    @property
    def best_clearance(self) -> float:
        return self.best[0].clearance if self.best else math.inf

    @property
    def violated(self) -> bool:
        return bool(self.best) and self.best[0].violated

    def as_dict(self) -> dict[str, Any]:
        """The JSON record of ``safety falsify --json``."""
        b = self.best[0] if self.best else None
        return {
            "optimizer": self.optimizer, "seed": self.seed, "budget": self.budget,
            "radius": self.radius, "evaluations": self.evaluations,
            "rejected": self.rejected, "rejection_example": self.rejection_example,
            "first_violation": self.first_violation,
            "violated": self.violated,
            "objective": {"formula": self.objective.text,
                          "requirement": self.objective.name,
                          "robustness_of": "clearance - radius" if self.objective.text is None
                          else "the formula (spec.robustness, exact dense time)"},
            "best": None if b is None else {"clearance": b.clearance,
                                            "robustness": b.robustness,
                                            "robustness_exact": b.outcome.spec_exact,
                                            "evaluation": b.evaluation,
                                            "scenario": scenario_record(b.scenario)},
            "counterexamples": [c.as_dict() for c in self.best],
            "history": {"robustness": list(self.history),
                        "best_so_far": list(self.best_so_far),
                        "free_coordinates": list(self.space.free_names),
                        "inputs": [list(u) for u in self.inputs]},
            "space": self.space.as_json(),
            "settings": self.settings.as_dict(),
        }


class _BudgetSpent(Exception):
    """Raised inside an optimizer's callback when the simulation budget is used up."""


class _Counter:
    """The counting wrapper every optimizer calls: decode, reject, simulate, record."""

    def __init__(self, space: SearchSpace, settings: SimSettings, budget: int, radius: float,
                 workers: int, progress: Callable[[int], None] | None, tag: str,
                 batch: BatchFn | None = None, objective: Objective | None = None) -> None:
        self.space, self.settings, self.budget, self.radius = space, settings, budget, radius
        self.objective = Objective() if objective is None else objective
        self.workers, self.progress, self.tag, self.batch = workers, progress, tag, batch
        self.records: list[Counterexample] = []
        self.inputs: list[tuple[float, ...]] = []
        self.rejected = 0
        self.proposals = 0
        self.rejection_example: str | None = None
        self.max_proposals = 50 * budget + 1000

    @property
    def remaining(self) -> int:
        return self.budget - len(self.records)

    def __call__(self, U: Array) -> list[float]:
        """Objective of each row of ``U`` (unit cube); raises _BudgetSpent when done."""
        vals: list[float] = [INFEASIBLE_PENALTY] * len(U)
        todo: list[tuple[int, Scenario]] = []
        for i, u in enumerate(U):
            if len(todo) >= self.remaining or self.proposals >= self.max_proposals:
                break
            self.proposals += 1
            n = len(self.records) + len(todo) + 1
            sc = self.space.decode(u, name=f"{self.tag} evaluation {n}")
            why = self.space.feasible(sc, self.settings.geometry)
            if why is None:
                todo.append((i, sc))
                self.inputs.append(tuple(float(x) for x in np.clip(u, 0.0, 1.0)))
            else:
                self.rejected += 1
                if self.rejection_example is None:
                    self.rejection_example = why
        outs = evaluate_scenarios([sc for _, sc in todo], self.settings,
                                  workers=self.workers, progress=self.progress,
                                  batch=self.batch, objective=self.objective)
        for (i, sc), o in zip(todo, outs, strict=True):
            rob = o.robustness(self.radius)
            self.records.append(Counterexample(len(self.records) + 1, sc, o, rob))
            vals[i] = min(max(rob, -_CAP), _CAP)  # +-inf (propositions) stay finite
        if self.remaining <= 0 or self.proposals >= self.max_proposals:
            raise _BudgetSpent
        return vals


def _int_seed(seed: int, salt: int = 0) -> int:
    """A positive 31-bit seed derived from ``seed`` (cma treats 0 as 'random')."""
    s = int(np.random.SeedSequence([int(seed), salt]).generate_state(1)[0])
    return s % (2**31 - 2) + 1


def _run_random(f: _Counter, space: SearchSpace, seed: int, batch: int) -> None:
    rng = np.random.default_rng(seed)
    while True:
        f(space.sample(rng, max(1, min(batch, f.remaining))))


def _run_de(f: _Counter, space: SearchSpace, seed: int, budget: int) -> None:
    from scipy.optimize import differential_evolution

    d = space.dim
    m = max(1, min(10, budget // (2 * d)))
    pop = max(5, m * d)  # scipy uses max(5, popsize * d) members
    if budget < pop:
        raise ParameterError(f"budget {budget} is below the DE population of {pop}")
    maxiter = max(0, budget // pop - 1)
    kw: dict[str, Any] = {}
    gen = np.random.default_rng(seed)
    if "rng" in inspect.signature(differential_evolution).parameters:
        kw["rng"] = gen
    else:  # pragma: no cover - scipy < 1.15
        kw["seed"] = gen

    def obj(X: Array) -> Array:
        # vectorized=True: X has shape (d, S)
        return np.asarray(f(np.atleast_2d(np.asarray(X).T)), dtype=float)

    differential_evolution(obj, [(0.0, 1.0)] * d, popsize=m, maxiter=maxiter, polish=False,
                           init="latinhypercube", tol=0.0, atol=0.0, vectorized=True,
                           updating="deferred", **kw)


def _run_cmaes(f: _Counter, space: SearchSpace, seed: int) -> None:
    import cma

    d = space.dim
    if d < 2:
        raise ParameterError(f"cmaes needs at least 2 searched coordinates, the space has {d}")
    rng = np.random.default_rng(seed)
    x0 = np.full(d, 0.5)
    restart = 0
    while True:
        opts = {"bounds": [0.0, 1.0], "seed": _int_seed(seed, restart), "verbose": -9,
                "verb_log": 0, "verb_disp": 0}
        es = cma.CMAEvolutionStrategy(list(x0), 0.3, opts)
        while not es.stop():
            X = es.ask()
            vals = f(np.asarray(X))
            es.tell(X, vals)
        restart += 1
        x0 = rng.random(d)


def _best(records: list[Counterexample], keep: int) -> list[Counterexample]:
    ranked = sorted(records, key=lambda c: (c.robustness, c.evaluation))
    best: list[Counterexample] = []
    for c in ranked:
        if all(c.scenario != b.scenario for b in best):
            best.append(c)
        if len(best) == keep:
            break
    return best



def _number(name: str, value: object) -> float:
    """A real number argument (bool and strings refused with a named error)."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise ParameterError(f"{name} must be a number, got {type(value).__name__}: "
                             f"{value!r:.80}")
    return float(value)

def falsify(
    space: SearchSpace,
    *,
    optimizer: str = "random",
    budget: int = 200,
    seed: int = 0,
    radius: float = paper.MU_MIN,
    settings: SimSettings | None = None,
    keep: int = 5,
    workers: int = 1,
    progress: Callable[[int], None] | None = None,
    backend: str | BatchFn = "auto",
    spec: str | None = None,
    requirement: str | None = None,
) -> FalsificationResult:
    """Search ``space`` for scenarios whose clearance falls below ``radius``, or that
    violate an STL requirement.

    Parameters
    ----------
    space : SearchSpace
    optimizer : {"random", "de", "cmaes"}
    budget : int, default 200
        Number of simulations (infeasible samples are rejected without simulating).
    seed : int, default 0
        Seeds the optimizer (``numpy.random.default_rng(seed)``; a derived positive
        seed for cma).
    radius : float, default mu = 0.05 m
        Collision radius: robustness = clearance - radius.
    settings : SimSettings, optional
        Gains, geometry, dwell times and simulator options; the paper's by default.
    keep : int, default 5
        How many of the best distinct scenarios to return.
    workers : int, default 1
        Simulations in parallel (:func:`~mapof_hybrid.safety.evaluate.evaluate_scenarios`).
    progress : callable, optional
        Called with the number of simulations finished.
    backend : {"auto", "reference"} or callable, default "auto"
        Simulator of the optimizers' batches (a ``random`` batch, a DE generation, a
        CMA-ES population): ``"auto"`` uses
        ``sim.batch.simulate_batch`` when it is installed and supports the settings
        (:func:`~mapof_hybrid.safety.evaluate.batch_backend`), ``"reference"`` always
        :func:`~mapof_hybrid.sim.exact.simulate`; a callable is used as the batch
        simulator. The ``keep`` best scenarios found by a batch simulator are re-run on
        the reference simulator, so their clearance is the one ``simulate --scenario``
        replays.
    spec : str, optional
        Minimise the robustness of this STL formula instead of the clearance
        (:func:`mapof_hybrid.spec.robustness`, exact on the exact runs; see
        :class:`~mapof_hybrid.safety.evaluate.Objective` for how each run is measured).
    requirement : str, optional
        A named requirement (:func:`mapof_hybrid.spec.requirements`, with ``radius`` as
        its ``mu``); exclusive with ``spec``.

    Returns
    -------
    FalsificationResult

    Raises
    ------
    ParameterError
        Unknown optimizer, budget < 1, radius < 0, a space with nothing to search, a
        bad formula, an unknown requirement, both ``spec`` and ``requirement``.

    Examples
    --------
    >>> from mapof_hybrid.safety.space import preset_space
    >>> r = falsify(preset_space("scenario2"), budget=4, seed=0)
    >>> r.evaluations, len(r.history)
    (4, 4)
    """
    if optimizer not in OPTIMIZERS:
        raise ParameterError(f"optimizer must be one of {', '.join(OPTIMIZERS)}, got "
                             f"{optimizer!r}")
    if not isinstance(budget, int | np.integer) or budget < 1:
        raise ParameterError(f"budget must be an integer >= 1, got {budget!r}")
    if not isinstance(keep, int) or keep < 1:
        raise ParameterError(f"keep must be an integer >= 1, got {keep!r}")
    check_types(space=(space, SearchSpace))
    r = _number("radius", radius)
    if not (math.isfinite(r) and r >= 0):
        raise ParameterError(f"radius must be finite and >= 0, got {radius!r}")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ParameterError(f"seed must be an integer >= 0, got {seed!r}")
    if isinstance(workers, bool) or not isinstance(workers, int | np.integer) or workers < 1:
        raise ParameterError(f"workers must be an integer >= 1, got {workers!r}")
    if space.dim == 0:
        raise ParameterError(f"search space {space.name!r} has no free coordinate (every "
                             "box is a point): nothing to search")
    st = SimSettings() if settings is None else settings
    if callable(backend):
        bfn: BatchFn | None = backend
    elif backend == "auto":
        bfn = batch_backend(st)
    elif backend == "reference":
        bfn = None
    else:
        raise ParameterError(f"backend must be 'auto', 'reference' or a callable, got "
                             f"{backend!r}")
    if spec is not None and requirement is not None:
        raise ParameterError("give a formula (spec) or a requirement name, not both")
    if requirement is not None:
        from ..spec import get_requirement

        req = get_requirement(requirement, mu=r, dwell=st.dwell, horizon=st.horizon)
        obj = Objective(req.text, req.name)
    else:
        obj = Objective(spec)
    f = _Counter(space, st, int(budget), r, workers, progress, f"{optimizer} seed {seed}",
                 batch=bfn, objective=obj)
    try:
        if optimizer == "random":
            # one batch per pool when parallel (a pool is started per batch)
            _run_random(f, space, seed, batch=64 if workers == 1 else int(budget))
        elif optimizer == "de":
            _run_de(f, space, seed, int(budget))
        else:
            _run_cmaes(f, space, seed)
    except _BudgetSpent:
        pass
    best = _best(f.records, keep)
    if f.batch is not None and best:
        # the reported counterexamples must replay on the reference simulator exactly
        outs = evaluate_scenarios([c.scenario for c in best], st, objective=obj)
        for c, o in zip(best, outs, strict=True):
            f.records[c.evaluation - 1] = Counterexample(c.evaluation, c.scenario, o,
                                                         o.robustness(r))
        best = _best([f.records[c.evaluation - 1] for c in best], keep)
    return FalsificationResult(
        optimizer=optimizer, seed=int(seed), budget=int(budget), radius=r,
        evaluations=len(f.records), rejected=f.rejected,
        rejection_example=f.rejection_example,
        history=tuple(c.robustness for c in f.records), best=tuple(best),
        inputs=tuple(f.inputs), space=space,
        settings=st, objective=obj,
    )
