"""The values of a design search: :class:`Design`, :class:`ScenarioClass`, the rule
names each supervisor rule set is certified under, and the injected certifiers.

See :mod:`mapof_hybrid.studies.design` (the search) and ``docs/design.md``.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (8), (11), (12), (26), Section V-B.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import MapofError, ParameterError
from ..model import paper
from ..model.params import DwellTimes, Gains, Geometry, Scenario
from ..model.supervisor import Rules

__all__ = [
    "CERTIFIED_RULES",
    "CertifierUnavailableError",
    "DEFAULT_CERTIFY_LEAF",
    "DEFAULT_CERTIFY_REGION",
    "Design",
    "ScenarioClass",
    "resolve_certifier",
]

#: (:func:`mapof_hybrid.certify.switching_graph.mapof_automaton`; docs/design.md).
CERTIFIED_RULES = {Rules.COROLLARY: "corollary1", Rules.THEOREM: "theorem1",
                   Rules.PROMPT: "prompt"}

#: Default region certifier and leaf method (region_api: safety.region).
DEFAULT_CERTIFY_REGION = "mapof_hybrid.safety.region:certify_region"
DEFAULT_CERTIFY_LEAF = "mapof_hybrid.safety.region:certify_leaf"


class CertifierUnavailableError(MapofError):
    """The region certifier named by the design search cannot be imported."""


def resolve_certifier(spec: str | Callable[..., Any]) -> Callable[..., Any]:
    """A callable from ``spec``: itself, or ``"module:function"`` imported now.

    Raises
    ------
    CertifierUnavailableError
        The module or the function does not exist.
    """
    if callable(spec):
        return spec
    if not isinstance(spec, str) or ":" not in spec:
        raise ParameterError(f"a certifier is a callable or 'module:function', got {spec!r}")
    mod, _, fn = spec.partition(":")
    try:
        m = importlib.import_module(mod)
    except ImportError as exc:
        raise CertifierUnavailableError(
            f"the region certifier {spec!r} is not available ({exc}); it comes with "
            "mapof_hybrid.safety.region (region certification), or pass another with "
            "the same signature") from None
    f = getattr(m, fn, None)
    if not callable(f):
        raise CertifierUnavailableError(f"{mod} has no function {fn!r} (region certifier)")
    return f


# --------------------------------------------------------------------------- values
def _num(name: str, v: Any) -> float:
    try:
        f = float(v)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number, got {v!r}") from None
    if isinstance(v, bool) or not math.isfinite(f):
        raise ParameterError(f"{name} must be a finite number, got {v!r}")
    return f


@dataclass(frozen=True)
class Design:
    """One point of the design space.

    Parameters
    ----------
    gains : Gains
        ``k_eta``, ``k_zeta``, ``k_d``, ``k_g`` (Eq. 8, 12).
    dwell : DwellTimes
        ``T_D1``, ``T_D2`` (s, Eq. 11).
    rules : Rules
        The supervisor's rule set (:mod:`mapof_hybrid.model.supervisor`).
    T_t : float
        Maximum time in mode 4 assumed by the stability certificate (s, Eq. 26).
    label : str
        A name for tables ("paper", "prompt", ...); not part of the design.
    """

    gains: Gains
    dwell: DwellTimes
    rules: Rules = Rules.COROLLARY
    T_t: float = paper.T_T
    label: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.gains, Gains) or not isinstance(self.dwell, DwellTimes):
            raise ParameterError("a Design needs Gains and DwellTimes")
        try:
            object.__setattr__(self, "rules", Rules(self.rules))
        except ValueError:
            raise ParameterError(f"rules must be one of {[r.value for r in Rules]}, got "
                                 f"{self.rules!r}") from None
        T_t = _num("T_t", self.T_t)
        if T_t <= 0:
            raise ParameterError(f"T_t must be a time > 0 s, got {self.T_t!r}")
        object.__setattr__(self, "T_t", T_t)

    @property
    def key(self) -> str:
        """A stable identifier of the design (its numbers, repr-exact)."""
        g, d = self.gains, self.dwell
        return (f"{self.rules.value}|{g.k_eta!r}|{g.k_zeta!r}|{g.k_d!r}|{g.k_g!r}|"
                f"{d.T_D1!r}|{d.T_D2!r}|{self.T_t!r}")

    @property
    def certified_rules(self) -> str:
        """The claim's rules name of its stability certificate."""
        return CERTIFIED_RULES[self.rules]

    def as_dict(self) -> dict[str, Any]:
        g, d = self.gains, self.dwell
        return {"gains": {"k_eta": g.k_eta, "k_zeta": g.k_zeta, "k_d": g.k_d, "k_g": g.k_g},
                "dwell": {"T_D1": d.T_D1, "T_D2": d.T_D2}, "rules": self.rules.value,
                "T_t": self.T_t, "label": self.label}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Design:
        """Inverse of :meth:`as_dict` (ParameterError on a malformed record)."""
        try:
            g, w = d["gains"], d["dwell"]
            return cls(Gains(*(_num(k, g[k]) for k in ("k_eta", "k_zeta", "k_d", "k_g"))),
                       DwellTimes(_num("T_D1", w["T_D1"]), _num("T_D2", w["T_D2"])),
                       d["rules"], d.get("T_t", paper.T_T), str(d.get("label", "")))
        except (KeyError, TypeError) as exc:
            raise ParameterError(f"a design record needs gains{{k_eta, k_zeta, k_d, k_g}}, "
                                 f"dwell{{T_D1, T_D2}} and rules: {exc!r}") from None


