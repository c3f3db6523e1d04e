"""Gain sweeps on the executor: certificates, clearance and validation over a grid of gains.

:func:`run_sweep` evaluates every point of a grid over any of the four gains
``k_eta, k_zeta, k_d, k_g`` (the others fixed at ``base``) as one task of
:func:`mapof_hybrid.runtime.run_tasks` (in process, local pool or dask; resumable with
``out``); what is computed at a point is :func:`~mapof_hybrid.studies.sweep_point.sweep_point`:
Eq. (37) with tight constants and a nominal simulation always, and on request the LMI
certificates (the certified ``T_D2`` bracket), the worst clearance found over seeded
random starts and a validation campaign. :func:`sweep_gains` is the historical
``k_g`` x ``k_d`` sweep, now a thin layer over :func:`run_sweep`.

Random draws (starts, campaigns) come from ``task_seeds(seed, 2)`` and are shared by
every gain point (common random numbers), so two cells differ by their gains only.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (27), (37), Section V.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from itertools import product
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import ParameterError
from ..model import paper
from ..model.params import DwellTimes, Gains, Geometry, Scenario
from .sweep_point import FALSIFIERS, WHAT, scenario_to_dict, sweep_point

__all__ = ["GAIN_NAMES", "GainSweep", "SweepResult", "run_sweep", "sweep_gains", "sweep_tasks"]

Array = NDArray[np.float64]
Values = Sequence[float] | Array

#: The gains a sweep can vary (fields of :class:`Gains`).
GAIN_NAMES = ("k_eta", "k_zeta", "k_d", "k_g")


@dataclass(frozen=True, eq=False)
class SweepResult:
    """Records of a sweep over the grid ``product(*axes.values())`` (C order).

    Attributes
    ----------
    axes : dict
        Swept gain name -> values, in the order given.
    base : Gains
        Supplies the gains not swept.
    what : tuple of str
        Evaluations asked for (subset of ``"certify"``, ``"falsify"``, ``"validate"``).
    points : tuple of dict
        One :func:`sweep_point` record per grid point.
    """

    axes: dict[str, Array]
    base: Gains
    what: tuple[str, ...]
    points: tuple[dict[str, Any], ...]

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(v) for v in self.axes.values())

    def field(self, path: str) -> Array:
        """A record field over the grid, e.g. ``"certify.T_D2"``, ``"nominal.reached"``.

        Missing values and None become NaN; ``inf`` stays.
        """
        vals = []
        for rec in self.points:
            v: Any = rec
            for part in path.split("."):
                v = v.get(part) if isinstance(v, dict) else None
            vals.append(math.nan if v is None else float(v))
        return np.asarray(vals, dtype=float).reshape(self.shape)


def _axes(axes: Mapping[str, Values]) -> dict[str, Array]:
    if not axes:
        raise ParameterError(f"a sweep needs at least one gain among {GAIN_NAMES}")
    out: dict[str, Array] = {}
    for name, vals in axes.items():
        if name not in GAIN_NAMES:
            raise ParameterError(f"cannot sweep {name!r}; the gains are {GAIN_NAMES}")
        a = np.asarray(vals, dtype=float)
        if a.ndim != 1 or a.size == 0:
            raise ParameterError(f"{name} must be a non-empty 1-D sequence of gains, "
                                 f"got {vals!r}")
        out[name] = a
    return out


def _key(g: Gains) -> str:
    return " ".join(f"{n}={getattr(g, n)!r}" for n in GAIN_NAMES)


def sweep_tasks(
    axes: Mapping[str, Values],
    *,
    what: Sequence[str] = ("certify",),
    base: Gains | None = None,
    geometry: Geometry | None = None,
    scenario: Scenario | None = None,
    dwell: DwellTimes | None = None,
    T_t: float | None = None,
    segments: int = 4,
    tol: float = 1e-2,
    bracket: bool = True,
    horizon: float = 60.0,
    samples: int = 16,
    runs: int = 8,
    seed: int = 0,
    falsifier: str = "sampled",
) -> list[dict[str, Any]]:
    """One JSON task per grid point for :func:`sweep_point` (arguments of :func:`run_sweep`)."""
    from ..runtime import task_seeds

    grid = _axes(axes)
    bad = sorted(set(what) - set(WHAT))
    if bad:
        raise ParameterError(f"unknown sweep evaluation(s) {bad}; choose from {WHAT}")
    if falsifier not in FALSIFIERS:
        raise ParameterError(f"unknown falsifier {falsifier!r}; known: {sorted(FALSIFIERS)}")
    for name, v in (("segments", segments), ("samples", samples), ("runs", runs)):
        if not isinstance(v, int) or v < 1:
            raise ParameterError(f"{name} must be an integer >= 1, got {v!r}")
    base = paper.GAINS if base is None else base
    geometry = paper.GEOMETRY if geometry is None else geometry
    scenario = paper.SCENARIO_1 if scenario is None else scenario
    dwell = paper.DWELL if dwell is None else dwell
    s_falsify, s_validate = task_seeds(seed, 2)
    common = {"what": [w for w in WHAT if w in what], "geometry": vars(geometry).copy(),
              "dwell": vars(dwell).copy(), "scenario": scenario_to_dict(scenario),
              "T_t": paper.T_T if T_t is None else float(T_t), "horizon": float(horizon),
              "certify": {"segments": segments, "tol": float(tol), "bracket": bool(bracket)},
              "falsify": {"samples": samples, "seed": s_falsify, "method": falsifier},
              "validate": {"runs": runs, "seed": s_validate}}
    tasks = []
    for values in product(*(a.tolist() for a in grid.values())):
        g = Gains(**{**vars(base), **dict(zip(grid, values, strict=True))})  # validates
        tasks.append({"key": _key(g), "gains": vars(g).copy(), **common})
    return tasks


def run_sweep(
    axes: Mapping[str, Values],
    *,
    workers: int = 1,
    scheduler: str | None = None,
    dask: bool | str = False,
    out: str | Path | None = None,
    progress: Callable[[int], None] | None = None,
    **options: Any,
) -> SweepResult:
    """Evaluate a grid of gains on the executor.

    Parameters
    ----------
    axes : mapping
        Gain name (``"k_eta"``, ``"k_zeta"``, ``"k_d"``, ``"k_g"``) -> values (> 0).
    workers, scheduler, dask, out, progress
        See :func:`mapof_hybrid.runtime.run_tasks` (one task per grid point).
    **options
        what : sequence of {"certify", "falsify", "validate"}, default ("certify",)
        base, geometry, scenario, dwell : default the paper's gains, geometry,
            Scenario 1 and printed dwell times (the simulations use ``dwell``).
        T_t : float, default 0.5 s (Section V).
        segments : int, default 4; tol : float, default 1e-2 s; bracket : bool, default
            True (also the lower bound of ``T_D2``). Coarse, so a sweep is affordable.
        horizon : float, default 60 s.
        samples : int, default 16 (starts per point for ``"falsify"``);
        falsifier : str, default ``"sampled"`` (:data:`FALSIFIERS`).
        runs : int, default 8 (campaign runs per point for ``"validate"``).
        seed : int, default 0.

    Returns
    -------
    SweepResult

    Raises
    ------
    ParameterError
        Unknown gain or evaluation, empty axis, non-positive gains.
    """
    from ..runtime import run_tasks

    grid = _axes(axes)
    tasks = sweep_tasks(grid, **options)
    base = options.get("base") or paper.GAINS
    res = run_tasks(sweep_point, tasks, workers=workers, scheduler=scheduler, dask=dask,
                    out=out, progress=progress)
    return SweepResult(grid, base, tuple(tasks[0]["what"]), tuple(res))


@dataclass(frozen=True, eq=False)
class GainSweep:
    """Results on the grid ``k_g[i], k_d[j]``; every 2-D array has shape ``(len(k_g), len(k_d))``.

    Attributes
    ----------
    k_g, k_d : (n,), (m,) ndarray
    base : Gains
        The other gains (``k_eta``, ``k_zeta``).
    T_D1_certified : ndarray or None
        Minimum dwell among modes 1-3 certified by Geromel-Colaneri, s (None if
        ``certify=False``).
    T_D2_certified : ndarray or None
        Smallest ``T_D2`` certified (``+inf``: none found up to the search limit), s.
    T_D2_tight : ndarray
        Eq. (37) with the tight constants (``+inf`` where the formula has no finite value), s.
    min_clearance : ndarray
        ``min_t min_j ||xi(t) - zeta_j||`` in the simulation, m.
    reached : ndarray of bool
        Whether the simulation reached the target within the horizon.
    segments : int
    """

    k_g: Array
    k_d: Array
    base: Gains
    T_D1_certified: Array | None
    T_D2_certified: Array | None
    T_D2_tight: Array
    min_clearance: Array
    reached: NDArray[np.bool_]
    segments: int


def sweep_gains(
    k_g: Sequence[float],
    k_d: Sequence[float],
    *,
    base: Gains | None = None,
    geometry: Geometry | None = None,
    scenario: Scenario | None = None,
    dwell: DwellTimes | None = None,
    T_t: float | None = None,
    segments: int = 8,
    certify: bool = True,
    horizon: float = 60.0,
    workers: int = 1,
    out: str | Path | None = None,
    progress: Callable[[int], None] | None = None,
) -> GainSweep:
    """Sweep ``k_g`` x ``k_d`` (a :func:`run_sweep` over those two gains).

    Parameters
    ----------
    k_g, k_d : sequence of float
        Grid values (each > 0).
    base : Gains, optional
        Supplies ``k_eta`` and ``k_zeta``; default the paper's.
    geometry, scenario, dwell : optional
        Default the paper's geometry, Scenario 1 and printed dwell times; the
        simulations use ``dwell`` (not the certified values).
    T_t : float, optional
        Maximum time in mode 4 for the certificates; default 0.5 s.
    segments : int, default 8
        Pieces of the piecewise-linear Lyapunov matrices.
    certify : bool, default True
        False skips the LMIs (``T_D1_certified`` and ``T_D2_certified`` are then
        None); use it for quick clearance maps.
    horizon : float, default 60
        Simulation horizon, s.
    workers, out, progress
        See :func:`mapof_hybrid.runtime.run_tasks`.

    Returns
    -------
    GainSweep

    Raises
    ------
    ParameterError
        Empty grid or non-positive gains.
    """
    r = run_sweep({"k_g": k_g, "k_d": k_d}, what=("certify",) if certify else (), base=base,
                  geometry=geometry, scenario=scenario, dwell=dwell, T_t=T_t,
                  segments=segments, tol=1e-2, bracket=False, horizon=horizon,
                  workers=workers, out=out, progress=progress)
    t1 = r.field("certify.T_D1") if certify else None
    t2 = r.field("certify.T_D2") if certify else None
    return GainSweep(r.axes["k_g"], r.axes["k_d"], r.base, t1, t2, r.field("T_D2_tight"),
                     r.field("nominal.min_clearance"),
                     r.field("nominal.reached") == 1.0, segments)
