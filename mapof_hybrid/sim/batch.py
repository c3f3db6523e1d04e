"""Batch simulator: many scenarios of the MAPOF closed loop in one compiled loop.

:func:`simulate_batch` runs N scenarios (different starts, obstacles, targets; gains and
dwell times per run allowed) with the semantics of the reference
:func:`mapof_hybrid.sim.exact.simulate` and returns per run what a campaign needs: the
switching events, the termination, the exact clearance to each obstacle and the time to
target, and on request the full :class:`~mapof_hybrid.sim.trajectory.HybridTrajectory`.

The inner loop (partition, dwell supervisor, closed-form arcs, certified crossing
search, clearance) is compiled with numba (:mod:`mapof_hybrid.sim._batch_run`,
:mod:`mapof_hybrid.sim._batch_flow`; ``cache=True``, loaded only when this function is
first called, so ``import mapof_hybrid`` does not load numba). It repeats the
reference's decisions, not an approximation of them: same event functions, same grid,
same certification tests, scipy's Brent ported. Whatever it cannot decide as the
reference would, it does not guess: the run is handed to the reference simulator
(``BatchResult.fallback = True``): a crossing it cannot certify (a graze the reference
decides by fiat below ``h_min``), a start within rounding of a boundary, degenerate cones
of Eq. (9), a non-finite state, a dwell expiry that does not switch, more than 100 000
crossings, a distance to a boundary within rounding of the threshold of
:func:`mapof_hybrid.sim.flow.leaving_time`, and every run with ``method="solve_ivp"`` or
a :class:`~mapof_hybrid.model.partition.Partition`.

Cost: the first call of a fresh installation compiles the kernel (about 40 s of CPU on
the project's machine); numba caches it next to the sources, and later processes load it
in 1-2 s. Warm, on random Scenario-2-like layouts, it runs about 60x the runs per second
of the loop over ``simulate`` (``benchmarks/bench_batch.py``).

Clearance: ``min_t ||xi(t) - zeta_j||`` per obstacle over ``[0, t_end]``, exactly on each
arc: the zeros of ``(xi - zeta) . xi'`` located by certified bracketing and Brent (no
sampling; cross-checked against :func:`mapof_hybrid.sim.clearance.trajectory_clearance`,
which gives the clearance of the runs handed to the reference).

Units: m, s.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (2)-(13), (16)-(19).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..model.geometry import Reading, Zone, as_reading
from ..model.params import (
    DwellTimes,
    Gains,
    Geometry,
    Mode,
    Scenario,
    check_scenario,
    check_types,
)
from ..model.partition import Partition
from ..model.supervisor import Rules, _rules
from .exact import _check_option, _check_positive, simulate
from .flow import Arc, ModeFlow
from .trajectory import HybridTrajectory, Segment, SwitchEvent, Termination

__all__ = ["BatchResult", "simulate_batch"]

#: Coarse step, subdivision floor and Brent tolerance of the crossing search
#: (the defaults of :func:`mapof_hybrid.sim.flow.first_crossing`, used by the reference).
_H0, _H_MIN, _XTOL = 0.02, 1e-12, 1e-13
_MAX_CROSSINGS = 100_000
#: rule codes of the kernel (``_batch_run.COROLLARY, THEOREM, PROMPT``)
_RULE_CODE = {Rules.COROLLARY: 0, Rules.THEOREM: 1, Rules.PROMPT: 2}
_TERM = {0: Termination.TARGET_REACHED, 1: Termination.TARGET_REACHED, 2: Termination.HORIZON,
         3: Termination.ZENO, 4: Termination.SWITCH_LIMIT}
_MODES = (None, *Mode)
_ZONES = (None, *Zone)


@dataclass(frozen=True)
class BatchResult:
    """What a campaign needs from one run of :func:`simulate_batch`.

    Attributes
    ----------
    events : tuple of SwitchEvent
    termination : Termination
    t_end : float
        Final time, s.
    clearance : tuple of float
        Exact ``min_t ||xi(t) - zeta_j||`` per obstacle over ``[0, t_end]``, m.
    time_to_target : float or None
        ``t_end`` if the target test holds there, else None (s).
    trajectory : HybridTrajectory or None
        The full hybrid arc, only with ``full=True``.
    fallback : bool
        True if the run was handed to :func:`mapof_hybrid.sim.exact.simulate`.
    """

    events: tuple[SwitchEvent, ...]
    termination: Termination
    t_end: float
    clearance: tuple[float, ...]
    time_to_target: float | None
    trajectory: HybridTrajectory | None
    fallback: bool


def _per_run(name: str, value: object, kind: type, n: int) -> list:
    if isinstance(value, kind):
        return [value] * n
    try:
        vals = list(value)  # type: ignore[call-overload]
    except TypeError:
        raise ParameterError(f"{name} must be a {kind.__name__} or a sequence of them, "
                             f"got {value!r}") from None
    if len(vals) != n or not all(isinstance(v, kind) for v in vals):
        raise ParameterError(f"{name} must be one {kind.__name__} or {n} of them (one per "
                             f"scenario), got {len(vals)} items")
    return vals


def _clearance_of(tr: HybridTrajectory) -> tuple[float, ...]:
    """Clearance of a reference trajectory: exact on closed-form arcs
    (:func:`~mapof_hybrid.sim.clearance.trajectory_clearance`); ``method="solve_ivp"``
    has no closed form to bracket on, and gets its sampled ``min_distance``."""
    from .clearance import trajectory_clearance

    if any(not isinstance(s.evaluator, Arc) for s in tr.segments):
        return tuple(d for d, _ in tr.min_distance)
    return tuple(trajectory_clearance(tr).per_obstacle)


def _from_reference(tr: HybridTrajectory, full: bool) -> BatchResult:
    return BatchResult(tr.events, tr.termination, tr.t_end, _clearance_of(tr),
                       tr.time_to_target, tr if full else None, True)


def _message(code: int, t: float, n_events: int, horizon: float) -> str:
    if code == 0:
        return "starts within the target tolerance"
    if code == 1:
        return "target tolerance reached"
    if code == 2:
        return f"horizon {horizon:g} s reached"
    reason = _TERM[code].value
    return f"{reason}: {n_events} switches, last at t = {t:.9g} s"


def _trajectory(sc: Scenario, gains: Gains, geometry: Geometry, dwell: DwellTimes,
                reading: Reading, rules: Rules, events: tuple[SwitchEvent, ...],
                states: np.ndarray, init: tuple[int, int], term: Termination, msg: str,
                t_end: float, crossings: int, zones: np.ndarray) -> HybridTrajectory:
    """The HybridTrajectory of a batch run: one closed-form arc per stay (as the reference)."""
    from ..model.geometry import virtual_goals

    eta = sc.eta
    goals = [virtual_goals(z, eta, geometry, reading) for z in sc.zetas]

    def flow(mode: Mode, obs: int) -> ModeFlow:
        if mode is Mode.ATTRACTION:
            return ModeFlow(gains.k_eta, gains.k_d, eta, mode, -1)
        if mode is Mode.REPULSION:
            return ModeFlow(-gains.k_zeta, gains.k_d, sc.zetas[obs], mode, obs)
        return ModeFlow(gains.k_g, gains.k_d, goals[obs][int(mode) - 2], mode, obs)

    starts = [(0.0, Mode(init[0]), init[1], sc.xi0, sc.v0)]
    for e, row in zip(events, states, strict=True):
        starts.append((e.t, e.to_mode, e.obstacle if e.to_mode is not Mode.ATTRACTION else -1,
                       row[:2], row[2:]))
    segs = []
    for i, (t0, mode, obs, xi, v) in enumerate(starts):
        t1 = starts[i + 1][0] if i + 1 < len(starts) else t_end
        segs.append(Segment(t0, t1, mode, obs, Arc(flow(mode, obs), t0, xi, v)))
    zc = tuple((float(t), Zone(int(z)), int(a)) for t, z, a in zones)
    return HybridTrajectory(
        scenario=sc, gains=gains, geometry=geometry, dwell=dwell, reading=reading,
        rules=rules, method="exact", segments=tuple(segs), events=events, termination=term,
        message=msg, t_end=t_end, crossings=crossings, zone_changes=zc)


def simulate_batch(
    scenarios: Sequence[Scenario],
    gains: Gains | Sequence[Gains],
    geometry: Geometry,
    dwell: DwellTimes | Sequence[DwellTimes],
    *,
    full: bool = False,
    reading: Reading | Partition | str = Reading.CORRECTED,
    rules: Rules | str = Rules.COROLLARY,
    horizon: float = 60.0,
    method: str = "exact",
    tol_pos: float = 0.05,
    tol_vel: float = 0.05,
    dwell_from_start: bool = False,
    zeno_switches: int = 20,
    zeno_window: float = 0.1,
    max_switches: int = 500,
    allow_close_obstacles: bool = False,
    peek: float = 1e-9,
    rtol: float = 1e-12,
) -> list[BatchResult]:
    """Simulate many scenarios of the MAPOF closed loop (Eq. 10-13) at once.

    Parameters
    ----------
    scenarios : sequence of Scenario
    gains : Gains or sequence of Gains
        One set for all runs, or one per scenario.
    geometry : Geometry
    dwell : DwellTimes or sequence of DwellTimes
        One pair ``T_D1``, ``T_D2`` of Eq. (11) for all runs, or one per scenario.
    full : bool, default False
        Also return each run's :class:`HybridTrajectory` (``BatchResult.trajectory``).
    reading, rules, horizon, method, tol_pos, tol_vel, dwell_from_start, zeno_switches,
    zeno_window, max_switches, allow_close_obstacles, peek, rtol
        As in :func:`mapof_hybrid.sim.exact.simulate`. ``method="solve_ivp"`` and a
        :class:`~mapof_hybrid.model.partition.Partition` as ``reading`` hand every run to
        the reference.

    Returns
    -------
    list of BatchResult
        In the order of ``scenarios``.

    Raises
    ------
    ParameterError
        As :func:`~mapof_hybrid.sim.exact.simulate` (the message names the scenario's
        index), ``scenarios`` not a sequence of Scenario, or gains/dwell sequences of
        the wrong length.

    Examples
    --------
    >>> from mapof_hybrid import paper
    >>> scs = [paper.SCENARIO_2.with_start(s) for s in paper.SCENARIO_2_STARTS[:2]]
    >>> rs = simulate_batch(scs, paper.GAINS, paper.GEOMETRY, paper.DWELL)
    >>> [r.termination.value for r in rs], [r.fallback for r in rs]
    (['target_reached', 'target_reached'], [False, False])
    """
    rd, rl = as_reading(reading), _rules(rules)
    if method not in ("exact", "solve_ivp"):
        raise ParameterError(f"method must be 'exact' or 'solve_ivp', got {method!r}")
    horizon = _check_option("horizon", horizon)
    tol_pos = _check_option("tol_pos", tol_pos)
    tol_vel = _check_option("tol_vel", tol_vel)
    peek = _check_option("peek", peek)
    rtol = _check_option("rtol", rtol)
    zeno_window = _check_positive("zeno_window", zeno_window)
    for name, val in (("zeno_switches", zeno_switches), ("max_switches", max_switches)):
        if not isinstance(val, int | np.integer) or val < 2:
            raise ParameterError(f"{name} must be an integer >= 2, got {val!r}")
    if isinstance(scenarios, Scenario | str | bytes) or not isinstance(scenarios, Iterable):
        raise ParameterError(f"scenarios must be a sequence of Scenario, got "
                             f"{type(scenarios).__name__}: {scenarios!r:.80}")
    check_types(geometry=(geometry, Geometry))
    scs = list(scenarios)
    n = len(scs)
    gl = _per_run("gains", gains, Gains, n)
    dl = _per_run("dwell", dwell, DwellTimes, n)
    for i, sc in enumerate(scs):
        if not isinstance(sc, Scenario):
            raise ParameterError(f"scenario {i} must be a Scenario, got {sc!r}")
        try:
            check_scenario(sc, geometry, allow_close_obstacles=allow_close_obstacles)
        except ParameterError as exc:
            raise ParameterError(f"scenario {i}: {exc}") from None
    opts = dict(reading=rd, rules=rl, horizon=horizon, method=method, tol_pos=tol_pos,
                tol_vel=tol_vel, dwell_from_start=dwell_from_start,
                zeno_switches=int(zeno_switches), zeno_window=zeno_window,
                max_switches=int(max_switches), allow_close_obstacles=allow_close_obstacles,
                peek=peek, rtol=rtol)
    if n == 0:
        return []
    # solve_ivp or a Partition: the reference
    if method != "exact" or not isinstance(rd, Reading):
        return [_from_reference(simulate(sc, g, geometry, d, **opts), full)  # type: ignore[arg-type]
                for sc, g, d in zip(scs, gl, dl, strict=True)]
    from ._batch_run import FALLBACK, run_batch

    counts = [len(sc.obstacles) for sc in scs]
    obs_off = np.zeros(n + 1, dtype=np.int64)
    obs_off[1:] = np.cumsum(counts)
    zetas = np.array([o for sc in scs for o in sc.obstacles], dtype=float).reshape(-1, 2)
    xi0 = np.array([sc.start for sc in scs], dtype=float)
    v0 = np.array([sc.start_velocity for sc in scs], dtype=float)
    eta = np.array([sc.target for sc in scs], dtype=float)
    G = np.array([(g.k_eta, g.k_zeta, g.k_d, g.k_g) for g in gl], dtype=float)
    D = np.array([(d.T_D1, d.T_D2) for d in dl], dtype=float)
    code = {Reading.CORRECTED: 0, Reading.LITERAL: 1, Reading.MINIMAL: 2}[rd]
    (status, _why, t_end, ncross, init, ev_off, evbuf, zc_off, zcbuf, clear) = run_batch(
        xi0, v0, eta, obs_off, zetas, G, D, geometry.r_m, geometry.r_d, geometry.goal_offset,
        code, _RULE_CODE[rl], horizon, tol_pos, tol_vel,
        bool(dwell_from_start), int(zeno_switches), zeno_window, int(max_switches), peek,
        _MAX_CROSSINGS, bool(full), _H0, _H_MIN, _XTOL)
    out: list[BatchResult] = []
    evlist = evbuf.tolist()
    clist = clear[:, 0].tolist()
    for i, sc in enumerate(scs):
        st = int(status[i])
        if st == FALLBACK:
            out.append(_from_reference(simulate(sc, gl[i], geometry, dl[i], **opts), full))  # type: ignore[arg-type]
            continue
        lo, hi = int(ev_off[i]), int(ev_off[i + 1])
        events = tuple(SwitchEvent(r[0], _MODES[int(r[1])], _MODES[int(r[2])],
                                   _ZONES[int(r[3])], int(r[4])) for r in evlist[lo:hi])
        term, t = _TERM[st], float(t_end[i])
        tr = None
        if full:
            tr = _trajectory(sc, gl[i], geometry, dl[i], rd, rl, events, evbuf[lo:hi, 5:],
                             (int(init[i, 0]), int(init[i, 1])), term,
                             _message(st, t, len(events), horizon), t, int(ncross[i]),
                             zcbuf[zc_off[i]:zc_off[i + 1]])
        out.append(BatchResult(
            events=events, termination=term, t_end=t,
            clearance=tuple(clist[obs_off[i]:obs_off[i + 1]]),
            time_to_target=t if term is Termination.TARGET_REACHED else None,
            trajectory=tr, fallback=False))
    return out
