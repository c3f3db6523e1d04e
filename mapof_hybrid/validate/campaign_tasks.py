"""Random validation campaigns as tasks of :func:`mapof_hybrid.runtime.run_tasks`.

:func:`campaign` of :mod:`~mapof_hybrid.validate.campaigns` draws every run from one
generator in one process. At scale (``validate random --runs 20000``) the same checks
run here as chunks of ``chunk_runs`` runs: the gain pool is drawn from
``default_rng(seed)`` exactly as :func:`campaign` draws it, and chunk ``c`` draws its
scenarios and gain-set indices from its own seed ``task_seeds(seed, n_chunks)[c]``
(``numpy.random.SeedSequence.spawn``). So a campaign is a function of ``(runs, seed,
n_gain_sets, chunk_runs, options)`` alone: the same on 1 or N workers, a local pool or a
dask cluster, interrupted and resumed or not. (It is a different draw from
:func:`campaign` with the same seed, which stays as it was.)

A chunk returns JSON only: its per-check summary (:func:`summarize`), the reproducible
records of the runs that violate a prediction, the certificate notes and the failing
checks; :func:`merge_campaign` folds the chunks in task order into the summary a single
sequential pass would give. Certificates are computed once per gain set per worker
process (a process-wide cache), not once per chunk.

References: Archila, Vande Wouwer, Schiffer, Section II, Section V, Eq. (36), (41).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..model.params import DwellTimes, Gains, Geometry, Scenario
from .campaigns import PREMISE_IDS, CampaignReport, _run_cases, random_gains, random_scenario

__all__ = ["DistributedCampaign", "campaign_tasks", "merge_campaign", "report_of_record",
           "run_campaign", "run_campaign_task"]

#: Per-process cache of (constants, certificates, notes) per gain set; bounded.
_CONTEXT_CACHE: dict[Gains, Any] = {}
_CACHE_MAX = 64


def _int_at_least(name: str, v: Any, lo: int) -> int:
    if not isinstance(v, int | np.integer) or isinstance(v, bool) or v < lo:
        raise ParameterError(f"{name} must be an integer >= {lo}, got {v!r}")
    return int(v)


def campaign_tasks(
    runs: int, seed: int, *, n_gain_sets: int = 3, horizon: float = 40.0,
    T_t: float | None = None, use_certificates: bool = True,
    time_limit: float | None = 10.0, chunk_runs: int = 100,
) -> list[dict[str, Any]]:
    """The tasks of a random campaign: one per chunk of ``chunk_runs`` runs.

    Parameters are those of :func:`~mapof_hybrid.validate.campaigns.campaign`, plus
    ``chunk_runs`` (runs per task, >= 1; part of the campaign's definition, since each
    chunk draws from its own seed).

    Returns
    -------
    list of dict
        JSON tasks for :func:`run_campaign_task` (key ``"runs A-B"``).
    """
    from ..model import paper
    from ..runtime import task_seeds

    runs = _int_at_least("runs", runs, 1)
    n_gain_sets = _int_at_least("n_gain_sets", n_gain_sets, 1)
    chunk_runs = _int_at_least("chunk_runs", chunk_runs, 1)
    seed = _int_at_least("seed", seed, 0)
    rng = np.random.default_rng(seed)
    pool = [paper.GAINS] + [random_gains(rng) for _ in range(n_gain_sets - 1)]
    n_chunks = math.ceil(runs / chunk_runs)
    common = {"seed": seed, "gains": [vars(g).copy() for g in pool], "horizon": float(horizon),
              "T_t": paper.T_T if T_t is None else float(T_t),
              "use_certificates": bool(use_certificates), "time_limit": time_limit}
    tasks = []
    for c, s in enumerate(task_seeds(seed, n_chunks)):
        lo, hi = c * chunk_runs, min(runs, (c + 1) * chunk_runs)
        tasks.append({"key": f"runs {lo}-{hi - 1}", "start": lo, "stop": hi,
                      "chunk_seed": s, **common})
    return tasks


def run_campaign_task(task: dict[str, Any]) -> dict[str, Any]:
    """Simulate and check the runs of one chunk (the task function of a campaign)."""
    from ..model import paper

    pool = [Gains(**g) for g in task["gains"]]
    rng = np.random.default_rng(task["chunk_seed"])
    cases: list[tuple[str, Scenario, Gains, dict[str, Any]]] = []
    for i in range(task["start"], task["stop"]):
        sc = random_scenario(rng, paper.GEOMETRY, name=f"random {task['seed']}/{i}")
        gi = int(rng.integers(0, len(pool)))
        cases.append((sc.name, sc, pool[gi], {"seed": task["seed"], "index": i,
                                              "gain_set": gi, "chunk_seed": task["chunk_seed"]}))
    if len(_CONTEXT_CACHE) > _CACHE_MAX:
        _CONTEXT_CACHE.clear()
    rep = _run_cases(cases, geometry=paper.GEOMETRY, dwell=paper.DWELL, T_t=task["T_t"],
                     horizon=task["horizon"], use_certificates=task["use_certificates"],
                     time_limit=task["time_limit"], cache=_CONTEXT_CACHE,
                     batch=bool(task.get("batch", True)))
    return _chunk_result(rep, len(cases))


def _chunk_result(rep: CampaignReport, n: int) -> dict[str, Any]:
    failed = [c.as_dict() for c in rep.checks if not c.holds and c.id not in PREMISE_IDS]
    return {"runs": n, "validated": len(rep.reports), "checks": len(rep.checks),
            "summary": rep.summary, "violations": list(rep.violations),
            "notes": list(rep.notes), "failed_checks": failed}


@dataclass(frozen=True)
class DistributedCampaign:
    """A campaign run as tasks, merged.

    Attributes
    ----------
    runs, validated, checks : int
        Runs drawn, runs simulated and checked, checks evaluated.
    summary : dict
        Per check id, as :func:`~mapof_hybrid.validate.campaigns.summarize`.
    violations : tuple of dict
        A reproducible record per run with a failing prediction (or a failed simulation).
    failed_checks : tuple of dict
        Every failing non-premise check (``Check.as_dict``).
    notes : tuple of str
    """

    runs: int
    validated: int
    checks: int
    summary: dict[str, dict[str, Any]]
    violations: tuple[dict[str, Any], ...]
    failed_checks: tuple[dict[str, Any], ...]
    notes: tuple[str, ...]


def merge_campaign(results: Sequence[dict[str, Any]]) -> DistributedCampaign:
    """Fold chunk results (in task order) into one campaign.

    Counts add up; the worst margin of a check id is the smallest over the chunks, its
    run the first one reaching it in task order, as one sequential pass would find.
    """
    summary: dict[str, dict[str, Any]] = {}
    viol: list[dict[str, Any]] = []
    failed: list[dict[str, Any]] = []
    notes: list[str] = []
    runs = validated = checks = 0
    for r in results:
        runs += r["runs"]
        validated += r["validated"]
        checks += r["checks"]
        viol += r["violations"]
        failed += r["failed_checks"]
        notes += r["notes"]
        for cid, d in r["summary"].items():
            m = summary.setdefault(cid, {"checks": 0, "violations": 0,
                                         "violations_premises_hold": 0,
                                         "worst_margin": math.inf, "worst_run": None})
            for k in ("checks", "violations", "violations_premises_hold"):
                m[k] += d[k]
            if d["worst_margin"] < m["worst_margin"]:
                m["worst_margin"], m["worst_run"] = d["worst_margin"], d["worst_run"]
    return DistributedCampaign(runs, validated, checks, dict(sorted(summary.items())),
                               tuple(viol), tuple(failed), tuple(dict.fromkeys(notes)))


def run_campaign(
    runs: int, seed: int, *, n_gain_sets: int = 3, horizon: float = 40.0,
    T_t: float | None = None, use_certificates: bool = True,
    time_limit: float | None = 10.0, chunk_runs: int = 100, workers: int = 1,
    scheduler: str | None = None, dask: bool | str = False, out: str | Path | None = None,
    progress: Callable[[int], None] | None = None,
) -> DistributedCampaign:
    """A random campaign on :func:`~mapof_hybrid.runtime.run_tasks`.

    Parameters
    ----------
    runs, seed, n_gain_sets, horizon, T_t, use_certificates, time_limit, chunk_runs
        See :func:`campaign_tasks`.
    workers, scheduler, dask, out
        See :func:`~mapof_hybrid.runtime.run_tasks` (``out``: resumable JSONL store).
    progress : callable, optional
        ``progress(n)``: ``n`` more runs done.

    Returns
    -------
    DistributedCampaign

    Raises
    ------
    ParameterError
        Bad counts or seed.
    """
    from ..runtime import run_tasks

    tasks = campaign_tasks(runs, seed, n_gain_sets=n_gain_sets, horizon=horizon, T_t=T_t,
                           use_certificates=use_certificates, time_limit=time_limit,
                           chunk_runs=chunk_runs)
    per_task = None
    if progress is not None:
        cb, chunk, done = progress, tasks[0]["stop"] - tasks[0]["start"], [0]

        def per_task(n: int) -> None:
            # run_tasks counts tasks; the bar counts runs (only the last chunk is shorter)
            step = min(runs - done[0], n * chunk)
            done[0] += step
            cb(step)

    results = run_tasks(run_campaign_task, tasks, workers=workers, scheduler=scheduler,
                        dask=dask, out=out, progress=per_task)
    return merge_campaign(results)


def report_of_record(record: dict[str, Any], *, use_certificates: bool = True,
                     T_t: float | None = None, horizon: float = 40.0) -> CampaignReport:
    """Re-run and re-check one run from its record (:func:`scenario_record`), e.g. to plot it."""
    from ..model import paper

    s = record["scenario"]
    sc = Scenario(start=tuple(s["start"]), target=tuple(s["target"]),
                  obstacles=tuple(tuple(o) for o in s["obstacles"]),
                  start_velocity=tuple(s["start_velocity"]), name=s["name"])
    cases: list[tuple[str, Scenario, Gains, dict[str, Any]]] = [
        (s["name"], sc, Gains(**record["gains"]), {})]
    return _run_cases(cases, geometry=Geometry(**record["geometry"]),
                      dwell=DwellTimes(**record["dwell"]),
                      T_t=paper.T_T if T_t is None else T_t,
                      horizon=float(record.get("horizon", horizon)),
                      use_certificates=use_certificates, time_limit=None)
