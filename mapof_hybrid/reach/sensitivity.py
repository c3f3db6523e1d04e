"""Exact first-order sensitivities of one hybrid run to its initial state: :func:`sensitivity`.

Along the exact run from ``x_0`` (:func:`mapof_hybrid.sim.simulate`) the state right after
the ``k``-th switch, at its own switch time ``t_k``, and ``t_k`` itself are differentiable
functions of ``x_0`` away from grazing events. With ``X_k = dx_k/dx_0`` (4x4) and
``T_k = dt_k/dx_0`` (4,), inside mode ``p`` the flow is ``phi_p(tau, x) = x_p* +
e^{A_p tau}(x - x_p*)`` (Eq. 16-19) and

* a zone crossing of ``g(xi) = 0`` after ``tau_c``: ``dtau = -grad g^T e^{A_p tau_c} X_k /
  (grad g . f_-)``, ``X_{k+1} = e^{A_p tau_c} X_k + f_- dtau`` and ``T_{k+1} = T_k + dtau``
  (:func:`mapof_hybrid.reach.events.linear_crossing`, the same map the set-based
  certifier uses for the linear part of its enclosures);
* a dwell expiry of Eq. (11) ``T_D`` after the switch that started the clock (the phase
  start): ``X_{k+1} = e^{A_p T_D} X_k``, ``T_{k+1} = T_k``;
* the target stop (the quadric ``|xi - eta|^2/tol_p^2 + |xi'|^2/tol_v^2 = 1``): a crossing
  with the gradient ``(2 (xi - eta)/tol_p^2, 2 xi'/tol_v^2)``.

The Jacobian of the state at a fixed time ``t`` in phase ``k`` is
``e^{A_p (t - t_k)} X_k - f(x(t)) T_k^T``; read across a switch it contains the saltation
matrix ``I + (f_+ - f_-) grad g^T / (grad g . f_-)``.

A crossing whose slope ``grad g . f`` is below ``grazing_tol |grad g| |f|`` is reported as
:class:`GrazingError`, never differentiated through.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (10), (11), (16)-(19); Kong, Payne, Zhu, Johnson,
"Saltation matrices: the essential tool for linearizing hybrid dynamical systems",
Proc. IEEE 2024.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import ParameterError, SimulationError
from ..model.geometry import Reading, as_reading
from ..model.params import DwellTimes, Gains, Geometry, Mode, Scenario
from ..model.partition import Partition
from ..model.supervisor import Rules, _rules
from ..sim.exact import simulate
from ..sim.flow import ModeFlow
from ..sim.trajectory import HybridTrajectory, Termination
from .result import GrazingError

__all__ = ["EventSensitivity", "GrazingError", "RunSensitivity", "sensitivity"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class EventSensitivity:
    """One switch (or the target stop) of the run and its derivatives.

    Attributes
    ----------
    t : float
        Time of the event, s.
    from_mode, to_mode : Mode
        ``to_mode == from_mode`` for the target stop.
    kind : str
        ``"crossing"``, ``"expiry"`` or ``"target"``.
    label : str
        The boundary crossed (its row label), the dwell, or ``"target"``.
    state : (4,) ndarray
        ``(x, y, vx, vy)`` at the event.
    dx_dx0 : (4, 4) ndarray
        Derivative of that state (at the event's own time) w.r.t. the initial state.
    dt_dx0 : (4,) ndarray
        Derivative of the event time w.r.t. the initial state, s per (m, m/s).
    """

    t: float
    from_mode: Mode
    to_mode: Mode
    kind: str
    label: str
    state: Array
    dx_dx0: Array
    dt_dx0: Array


@dataclass(frozen=True)
class RunSensitivity:
    """Sensitivities of one run: its events and the state Jacobian at any time."""

    trajectory: HybridTrajectory
    events: tuple[EventSensitivity, ...]
    _phases: tuple[tuple[float, ModeFlow, Array, Array, Array], ...]

    def state_jacobian(self, t: float) -> Array:
        """``d x(t) / d x_0`` at the fixed time ``t`` (4, 4): ``Phi(t - t_k) X_k - f T_k^T``.

        Raises
        ------
        ParameterError
            ``t`` outside ``[0, t_end]`` of the run.
        """
        from .affine import coefficients

        if not (0.0 <= t <= self.trajectory.t_end):
            raise ParameterError(f"t must lie in [0, {self.trajectory.t_end:.6g}] s, got {t!r}")
        t0, flow, c, X, T = next(p for p in reversed(self._phases) if p[0] <= t)
        k = coefficients(flow, np.array([t - t0]), 3)[0]
        I2 = np.eye(2)
        Phi = np.block([[k[0, 0] * I2, k[0, 1] * I2], [k[1, 0] * I2, k[1, 1] * I2]])
        e0, v0 = c[:2] - flow.q, c[2:]
        f = np.concatenate([k[1, 0] * e0 + k[1, 1] * v0, k[2, 0] * e0 + k[2, 1] * v0])
        return Phi @ X - np.outer(f, T)


def sensitivity(
    scenario: Scenario,
    gains: Gains,
    geometry: Geometry,
    dwell: DwellTimes,
    *,
    rules: Rules | str,
    start_velocity: ArrayLike | None = None,
    horizon: float = 60.0,
    reading: Reading | Partition | str = Reading.CORRECTED,
    tol_pos: float = 0.05,
    tol_vel: float = 0.05,
    grazing_tol: float = 1e-6,
) -> RunSensitivity:
    """Derivatives of the switch states and times of the run from the scenario's start.

    Parameters
    ----------
    scenario, gains, geometry, dwell
        The run (:func:`mapof_hybrid.sim.simulate`).
    rules : Rules or str
    start_velocity : 2 floats, optional
        Overrides the scenario's start velocity.
    horizon, reading, tol_pos, tol_vel
        As in :func:`~mapof_hybrid.sim.simulate`.
    grazing_tol : float, default 1e-6
        A crossing with ``|grad g . f| <= grazing_tol |grad g| |f|`` is grazing.

    Returns
    -------
    RunSensitivity

    Raises
    ------
    GrazingError
        A switch of the run is (nearly) tangential.
    SimulationError
        Two switches at one instant, or the run ended by Zeno / switch limit / error.
    ParameterError
        Bad options (as :func:`~mapof_hybrid.sim.simulate`; ``grazing_tol`` not in
        ``(0, 1)``).
    """
    from .affine import map_state, point_sets
    from .boxbound import _dwell_table, _flows, _row_at
    from .events import GuardRow, centre_root, linear_crossing
    from .zonetable import rows_of

    if not (isinstance(grazing_tol, float | int) and 0 < grazing_tol < 1):
        raise ParameterError(f"grazing_tol must be in (0, 1), got {grazing_tol!r}")
    rl, rd = _rules(rules), as_reading(reading)
    if start_velocity is None:
        sc = scenario
    else:
        sv = np.asarray(start_velocity, dtype=float).ravel()
        if sv.shape != (2,):
            raise ParameterError(f"start_velocity must be 2 numbers, got {start_velocity!r}")
        sc = replace(scenario, start_velocity=(float(sv[0]), float(sv[1])))
    tr = simulate(sc, gains, geometry, dwell, reading=rd, rules=rl, horizon=horizon,
                  tol_pos=tol_pos, tol_vel=tol_vel)
    if tr.termination not in (Termination.TARGET_REACHED, Termination.HORIZON):
        raise SimulationError(f"run ended by {tr.termination.value}: no sensitivities")
    rows = rows_of(sc, geometry, rd)
    flows = _flows(gains, geometry, sc, rd)
    c = np.concatenate([sc.xi0, sc.v0]).astype(float)
    X, T, t = np.eye(4), np.zeros(4), 0.0
    mode = int(tr.segments[0].mode)
    obs = int(tr.segments[0].obstacle)
    from_rep, first = False, True
    out: list[EventSensitivity] = []
    phases: list[tuple[float, ModeFlow, Array, Array, Array]] = []
    events = list(tr.events)
    for i in range(1, len(events)):
        if events[i].t == events[i - 1].t:
            raise SimulationError(f"two switches at t = {events[i].t!r}: not differentiable")

    def crossing(flow: ModeFlow, row: GuardRow,
                 tau_est: float) -> tuple[float, Array, Array, Array]:
        tau_c = centre_root(flow, c, row, tau_est)
        c1, _, Phi = map_state(flow, tau_c, c, np.zeros((4, 0)))
        ps = point_sets(flow, np.array([tau_c]), c, np.zeros((4, 0)), order=3)
        f = np.concatenate([ps.cen[0, 1], ps.cen[0, 2]])
        return tau_c, c1, Phi, f

    for ev in events + [None]:
        flow = flows[(mode, obs if mode != 1 else -1)]
        phases.append((t, flow, c.copy(), X.copy(), T.copy()))
        dz = _dwell_table(mode, from_rep, first, dwell, rl)
        if ev is None:
            if tr.termination is not Termination.TARGET_REACHED:
                break
            tau_est = tr.t_end - t
            tau_c, c1, Phi, f = _target_time(flow, c, sc.eta, tol_pos, tol_vel, tau_est)
            grad = np.concatenate([2.0 * (c1[:2] - sc.eta) / tol_pos**2,
                                   2.0 * c1[2:] / tol_vel**2])
            dtau, X1 = linear_crossing(Phi, X, grad, f, grazing_tol)
            out.append(EventSensitivity(t + tau_c, Mode(mode), Mode(mode), "target", "target",
                                        c1, X1, T + dtau))
            break
        tau_est = ev.t - t
        d_to = dz[int(ev.to_mode)]
        if not first and 0 < d_to < math.inf and abs(tau_est - d_to) < 1e-7:
            c1, _, Phi = map_state(flow, d_to, c, np.zeros((4, 0)))
            X1, dtau, kind, label = Phi @ X, np.zeros(4), "expiry", f"dwell {d_to:g} s"
            tau_c = d_to
        else:
            seg = next(s for s in tr.segments if s.t0 <= ev.t <= s.t1)
            xi_sw, v_sw = (a[0] for a in seg.state(np.array([ev.t])))
            k = _row_at(rows, xi_sw, v_sw)
            circle = not rows.is_line[k]
            row = GuardRow(circle, rows.n[k], float(rows.k[k]), rows.c[k], float(rows.r[k]))
            tau_c, c1, Phi, f = crossing(flow, row, tau_est)
            grad = np.concatenate([2.0 * (c1[:2] - row.c) if circle else row.n, np.zeros(2)])
            try:
                dtau, X1 = linear_crossing(Phi, X, grad, f, grazing_tol)
            except GrazingError as e:
                raise GrazingError(f"switch at t = {ev.t:.9g} s on {rows.labels[k]}: {e}") from None
            kind, label = "crossing", rows.labels[k]
        out.append(EventSensitivity(t + tau_c, Mode(mode), Mode(int(ev.to_mode)), kind, label,
                                    c1, X1, T + dtau))
        c, X, T, t = c1, X1, T + dtau, t + tau_c
        from_rep = mode == 4
        mode, obs, first = int(ev.to_mode), int(ev.obstacle), False
    return RunSensitivity(tr, tuple(out), tuple(phases))


def _target_time(flow: ModeFlow, c: Array, eta: Array, tol_pos: float, tol_vel: float,
                 tau_est: float) -> tuple[float, Array, Array, Array]:
    """Newton on the target quadric along the closed form (mode 1)."""
    from .affine import coefficients, map_state

    tau = tau_est
    e0, v0 = c[:2] - flow.q, c[2:]
    for _ in range(30):
        k = coefficients(flow, np.array([tau]), 3)[0]
        p = flow.q + k[0, 0] * e0 + k[0, 1] * v0
        v = k[1, 0] * e0 + k[1, 1] * v0
        a = k[2, 0] * e0 + k[2, 1] * v0
        g = (p - eta) @ (p - eta) / tol_pos**2 + v @ v / tol_vel**2 - 1.0
        dg = 2.0 * (p - eta) @ v / tol_pos**2 + 2.0 * v @ a / tol_vel**2
        if dg == 0.0:
            break
        step = g / dg
        tau -= step
        if abs(step) < 1e-15 * max(1.0, tau):
            break
    c1, _, Phi = map_state(flow, tau, c, np.zeros((4, 0)))
    k = coefficients(flow, np.array([tau]), 3)[0]
    f = np.concatenate([k[1, 0] * e0 + k[1, 1] * v0, k[2, 0] * e0 + k[2, 1] * v0])
    return tau, c1, Phi, f
