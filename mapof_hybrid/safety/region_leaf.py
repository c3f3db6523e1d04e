"""Leaf methods of the region certifier: one box of starts -> :class:`BoxBound`.

Two methods decide a leaf, behind one dispatch (:func:`certify_leaf`):

``"set"``
    the set-based engine :func:`mapof_hybrid.reach.box_bound` (affine forms carried
    event by event).
``"tube"``
    the exact tube of :func:`mapof_hybrid.safety.tube.tube_certificate`: the box
    centre's exact run (:func:`mapof_hybrid.sim.exact.simulate`) plus a sound bound on
    the deviation of every other start. It gives a lower bound only: the centre's own
    clearance bounds one start, not every start, so the upper bound is None (a tube
    leaf is never ``unsafe``; violations are found by the region driver's exact runs).

A box is ``lo, hi`` over the start state ``(x, y, vx, vy)`` (m, m/s); a side with
``lo == hi`` is a fixed coordinate (for example starts at rest).

Units: m, m/s, s.

References
----------
Archila, Vande Wouwer, Schiffer, Section V (mu = 5 cm).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

from .. import reach
from ..errors import MapofError, ParameterError
from ..model.geometry import Reading
from ..model.params import DwellTimes, Gains, Geometry, Scenario
from ..model.supervisor import Rules
from ..reach.result import BoxBound
from ..sim.exact import simulate

__all__ = ["METHODS", "certify_leaf", "tube_leaf"]

#: Leaf methods accepted by :func:`certify_leaf`.
METHODS = ("set", "tube")

Box4 = tuple[float, float, float, float]


def box4(values: Sequence[float], name: str) -> Box4:
    """``values`` as 4 finite floats, or :class:`ParameterError` naming ``name``."""
    try:
        v = tuple(float(x) for x in values)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be 4 numbers (x, y, vx, vy), got {values!r}") from None
    if len(v) != 4 or not all(math.isfinite(x) for x in v):
        raise ParameterError(f"{name} must be 4 finite numbers (x, y, vx, vy), got {values!r}")
    return v[0], v[1], v[2], v[3]


def check_box(lo: Sequence[float], hi: Sequence[float]) -> tuple[Box4, Box4]:
    """Validated box corners: 4 finite numbers each, ``lo <= hi`` on every side."""
    a, b = box4(lo, "lo"), box4(hi, "hi")
    for i, name in enumerate(("x", "y", "vx", "vy")):
        if a[i] > b[i]:
            raise ParameterError(f"box side {name}: lo {a[i]!r} exceeds hi {b[i]!r}")
    return a, b


def tube_leaf(
    scenario: Scenario, gains: Gains, geometry: Geometry, dwell: DwellTimes,
    lo: Sequence[float], hi: Sequence[float], *, rules: Rules | str,
    radius: float = 0.05, horizon: float = 60.0, reading: Reading | str = Reading.CORRECTED,
) -> BoxBound:
    """The exact tube around the box centre's run, as a :class:`BoxBound`.

    The tube's initial deviations are the half-diagonals of the box, in position
    (``rho0``, m) and velocity (``nu0``, m/s). A certified tube gives the lower bound
    (``t_claim`` inf: the whole run, tail included, which also means every start
    reaches the target); an uncertified one gives no bound. The upper bound is always
    None (see the module docstring). ``radius`` is not used by the tube itself.
    """
    from .tube import tube_certificate

    a, b = check_box(lo, hi)
    c = [0.5 * (p + q) for p, q in zip(a, b, strict=True)]
    h = [0.5 * (q - p) for p, q in zip(a, b, strict=True)]
    sc = replace(scenario, start=(c[0], c[1]), start_velocity=(c[2], c[3]), name="centre")
    try:
        tr = simulate(sc, gains, geometry, dwell, reading=reading, rules=rules,
                      horizon=horizon)
    except MapofError as exc:
        return BoxBound(None, None, False, 0.0, reason=f"centre: {exc}")
    if not any(s.t1 > s.t0 for s in tr.segments):  # starts within the target tolerance
        return BoxBound(None, None, False, 0.0, reason="centre: the run has no arc (it "
                        "starts at the target)")
    res = tube_certificate(tr, math.hypot(h[0], h[1]), math.hypot(h[2], h[3]))
    if not res.certified or not math.isfinite(res.lower_bound):
        return BoxBound(None, None, False, 0.0, reason=res.reason or "tube not certified")
    return BoxBound(float(res.lower_bound), None, math.isinf(res.t_claim), float(res.t_claim),
                    reason=res.reason)


def certify_leaf(
    scenario: Scenario, gains: Gains, geometry: Geometry, dwell: DwellTimes,
    lo: Sequence[float], hi: Sequence[float], *, rules: Rules | str,
    radius: float = 0.05, horizon: float = 60.0, method: str = "set",
    reading: Reading | str = Reading.CORRECTED,
) -> BoxBound:
    """Sound clearance bounds for every start of one box, by the chosen leaf method.

    Parameters
    ----------
    scenario : Scenario
        Target and obstacles (its start is ignored).
    gains, geometry, dwell : Gains, Geometry, DwellTimes
    lo, hi : 4 numbers each
        Box corners over ``(x, y, vx, vy)``, m and m/s; ``lo == hi`` on a side allowed.
    rules : Rules or str
        Dwell rule set (:mod:`mapof_hybrid.model.supervisor`); required.
    radius : float, default 0.05
        Collision radius mu (Section V), m.
    horizon : float, default 60
        Simulation horizon, s.
    method : {"set", "tube"}, default "set"
        Leaf method (module docstring).
    reading : Reading or str, default CORRECTED

    Returns
    -------
    BoxBound

    Raises
    ------
    ParameterError
        Unknown method, malformed box.
    """
    a, b = check_box(lo, hi)
    if method == "tube":
        return tube_leaf(scenario, gains, geometry, dwell, a, b, rules=rules, radius=radius,
                         horizon=horizon, reading=reading)
    if method == "set":
        out: Any = reach.box_bound(scenario, gains, geometry, dwell, a, b, rules=rules,
                             radius=radius, horizon=horizon, reading=reading)
        if not isinstance(out, BoxBound):
            raise MapofError(f"reach.box_bound returned {type(out).__name__}, not a BoxBound")
        return out
    raise ParameterError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
