"""Search spaces of the falsifier: boxes over start, velocity, obstacles and target.

A :class:`SearchSpace` is a product of closed intervals (one :class:`Box` per point of a
scenario) plus a range for the number of obstacles. The optimizers see only the *free*
coordinates (those with ``lo < hi``) scaled to the unit cube ``[0, 1]^d``;
:meth:`SearchSpace.decode` turns such a vector into a :class:`~mapof_hybrid.model.params.Scenario`.
Every decoded scenario is checked with :func:`~mapof_hybrid.model.params.check_scenario`
(Section II: target at least ``r_d`` from every obstacle, start outside every security
disk, obstacles ``r_d`` apart); :meth:`SearchSpace.feasible` returns the verdict and the
reason so the falsifier can reject and count infeasible samples instead of simulating them.

JSON schema (``safety falsify --space FILE.json``), every coordinate in metres or m/s::

    {
      "name": "my space",                          # optional
      "start": [[xmin, xmax], [ymin, ymax]],
      "start_velocity": [[vxmin, vxmax], [vymin, vymax]],   # optional, default at rest
      "target": [[xmin, xmax], [ymin, ymax]],      # a point [x, y] is a fixed value
      "obstacles": [ [[xmin, xmax], [ymin, ymax]], [x, y], ... ],
      "n_obstacles": [nmin, nmax]                  # optional, default all of them
    }

Any box may be given as a point ``[x, y]`` (a fixed coordinate pair) or per coordinate
as a number. With ``n_obstacles = [nmin, nmax]`` the first ``n`` obstacle boxes are used,
``n`` drawn as one more free coordinate.

References
----------
Archila, Vande Wouwer, Schiffer, Section II (assumptions), Section V-B (Scenario 2).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import ParameterError
from ..model import paper
from ..model.params import START_SPEED_MAX, Geometry, Scenario, check_scenario

__all__ = ["Box", "PRESETS", "SearchSpace", "load_space", "preset_space", "space_from_dict"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Box:
    """An axis-aligned box ``[x_lo, x_hi] x [y_lo, y_hi]`` for one point, m (or m/s).

    Raises
    ------
    ParameterError
        Non-finite bound or ``lo > hi``.

    Examples
    --------
    >>> Box((-7.0, -3.0), (-7.0, 9.0)).free
    (True, True)
    >>> Box.point((6.0, 0.0)).free
    (False, False)
    """

    x: tuple[float, float]
    y: tuple[float, float]

    def __post_init__(self) -> None:
        for name in ("x", "y"):
            lo, hi = _interval(name, getattr(self, name))
            object.__setattr__(self, name, (lo, hi))

    @classmethod
    def point(cls, p: Sequence[float]) -> Box:
        """The degenerate box of one fixed point."""
        return cls((float(p[0]), float(p[0])), (float(p[1]), float(p[1])))

    @property
    def free(self) -> tuple[bool, bool]:
        """Which of the two coordinates is searched (``lo < hi``)."""
        return (self.x[0] < self.x[1], self.y[0] < self.y[1])

    @property
    def centre(self) -> tuple[float, float]:
        return (0.5 * (self.x[0] + self.x[1]), 0.5 * (self.y[0] + self.y[1]))

    def as_json(self) -> list[list[float]]:
        return [list(self.x), list(self.y)]


def _interval(name: str, value: Any) -> tuple[float, float]:
    try:
        if isinstance(value, int | float):
            lo = hi = float(value)
        else:
            lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ParameterError(
            f"{name} must be a number or an interval [lo, hi], got {value!r}"
        ) from None
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ParameterError(f"{name} must be finite, got [{lo!r}, {hi!r}]")
    if lo > hi:
        raise ParameterError(f"{name}: lower bound {lo!r} exceeds upper bound {hi!r}")
    return lo, hi


@dataclass(frozen=True)
class SearchSpace:
    """The set of scenarios a falsifier searches (module docstring).

    Parameters
    ----------
    start, start_velocity, target : Box
        Boxes for xi(0) (m), xi'(0) (m/s) and eta (m).
    obstacles : tuple of Box
        One box per obstacle zeta_j (m), in order.
    n_obstacles : (int, int), optional
        Range of the number of obstacles used (the first ``n`` boxes); default all.
    name : str

    Raises
    ------
    ParameterError
        ``n_obstacles`` outside ``0 <= nmin <= nmax <= len(obstacles)``.
    """

    start: Box
    target: Box
    obstacles: tuple[Box, ...]
    start_velocity: Box = Box((0.0, 0.0), (0.0, 0.0))
    n_obstacles: tuple[int, int] | None = None
    name: str = "space"

    def __post_init__(self) -> None:
        m = len(self.obstacles)
        n = (m, m) if self.n_obstacles is None else self.n_obstacles
        try:
            nmin, nmax = (_count(v) for v in n)
        except (TypeError, ValueError):
            raise ParameterError(f"n_obstacles must be two integers [nmin, nmax], got "
                                 f"{n!r}") from None
        if not 0 <= nmin <= nmax <= m:
            raise ParameterError(
                f"n_obstacles must satisfy 0 <= nmin <= nmax <= {m} (the number of "
                f"obstacle boxes), got [{nmin}, {nmax}]"
            )
        object.__setattr__(self, "n_obstacles", (nmin, nmax))
        object.__setattr__(self, "obstacles", tuple(self.obstacles))
        vb = self.start_velocity
        if isinstance(vb, Box):
            fastest = math.hypot(max(map(abs, vb.x)), max(map(abs, vb.y)))
            if fastest > START_SPEED_MAX:
                raise ParameterError(
                    f"start_velocity box {vb.as_json()} reaches speed {fastest:.6g} m/s, "
                    f"outside the supported range [0, {START_SPEED_MAX:g}] m/s "
                    "(docs/limits.md)")

    # ------------------------------------------------------------------ coordinates
    def _boxes(self) -> list[tuple[str, Box]]:
        out = [("start", self.start), ("start_velocity", self.start_velocity),
               ("target", self.target)]
        out += [(f"obstacle {j}", b) for j, b in enumerate(self.obstacles)]
        return out

    def _intervals(self) -> list[tuple[str, float, float]]:
        """Every scalar coordinate (name, lo, hi), the obstacle count last."""
        out = []
        for name, b in self._boxes():
            out.append((f"{name} x", *b.x))
            out.append((f"{name} y", *b.y))
        nmin, nmax = self.n_obstacles  # type: ignore[misc]
        # n is drawn uniformly from {nmin..nmax}: floor of a value in [nmin, nmax + 1)
        out.append(("n_obstacles", float(nmin), float(nmax + 1) if nmax > nmin else float(nmin)))
        return out

    @property
    def free_names(self) -> tuple[str, ...]:
        """Names of the searched coordinates, in the order of the unit-cube vector."""
        return tuple(n for n, lo, hi in self._intervals() if lo < hi)

    @property
    def dim(self) -> int:
        """Number of searched coordinates ``d``."""
        return len(self.free_names)

    def decode(self, u: ArrayLike, name: str = "sample") -> Scenario:
        """The scenario at unit-cube point ``u`` (shape ``(d,)``, clipped to ``[0, 1]``).

        Raises
        ------
        ParameterError
            ``u`` of the wrong shape or not finite.
        """
        arr = np.asarray(u, dtype=float).reshape(-1)
        if arr.shape != (self.dim,) or not np.all(np.isfinite(arr)):
            raise ParameterError(
                f"u must be a finite vector of length {self.dim}, got {np.asarray(u)!r}"
            )
        arr = np.clip(arr, 0.0, 1.0)
        vals: list[float] = []
        k = 0
        for _, lo, hi in self._intervals():
            if lo < hi:
                vals.append(lo + float(arr[k]) * (hi - lo))
                k += 1
            else:
                vals.append(lo)
        nmin, nmax = self.n_obstacles  # type: ignore[misc]
        n = min(int(math.floor(vals[-1])), nmax)
        pts = [(vals[2 * i], vals[2 * i + 1]) for i in range(3 + len(self.obstacles))]
        return Scenario(start=pts[0], start_velocity=pts[1], target=pts[2],
                        obstacles=tuple(pts[3:3 + n]), name=name)

    def sample(self, rng: np.random.Generator, n: int) -> Array:
        """``n`` uniform points of the unit cube, shape ``(n, d)``."""
        return rng.random((int(n), self.dim))

    def feasible(self, scenario: Scenario, geometry: Geometry) -> str | None:
        """``None`` if ``scenario`` satisfies Section II's assumptions, else the reason."""
        try:
            check_scenario(scenario, geometry)
        except ParameterError as exc:
            return str(exc)
        return None

    def as_json(self) -> dict[str, Any]:
        """The JSON form read by :func:`load_space`."""
        return {
            "name": self.name,
            "start": self.start.as_json(),
            "start_velocity": self.start_velocity.as_json(),
            "target": self.target.as_json(),
            "obstacles": [b.as_json() for b in self.obstacles],
            "n_obstacles": list(self.n_obstacles),  # type: ignore[arg-type]
        }


