"""Parameters of the MAPOF scheme as frozen, validated values.

Units are SI throughout: metres, seconds, gains in s^-2 (``k_eta``, ``k_zeta``,
``k_g``) and s^-1 (``k_d``).

References
----------
Archila, Vande Wouwer, Schiffer, "A Multiple Artificial Potential Functions
Approach for Collision Avoidance in UAV Systems": forces Eq. (8), control
Eq. (12), dwell times Eq. (11), (27), (28), (37); assumptions of Section II.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np
from numpy.typing import NDArray

from ..errors import ParameterError

__all__ = [
    "DwellTimes",
    "GAIN_RANGE",
    "Gains",
    "Geometry",
    "Mode",
    "RADIUS_RANGE",
    "START_SPEED_MAX",
    "Scenario",
    "as_point",
    "as_points",
    "as_real_array",
    "check_scenario",
    "check_types",
]


class Mode(IntEnum):
    """The four closed-loop modes, numbered as the forces of Eq. (8).

    ``ATTRACTION`` (F_1, towards the target), ``AVOID_1`` (F_2, towards g_1*),
    ``AVOID_2`` (F_3, towards g_2*), ``REPULSION`` (F_4, away from the obstacle).
    """

    ATTRACTION = 1
    AVOID_1 = 2
    AVOID_2 = 3
    REPULSION = 4

    @property
    def stable(self) -> bool:
        """Whether the mode's matrix A_p is Hurwitz for all positive gains (Eq. 17)."""
        return self is not Mode.REPULSION