@dataclass(frozen=True)
class ScenarioClass:
    """Target and obstacles fixed, starts in the box ``[lo, hi]`` of ``(x, y, vx, vy)``.

    Parameters
    ----------
    scenario : Scenario
        Target and obstacles (its start is ignored).
    lo, hi : 4-tuples
        The start box, m and m/s (``lo == hi`` on a side is allowed: at rest).
    geometry : Geometry
    radius : float
        Minimum distance to keep, m (mu = 0.05 m, Section V).
    horizon : float
        Simulated and certified time, s.
    name : str
    """

    scenario: Scenario
    lo: tuple[float, float, float, float]
    hi: tuple[float, float, float, float]
    geometry: Geometry = paper.GEOMETRY
    radius: float = paper.MU_MIN
    horizon: float = 60.0
    name: str = "region"

    def __post_init__(self) -> None:
        lo = tuple(_num("lo", v) for v in self.lo)
        hi = tuple(_num("hi", v) for v in self.hi)
        if len(lo) != 4 or len(hi) != 4 or any(a > b for a, b in zip(lo, hi, strict=True)):
            raise ParameterError(f"the start box needs lo <= hi, 4 coordinates each, got "
                                 f"{self.lo} .. {self.hi}")
        object.__setattr__(self, "lo", lo)
        object.__setattr__(self, "hi", hi)
        if not 0 < _num("radius", self.radius) < self.geometry.r_m:
            raise ParameterError(f"radius must lie in (0, r_m), got {self.radius!r}")
        if not _num("horizon", self.horizon) > 0:
            raise ParameterError(f"horizon must be > 0 s, got {self.horizon!r}")

    @classmethod
    def preset(cls, name: str = "scenario2") -> ScenarioClass:
        """The start region of a falsifier preset (:func:`~mapof_hybrid.safety.space.preset_space`)
        with its target and obstacles fixed (ParameterError if they are not fixed)."""
        from ..safety.space import preset_space

        sp = preset_space(name)
        boxes = [sp.target, *sp.obstacles]
        n_obs = sp.n_obstacles or (len(sp.obstacles), len(sp.obstacles))
        if any(any(b.free) for b in boxes) or n_obs[0] != n_obs[1]:
            raise ParameterError(f"preset {name!r} varies target or obstacles; a design "
                                 "scenario class fixes them")
        sc = Scenario(start=sp.start.centre, target=sp.target.centre,
                      obstacles=tuple(b.centre for b in sp.obstacles), name=name)
        s, v = sp.start, sp.start_velocity
        return cls(sc, (s.x[0], s.y[0], v.x[0], v.y[0]), (s.x[1], s.y[1], v.x[1], v.y[1]),
                   name=name)

    def sample(self, n: int) -> tuple[tuple[float, float, float, float], ...]:
        """A fixed grid of about ``n`` starts of the box (``ceil(sqrt n)`` per free side
        of the position; velocities at the box centre): the same for every design."""
        if not isinstance(n, int) or isinstance(n, bool) or n < 1:
            raise ParameterError(f"the sample size must be an integer >= 1, got {n!r}")
        k = max(1, math.ceil(math.sqrt(n)))
        axes = [np.linspace(a, b, k) if b > a else np.array([a])
                for a, b in zip(self.lo[:2], self.hi[:2], strict=True)]
        v = tuple(0.5 * (a + b) for a, b in zip(self.lo[2:], self.hi[2:], strict=True))
        return tuple((float(x), float(y), v[0], v[1]) for x in axes[0] for y in axes[1])

    def scenario_at(self, s: Sequence[float], name: str = "start") -> Scenario:
        return Scenario(start=(s[0], s[1]), target=self.scenario.target,
                        obstacles=self.scenario.obstacles, start_velocity=(s[2], s[3]),
                        name=name)

    def as_dict(self) -> dict[str, Any]:
        g = self.geometry
        return {"name": self.name, "target": list(self.scenario.target),
                "obstacles": [list(z) for z in self.scenario.obstacles],
                "start_lo": list(self.lo), "start_hi": list(self.hi),
                "geometry": {"r_m": g.r_m, "r_d": g.r_d, "goal_offset": g.goal_offset},
                "radius": self.radius, "horizon": self.horizon}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> ScenarioClass:
        try:
            sc = Scenario(start=tuple(d["start_lo"][:2]), target=tuple(d["target"]),
                          obstacles=tuple(tuple(z) for z in d["obstacles"]), name=d["name"])
            return cls(sc, tuple(d["start_lo"]), tuple(d["start_hi"]),
                       Geometry(**d["geometry"]), d["radius"], d["horizon"], d["name"])
        except (KeyError, TypeError) as exc:
            raise ParameterError(f"malformed scenario class record: {exc!r}") from None
