"""Closed-form safety limits of the mode-4 passage (the saddle inside the security disk).

Inside the security disk mode 4 applies ``z'' = k_zeta z - k_d z'`` to ``z = xi - zeta``
(Eq. 8, 13, 17), a saddle with eigenvalues ``l_+ > 0 > l_-`` (``l_- = -k_d/2 -
sqrt(k_d^2/4 + k_zeta)``). :func:`mapof_hybrid.bounds.dwell.mode4_passage` gives the
exact passage (minimum distance, time of the minimum, time spent in the disk) from the
entry speed and angle; :func:`passage_from_state` applies it to any entry state by the
rotation and reflection invariance of mode 4.

Radial entry at speed ``v`` reaches the minimum distance (``z' = 0``)

    z_min(v) = (r_m + v/l_+) [ |l_-| (l_+ r_m + v) / (l_+ (|l_-| r_m - v)) ]^(-|l_-|/(l_+ - l_-)),

decreasing from ``r_m`` at ``v = 0`` to 0 at the stable-manifold speed
``v_s = r_m |l_-|`` (:func:`mapof_hybrid.bounds.dwell.critical_speed`); the critical entry
speed for a clearance ``R`` is its inverse at ``R``
(:func:`mapof_hybrid.bounds.dwell.radial_speed_for_min_distance`).

Head-on run
-----------
A start at rest at distance ``D`` from the target ``eta`` moves under mode 1 on the line
to ``eta`` (:func:`mapof_hybrid.bounds.dwell.mode1_max_speed_from_rest`): with
``e(t) = D h(t)`` the remaining distance and ``v(t) = D k_eta g(t)`` the speed (``g`` the
impulse response of ``s^2 + k_d s + k_eta``, ``h = 1 - k_eta int g`` its complementary
step response). Put an obstacle on that line at distance ``L >= r_d`` from ``eta``
(Section II) and let the run stay in mode 1 until the security disk (the LITERAL reading,
whose zones 2 and 3 are empty, or an avoidance held off by a dwell time, the Scenario 2
mechanism): it enters radially at ``c = L + r_m`` from ``eta`` with speed
``D k_eta g(t_e)``, ``D h(t_e) = c``. Later passages are slower (``|z'|^2/2 - k_zeta
|z|^2/2`` decreases in mode 4, ``|xi'|^2/2 + k_eta |xi - eta|^2/2`` in mode 1, both at rate
``k_d |xi'|^2``), so the first passage decides the clearance. The entry speed is largest
(over ``L``) when the disk is entered at the speed peak, ``r D`` with ``r`` the
``mode1_peak_speed_ratio``, which is possible when the peak lies at ``D h(t_peak) >=
r_d + r_m`` from ``eta``. Hence the largest safe distance

    D* = v_c(R) / r                       if (v_c(R) / r) h(t_peak) >= r_d + r_m,
    D* = c / h(t_e),  k_eta g(t_e)/h(t_e) = v_c(R)/c,  c = r_d + r_m,   otherwise,

(``k_eta g/h`` increases on ``(0, t_peak)``: one monotone root). With a given obstacle
distance ``L`` the same second formula with ``c = L + r_m`` gives the safe distance for
that placement.

Units: m, s, m/s.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (8), (13), (17), (23); Section V (mu = 5 cm).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..bounds.dwell import (
    Passage,
    critical_speed,
    mode1_max_speed_from_rest,
    mode4_passage,
    radial_speed_for_min_distance,
)
from ..errors import ParameterError
from ..model.params import Gains, Geometry

__all__ = [
    "SafetyLimits",
    "head_on_safe_distance",
    "mode1_profile",
    "passage_from_state",
    "safety_limits",
]


@dataclass(frozen=True)
class SafetyLimits:
    """Closed-form limits of the mode-4 passage for one set of gains and radii.

    Attributes
    ----------
    critical_entry_speed : float
        Radial entry speed into the security disk whose mode-4 passage comes exactly
        within ``radius`` of the obstacle, m/s (slower entries keep more clearance).
    stable_manifold_speed : float
        Radial entry speed on the stable manifold (clearance 0), ``r_m |l_-|``, m/s.
    mode1_peak_speed_ratio : float
        Peak speed over distance to the target of a start at rest in mode 1, 1/s.
    head_on_safe_distance : float
        Largest distance from the target from which a start at rest, head-on through an
        obstacle placed anywhere on the line at ``>= r_d`` from the target, keeps
        clearance ``>= radius`` while it stays in mode 1 up to the security disk, m.
    """

    critical_entry_speed: float
    stable_manifold_speed: float
    mode1_peak_speed_ratio: float
    head_on_safe_distance: float

    def as_dict(self) -> dict[str, Any]:
        """The JSON record of ``mapof-hybrid safety limits``."""
        return asdict(self)


def _radius(radius: float, geometry: Geometry) -> float:
    try:
        R = float(radius)
    except (TypeError, ValueError):
        raise ParameterError(f"radius must be a real number, got {radius!r}") from None
    if not (math.isfinite(R) and 0 < R < geometry.r_m):
        raise ParameterError(
            f"radius must satisfy 0 < radius < r_m = {geometry.r_m:g} m, got {radius!r}"
        )
    return R


def mode1_profile(gains: Gains) -> tuple[Any, Any, float]:
    """``(g, h, t_peak)`` of mode 1 from rest: speed ``D k_eta g(t)``, distance ``D h(t)``.

    ``g`` is the impulse response of ``s^2 + k_d s + k_eta`` and ``h`` the fraction of
    the initial distance left at ``t`` (``h(0) = 1``, ``h' = -k_eta g``); ``t_peak`` is
    the time of the speed peak (:func:`mapof_hybrid.bounds.dwell.mode1_max_speed_from_rest`).
    """
    hd = 0.5 * gains.k_d
    disc = hd * hd - gains.k_eta
    if disc > 0:
        s = math.sqrt(disc)
        l1, l2 = -hd + s, -hd - s

        def g(t: float) -> float:
            return (math.exp(l1 * t) - math.exp(l2 * t)) / (l1 - l2)

        def h(t: float) -> float:
            return (l1 * math.exp(l2 * t) - l2 * math.exp(l1 * t)) / (l1 - l2)

        t_peak = math.log(l2 / l1) / (l1 - l2)
    elif disc < 0:
        w = math.sqrt(-disc)

        def g(t: float) -> float:
            return math.exp(-hd * t) * math.sin(w * t) / w

        def h(t: float) -> float:
            return math.exp(-hd * t) * (math.cos(w * t) + hd * math.sin(w * t) / w)

        t_peak = math.atan2(w, hd) / w
    else:

        def g(t: float) -> float:
            return t * math.exp(-hd * t)

        def h(t: float) -> float:
            return (1.0 + hd * t) * math.exp(-hd * t)

        t_peak = 1.0 / hd
    return g, h, t_peak


def head_on_safe_distance(
    gains: Gains, geometry: Geometry, radius: float = 0.05,
    obstacle_distance: float | None = None,
) -> float:
    """Largest start distance from the target keeping clearance ``>= radius`` head-on, m.

    Parameters
    ----------
    gains : Gains
    geometry : Geometry
    radius : float, default 0.05
        Required clearance ``R`` (``0 < R < r_m``), m.
    obstacle_distance : float, optional
        Distance ``L`` from the target to the obstacle on the line (``>= r_d``). None:
        the worst placement (module docstring).

    Returns
    -------
    float
        ``D*`` (``inf`` if no start distance reaches the critical entry speed).

    Notes
    -----
    ``phi = k_eta g / h`` (speed over remaining distance) increases while ``h > 0``:
    overdamped, ``phi = k_eta (1 - x) / (|l_2| - |l_1| x)`` with ``x = e^{-(|l_2| -
    |l_1|) t}`` decreasing; underdamped, ``phi = k_eta / (w cot(w t) + k_d/2)``;
    repeated, ``phi = k_eta t / (1 + k_d t / 2)``. So the entry speed ``c phi(t_e)`` at
    the level ``c`` grows with ``D`` and the root ``phi(t_e) = v_c / c`` is unique.
    """
    from scipy.optimize import brentq

    R = _radius(radius, geometry)
    vc = radial_speed_for_min_distance(gains, geometry.r_m, R)
    g, h, t_peak = mode1_profile(gains)
    if obstacle_distance is None:
        ratio = gains.k_eta * g(t_peak)
        D_peak = vc / ratio
        if D_peak * h(t_peak) >= geometry.r_d + geometry.r_m:
            return D_peak
        c = geometry.r_d + geometry.r_m  # the worst level is the nearest allowed one
    else:
        L = float(obstacle_distance)
        if not (math.isfinite(L) and L >= geometry.r_d):
            raise ParameterError(
                f"obstacle_distance must be finite and >= r_d = {geometry.r_d:g} m "
                f"(Section II), got {obstacle_distance!r}"
            )
        c = L + geometry.r_m

    def phi(t: float) -> float:
        return gains.k_eta * g(t) / h(t) - vc / c

    # phi increases on (0, t_h0), t_h0 the first zero of h: to the slow rate |l_1|
    # (overdamped), to k_eta / (k_d/2) (repeated) or to +inf at t_h0 (underdamped)
    hd = 0.5 * gains.k_d
    disc = hd * hd - gains.k_eta
    if disc >= 0:
        sup = hd - math.sqrt(disc) if disc > 0 else gains.k_eta / hd
        if sup <= vc / c:
            return math.inf
        hi = t_peak
        while phi(hi) <= 0:
            hi *= 2.0
    else:
        w = math.sqrt(-disc)
        hi = (math.pi - math.atan2(w, hd)) / w * (1 - 1e-9)
    t_e = float(brentq(phi, 0.0, hi, xtol=1e-15, rtol=1e-15))
    return c / h(t_e)


def safety_limits(gains: Gains, geometry: Geometry, radius: float = 0.05) -> SafetyLimits:
    """The closed-form limits of the mode-4 passage (module docstring).

    Parameters
    ----------
    gains : Gains
    geometry : Geometry
    radius : float, default 0.05
        Required clearance ``R`` (Section V's ``mu = 5 cm``), ``0 < R < r_m``, m.

    Returns
    -------
    SafetyLimits

    Examples
    --------
    >>> from mapof_hybrid import paper
    >>> lim = safety_limits(paper.GAINS, paper.GEOMETRY, paper.MU_MIN)
    >>> round(lim.stable_manifold_speed, 3), lim.critical_entry_speed < lim.stable_manifold_speed
    (21.487, True)
    """
    R = _radius(radius, geometry)
    return SafetyLimits(
        critical_entry_speed=radial_speed_for_min_distance(gains, geometry.r_m, R),
        stable_manifold_speed=critical_speed(gains, geometry.r_m),
        mode1_peak_speed_ratio=mode1_max_speed_from_rest(gains, 1.0),
        head_on_safe_distance=head_on_safe_distance(gains, geometry, R),
    )


def passage_from_state(
    gains: Gains, geometry: Geometry, xi: ArrayLike, v: ArrayLike, zeta: ArrayLike
) -> Passage:
    """The exact mode-4 passage from an entry state on the security circle.

    Parameters
    ----------
    gains : Gains
    geometry : Geometry
    xi, v : (2,) array_like
        Entry position (``||xi - zeta|| = r_m`` to 1e-9 relative) and velocity (pointing
        into the disk).
    zeta : (2,) array_like
        The obstacle.

    Returns
    -------
    Passage
        Minimum distance, its time and the time spent in mode 4 (``exit_time``), from
        :func:`mapof_hybrid.bounds.dwell.mode4_passage` with the entry speed and the
        angle between the velocity and the inward normal (mode 4 is invariant under
        rotations and reflections about ``zeta``).
    """
    z = np.asarray(xi, dtype=float) - np.asarray(zeta, dtype=float)
    vv = np.asarray(v, dtype=float)
    if z.shape != (2,) or vv.shape != (2,) or not (np.all(np.isfinite(z))
                                                   and np.all(np.isfinite(vv))):
        raise ParameterError("xi, v and zeta must be finite points of shape (2,)")
    r = float(np.hypot(*z))
    if abs(r - geometry.r_m) > 1e-9 * geometry.r_m:
        raise ParameterError(
            f"the entry state must lie on the security circle ||xi - zeta|| = r_m = "
            f"{geometry.r_m:g} m, got {r!r} m"
        )
    speed = float(np.hypot(*vv))
    inward = float(-(z @ vv)) / (r * speed) if speed > 0 else 0.0
    if not inward > 0:
        raise ParameterError("the entry velocity must point into the security disk")
    angle = math.acos(min(1.0, inward))
    return mode4_passage(gains, geometry.r_m, speed, angle)
