"""Per-run metrics shared by every controller: safety, progress, deadlock, chattering.

A :class:`RunMetrics` holds, for one run of one controller: collision (clearance
below ``mu``, default Section V's 5 cm), the minimum clearance to each obstacle,
whether and when the target test of :mod:`mapof_hybrid.sim.exact` held
(``|xi - eta|^2/tol_pos^2 + |xi'|^2/tol_vel^2 < 1``), the path length, deadlock (the
stall test :class:`StallTest`), switches (MAPOF: mode switches; CBF: changes of the
active set; APF: none) and the control's total variation.

:func:`exact_metrics` computes them for a run of the exact hybrid simulator: its
clearance is exact on the affine flow (:func:`mapof_hybrid.sim.clearance.trajectory_clearance`
once it is available, else ``HybridTrajectory.min_distance``).

Units: m, s, m/s^2.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..model.forces import control
from ..model.geometry import virtual_goals
from ..model.params import Mode, _positive

__all__ = ["RunMetrics", "StallTest", "exact_metrics", "mapof_clearance"]

Array = NDArray[np.float64]

#: Section V's minimum distance mu (m): a clearance below it is a collision.
MU_COLLISION = 0.05


@dataclass(frozen=True)
class StallTest:
    """Deadlock: stalled away from the target (the local minimum of a single potential).

    Over the last ``window`` seconds the mean speed is below ``speed`` (m/s), the
    norm of the mean control below ``control`` (m/s^2) and the UAV farther than
    ``distance`` (m) from the target. Means, not instantaneous values, so that
    measurement noise on the control does not hide a stall.
    """

    window: float = 2.0
    speed: float = 0.01
    control: float = 0.05
    distance: float = 1.0

    def __post_init__(self) -> None:
        for n in ("window", "speed", "control", "distance"):
            object.__setattr__(self, n, _positive(n, getattr(self, n)))

    def stalled(self, speeds: Array, controls: Array, distance: float) -> bool:
        """The test on the samples of one window (speeds ``(n,)``, controls ``(n, 2)``)."""
        if len(speeds) == 0:
            return False
        mean_u = np.mean(controls, axis=0)
        return bool(np.mean(speeds) < self.speed and math.hypot(*mean_u) < self.control
                    and distance > self.distance)


@dataclass(frozen=True)
class RunMetrics:
    """The metrics of one run (module docstring).

    Attributes
    ----------
    controller, method : str
        Controller name; ``"exact"``, ``"zoh"`` or ``"solve_ivp"``.
    termination : str
        ``target_reached``, ``horizon``, ``deadlock``, ``diverged`` or the exact
        simulator's termination.
    clearance : float
        Minimum over obstacles of the minimum distance, m (inf without obstacles).
    clearance_per_obstacle : tuple of float
    collision : bool
        ``clearance < mu``.
    reached : bool
    time_to_target : float or None
    path_length : float
    deadlock : bool
    switches : int
    switches_per_s : float
        ``switches / t_end``.
    control_tv : float
        Total variation of ``u`` over the run, m/s^2.
    flagged_steps : int
        CBF steps with infeasible hard constraints (slack solution used).
    t_end : float
    """

    controller: str
    method: str
    termination: str
    clearance: float
    clearance_per_obstacle: tuple[float, ...]
    collision: bool
    reached: bool
    time_to_target: float | None
    path_length: float
    deadlock: bool
    switches: int
    switches_per_s: float
    control_tv: float
    flagged_steps: int
    t_end: float

    def as_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["clearance_per_obstacle"] = list(self.clearance_per_obstacle)
        return d


def make_metrics(*, controller: str, method: str, termination: str,
                 clearance: tuple[float, ...], mu: float, time_to_target: float | None,
                 path_length: float, deadlock: bool, switches: int, control_tv: float,
                 flagged_steps: int, t_end: float) -> RunMetrics:
    """Assemble :class:`RunMetrics` (the derived fields computed once, here)."""
    cmin = min(clearance, default=math.inf)
    return RunMetrics(
        controller=controller, method=method, termination=termination, clearance=cmin,
        clearance_per_obstacle=tuple(clearance), collision=bool(cmin < mu),
        reached=time_to_target is not None, time_to_target=time_to_target,
        path_length=float(path_length), deadlock=bool(deadlock), switches=int(switches),
        switches_per_s=switches / t_end if t_end > 0 else 0.0, control_tv=float(control_tv),
        flagged_steps=int(flagged_steps), t_end=float(t_end))


def mapof_clearance(tr: Any) -> tuple[float, ...]:
    """Exact minimum distance to each obstacle of a run of the exact simulator.

    Uses :func:`mapof_hybrid.sim.clearance.trajectory_clearance` (closed form on the
    affine flow) where it exists, else ``HybridTrajectory.min_distance`` (5 ms
    sampling refined by bounded Brent on the closed-form flow).
    """
    try:
        from ..sim.clearance import trajectory_clearance
    except ImportError:
        return tuple(float(d) for d, _ in tr.min_distance)
    return tuple(float(d) for d in trajectory_clearance(tr).per_obstacle)


def exact_metrics(tr: Any, *, mu: float = MU_COLLISION, stall: StallTest | None = None,
                  dt: float = 0.002, name: str = "mapof") -> RunMetrics:
    """:class:`RunMetrics` of a :class:`~mapof_hybrid.sim.trajectory.HybridTrajectory`.

    Path length and control total variation from the closed-form flow on a grid of
    ``dt`` s per segment (plus the jumps of ``u`` at the switches); deadlock by
    ``stall`` on the last window of a run that hit its horizon.
    """
    mu = _positive("mu", mu)
    dt = _positive("dt", dt)
    stall = stall or StallTest()
    sc, g = tr.scenario, tr.gains
    eta, zetas = sc.eta, sc.zetas
    length, tv = 0.0, 0.0
    u_prev: Array | None = None
    t_all, u_all, sp_all = [], [], []
    for s in tr.segments:
        n = max(2, math.ceil((s.t1 - s.t0) / dt) + 1)
        ts = np.linspace(s.t0, s.t1, n)
        xi, v = s.state(ts)
        if s.mode is Mode.ATTRACTION or s.obstacle < 0:
            u = control(1, xi, v, g, eta, eta, eta, eta)
        else:
            zeta = zetas[s.obstacle]
            g1, g2 = virtual_goals(zeta, eta, tr.geometry, tr.reading)
            u = control(int(s.mode), xi, v, g, eta, zeta, g1, g2)
        length += float(np.sum(np.hypot(*np.diff(xi, axis=0).T)))
        tv += float(np.sum(np.hypot(*np.diff(u, axis=0).T)))
        if u_prev is not None:
            tv += float(np.hypot(*(u[0] - u_prev)))
        u_prev = u[-1]
        t_all.append(ts)
        u_all.append(u)
        sp_all.append(np.hypot(*v.T))
    deadlock = False
    if tr.termination.value == "horizon" and tr.t_end > stall.window and t_all:
        ts, us, sp = np.concatenate(t_all), np.concatenate(u_all), np.concatenate(sp_all)
        w = ts >= tr.t_end - stall.window
        deadlock = stall.stalled(sp[w], us[w], float(np.hypot(*(tr.final_position - eta))))
    return make_metrics(
        controller=name, method="exact", termination=tr.termination.value,
        clearance=mapof_clearance(tr), mu=mu, time_to_target=tr.time_to_target,
        path_length=length, deadlock=deadlock, switches=tr.switches, control_tv=tv,
        flagged_steps=0, t_end=tr.t_end)