def _real(name: str, value: float, *, strict: bool) -> float:
    """``value`` as a finite float, > 0 (``strict``) or >= 0."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a real number, got {value!r}") from None
    if not math.isfinite(v):
        raise ParameterError(f"{name} must be finite, got {v!r}")
    if v < 0.0 or (strict and v == 0.0):
        raise ParameterError(f"{name} must be {'>' if strict else '>='} 0, got {v!r}")
    return v


def _positive(name: str, value: float) -> float:
    return _real(name, value, strict=True)


def _nonnegative(name: str, value: float) -> float:
    return _real(name, value, strict=False)


def _show(value: object, limit: int = 80) -> str:
    r = repr(value)
    return r if len(r) <= limit else r[: limit - 3] + "..."


def as_real_array(name: str, value: object) -> NDArray[np.float64]:
    """``value`` as a float array, refusing what is not an array of real numbers.

    Strings, bytes, complex numbers, booleans, ``None`` and ragged nested lists raise
    :class:`ParameterError` (``numpy.asarray(..., dtype=float)`` would parse ``"1"``,
    and fail on the others with TypeError or a shape message). Shape and
    finiteness are the caller's business.
    """
    if isinstance(value, str | bytes):
        raise ParameterError(f"{name} must be numbers, got the string {_show(value)}")
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        raise ParameterError(
            f"{name} must be a (nested) list of real numbers of one shape, got "
            f"{_show(value)}"
        ) from None
    if arr.dtype.kind not in "iuf":
        what = {"c": "complex numbers", "b": "booleans", "U": "strings", "S": "bytes",
                "O": "a ragged or non-numeric list"}.get(arr.dtype.kind, f"dtype {arr.dtype}")
        raise ParameterError(f"{name} must be real numbers, got {what}: {_show(value)}")
    return np.asarray(arr, dtype=float)


def as_point(name: str, value: object) -> NDArray[np.float64]:
    """``value`` as a finite point of shape (2,) (m), or :class:`ParameterError`.

    Examples
    --------
    >>> as_point("start", [1, 2.5]).tolist()
    [1.0, 2.5]
    """
    arr = as_real_array(name, value)
    if arr.shape != (2,):
        raise ParameterError(f"{name} must be a point of shape (2,), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be finite, got {arr.tolist()!r}")
    return arr


def as_points(name: str, value: object) -> NDArray[np.float64]:
    """``value`` as finite points of shape (M, 2), ``M >= 0`` (an empty list is (0, 2))."""
    arr = as_real_array(name, value)
    if arr.size == 0:
        arr = arr.reshape(0, 2)
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ParameterError(f"{name} must have shape (M, 2), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be finite, got {_show(arr.tolist())}")
    return arr


def check_types(**args: tuple[object, type]) -> None:
    """``ParameterError`` naming the first argument that is not of its type.

    ``check_types(gains=(g, Gains))``: a wrong type at the API (``simulate(sc, G, 'x',
    DW)``) is named here instead of surfacing as an AttributeError deep inside.
    """
    for name, (value, kind) in args.items():
        if not isinstance(value, kind):
            raise ParameterError(f"{name} must be a {kind.__module__}.{kind.__qualname__}, "
                                 f"got {type(value).__name__}: {value!r:.80}")


def _point(name: str, value: Iterable[float]) -> tuple[float, float]:
    arr = as_point(name, value)
    return (float(arr[0]), float(arr[1]))


#: Supported range of every gain (s^-2 for k_eta, k_zeta, k_g; s^-1 for k_d); see
#: docs/limits.md. Inside it the slow eigenvalue ``-k/k_d`` of a stable block
#: (Eq. 17) is at least 1e-8 s^-1, far above the LAPACK error ``eps * ||A||`` (at
#: most 2e-12 s^-1), so Hurwitz flags, bounds and dwell times are decided by the
#: gains and not by rounding. Far outside it they are not (``k_d = 1e308`` gave
#: eigenvalues ``-inf`` and ``+0``), and squares of the gains in Eq. (21)-(28)
#: overflow.
GAIN_RANGE: tuple[float, float] = (1e-4, 1e4)

#: Largest supported start speed ``|xi'(0)|`` (m/s); see docs/limits.md. A mode of
#: stiffness ``k`` keeps ``|xi'|^2 / 2 + k |xi - q|^2 / 2`` non-increasing (Eq. 13,
#: damping ``k_d > 0``), so the start speed moves the UAV up to ``|v0| / sqrt(k)``
#: from where it would otherwise go: 1e7 m at this speed and the smallest gain 1e-4,
#: positions still resolved to 2e-9 m. ``1e300`` overflowed in the closed form.
START_SPEED_MAX = 1e5


@dataclass(frozen=True)
class Gains:
    """Controller gains of Eq. (8) and (12).

    Parameters
    ----------
    k_eta : float
        Attraction gain towards the target (F_1), s^-2.
    k_zeta : float
        Repulsion gain away from the obstacle (F_4), s^-2.
    k_d : float
        Velocity damping gain of Eq. (12), s^-1.
    k_g : float
        Attraction gain towards a virtual goal (F_2, F_3), s^-2.

    Raises
    ------
    ParameterError
        If a gain is not a finite positive number (the paper requires all > 0),
        or lies outside the supported range :data:`GAIN_RANGE` ``[1e-4, 1e4]``.

    Examples
    --------
    >>> Gains(k_eta=3.77, k_zeta=20.0, k_d=4.37, k_g=1.90).k_d
    4.37
    """

    k_eta: float
    k_zeta: float
    k_d: float
    k_g: float

    def __post_init__(self) -> None:
        lo, hi = GAIN_RANGE
        for name in ("k_eta", "k_zeta", "k_d", "k_g"):
            v = _positive(name, getattr(self, name))
            if not lo <= v <= hi:
                raise ParameterError(
                    f"{name} = {v!r} is outside the supported range [{lo:g}, {hi:g}] of "
                    "the gains: beyond it eigenvalues, bounds and dwell times are decided "
                    "by floating-point rounding (docs/limits.md)"
                )
            object.__setattr__(self, name, v)


#: Supported range of the radii r_m, r_d and goal_offset, m (docs/limits.md): the
#: event functions use their squares, and a detection disk of 1e308 m (accepted
#: before) overflows them.
RADIUS_RANGE: tuple[float, float] = (1e-3, 1e5)


@dataclass(frozen=True)
class Geometry:
    """Radii of the partition (Section II, III-A, V).

    Parameters
    ----------
    r_m : float
        Security radius around an obstacle (zone 4), m.
    r_d : float
        Detection radius of the UAV, m; the paper requires ``r_d > r_m``.
    goal_offset : float
        Distance of the virtual goals g_1*, g_2* from the obstacle along the
        line through p_1 and p_2, m (4.5 m in Section V). Must exceed ``r_m``,
        otherwise the virtual goal lies inside the security region.

    Raises
    ------
    ParameterError
        Non-finite or non-positive radius, a radius outside :data:`RADIUS_RANGE`
        ``[1e-3, 1e5]`` m, ``r_d <= r_m``, or ``goal_offset <= r_m``.
    """

    r_m: float
    r_d: float
    goal_offset: float

    def __post_init__(self) -> None:
        lo, hi = RADIUS_RANGE
        for name in ("r_m", "r_d", "goal_offset"):
            v = _positive(name, getattr(self, name))
            if not lo <= v <= hi:
                raise ParameterError(
                    f"{name} = {v!r} m is outside the supported range [{lo:g}, {hi:g}] m "
                    "of the radii (docs/limits.md)"
                )
            object.__setattr__(self, name, v)
        if self.r_d <= self.r_m:
            raise ParameterError(
                f"r_d must be greater than r_m (Section III-A), got r_d={self.r_d!r} "
                f"<= r_m={self.r_m!r}"
            )
        if self.goal_offset <= self.r_m:
            raise ParameterError(
                f"goal_offset must be greater than r_m so that the virtual goals lie "
                f"outside the security region, got goal_offset={self.goal_offset!r} "
                f"<= r_m={self.r_m!r}"
            )


@dataclass(frozen=True)
class DwellTimes:
    """Dwell times of the switching law Eq. (11), in seconds.

    Parameters
    ----------
    T_D1 : float
        Minimum time between a switch out of a stable mode and the next switch.
    T_D2 : float
        Minimum time in a stable mode entered from mode 4 before the next
        stable-to-stable switch. The paper requires ``T_D2 > T_D1``; equality
        is allowed here so that the rule can be switched off.

    Raises
    ------
    ParameterError
        Negative or non-finite times, or ``T_D2 < T_D1``.
    """

    T_D1: float
    T_D2: float

    def __post_init__(self) -> None:
        for name in ("T_D1", "T_D2"):
            object.__setattr__(self, name, _nonnegative(name, getattr(self, name)))
        if self.T_D2 < self.T_D1:
            raise ParameterError(
                f"T_D2 must be >= T_D1 (the paper requires T_D2 > T_D1, Section III-C), "
                f"got T_D2={self.T_D2!r} < T_D1={self.T_D1!r}"
            )


@dataclass(frozen=True)
class Scenario:
    """A start, a target and point obstacles (Section V).

    Parameters
    ----------
    start : (2,) array_like
        Initial position xi(0), m.
    target : (2,) array_like
        Target position eta, m.
    obstacles : (M, 2) array_like
        Obstacle positions zeta_j, m. ``M = 0`` is allowed.
    start_velocity : (2,) array_like, optional
        Initial velocity xi'(0), m/s; the paper starts at rest.
    name : str, optional
        Label used in reports.

    Notes
    -----
    Checks that need the radii (target outside every detection disk, start
    outside every security disk, obstacle spacing) are in
    :func:`check_scenario`, which the simulator calls.
    """

    start: tuple[float, float]
    target: tuple[float, float]
    obstacles: tuple[tuple[float, float], ...]
    start_velocity: tuple[float, float] = (0.0, 0.0)
    name: str = field(default="scenario")

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _point("start", self.start))
        object.__setattr__(self, "target", _point("target", self.target))
        v0 = _point("start_velocity", self.start_velocity)
        speed = math.hypot(*v0)
        if speed > START_SPEED_MAX:
            raise ParameterError(
                f"start_velocity {v0} has speed {speed:.6g} m/s, outside the supported "
                f"range [0, {START_SPEED_MAX:g}] m/s (docs/limits.md): the excursion it "
                "drives, up to |v0| / sqrt(k) m, must stay resolved"
            )
        object.__setattr__(self, "start_velocity", v0)
        obs = as_points("obstacles", self.obstacles)
        object.__setattr__(
            self, "obstacles", tuple((float(x), float(y)) for x, y in obs)
        )

    @property
    def xi0(self) -> NDArray[np.float64]:
        """Initial position as an array of shape (2,)."""
        return np.array(self.start)

    @property
    def v0(self) -> NDArray[np.float64]:
        """Initial velocity as an array of shape (2,)."""
        return np.array(self.start_velocity)

    @property
    def eta(self) -> NDArray[np.float64]:
        """Target as an array of shape (2,)."""
        return np.array(self.target)

    @property
    def zetas(self) -> NDArray[np.float64]:
        """Obstacles as an array of shape (M, 2)."""
        return np.array(self.obstacles, dtype=float).reshape(-1, 2)

    def with_start(self, start: Sequence[float], name: str | None = None) -> Scenario:
        """Return a copy with another start position."""
        return Scenario(
            start=tuple(start),  # type: ignore[arg-type]
            target=self.target,
            obstacles=self.obstacles,
            start_velocity=self.start_velocity,
            name=self.name if name is None else name,
        )


def check_scenario(
    scenario: Scenario, geometry: Geometry, *, allow_close_obstacles: bool = False
) -> None:
    """Check a scenario against the assumptions of Section II.

    Parameters
    ----------
    scenario : Scenario
    geometry : Geometry
    allow_close_obstacles : bool, default False
        The paper assumes any two obstacles at least ``r_d`` apart, so that
        only one obstacle is seen at a time. Set True to accept closer
        obstacles (the nearest one within ``r_d`` is then the active one), or
        merge them first with :func:`mapof_hybrid.model.geometry.merge_close_obstacles`
        (the remedy of Section IV-D).

    Raises
    ------
    ParameterError
        If the target is within ``r_d`` of an obstacle (Section II assumes
        ``||eta - zeta|| >= r_d``), the start is inside a security disk
        (``||xi0 - zeta|| < r_m``), or two obstacles are closer than ``r_d``
        and ``allow_close_obstacles`` is False.
    """
    eta = scenario.eta
    zetas = scenario.zetas
    for j, zeta in enumerate(zetas):
        d_t = float(np.hypot(*(eta - zeta)))
        if d_t < geometry.r_d:
            raise ParameterError(
                f"target {scenario.target} is {d_t!r} m from obstacle {j} at "
                f"{tuple(zeta.tolist())}; Section II assumes ||eta - zeta|| >= r_d = "
                f"{geometry.r_d!r} m"
            )
        d_s = float(np.hypot(*(scenario.xi0 - zeta)))
        if d_s < geometry.r_m:
            raise ParameterError(
                f"start {scenario.start} is {d_s!r} m from obstacle {j} at "
                f"{tuple(zeta.tolist())}, inside the security radius r_m = "
                f"{geometry.r_m!r} m by {geometry.r_m - d_s:.3g} m; the start must "
                "satisfy ||xi0 - zeta|| >= r_m"
            )
    if not allow_close_obstacles:
        for i in range(len(zetas)):
            for j in range(i + 1, len(zetas)):
                d = float(np.hypot(*(zetas[i] - zetas[j])))
                if d < geometry.r_d:
                    raise ParameterError(
                        f"obstacles {i} and {j} are {d!r} m apart; Section II assumes "
                        f"at least r_d = {geometry.r_d!r} m. Pass allow_close_obstacles=True "
                        f"or merge them (geometry.merge_close_obstacles, Section IV-D)"
                    )
