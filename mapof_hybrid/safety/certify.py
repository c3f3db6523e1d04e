"""Certify collision avoidance over a set of starts: "proved", "proved_until", "violated"
or "unknown".

The start set is a box of positions (optionally times a box of velocities); target,
obstacles, gains, geometry and dwell times are fixed. Each sub-box is decided by
:func:`mapof_hybrid.safety.tube.tube_certificate`: the exact run of its centre plus a
sound bound on how far any other start of the box can be from it, valid when every start
provably follows the centre's switching sequence (simulation plus exact discrepancy, as
in DryVR/Verse, exact here because every mode is affine). A sub-box that cannot be
certified, or whose bound does not clear the radius, is split in two along its widest
side, up to ``max_depth`` levels and ``max_boxes`` boxes in all.

Verdicts (a "proved" is a promise, so the method is conservative):

``violated``
    a concrete start (a box centre, or a corner of an undecided box) whose exact
    simulated run comes closer than ``radius`` to an obstacle; the worst one found is
    the counterexample.
``proved``
    every sub-box is certified with a clearance lower bound above ``radius`` over the
    whole run of every start, the tail after the target included.
``proved_until``
    the same, but only up to ``t_claim`` (finite): some run was cut by the horizon, and
    nothing is claimed after it (a collision after ``t_claim`` is not excluded).
``unknown``
    otherwise (``reason`` says why when a cause is known, e.g. starts inside a security
    disk, which Section II excludes).

A box whose positions all lie inside one security disk (``||xi0 - zeta|| < r_m``) is
refused (:class:`~mapof_hybrid.errors.ParameterError`); a sub-box inside one is left
``unknown`` without being split.

Units: m, m/s, s.

References
----------
Archila, Vande Wouwer, Schiffer, Section V ("the minimum distance between the UAV and
the obstacle is mu = 5 cm").
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..errors import MapofError, ParameterError
from ..model.geometry import Reading
from ..model.params import DwellTimes, Gains, Geometry, Scenario, check_types
from ..model.supervisor import Rules
from ..sim.clearance import DEFAULT_RADIUS, trajectory_clearance
from ..sim.exact import simulate
from .evaluate import scenario_record
from .tube import tube_certificate

__all__ = ["BoxResult", "SafetyCertificate", "StartBox", "certify_start_set"]

Verdict = str  # "proved" | "proved_until" | "violated" | "unknown"


@dataclass(frozen=True)
class StartBox:
    """A box of initial states ``[lo_i, hi_i]`` over ``(x, y, vx, vy)`` (m, m/s)."""

    lo: tuple[float, float, float, float]
    hi: tuple[float, float, float, float]
    depth: int = 0

    @property
    def centre(self) -> tuple[float, ...]:
        return tuple(0.5 * (a + b) for a, b in zip(self.lo, self.hi, strict=True))

    @property
    def half(self) -> tuple[float, ...]:
        return tuple(0.5 * (b - a) for a, b in zip(self.lo, self.hi, strict=True))

    def split(self) -> tuple[StartBox, StartBox]:
        """Halve along the widest side (positions and velocities alike)."""
        i = int(np.argmax(self.half))
        m = self.centre[i]
        hi1 = list(self.hi)
        lo2 = list(self.lo)
        hi1[i] = m
        lo2[i] = m
        return (StartBox(self.lo, tuple(hi1), self.depth + 1),  # type: ignore[arg-type]
                StartBox(tuple(lo2), self.hi, self.depth + 1))  # type: ignore[arg-type]

    def corners(self) -> list[tuple[float, ...]]:
        """The box's vertices (sides of zero width counted once)."""
        sides = [sorted({a, b}) for a, b in zip(self.lo, self.hi, strict=True)]
        return [tuple(c) for c in itertools.product(*sides)]


@dataclass(frozen=True)
class BoxResult:
    """Outcome of one leaf box.

    Attributes
    ----------
    box : StartBox
    status : str
        "proved" (the whole run), "proved_until" (up to ``t_claim`` only), "violated"
        or "unknown".
    lower_bound : float | None
        Certified clearance lower bound on the box, m (None unless proved).
    centre_clearance : float
        Exact clearance of the centre's run, m (nan if it could not be simulated).
    t_claim : float
        Time up to which the bound holds (inf: the whole run), s.
    reason : str
    """

    box: StartBox
    status: Verdict
    lower_bound: float | None
    centre_clearance: float
    t_claim: float
    reason: str = ""


