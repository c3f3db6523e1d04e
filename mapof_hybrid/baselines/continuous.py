"""Continuous-time runs of the non-affine controllers with ``scipy.integrate.solve_ivp``.

The closed loop ``xi'' = u(xi, xi')`` of a memoryless controller (APF, CBF filters) is
integrated with DOP853 at tight tolerances (``rtol = atol = 1e-10`` by default) and
dense output, with the target test of :mod:`mapof_hybrid.sim.exact` as a terminal
event. This flow is not affine, so its clearance is not closed form: per obstacle
the distance is evaluated on the dense output at 8 points per accepted step and each
local minimum is refined with a bounded scalar minimiser (``xatol = 1e-10`` s) on
the dense output: as accurate as the integration, stated as such in
``docs/baselines.md``. Path length, control total variation and active-set changes
are evaluated on the same grid.

Units: m, s.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import ParameterError, SimulationError
from ..model.params import Scenario, _positive
from .metrics import MU_COLLISION, RunMetrics, StallTest, make_metrics

__all__ = ["simulate_continuous"]

Array = NDArray[np.float64]


def _dense_clearance(sol: Any, grid: Array, zeta: Array) -> float:
    from scipy.optimize import minimize_scalar

    d = np.hypot(*(sol(grid)[:2].T - zeta).T)
    best = float(d.min())
    for i in range(1, len(grid) - 1):
        if d[i] <= d[i - 1] and d[i] <= d[i + 1]:
            r = minimize_scalar(lambda t: float(np.hypot(*(sol(t)[:2] - zeta))),
                                bounds=(grid[i - 1], grid[i + 1]), method="bounded",
                                options={"xatol": 1e-10})
            best = min(best, float(r.fun))
    return best


def simulate_continuous(
    scenario: Scenario, controller: Any, *, horizon: float = 40.0, rtol: float = 1e-10,
    atol: float = 1e-10, tol_pos: float = 0.05, tol_vel: float = 0.05,
    mu: float = MU_COLLISION, stall: StallTest | None = None,
) -> RunMetrics:
    """Integrate a memoryless controller in continuous time; return its metrics.

    Parameters
    ----------
    scenario : Scenario
    controller : Apf, Cbf or CbfQp
        Must keep no memory between steps (``memoryless``); the
        sampled-data MAPOF is run by :func:`mapof_hybrid.sim.exact.simulate` instead.
    horizon, rtol, atol : float
    tol_pos, tol_vel : float
        Target test of :mod:`mapof_hybrid.sim.exact` (terminal event).
    mu : float
        Collision radius, m.
    stall : StallTest, optional
        Deadlock test on the last window of a run that reaches the horizon.

    Raises
    ------
    ParameterError
        A controller with memory, or bad tolerances.
    SimulationError
        The integrator fails.
    """
    from scipy.integrate import solve_ivp

    horizon, rtol, atol = (_positive("horizon", horizon), _positive("rtol", rtol),
                           _positive("atol", atol))
    tol_pos, tol_vel = _positive("tol_pos", tol_pos), _positive("tol_vel", tol_vel)
    if not getattr(controller, "memoryless", False):
        raise ParameterError(f"controller {controller.name!r} keeps memory; "
                             "simulate_continuous takes memoryless controllers")
    stall = stall or StallTest()
    eta, zetas = scenario.eta, scenario.zetas

    def ctrl(t: float, y: Array) -> tuple[Array, Any, bool]:
        u, tag, flag, _ = controller.step(None, t, y[:2], y[2:], eta, zetas)
        return np.asarray(u, dtype=float), tag, flag

    def rhs(t: float, y: Array) -> Array:
        return np.concatenate([y[2:], ctrl(t, y)[0]])

    def target(t: float, y: Array) -> float:
        e = y[:2] - eta
        return float((e @ e) / tol_pos**2 + (y[2:] @ y[2:]) / tol_vel**2 - 1.0)

    target.terminal = True  # type: ignore[attr-defined]
    target.direction = -1  # type: ignore[attr-defined]
    y0 = np.concatenate([scenario.xi0, scenario.v0])
    sol = solve_ivp(rhs, (0.0, horizon), y0, method="DOP853", rtol=rtol, atol=atol,
                    events=[target], dense_output=True)
    if sol.status < 0:
        raise SimulationError(f"solve_ivp failed for {controller.name}: {sol.message}")
    t_end = float(sol.t[-1])
    reached = sol.status == 1 and len(sol.t_events[0]) > 0
    steps = np.asarray(sol.t)
    grid = np.unique(np.concatenate(
        [np.linspace(a, b, 8, endpoint=False) for a, b in zip(steps[:-1], steps[1:],
                                                              strict=True)] + [[t_end]]))
    Y = sol.sol(grid)
    clear = tuple(_dense_clearance(sol.sol, grid, z) for z in zetas)
    pieces = [ctrl(float(t), Y[:, i]) for i, t in enumerate(grid)]
    U = np.array([p[0] for p in pieces])
    tags = [p[1] for p in pieces]
    speed = np.hypot(*Y[2:])
    length = float(np.sum(0.5 * (speed[1:] + speed[:-1]) * np.diff(grid)))
    tv = float(np.sum(np.hypot(*np.diff(U, axis=0).T)))
    switches = sum(1 for a, b in zip(tags, tags[1:], strict=False) if a != b)
    deadlock = False
    termination = "target_reached" if reached else "horizon"
    if not reached and t_end > stall.window:
        w = grid >= t_end - stall.window
        deadlock = stall.stalled(speed[w], U[w], math.hypot(*(Y[:2, -1] - eta)))
        termination = "deadlock" if deadlock else termination
    return make_metrics(
        controller=str(controller.name), method="solve_ivp", termination=termination,
        clearance=clear, mu=_positive("mu", mu),
        time_to_target=float(sol.t_events[0][0]) if reached else None, path_length=length,
        deadlock=deadlock, switches=switches, control_tv=tv,
        flagged_steps=sum(bool(p[2]) for p in pieces), t_end=t_end)
