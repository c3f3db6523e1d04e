"""Reference hybrid simulator of the MAPOF closed loop (Eq. 10-13, 16) -> HybridTrajectory.

The hybrid system is its data (HyEQ style):

flow map
    ``x' = A_p x + b_p`` of the applied mode (Eq. 16), solved in closed form between
    switches (:mod:`mapof_hybrid.sim.flow`);
jump set
    the zone ``sigma_s`` of Eq. (10) (with the active obstacle) changes, or a dwell time
    of Eq. (11) expires while the zone differs from the mode;
jump map
    the supervisor (:func:`mapof_hybrid.model.supervisor.step`) decides the new mode; the
    position and velocity are continuous.

Hybrid state: ``(xi, xi', sigma, obstacle of sigma, supervisor state)``. The
obstacle of a mode 2, 3 or 4 is the obstacle that was active when the mode was
entered; it is kept while the mode is held, even if the UAV meanwhile sees another
obstacle or none (the virtual goal it is heading for does not jump). A zone with the
same mode number but another obstacle is therefore *not* a switch. Mode 1 uses no
obstacle.

Events. The zone can only change where one of these functions changes sign: for
every obstacle the circles ``r_m`` and ``r_d`` and the lines carrying the wedge edges
(:func:`mapof_hybrid.model.geometry.boundaries`), and for every pair of obstacles whose
detection disks overlap the perpendicular bisector (change of nearest obstacle).
:func:`mapof_hybrid.sim.flow.first_crossing` locates the first sign change on the exact
flow (certified bracketing, then Brent to 1e-13 s). The zone after a crossing at
``t_c`` -- and at the start, and after every switch -- is the zone the applied flow
enters: read on the exact arc at :func:`mapof_hybrid.sim.flow.leaving_time`, which is
``t_c + peek`` (1e-9 s) unless the state sits on a boundary it leaves too slowly to be
off it in floating point by then (a start at rest on ``r_d`` or ``r_m``), and then the
first ``t_c + 2^i peek`` at which it is. Rounding on the boundary therefore cannot
decide the zone. A start on a boundary whose flow enters another zone switches at
``t = 0``; a crossing with no change of zone or active obstacle is not a switch.
Dwell expiries (:func:`mapof_hybrid.model.supervisor.earliest_switch_time`)
are time events.

Termination: target reached (``|xi - eta|^2/tol_pos^2 + |xi'|^2/tol_vel^2 < 1``, an
event function like the others, so it implies ``|xi - eta| < tol_pos`` and
``|xi'| < tol_vel``), horizon, Zeno suspicion (``zeno_switches`` switches within
``zeno_window`` s), switch limit, or error (non-finite state).

``method="solve_ivp"`` integrates the *original* closed loop
``xi'' = F_sigma(xi) - k_d xi'`` (Eq. 12, :func:`mapof_hybrid.model.forces.control`) in
position coordinates with DOP853, one terminal event per boundary, restarted at each
crossing: an independent route used as a cross-check and as the benchmark baseline.

Units: m, s.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (8), (10)-(14), (16)-(19), Table I.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import ParameterError, SimulationError
from ..model.forces import control
from ..model.geometry import Reading, Zone, as_reading, boundaries, virtual_goals, zones_multi
from ..model.modes import closed_loop_modes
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
from ..model.supervisor import Rules, _rules, earliest_switch_time, initial_state, step
from .flow import (
    Arc,
    EventFunctions,
    ModeFlow,
    first_crossing,
    flow_from_affine,
    leaving_time,
    mode_flow,
)
from .trajectory import HybridTrajectory, Segment, SwitchEvent, Termination

__all__ = [
    "OPTION_RANGES",
    "HybridTrajectory",
    "Segment",
    "SwitchEvent",
    "Termination",
    "simulate",
]

Array = NDArray[np.float64]


# --------------------------------------------------------------------------- problem data
@dataclass(frozen=True, eq=False)
class _Problem:
    """Everything fixed during a run: obstacles, goals, event functions, mode flows."""

    scenario: Scenario
    gains: Gains
    geometry: Geometry
    reading: Reading | Partition
    funcs: EventFunctions
    goals: tuple[tuple[Array, Array], ...]
    flows: dict[tuple[int, int], ModeFlow]
    scale: float  # size of the scene, m (rounding of positions is eps * scale)

    @property
    def target_index(self) -> int:
        return len(self.funcs) - 1

    def zone(self, xi: Array) -> tuple[Zone, int]:
        z, act = zones_multi(xi[None, :], self.scenario.zetas, self.scenario.eta,
                             self.geometry, self.reading)
        return Zone(int(z[0])), int(act[0])

    def flow(self, mode: Mode, obstacle: int) -> ModeFlow:
        return self.flows[(int(mode), obstacle if mode is not Mode.ATTRACTION else -1)]


#: Kinds of zone boundary rows (:func:`boundary_rows`).
ROW_RM, ROW_RD, ROW_WEDGE, ROW_BISECTOR = 0, 1, 2, 3


def boundary_rows(
    scenario: Scenario, geometry: Geometry, reading: Reading | Partition | str
) -> tuple[list[tuple[float, Any, Any, float, float, str]], list[int], list[tuple[int, int]]]:
    """The zone boundaries of Eq. (10) as :class:`~mapof_hybrid.sim.flow.EventFunctions` rows.

    Per obstacle its ``r_m`` and ``r_d`` circles and the lines carrying its wedge edges,
    then the bisector of every pair of obstacles whose detection disks overlap (where the
    active obstacle changes). The one list the simulator locates crossings on, and the
    one the safety certifier reasons about (:mod:`mapof_hybrid.safety.sequence`).

    Returns
    -------
    rows : list
        ``(w_p, c_p, n, w_v, k, label)`` rows for ``EventFunctions.build``.
    kind : list of int
        :data:`ROW_RM`, :data:`ROW_RD`, :data:`ROW_WEDGE` or :data:`ROW_BISECTOR` per row.
    owner : list of (int, int)
        The obstacle(s) each row belongs to (``(j, j)``, or ``(i, j)`` for a bisector).
    """
    eta, zetas = scenario.eta, scenario.zetas
    rows: list[tuple[float, Any, Any, float, float, str]] = []
    kind: list[int] = []
    owner: list[tuple[int, int]] = []
    zero = np.zeros(2)
    for j, zeta in enumerate(zetas):
        b = boundaries(zeta, eta, geometry, reading)
        for (cx, cy, r), kd in zip(b.circles, (ROW_RM, ROW_RD), strict=True):
            rows.append((1.0, (cx, cy), zero, 0.0, r * r, f"circle r={r:g} obstacle {j}"))
            kind.append(kd)
            owner.append((j, j))
        for nx, ny, c in b.lines:
            rows.append((0.0, zero, (nx, ny), 0.0, c, f"line obstacle {j}"))
            kind.append(ROW_WEDGE)
            owner.append((j, j))
    for i in range(len(zetas)):
        for j in range(i + 1, len(zetas)):
            dz = zetas[j] - zetas[i]
            dist = float(np.hypot(*dz))
            if 0 < dist < 2 * geometry.r_d:
                n = dz / dist
                rows.append((0.0, zero, n, 0.0, float(n @ (zetas[i] + zetas[j]) / 2),
                             f"bisector {i}|{j}"))
                kind.append(ROW_BISECTOR)
                owner.append((i, j))
    return rows, kind, owner


@lru_cache(maxsize=32)
def _problem(
    scenario: Scenario, gains: Gains, geometry: Geometry, reading: Reading | Partition,
    tol_pos: float, tol_vel: float,
) -> _Problem:
    eta, zetas = scenario.eta, scenario.zetas
    rows, _, _ = boundary_rows(scenario, geometry, reading)
    goals = []
    flows = {(1, -1): mode_flow(gains, Mode.ATTRACTION, eta)}
    zero = np.zeros(2)
    for j, zeta in enumerate(zetas):
        g1, g2 = virtual_goals(zeta, eta, geometry, reading)
        goals.append((g1, g2))
        ams = closed_loop_modes(gains, eta, zeta, g1, g2)
        for m in (Mode.AVOID_1, Mode.AVOID_2, Mode.REPULSION):
            flows[(int(m), j)] = flow_from_affine(gains, ams[m], eta, obstacle=j)
    rows.append((1.0 / tol_pos**2, eta, zero, 1.0 / tol_vel**2, 1.0, "target"))
    scale = max([1.0, float(np.max(np.abs(eta)))]
                + [float(np.max(np.abs(z))) + geometry.r_d for z in zetas])
    return _Problem(scenario, gains, geometry, reading, EventFunctions.build(rows),
                    tuple(goals), flows, scale)


def _check_positive(name: str, value: float) -> float:
    if isinstance(value, str | bytes | bool):
        raise ParameterError(f"{name} must be a real number, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a real number, got {value!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise ParameterError(f"{name} must be finite and > 0, got {value!r}")
    return v


#: Supported ranges of the options of :func:`simulate` (value range, unit, reason);
#: docs/limits.md explains them.
OPTION_RANGES: dict[str, tuple[float, float, str, str]] = {
    "horizon": (1e-9, 1e12, "s", "beyond 1e12 s the time grid resolves only 2.2e-16 t "
                "(1.2e-4 s at 1e12 s), no longer small against dwell times"),
    "tol_pos": (1e-9, 1e9, "m", "the target test weighs |xi - eta|^2 / tol_pos^2: below "
                "1e-9 m that weight overflows or the test falls under the rounding of "
                "positions (2.2e-16 |xi|)"),
    "tol_vel": (1e-9, 1e9, "m/s", "the target test weighs |xi'|^2 / tol_vel^2: below "
                "1e-9 m/s that weight overflows or the test falls under rounding"),
    "peek": (1e-12, 1e-4, "s", "the zone after a crossing is read at least peek later; "
             "below 1e-12 s t + peek does not move t, above 1e-4 s crossings closer "
             "together than peek are merged"),
    "rtol": (1e-13, 1e-2, "", "DOP853 cannot honour rtol below ~100 eps"),
}


def _check_option(name: str, value: float) -> float:
    v = _check_positive(name, value)
    lo, hi, unit, why = OPTION_RANGES[name]
    if not lo <= v <= hi:
        raise ParameterError(
            f"{name} = {v!r} is outside the supported range [{lo:g}, {hi:g}] {unit}: {why}"
        )
    return v


#: Positions are resolved to ``eps * L`` (``L`` the largest coordinate of the scene);
#: that must stay below this fraction of ``tol_pos`` and ``r_m``.
_RESOLUTION_FRACTION = 1e-3


def _check_resolution(scenario: Scenario, geometry: Geometry, tol_pos: float,
                      gains: Gains | None = None) -> None:
    """Refuse a scene whose coordinates are too large for its tolerances (docs/limits.md).

    With ``gains``, ``L`` also counts the excursion the start velocity drives in the
    first mode, at most ``|v0| / sqrt(k)`` (energy bound; ``k`` the smallest stiffness
    of the stable modes, ``min(k_eta, k_g)``).
    """
    pts = np.vstack([scenario.xi0, scenario.eta, scenario.zetas])
    L = float(np.max(np.abs(pts))) + geometry.r_d
    if gains is not None:
        L += math.hypot(*scenario.start_velocity) / math.sqrt(min(gains.k_eta, gains.k_g))
    res = float(np.finfo(float).eps) * L
    need = _RESOLUTION_FRACTION * min(tol_pos, geometry.r_m)
    if res > need:
        raise ParameterError(
            f"coordinates up to {L:.3g} m are resolved only to {res:.3g} m, more than "
            f"{_RESOLUTION_FRACTION:g} x min(tol_pos, r_m) = {need:.3g} m: zones and the target "
            f"test would be decided by rounding; use coordinates from a nearby origin "
            f"(|x| <= {need / float(np.finfo(float).eps) - geometry.r_d:.3g} m) or a larger tol_pos"
        )


# --------------------------------------------------------------------------- flow drivers
class _ExactDriver:
    """Closed-form flow (:class:`mapof_hybrid.sim.flow.Arc`) between switches."""

    def __init__(self, prob: _Problem) -> None:
        self.prob = prob
        self.done: list[Segment] = []
        self.arc: Arc | None = None
        self.mode, self.obs = Mode.ATTRACTION, -1

    def start(self, mode: Mode, obs: int, t: float, xi: Array, v: Array) -> None:
        self.close(t)
        self.mode, self.obs = mode, (obs if mode is not Mode.ATTRACTION else -1)
        self.arc = Arc(self.prob.flow(mode, obs), t, xi, v)

    def close(self, t: float) -> None:
        if self.arc is not None:
            self.done.append(Segment(self.arc.t0, t, self.mode, self.obs, self.arc))
            self.arc = None

    def scan(self, t_from: float, t_limit: float) -> tuple[float, int] | None:
        assert self.arc is not None
        return first_crossing(self.arc, self.prob.funcs, t_from, t_limit)

    def state_at(self, t: float) -> tuple[Array, Array]:
        assert self.arc is not None
        xi, v = self.arc.state(t)
        return xi[0], v[0]

    def local_arc(self, t: float) -> Arc:
        """The exact flow applied from ``t`` on (the current arc)."""
        assert self.arc is not None
        return self.arc


@dataclass(frozen=True, eq=False)
class _Dense:
    """Dense output of one ``solve_ivp`` piece (extrapolates a little past its end)."""

    sol: Any

    def state(self, t: ArrayLike) -> tuple[Array, Array]:
        y = np.asarray(self.sol(np.atleast_1d(np.asarray(t, dtype=float))))
        return y[:2].T.copy(), y[2:].T.copy()


class _IvpDriver:
    """``solve_ivp`` (DOP853) on ``xi'' = F_sigma(xi) - k_d xi'`` (Eq. 12), position form."""

    def __init__(self, prob: _Problem, rtol: float) -> None:
        self.prob = prob
        self.rtol = rtol
        self.done: list[Segment] = []
        self.mode, self.obs = Mode.ATTRACTION, -1
        self.t0 = 0.0
        self.y0 = np.zeros(4)
        self.piece: tuple[float, _Dense] | None = None
        f = prob.funcs
        self.events = [self._event(k) for k in range(len(f))]

    def _event(self, k: int) -> Callable[[float, Array], float]:
        f = self.prob.funcs
        w_p, c, n, w_v, kk = f.w_p[k], f.c[k], f.n[k], f.w_v[k], f.k[k]

        def g(t: float, y: Array) -> float:
            dx0, dx1 = y[0] - c[0], y[1] - c[1]
            return float(w_p * (dx0 * dx0 + dx1 * dx1) + n[0] * y[0] + n[1] * y[1]
                         + w_v * (y[2] * y[2] + y[3] * y[3]) - kk)

        g.terminal = True  # type: ignore[attr-defined]
        return g

    def start(self, mode: Mode, obs: int, t: float, xi: Array, v: Array) -> None:
        self.close(t)
        self.mode, self.obs = mode, (obs if mode is not Mode.ATTRACTION else -1)
        self.t0, self.y0 = t, np.concatenate([xi, v])

    def close(self, t: float) -> None:
        if self.piece is not None:
            self.done.append(Segment(self.piece[0], t, self.mode, self.obs, self.piece[1]))
            self.piece = None

    def _rhs(self) -> Callable[[float, Array], Array]:
        p = self.prob
        eta = p.scenario.eta
        if self.obs >= 0:
            zeta = p.scenario.zetas[self.obs]
            g1, g2 = p.goals[self.obs]
        else:
            zeta = g1 = g2 = eta + 1.0  # mode 1 does not use them
        gains, mode = p.gains, int(self.mode)

        def rhs(t: float, y: Array) -> Array:
            u = control(mode, y[:2], y[2:], gains, eta, zeta, g1, g2)
            return np.concatenate([y[2:], u])

        return rhs

    def scan(self, t_from: float, t_limit: float) -> tuple[float, int] | None:
        from scipy.integrate import solve_ivp

        if t_limit <= t_from:
            return None
        # state at t_from: dense output of the last piece, or (right after a switch at
        # t0 = t_from - peek) the second-order Taylor step from the switching state
        y0 = np.concatenate(self.state_at(t_from))
        if self.piece is not None:
            self.close(t_from)
        sol = solve_ivp(self._rhs(), (t_from, t_limit), y0, method="DOP853", rtol=self.rtol,
                        atol=self.rtol, events=self.events, dense_output=True)
        if sol.status < 0:
            raise SimulationError(f"solve_ivp failed: {sol.message}")
        self.piece = (t_from, _Dense(sol.sol))
        hits = [(float(te[0]), k) for k, te in enumerate(sol.t_events) if len(te)]
        return min(hits) if hits else None

    def state_at(self, t: float) -> tuple[Array, Array]:
        if self.piece is None:  # not integrated yet: second-order Taylor from the start
            dt = t - self.t0
            a = self._rhs()(self.t0, self.y0)[2:]
            return (self.y0[:2] + self.y0[2:] * dt + 0.5 * a * dt * dt,
                    self.y0[2:] + a * dt)
        xi, v = self.piece[1].state(t)
        return xi[0], v[0]

    def local_arc(self, t: float) -> Arc:
        """The closed-form flow of the current mode from the state at ``t``.

        Only used to decide which zone the state enters at ``t``
        (:func:`mapof_hybrid.sim.flow.leaving_time`); the baseline itself keeps
        integrating Eq. (12) with DOP853.
        """
        xi, v = self.state_at(t)
        return Arc(self.prob.flow(self.mode, self.obs), t, xi, v)


