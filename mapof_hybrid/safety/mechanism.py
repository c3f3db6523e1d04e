"""Why a counterexample happens: entry speed, dwell holds and the mode-4 passage.

For the closest approach of a run to an obstacle ``zeta_j`` the record says

* how the UAV entered the security disk ``|xi - zeta_j| = r_m``: speed, radial speed,
  angle from the inward normal, against the radial entry speed for which a mode-4
  passage (Eq. 8, F_4, alone from the entry) comes exactly ``radius`` close
  (:func:`~mapof_hybrid.bounds.dwell.radial_speed_for_min_distance`) and the stable-
  manifold speed ``r_m |lambda_-|`` (:func:`~mapof_hybrid.bounds.dwell.critical_speed`);
  and what mode 4 alone from that entry state would give
  (:func:`~mapof_hybrid.bounds.dwell.mode4_passage`);
* which dwell hold of Eq. (11) kept the avoidance logic off: the supervisor was asked
  for an avoidance mode of obstacle j (``sigma_s`` in zone 2, 3 or 4 of j, read from the
  trajectory's ``zone_changes``) while the applied mode was held by ``T_D1`` (after a
  switch between stable modes) or ``T_D2`` (in a stable mode entered from mode 4), or was
  a mode of the same number still tied to another obstacle ("stale": not a switch);
* the time spent in mode 4 for obstacle j against ``T_t`` (Eq. 25-26, 0.5 s in
  Section V), the time the paper's dwell-time design assumes a passage takes.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (8), (10), (11), (23), (25)-(26), Section V.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..bounds.dwell import critical_speed, mode4_passage, radial_speed_for_min_distance
from ..model import paper
from ..model.geometry import Zone
from ..model.params import Gains, Mode, Scenario
from ..sim.exact import HybridTrajectory
from .evaluate import SimSettings, trajectory_min_clearance

__all__ = ["Mechanism", "explain", "explain_trajectory"]

_EPS_T = 1e-7  # s: a switch within this of a request counts as immediate


@dataclass(frozen=True)
class Mechanism:
    """What let the closest approach of one run happen (module docstring).

    Attributes
    ----------
    obstacle : int
        Index of the closest obstacle (-1: no obstacle).
    clearance, time : float
        Closest distance (m) and when (s).
    radius : float
        Collision radius, m.
    entry_time : float or None
        Last entry into the security disk of ``obstacle`` before ``time`` (None: the UAV
        stayed outside it).
    entry_speed, entry_radial_speed, entry_angle : float or None
        ``|xi'|`` (m/s), ``-xi'.n`` (m/s) and the angle between xi' and the inward normal
        (rad) at entry.
    critical_radial_speed : float or None
        Radial entry speed whose mode-4 passage comes exactly ``radius`` close, m/s.
    stable_manifold_speed : float
        ``r_m |lambda_-|`` (Eq. 23), m/s: radial entry at this speed never leaves.
    mode4_prediction : float or None
        Closest distance of a mode-4 passage from the actual entry state, m.
    mode_at_entry : Mode or None
        Applied mode just after the entry.
    mode4_delay : float or None
        Time from the entry to the switch into mode 4 for this obstacle (None: never).
    request_time : float or None
        First time in this approach at which ``sigma_s`` asked for an avoidance mode
        (zone 2, 3 or 4) of this obstacle.
    request_zone : Zone or None
    avoidance_time : float or None
        First switch into a mode of this obstacle at or after ``request_time``.
    hold : str or None
        ``"T_D1"``, ``"T_D2"``, ``"stale"`` or None (avoidance started at once).
    hold_from, hold_until : float or None
        The last switch ``t_k`` and ``t_k + T`` of the hold, s.
    time_in_mode4 : float
        Time in mode 4 for this obstacle during the approach, s.
    attraction_start, attraction_speed, attraction_distance : float or None
        When the mode-1 stay in force at the avoidance request began (s), the speed
        (m/s) and the distance to the target (m) then; None if mode 1 was not applied.
    T_t : float
        The paper's passage time (Section V), s.
    explanation : str
        One line.
    """

    obstacle: int
    clearance: float
    time: float
    radius: float
    entry_time: float | None
    entry_speed: float | None
    entry_radial_speed: float | None
    entry_angle: float | None
    critical_radial_speed: float | None
    stable_manifold_speed: float
    mode4_prediction: float | None
    mode_at_entry: Mode | None
    mode4_delay: float | None
    request_time: float | None
    request_zone: Zone | None
    avoidance_time: float | None
    hold: str | None
    hold_from: float | None
    hold_until: float | None
    time_in_mode4: float
    attraction_start: float | None
    attraction_speed: float | None
    attraction_distance: float | None
    T_t: float
    explanation: str

    @property
    def violated(self) -> bool:
        return self.clearance < self.radius

    def as_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for k, v in self.__dict__.items():
            out[k] = int(v) if isinstance(v, Mode | Zone) else v
        return out


def _critical_radial_speed(g: Gains, r_m: float, radius: float, v_sm: float) -> float | None:
    """Radial entry speed whose mode-4 passage comes ``radius`` close (None unless
    ``0 < radius < r_m``)."""
    if not 0 < radius < r_m:
        return None
    try:
        return radial_speed_for_min_distance(g, r_m, radius)
    except ValueError:  # ParameterError: the radius is below what the passage resolves
        # (its clearance at (1 - 1e-12) v_sm), so the speed lies within 1e-12 v_sm of v_sm
        return v_sm


def _approach_window(tr: HybridTrajectory, j: int, t_star: float) -> float:
    """Start of the approach to obstacle j: after the last zone change before ``t_star``
    whose active obstacle is another one (or 0)."""
    start = 0.0
    for t, _, act in tr.zone_changes:
        if t > t_star:
            break
        if act != j:
            start = t
    return start


def _hold_at(tr: HybridTrajectory, t: float) -> tuple[str | None, float | None, float | None]:
    """Which dwell of Eq. (11) blocks a stable-to-other switch requested at ``t``."""
    prev = [e for e in tr.events if e.t <= t + _EPS_T]
    if not prev:
        return None, None, None
    e = prev[-1]
    if e.to_mode is Mode.REPULSION:
        return None, None, None
    if e.from_mode is Mode.REPULSION:
        return "T_D2", e.t, e.t + tr.dwell.T_D2
    return "T_D1", e.t, e.t + tr.dwell.T_D1


def explain_trajectory(tr: HybridTrajectory, radius: float = paper.MU_MIN) -> Mechanism:
    """The :class:`Mechanism` of the closest approach of run ``tr`` (module docstring)."""
    d, j, t_star = trajectory_min_clearance(tr)
    g, r_m = tr.gains, tr.geometry.r_m
    v_sm = critical_speed(g, r_m)
    if j < 0:
        return Mechanism(-1, d, t_star, radius, None, None, None, None, None, v_sm, None,
                         None, None, None, None, None, None, None, None, 0.0, None, None,
                         None, paper.T_T, "no obstacle")
    zeta = tr.scenario.zetas[j]
    t_a = _approach_window(tr, j, t_star)
    # the security-disk entry: last zone-4 change of obstacle j in the window
    entries = [t for t, z, a in tr.zone_changes if a == j and z is Zone.REPULSION
               and t_a <= t <= t_star + _EPS_T]
    t_in = entries[-1] if entries else None
    sp = vr = ang = pred = None
    mode_in = None
    delay = None
    if t_in is not None:
        xi, v = (a[0] for a in tr.state(t_in))
        nrm = (xi - zeta) / max(float(np.hypot(*(xi - zeta))), 1e-300)
        sp = float(np.hypot(*v))
        vr = float(-(v @ nrm))
        ang = math.acos(max(-1.0, min(1.0, vr / sp))) if sp > 0 else 0.0
        if sp > 0 and ang < 0.5 * math.pi:
            pred = mode4_passage(g, r_m, sp, ang).min_distance
        mode_in = Mode(int(tr.mode_at(min(t_in + 1e-9, tr.t_end))[0]))
        sw4 = [e.t for e in tr.events if e.to_mode is Mode.REPULSION and e.obstacle == j
               and e.t >= t_in - _EPS_T]
        delay = (sw4[0] - t_in) if sw4 else None
    v_c = _critical_radial_speed(g, r_m, radius, v_sm)
    # the avoidance request and the hold that delayed it
    reqs = [(t, z) for t, z, a in tr.zone_changes if a == j and z is not Zone.ATTRACTION
            and t_a <= t <= t_star]
    t_req, z_req = reqs[0] if reqs else (None, None)
    t_av = hold = h0 = h1 = None
    a0 = a_sp = a_d = None
    t_ref = t_req if t_req is not None else t_in
    if t_ref is not None:
        iv = [(a, b) for m_, a, b in tr.mode_intervals()
              if m_ is Mode.ATTRACTION and a <= t_ref <= b]
        if iv:
            a0 = iv[-1][0]
            xa, va = (x[0] for x in tr.state(a0))
            a_sp = float(np.hypot(*va))
            a_d = float(np.hypot(*(xa - tr.scenario.eta)))
    if t_req is not None:
        avs = [e.t for e in tr.events if e.obstacle == j and e.to_mode is not Mode.ATTRACTION
               and e.t >= t_req - _EPS_T]
        t_av = avs[0] if avs else None
        seg = tr.segments[int(np.searchsorted([s.t0 for s in tr.segments], t_req,
                                              side="right")) - 1]
        if t_av is None or t_av - t_req > _EPS_T:
            if (z_req is not None and int(seg.mode) == int(z_req) and seg.obstacle != j):
                hold = "stale"
                h0 = seg.t0
            else:
                hold, h0, h1 = _hold_at(tr, t_req)
    # time in mode 4 for obstacle j within the approach
    t_end_w = next((t for t, _, a in tr.zone_changes if t > t_star and a != j), tr.t_end)
    t4 = sum(max(0.0, min(s.t1, t_end_w) - max(s.t0, t_a)) for s in tr.segments
             if s.mode is Mode.REPULSION and s.obstacle == j)
    text = _sentence(j, d, t_star, radius, t_in, sp, vr, v_c, pred, delay, t_req, z_req,
                     t_av, hold, h0, h1, t4)
    if a0 is not None:
        text += (f"; mode 1 since {a0:.3f} s, from {a_sp:.3g} m/s at {a_d:.4g} m from the "
                 "target")
    return Mechanism(j, d, t_star, radius, t_in, sp, vr, ang, v_c, v_sm, pred, mode_in, delay,
                     t_req, z_req, t_av, hold, h0, h1, t4, a0, a_sp, a_d, paper.T_T, text)


def _sentence(j: int, d: float, t_star: float, radius: float, t_in: float | None,
              sp: float | None, vr: float | None, v_c: float | None, pred: float | None,
              delay: float | None, t_req: float | None, z_req: Zone | None,
              t_av: float | None, hold: str | None, h0: float | None, h1: float | None,
              t4: float) -> str:
    verdict = "VIOLATION" if d < radius else "ok"
    parts = [f"{verdict}: {d:.4g} m from obstacle {j} at {t_star:.3f} s"]
    if t_in is None:
        parts.append("never inside the security disk")
    else:
        cmp = "" if v_c is None else (f" {'>' if (vr or 0) > v_c else '<='} {v_c:.3g} m/s "
                                      f"(mode 4 keeps {radius:g} m)")
        parts.append(f"entered the disk at {t_in:.3f} s, speed {sp:.3g} m/s, radial "
                     f"{vr:.3g} m/s{cmp}")
        if pred is not None:
            parts.append(f"mode 4 from entry would give {pred:.3g} m")
        parts.append("mode 4 never applied" if delay is None
                     else f"mode 4 after {delay:.3f} s for {t4:.3f} s (T_t = {paper.T_T:g} s)")
    if t_req is not None:
        zr = int(z_req) if z_req is not None else "?"
        if hold in ("T_D1", "T_D2"):
            parts.append(f"zone {zr} at {t_req:.3f} s held off by {hold} (switch at "
                         f"{h0:.3f} s, hold until {h1:.3f} s)")
        elif hold == "stale":
            parts.append(f"zone {zr} at {t_req:.3f} s not a switch: mode {zr} still tied to "
                         f"another obstacle since {h0:.3f} s")
        else:
            parts.append(f"avoidance at once (zone {zr} at {t_req:.3f} s)")
    return "; ".join(parts)


def explain(scenario: Scenario, settings: SimSettings | None = None,
            radius: float = paper.MU_MIN) -> Mechanism:
    """Simulate ``scenario`` and explain its closest approach (:func:`explain_trajectory`)."""
    st = SimSettings() if settings is None else settings
    return explain_trajectory(st.simulate(scenario), radius)