def _count(v: Any) -> int:
    """An integer count: ints (not bools) and integral floats; TypeError/ValueError else."""
    if isinstance(v, bool) or not isinstance(v, int | float | np.integer):
        raise TypeError(v)
    if not (math.isfinite(v) and float(v).is_integer()):
        raise ValueError(v)
    return int(v)


def _box(name: str, value: Any) -> Box:
    if isinstance(value, Box):
        return value
    if not isinstance(value, list | tuple) or len(value) != 2:
        raise ParameterError(
            f"{name} must be a point [x, y] or a box [[xmin, xmax], [ymin, ymax]], "
            f"got {value!r}"
        )
    return Box(_interval(f"{name} x", value[0]), _interval(f"{name} y", value[1]))


def space_from_dict(raw: Any) -> SearchSpace:
    """A :class:`SearchSpace` from its JSON form (module docstring).

    Raises
    ------
    ParameterError
        Missing key, unknown key, or a malformed box.
    """
    if not isinstance(raw, dict):
        raise ParameterError(f"a search space must be a JSON object, got {type(raw).__name__}")
    allowed = {"name", "start", "start_velocity", "target", "obstacles", "n_obstacles"}
    unknown = set(raw) - allowed
    if unknown:
        raise ParameterError(
            f"unknown key(s) {sorted(unknown)} in search space; allowed: {sorted(allowed)}"
        )
    missing = {"start", "target"} - set(raw)
    if missing:
        raise ParameterError(f"search space needs key(s) {sorted(missing)}")
    obs = raw.get("obstacles", [])
    if not isinstance(obs, list | tuple):
        raise ParameterError(f"obstacles must be a list of boxes, got {obs!r}")
    return SearchSpace(
        start=_box("start", raw["start"]),
        start_velocity=_box("start_velocity", raw.get("start_velocity", [0.0, 0.0])),
        target=_box("target", raw["target"]),
        obstacles=tuple(_box(f"obstacle {j}", b) for j, b in enumerate(obs)),
        n_obstacles=raw.get("n_obstacles"),
        name=str(raw.get("name", "space")),
    )


