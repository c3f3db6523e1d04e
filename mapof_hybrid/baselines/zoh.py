"""Zero-order-hold runs: a controller sampled at a fixed rate on ``xi'' = u`` (Eq. 1).

At each sample ``t_k = k / rate`` the controller sees the measured position
``xi(t_k) + n_xi`` and obstacle positions ``zeta_j + n_zeta,j`` (independent Gaussian
noise of standard deviation ``noise``, ``noise_obstacles``, redrawn at every sample;
the velocity is measured exactly) and returns ``u_k``, held until ``t_{k+1}``. Between
samples the flow is the exact double integrator

``xi(t_k + tau) = xi_k + xi'_k tau + u_k tau^2 / 2``,  ``xi'(t_k + tau) = xi'_k + u_k tau``,

so everything is closed form: the clearance to an obstacle on one interval is the
minimum of the quartic ``||xi(t_k + tau) - zeta||^2`` (at the ends or at a real root
in the interval of its cubic derivative); only intervals whose lower bound
``min(d_k, d_{k+1}) - (dt/2) max(|xi'_k|, |xi'_{k+1}|)`` is below the best sampled
distance need the roots (the speed is convex along a linear velocity, so its maximum
is at an end). The target time is the first root in the interval of the quartic
target test of :mod:`mapof_hybrid.sim.exact`; the path length integrates the speed with
4-point Gauss-Legendre per interval (exact to ~1e-10 m here).

A controller is any object with ``name``, ``initial_memory()`` and
``step(memory, t, xi, v, eta, zetas) -> (u, tag, flagged, memory)``: ``tag`` is the
mode or active set (a change counts as a switch), ``flagged`` marks an infeasible
CBF step.

Units: m, s, Hz.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import ParameterError
from ..model.params import Scenario, _nonnegative, _positive
from .metrics import MU_COLLISION, RunMetrics, StallTest, make_metrics

__all__ = ["ZohRun", "simulate_zoh", "zoh_clearance"]

Array = NDArray[np.float64]

_GL_X, _GL_W = np.polynomial.legendre.leggauss(4)


@dataclass(frozen=True, eq=False)
class ZohRun:
    """One sampled-data run.

    Attributes
    ----------
    controller : str
    scenario : Scenario
    rate : float
        Control rate, Hz.
    t : (K+1,) ndarray
        Sample times (the last one may be the target time inside an interval).
    xi, v : (K+1, 2) ndarray
        True position and velocity at ``t``.
    u : (K, 2) ndarray
        Control held on ``[t_k, t_{k+1})``.
    tags : tuple
        Mode / active set at each sample.
    flagged : int
        Flagged steps.
    termination : str
        ``target_reached``, ``horizon``, ``deadlock`` or ``diverged``.
    time_to_target : float or None
    """

    controller: str
    scenario: Scenario
    rate: float
    t: Array = field(repr=False)
    xi: Array = field(repr=False)
    v: Array = field(repr=False)
    u: Array = field(repr=False)
    tags: tuple[Any, ...] = field(repr=False)
    flagged: int
    termination: str
    time_to_target: float | None

    @property
    def t_end(self) -> float:
        return float(self.t[-1])

    def state(self, t: float) -> tuple[Array, Array]:
        """Exact position and velocity at one time ``t`` in ``[0, t_end]``."""
        if not 0.0 <= t <= self.t_end:
            raise ParameterError(f"t must lie in [0, {self.t_end:g}] s, got {t!r}")
        k = min(int(np.searchsorted(self.t, t, side="right")) - 1, len(self.u) - 1)
        k = max(k, 0)
        tau = t - self.t[k]
        u = self.u[k] if len(self.u) else np.zeros(2)
        return self.xi[k] + self.v[k] * tau + 0.5 * u * tau * tau, self.v[k] + u * tau

    def clearance(self) -> tuple[tuple[float, float], ...]:
        """Per obstacle, exact ``(min distance, argmin time)`` (module docstring)."""
        return tuple(zoh_clearance(self.t, self.xi, self.v, self.u, z)
                     for z in self.scenario.zetas)

    def path_length(self) -> float:
        dts = np.diff(self.t)
        if len(dts) == 0:
            return 0.0
        tau = 0.5 * (_GL_X[None, :] + 1.0) * dts[:, None]  # (K, 4)
        vel = self.v[:-1, None, :] + self.u[:, None, :] * tau[..., None]
        return float(np.sum(0.5 * dts[:, None] * _GL_W[None, :] * np.hypot(vel[..., 0],
                                                                           vel[..., 1])))

    def switches(self) -> int:
        return sum(1 for a, b in zip(self.tags, self.tags[1:], strict=False) if a != b)

    def control_tv(self) -> float:
        return float(np.sum(np.hypot(*np.diff(self.u, axis=0).T))) if len(self.u) > 1 else 0.0

    def metrics(self, mu: float = MU_COLLISION) -> RunMetrics:
        """:class:`~mapof_hybrid.baselines.metrics.RunMetrics` of this run."""
        return make_metrics(
            controller=self.controller, method="zoh", termination=self.termination,
            clearance=tuple(d for d, _ in self.clearance()), mu=_positive("mu", mu),
            time_to_target=self.time_to_target, path_length=self.path_length(),
            deadlock=self.termination == "deadlock", switches=self.switches(),
            control_tv=self.control_tv(), flagged_steps=self.flagged, t_end=self.t_end)


def zoh_clearance(t: Array, xi: Array, v: Array, u: Array, zeta: Array) -> tuple[float, float]:
    """Exact ``min ||xi(t) - zeta||`` over a piecewise-constant-acceleration path, and where.

    Parameters
    ----------
    t : (K+1,) ndarray
        Sample times.
    xi, v : (K+1, 2) ndarray
        Position and velocity at ``t``.
    u : (K, 2) ndarray
        Acceleration held on each interval.
    zeta : (2,) array_like

    Examples
    --------
    A straight pass at unit speed, 1 m from the obstacle, with the closest point
    inside the interval:

    >>> d, tm = zoh_clearance(np.array([0.0, 2.0]), np.array([[-1.0, 1.0], [1.0, 1.0]]),
    ...                       np.array([[1.0, 0.0], [1.0, 0.0]]), np.zeros((1, 2)), [0, 0])
    >>> round(d, 12), round(tm, 12)
    (1.0, 1.0)
    """
    z = np.asarray(zeta, dtype=float)
    d = np.hypot(*(xi - z).T)
    i0 = int(np.argmin(d))
    best, t_best = float(d[i0]), float(t[i0])
    if len(u) == 0:
        return best, t_best
    dts = np.diff(t)
    sp = np.hypot(*v.T)
    lb = np.minimum(d[:-1], d[1:]) - 0.5 * dts * np.maximum(sp[:-1], sp[1:])
    for k in np.flatnonzero(lb < best):
        p, vk, uk = xi[k] - z, v[k], u[k]
        coef = [0.5 * (uk @ uk), 1.5 * (vk @ uk), vk @ vk + p @ uk, p @ vk]
        if not np.any(coef):
            continue
        for r in np.roots(coef):
            if abs(r.imag) > 1e-9 or not 0.0 < r.real < dts[k]:
                continue
            tau = float(r.real)
            dd = float(np.hypot(*(p + vk * tau + 0.5 * uk * tau * tau)))
            if dd < best:
                best, t_best = dd, float(t[k] + tau)
    return best, t_best


def _target_root(p: Array, v: Array, u: Array, dt: float, tp: float, tv: float) -> float:
    """First ``tau`` in ``[0, dt]`` where the quartic target test reaches 1."""
    a, b2 = 1.0 / tp**2, 1.0 / tv**2
    coef = [a * (u @ u) / 4, a * (v @ u), a * (v @ v + p @ u) + b2 * (u @ u),
            2 * a * (p @ v) + 2 * b2 * (v @ u), a * (p @ p) + b2 * (v @ v) - 1.0]
    ts = [float(r.real) for r in np.roots(coef)
          if abs(r.imag) < 1e-9 and -1e-12 <= r.real <= dt * (1 + 1e-12)]
    return min(ts) if ts else dt


def simulate_zoh(
    scenario: Scenario, controller: Any, *, rate: float = 100.0, horizon: float = 40.0,
    noise: float = 0.0, noise_obstacles: float | None = None,
    rng: np.random.Generator | None = None, tol_pos: float = 0.05, tol_vel: float = 0.05,
    stall: StallTest | None = None, diverge: float = 1e4,
) -> ZohRun:
    """Run ``controller`` at ``rate`` Hz from the scenario's start (module docstring).

    Parameters
    ----------
    scenario : Scenario
    controller : Apf, Cbf, CbfQp, MapofSampled, or any object with ``step``
    rate : float, default 100
        Control rate, Hz.
    horizon : float, default 40
        s.
    noise : float, default 0
        Standard deviation of the position measurement noise, m (each axis).
    noise_obstacles : float, optional
        Same for the obstacle positions; default ``noise``.
    rng : numpy.random.Generator, optional
        Required when there is noise.
    tol_pos, tol_vel : float
        Target test of :mod:`mapof_hybrid.sim.exact`.
    stall : StallTest, optional
        Deadlock test, checked every quarter window; the run stops on a stall.
    diverge : float, default 1e4
        Stop with ``diverged`` when ``||xi - eta||`` exceeds it (m).

    Raises
    ------
    ParameterError
        Non-positive rate, horizon or tolerances, negative noise, noise without
        ``rng``.
    """
    rate, horizon = _positive("rate", rate), _positive("horizon", horizon)
    tol_pos, tol_vel = _positive("tol_pos", tol_pos), _positive("tol_vel", tol_vel)
    s_x = _nonnegative("noise", noise)
    s_z = s_x if noise_obstacles is None else _nonnegative("noise_obstacles", noise_obstacles)
    if (s_x > 0 or s_z > 0) and rng is None:
        raise ParameterError("noise > 0 needs an rng (numpy.random.Generator)")
    stall = stall or StallTest()
    dt = 1.0 / rate
    eta, zetas = scenario.eta, scenario.zetas
    M = len(zetas)
    n_max = int(math.ceil(horizon * rate - 1e-9))
    n_win = max(1, int(round(stall.window * rate)))
    check_every = max(1, n_win // 4)
    h2, eta_x, eta_y = 0.5 * dt * dt, float(eta[0]), float(eta[1])
    ip, iv = 1.0 / tol_pos**2, 1.0 / tol_vel**2
    ts, X, V, U, tags = [0.0], [scenario.xi0], [scenario.v0], [], []
    xi, v = scenario.xi0, scenario.v0
    mem = controller.initial_memory()
    flagged, termination, t_target = 0, "horizon", None
    for k in range(n_max):
        t = k * dt
        if s_x > 0 or s_z > 0:
            assert rng is not None
            w = rng.standard_normal(2 + 2 * M)
            xm, zm = xi + s_x * w[:2], zetas + s_z * w[2:].reshape(M, 2)
        else:
            xm, zm = xi, zetas
        u, tag, flag, mem = controller.step(mem, t, xm, v, eta, zm)
        u = np.asarray(u, dtype=float)
        flagged += bool(flag)
        xi1 = xi + dt * v + h2 * u
        v1 = v + dt * u
        ex, ey = float(xi1[0]) - eta_x, float(xi1[1]) - eta_y
        vx, vy = float(v1[0]), float(v1[1])
        U.append(u)
        tags.append(tag)
        if (ex * ex + ey * ey) * ip + (vx * vx + vy * vy) * iv < 1.0:
            tau = _target_root(xi - eta, v, u, dt, tol_pos, tol_vel)
            xi1, v1 = xi + v * tau + 0.5 * u * tau * tau, v + u * tau
            ts.append(t + tau)
            X.append(xi1)
            V.append(v1)
            termination, t_target = "target_reached", t + tau
            break
        xi, v = xi1, v1
        ts.append((k + 1) * dt)
        X.append(xi)
        V.append(v)
        if not (math.isfinite(ex) and math.isfinite(ey) and ex * ex + ey * ey < diverge**2):
            termination = "diverged"
            break
        if k + 1 >= n_win and (k + 1) % check_every == 0:
            sp = np.hypot(*np.asarray(V[-n_win:]).T)
            if stall.stalled(sp, np.asarray(U[-n_win:]), math.hypot(*(xi - eta))):
                termination = "deadlock"
                break
    return ZohRun(controller=str(getattr(controller, "name", type(controller).__name__)),
                  scenario=scenario, rate=rate, t=np.asarray(ts), xi=np.asarray(X),
                  v=np.asarray(V), u=np.asarray(U).reshape(-1, 2), tags=tuple(tags),
                  flagged=flagged, termination=termination, time_to_target=t_target)