# --------------------------------------------------------------------------- the run loop
@dataclass
class _Book:
    """Switch bookkeeping of one run (private; the result is immutable)."""

    zeno_switches: int
    zeno_window: float
    max_switches: int
    events: list[SwitchEvent] = field(default_factory=list)
    zones: list[tuple[float, Zone, int]] = field(default_factory=list)
    t_good: float = 0.0  # last instant up to which the flow is known to be valid

    def zone(self, t: float, zone: Zone, act: int) -> None:
        """Record ``sigma_s`` from ``t`` on if it (or the active obstacle) changed.

        A second record at the same instant (the zone the flow enters from a
        boundary point, or after a switch) replaces the first.
        """
        if self.zones and self.zones[-1][0] == t:
            self.zones.pop()
        if not self.zones or self.zones[-1][1:] != (zone, act):
            self.zones.append((t, zone, act))

    def record(self, t: float, old: Mode, new: Mode, zone: Zone, act: int) -> str | None:
        """Record a switch; return a termination reason if the run must stop."""
        self.events.append(SwitchEvent(t, old, new, zone, act))
        n = len(self.events)
        if n >= self.max_switches:
            return "switch_limit"
        if n >= self.zeno_switches and t - self.events[n - self.zeno_switches].t < (
            self.zeno_window
        ):
            return "zeno"
        return None