@dataclass(frozen=True)
class SafetyCertificate:
    """Result of :func:`certify_start_set`.

    Attributes
    ----------
    verdict : str
        "proved", "proved_until" (proved up to ``t_claim`` only), "violated" or
        "unknown".
    clearance_lower_bound : float | None
        Certified lower bound on the clearance of every start of the set, m ("proved"
        and "proved_until" only; for the latter up to ``t_claim``).
    counterexample : Scenario | None
        The worst concrete violating start ("violated" only).
    boxes : int
        Number of sub-boxes examined (leaves and split ones).
    radius : float
        Collision radius, m.
    t_claim : float
        Time up to which the proof holds (inf: every run to the end, tail included), s.
    sampled_min : float
        Smallest exact clearance over every start simulated (centres, corners), m.
    leaves : tuple of BoxResult
    reason : str
        Why the verdict is not a proof, when a cause is known ("" otherwise).
    """

    verdict: Verdict
    clearance_lower_bound: float | None
    counterexample: Scenario | None
    boxes: int
    radius: float
    t_claim: float
    sampled_min: float
    leaves: tuple[BoxResult, ...]
    reason: str = ""

    @property
    def proved(self) -> bool:
        """A proof over every whole run ("proved_until" is not)."""
        return self.verdict == "proved"

    def as_dict(self) -> dict[str, Any]:
        """JSON record: ``verdict``, ``clearance_lower_bound``, ``counterexample``, ``boxes``,
        ``t_claim`` (null: every whole run), ``reason``."""
        ce = self.counterexample
        return {
            "verdict": self.verdict,
            "clearance_lower_bound": self.clearance_lower_bound,
            "counterexample": None if ce is None else scenario_record(ce),
            "boxes": self.boxes,
            "radius": self.radius,
            "t_claim": None if math.isinf(self.t_claim) else self.t_claim,
            "sampled_min": self.sampled_min,
            "leaves": {s: sum(1 for b in self.leaves if b.status == s)
                       for s in ("proved", "proved_until", "violated", "unknown")},
            "reason": self.reason,
        }


def _box(values: Sequence[float], name: str) -> tuple[float, float, float, float]:
    try:
        v = tuple(float(x) for x in values)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be 4 numbers, got {values!r}") from None
    if len(v) != 4 or not all(math.isfinite(x) for x in v):
        raise ParameterError(f"{name} must be 4 finite numbers (min, max, min, max), got {v!r}")
    if v[0] > v[1] or v[2] > v[3]:
        raise ParameterError(f"{name} needs min <= max on each axis, got {v!r}")
    return v[0], v[1], v[2], v[3]


