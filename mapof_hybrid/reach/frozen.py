"""Zone boundaries no start of a set crosses within a phase: lines through the equilibrium.

Every mode is isotropic (Eq. 13, 17): with ``q`` the mode's equilibrium position and
``e = xi - q``, ``e'' + k_d e' + s e = 0`` on both axes. For a line ``n . xi = k`` through
``q`` (``n . q = k``) the row ``g = n . xi - k = n . e`` obeys the same scalar equation,
so a start whose velocity has no component along ``n`` (``n . xi' = 0``, e.g. a start at
rest) has

    g(t) = a(t) g(0),    a(t) = e^{-d t} [C(t) + d S(t)]   (:mod:`mapof_hybrid.sim.flow`),

and ``a > 0`` for all ``t`` when ``D = d^2 - s >= 0`` (the paper's attraction and
repulsion modes), up to ``(pi - atan(w / d)) / w`` with ``w = sqrt(-D)`` otherwise. On
that span *each* start keeps the sign its row had at the phase start, even where the
set as a whole straddles the line for seconds: a start at rest on the tangent from the
target to a security circle (the wedge edge of zones 2 and 3, Eq. 9, 10) moves along it
in mode 1. :func:`frozen_lines` finds such rows; :mod:`.boxbound` then splits the set
by the row's sign at the phase start (each branch knows the sign for the whole span)
instead of looking for a switch window, which such a set never closes.

Starts on the line itself (``g(0) = 0``) stay on it; each of them is followed by the
branch whose side the zone test of Eq. (9) gives it (``Gamma`` is a closed cone, so the
line is in the zone of one side): both branches are followed, so every start is.

A line through ``q`` is taken with a tolerance :data:`THROUGH` on ``n . q - k`` (the
rows are computed in floating point: the tangent lines from the target pass within
1e-15 m of it); starts within that distance of the line are read as on it.

Units: m, s.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (9), (10), (13), (17).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ..sim.flow import ModeFlow
from .zonetable import Rows

__all__ = ["THROUGH", "frozen_lines", "sign_span"]

Array = NDArray[np.float64]

#: How far from the equilibrium a line may pass and still count as through it, m.
THROUGH = 1e-12


def sign_span(flow: ModeFlow) -> float:
    """Elapsed time up to which ``a(t) > 0`` (module docstring), s; ``inf`` if always."""
    if flow.D >= 0.0:
        return math.inf
    w = math.sqrt(-flow.D)
    return (math.pi - math.atan2(w, flow.d)) / w


def frozen_lines(rows: Rows, flow: ModeFlow, v_lo: Array, v_hi: Array) -> dict[int, float]:
    """The line rows through ``flow``'s equilibrium along which no start moves, for starts
    whose velocities at the phase start fill the box ``[v_lo, v_hi]`` (the velocity's
    component along the normal is exactly 0 on it: the starts themselves, not an
    enclosure of them, whose rounding remainders are never exactly 0), each with the
    elapsed time up to which every start keeps its side (:func:`sign_span`)."""
    out: dict[int, float] = {}
    v_lo, v_hi = np.asarray(v_lo, dtype=float), np.asarray(v_hi, dtype=float)
    span = sign_span(flow)
    for row in np.flatnonzero(rows.is_line):
        n = rows.n[row]
        nn = float(np.hypot(*n))
        if nn == 0.0 or abs(float(n @ flow.q) - float(rows.k[row])) > THROUGH * nn:
            continue
        # n . v over the box: exactly 0 only if every coordinate with n_i != 0 is fixed at 0
        moving = (n != 0.0) & ((v_lo != 0.0) | (v_hi != 0.0))
        if np.any(moving):
            continue
        out[int(row)] = span
    return out