def _zone_after(
    prob: _Problem, drv: _ExactDriver | _IvpDriver, t: float, peek: float
) -> tuple[Zone, int, float]:
    """Zone and active obstacle the applied flow enters at ``t``, and when it is read.

    Read on the exact arc at :func:`mapof_hybrid.sim.flow.leaving_time`: ``t + peek``
    unless the state sits on a boundary it leaves too slowly to have moved off it in
    floating point by then (a start at rest on a circle), in which case the first
    ``t + 2^i peek`` at which it has.
    """
    arc = drv.local_arc(t)
    t_read = leaving_time(arc, prob.funcs, t, peek, scale=prob.scale)
    zone, act = prob.zone(arc.state(t_read)[0][0])
    return zone, act, t_read


def _run(
    scenario: Scenario,
    prob: _Problem,
    drv: _ExactDriver | _IvpDriver,
    dwell: DwellTimes,
    rules: Rules,
    horizon: float,
    book: _Book,
    *,
    dwell_from_start: bool,
    peek: float,
    max_crossings: int = 100_000,
) -> tuple[Termination, str, float, int]:
    xi, v = scenario.xi0, scenario.v0
    zone, act = prob.zone(xi)
    book.zone(0.0, zone, act)
    sup = initial_state(zone, dwell_from_start=dwell_from_start)
    drv.start(sup.mode, act, 0.0, xi, v)
    g0, _ = prob.funcs.values(xi[None], v[None])
    if g0[0, prob.target_index] < 0:
        drv.close(0.0)
        return Termination.TARGET_REACHED, "starts within the target tolerance", 0.0, 0
    # the zone the flow enters from the start: on a boundary (a start at rest on r_d
    # or r_m) it differs from the zone of the start point itself
    t, crossings = 0.0, 0
    zone, act, scan_from = _zone_after(prob, drv, t, peek)
    book.zone(t, zone, act)
    new = step(sup, zone, t, dwell, rules)
    while True:
        if new is not sup:
            if t > 0.0:
                xi, v = drv.state_at(t)
            if not (np.all(np.isfinite(xi)) and np.all(np.isfinite(v))):
                drv.close(t)
                return Termination.ERROR, f"non-finite state at t = {t:.6g} s", t, crossings
            while new is not sup:  # a cascade of switches at the same instant is possible
                old, sup = sup.mode, new
                reason = book.record(t, old, sup.mode, zone, act)
                drv.start(sup.mode, act, t, xi, v)
                if reason is not None:
                    drv.close(t)
                    return (Termination(reason), f"{reason}: {len(book.events)} switches, "
                            f"last at t = {t:.9g} s", t, crossings)
                zone, act, scan_from = _zone_after(prob, drv, t, peek)
                book.zone(t, zone, act)
                new = step(sup, zone, t, dwell, rules)
        t_limit, timed = horizon, False
        if int(zone) != int(sup.mode):
            te = earliest_switch_time(sup, zone, dwell, rules)
            if te < horizon:
                t_limit, timed = max(te, scan_from), True
        book.t_good = scan_from
        hit = drv.scan(scan_from, t_limit)
        if hit is None:
            t = t_limit
            if not timed:
                drv.close(t)
                return Termination.HORIZON, f"horizon {horizon:g} s reached", t, crossings
            new = step(sup, zone, t, dwell, rules)
            if new is sup:
                raise SimulationError(
                    f"dwell expiry at t = {t:.9g} s did not switch {int(sup.mode)} -> {int(zone)}"
                )
        else:
            t, k = hit
            if k == prob.target_index:
                drv.close(t)
                return Termination.TARGET_REACHED, "target tolerance reached", t, crossings
            crossings += 1
            if crossings > max_crossings:
                drv.close(t)
                return (Termination.ERROR, f"more than {max_crossings} boundary crossings",
                        t, crossings)
            zone, act, scan_from = _zone_after(prob, drv, t, peek)
            book.zone(t, zone, act)
            new = step(sup, zone, t, dwell, rules)