def certify_start_set(
    scenario: Scenario,
    gains: Gains,
    geometry: Geometry,
    dwell: DwellTimes,
    start_box: Sequence[float],
    velocity_box: Sequence[float] | None = None,
    *,
    radius: float = DEFAULT_RADIUS,
    reading: Reading | str = Reading.CORRECTED,
    rules: Rules | str = Rules.COROLLARY,
    horizon: float = 60.0,
    max_depth: int = 12,
    max_boxes: int = 2000,
    progress: Callable[[int], None] | None = None,
) -> SafetyCertificate:
    """Certify that every start of a box keeps clearance above ``radius``.

    Parameters
    ----------
    scenario : Scenario
        Target and obstacles (its start is ignored).
    gains, geometry, dwell : Gains, Geometry, DwellTimes
    start_box : (xmin, xmax, ymin, ymax)
        Positions, m.
    velocity_box : (vxmin, vxmax, vymin, vymax), optional
        Initial velocities, m/s (default: ``scenario.start_velocity`` exactly).
    radius : float, default 0.05
        Collision radius ``mu`` (Section V), m.
    reading, rules, horizon
        As :func:`mapof_hybrid.sim.exact.simulate`.
    max_depth : int
        Largest number of halvings of a box.
    max_boxes : int
        Budget of boxes (each costs one exact run and its tube).
    progress : callable, optional
        Called with 1 after each box.

    Returns
    -------
    SafetyCertificate
        ``verdict`` "proved" only for claims over every whole run; "proved_until" when
        a run was cut by the horizon (``t_claim``).

    Raises
    ------
    ParameterError
        For a malformed box or budget, or a start box whose positions all lie inside one
        security disk (Section II assumes ``||xi0 - zeta|| >= r_m``).
    """
    check_types(scenario=(scenario, Scenario), gains=(gains, Gains),
                geometry=(geometry, Geometry), dwell=(dwell, DwellTimes))
    if isinstance(radius, bool) or not isinstance(radius, int | float | np.integer | np.floating):
        raise ParameterError(f"radius must be a number, got {type(radius).__name__}: "
                             f"{radius!r:.80}")
    pb = _box(start_box, "start_box")
    vb = _box(velocity_box, "velocity_box") if velocity_box is not None else (
        scenario.start_velocity[0], scenario.start_velocity[0],
        scenario.start_velocity[1], scenario.start_velocity[1])
    r = float(radius)
    if not (math.isfinite(r) and r >= 0):
        raise ParameterError(f"radius must be finite and >= 0, got {radius!r}")
    if not (isinstance(max_depth, int) and max_depth >= 0):
        raise ParameterError(f"max_depth must be an integer >= 0, got {max_depth!r}")
    if not (isinstance(max_boxes, int) and max_boxes >= 1):
        raise ParameterError(f"max_boxes must be an integer >= 1, got {max_boxes!r}")

    def run(state: Sequence[float]) -> tuple[float, Any]:
        sc = replace(scenario, start=(state[0], state[1]),
                     start_velocity=(state[2], state[3]), name="start")
        tr = simulate(sc, gains, geometry, dwell, reading=reading, rules=rules,
                      horizon=horizon)
        return trajectory_clearance(tr).distance, tr

    root = StartBox((pb[0], pb[2], vb[0], vb[2]), (pb[1], pb[3], vb[1], vb[3]))
    j_in = inside_security_disk(root, scenario, geometry)
    if j_in is not None:
        raise ParameterError(
            f"every start of start_box {pb!r} is inside the security disk of obstacle {j_in} "
            f"at {tuple(float(c) for c in scenario.zetas[j_in])} (r_m = {geometry.r_m:g} m); "
            "Section II assumes starts outside every security disk, ||xi0 - zeta|| >= r_m")
    queue = [root]
    inside = 0
    leaves: list[BoxResult] = []
    worst: tuple[float, tuple[float, ...]] | None = None
    sampled = math.inf
    count = 0
    while queue:
        box = queue.pop(0)
        count += 1
        c = box.centre
        h = box.half
        j_in = inside_security_disk(box, scenario, geometry)
        if j_in is not None:
            inside += 1
            leaves.append(BoxResult(box, "unknown", None, math.nan, 0.0,
                                    f"every start inside the security disk of obstacle {j_in} "
                                    "(outside Section II's assumption ||xi0 - zeta|| >= r_m)"))
            if progress is not None:
                progress(1)
            continue
        try:
            dist, tr = run(c)
        except MapofError as exc:
            res = BoxResult(box, "unknown", None, math.nan, 0.0, f"centre: {exc}")
            dist = math.nan
            tr = None
        if tr is not None:
            sampled = min(sampled, dist)
            if dist < r:
                if worst is None or dist < worst[0]:
                    worst = (dist, c)
                res = BoxResult(box, "violated", None, dist, tr.t_end, "centre violates")
            else:
                tube = tube_certificate(tr, math.hypot(h[0], h[1]), math.hypot(h[2], h[3]),
                                        rules=rules)
                if tube.certified and tube.lower_bound > r:
                    res = BoxResult(box, "proved" if math.isinf(tube.t_claim) else
                                    "proved_until", tube.lower_bound, dist, tube.t_claim)
                else:
                    why = tube.reason or (f"bound {tube.lower_bound:.4g} m does not clear "
                                          f"{r:g} m")
                    res = BoxResult(box, "unknown", None, dist, 0.0, why)
        if progress is not None:
            progress(1)
        if res.status == "unknown" and box.depth < max_depth and (
                count + len(queue) + 2 <= max_boxes):
            queue.extend(box.split())
            continue
        if res.status == "unknown":
            for corner in box.corners():
                try:
                    d, _ = run(corner)
                except MapofError:
                    continue
                sampled = min(sampled, d)
                if d < r and (worst is None or d < worst[0]):
                    worst = (d, corner)
        leaves.append(res)
    if worst is not None:
        s = worst[1]
        ce = replace(scenario, start=(s[0], s[1]), start_velocity=(s[2], s[3]),
                     name=f"{scenario.name}-counterexample")
        return SafetyCertificate("violated", None, ce, count, r, 0.0, sampled, tuple(leaves))
    if all(b.status in ("proved", "proved_until") for b in leaves):
        lb = min(b.lower_bound for b in leaves if b.lower_bound is not None)
        tc = min(b.t_claim for b in leaves)
        verdict = "proved" if math.isinf(tc) else "proved_until"
        why = "" if math.isinf(tc) else (f"runs cut by the horizon: nothing is claimed after "
                                         f"t = {tc:g} s")
        return SafetyCertificate(verdict, lb, None, count, r, tc, sampled, tuple(leaves), why)
    why = ""
    if inside:
        why = (f"{inside} sub-box(es) lie inside a security disk: their starts are outside "
               "Section II's assumption ||xi0 - zeta|| >= r_m (not certified)")
    elif any(_meets_security(b.box, scenario, geometry) for b in leaves
             if b.status == "unknown"):
        why = ("undecided sub-boxes reach into a security disk: starts there are outside "
               "Section II's assumption ||xi0 - zeta|| >= r_m")
    return SafetyCertificate("unknown", None, None, count, r, 0.0, sampled, tuple(leaves), why)


def inside_security_disk(box: StartBox, scenario: Scenario, geometry: Geometry) -> int | None:
    """Index of an obstacle whose open security disk contains every start position of
    ``box`` (Section II excludes such starts), or None."""
    for j, z in enumerate(scenario.zetas):
        far = max(math.hypot(x - z[0], y - z[1])
                  for x in (box.lo[0], box.hi[0]) for y in (box.lo[1], box.hi[1]))
        if far < geometry.r_m:  # the disk is convex: the corners decide
            return j
    return None


def _meets_security(box: StartBox, scenario: Scenario, geometry: Geometry) -> bool:
    """Some start position of the box lies inside an open security disk."""
    for z in scenario.zetas:
        dx = max(box.lo[0] - z[0], 0.0, z[0] - box.hi[0])
        dy = max(box.lo[1] - z[1], 0.0, z[1] - box.hi[1])
        if math.hypot(dx, dy) < geometry.r_m:
            return True
    return False