def load_space(path: str | Path) -> SearchSpace:
    """Read a search space from a JSON file (schema in the module docstring).

    Raises
    ------
    ParameterError
        Unreadable file, invalid JSON or an invalid space.
    """
    from ..model.files import load_json  # strict: long numbers, NaN, deep nesting refused

    return space_from_dict(load_json(path, "search space"))


def _scenario2() -> SearchSpace:
    # Section V-B prints no starts; ours sit on x = -5 m, y in [-6, 8] m
    # (paper.SCENARIO_2_STARTS). The box spans that line with 2 m / 1 m of margin.
    xs = [s[0] for s in paper.SCENARIO_2_STARTS]
    ys = [s[1] for s in paper.SCENARIO_2_STARTS]
    return SearchSpace(
        start=Box((min(xs) - 2.0, max(xs) + 2.0), (min(ys) - 1.0, max(ys) + 1.0)),
        target=Box.point(paper.SCENARIO_2.target),
        obstacles=tuple(Box.point(z) for z in paper.SCENARIO_2.obstacles),
        name="scenario2",
    )


def _scenario2_layouts() -> SearchSpace:
    # the falsifier's own layouts: Scenario 2's start box, every obstacle free within
    # +-2 m of its printed position, one to three of them, and the target +-2 m
    s2 = _scenario2()
    return SearchSpace(
        start=s2.start,
        target=Box((38.0, 42.0), (0.0, 4.0)),
        obstacles=tuple(Box((x - 2.0, x + 2.0), (y - 2.0, y + 2.0))
                        for x, y in paper.SCENARIO_2.obstacles),
        n_obstacles=(1, 3),
        name="scenario2-layouts",
    )


#: Named search spaces: ``scenario2`` (starts at rest around Section V-B's start line,
#: Scenario 2's target and obstacles) and ``scenario2-layouts`` (also the obstacle
#: positions, their number and the target).
PRESETS = {"scenario2": _scenario2, "scenario2-layouts": _scenario2_layouts}


def preset_space(name: str) -> SearchSpace:
    """A named search space from :data:`PRESETS`.

    Raises
    ------
    ParameterError
        Unknown name.
    """
    try:
        return PRESETS[name]()
    except KeyError:
        raise ParameterError(
            f"unknown preset {name!r}; available: {', '.join(sorted(PRESETS))}"
        ) from None