def simulate(
    scenario: Scenario,
    gains: Gains,
    geometry: Geometry,
    dwell: DwellTimes,
    *,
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
) -> HybridTrajectory:
    """Simulate the MAPOF closed loop (Eq. 10-13) from the scenario's start.

    Parameters
    ----------
    scenario : Scenario
        Start (at ``start_velocity``), target ``eta`` and obstacles.
    gains : Gains
    geometry : Geometry
    dwell : DwellTimes
        ``T_D1``, ``T_D2`` of Eq. (11).
    reading : Reading or Partition, default CORRECTED
        Partition reading (:mod:`mapof_hybrid.model.geometry`), or any
        :class:`~mapof_hybrid.model.partition.Partition`.
    rules : Rules, default COROLLARY
        Dwell rule set (:mod:`mapof_hybrid.model.supervisor`).
    horizon : float, default 60
        Final time, s; > 0.
    method : {"exact", "solve_ivp"}
        Closed form between switches, or the DOP853 baseline (module docstring).
    tol_pos, tol_vel : float, default 0.05
        Target test ``|xi - eta|^2/tol_pos^2 + |xi'|^2/tol_vel^2 < 1`` (m, m/s).
    dwell_from_start : bool, default False
        Count the first dwell from ``t = 0`` (see :mod:`mapof_hybrid.model.supervisor`).
    zeno_switches, zeno_window : int, float
        Stop with ``Termination.ZENO`` when ``zeno_switches`` switches fall within
        ``zeno_window`` seconds.
    max_switches : int
        Stop with ``Termination.SWITCH_LIMIT`` after this many switches.
    allow_close_obstacles : bool
        Passed to :func:`mapof_hybrid.model.params.check_scenario`.
    peek : float, default 1e-9
        After a crossing at ``t_c`` (and at the start, and after a switch) the zone is
        read at ``t_c + peek`` s, or later if the state has not moved off the
        boundary by then (:func:`mapof_hybrid.sim.flow.leaving_time`); crossings
        closer together than that count as one.
    rtol : float, default 1e-12
        ``rtol`` and ``atol`` of the ``solve_ivp`` baseline.

    Returns
    -------
    HybridTrajectory

    Raises
    ------
    ParameterError
        An argument of the wrong type (the message names it), a bad scenario (start
        inside a security radius, target within ``r_d`` of an obstacle, ...),
        coordinates (plus the excursion ``|v0| / sqrt(min(k_eta, k_g))`` of the start
        velocity) so large that positions are resolved to more than 1e-3 of
        ``min(tol_pos, r_m)``, an option outside its supported range
        (:data:`OPTION_RANGES`: ``horizon`` in [1e-9, 1e12] s, ``tol_pos``,
        ``tol_vel`` in [1e-9, 1e9], ``peek`` in [1e-12, 1e-4] s, ``rtol`` in
        [1e-13, 1e-2]), unknown method, reading or rules.

    Examples
    --------
    >>> from mapof_hybrid import paper
    >>> tr = simulate(paper.SCENARIO_1, paper.GAINS, paper.GEOMETRY, paper.DWELL)
    >>> tr.reached_target, [int(e.to_mode) for e in tr.events]
    (True, [3, 1])
    """
    check_types(scenario=(scenario, Scenario), gains=(gains, Gains),
                geometry=(geometry, Geometry), dwell=(dwell, DwellTimes))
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
        if not isinstance(val, int | np.integer) or isinstance(val, bool) or val < 2:
            raise ParameterError(f"{name} must be an integer >= 2, got {val!r}")
    check_scenario(scenario, geometry, allow_close_obstacles=allow_close_obstacles)
    _check_resolution(scenario, geometry, tol_pos, gains)
    # the problem data do not depend on the start: cached across the starts of a sweep
    key = replace(scenario, start=(0.0, 0.0), start_velocity=(0.0, 0.0), name="")
    prob = _problem(key, gains, geometry, rd, tol_pos, tol_vel)
    drv: _ExactDriver | _IvpDriver = (
        _ExactDriver(prob) if method == "exact" else _IvpDriver(prob, rtol)
    )
    book = _Book(int(zeno_switches), zeno_window, int(max_switches))
    try:
        term, msg, t_end, crossings = _run(scenario, prob, drv, dwell, rl, horizon, book,
                                           dwell_from_start=dwell_from_start, peek=peek)
    except SimulationError as exc:
        # keep what was computed: the flow up to the last instant known to be good
        t_end = book.t_good
        drv.close(t_end)
        if not drv.done:
            raise
        term, msg, crossings = Termination.ERROR, str(exc), 0
    return HybridTrajectory(
        scenario=scenario, gains=gains, geometry=geometry, dwell=dwell, reading=rd, rules=rl,
        method=method, segments=tuple(s for s in drv.done if s.t1 >= s.t0),
        events=tuple(book.events), termination=term, message=msg, t_end=t_end,
        crossings=crossings, zone_changes=tuple(book.zones),
    )
