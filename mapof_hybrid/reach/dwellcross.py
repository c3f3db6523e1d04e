"""A guard crossed while the dwell of the zone across it runs out: one switch, two causes.

A start that crosses a zone boundary into a zone whose dwell (Eq. 11) has not elapsed
does not switch there: the switch waits, and happens when the dwell ends (the
supervisor's pending switch, :mod:`mapof_hybrid.model.supervisor`), in the zone it is in
then. If the crossing window ``[tau_lo, tau_hi]`` of a set (:func:`.events.cross`: each
start crosses once, at ``tau(u)``, with the row's slope of one sign on the whole window)
contains the end ``d`` of that dwell, the early crossers switch at ``d`` and the late ones
at their own crossing: every start switches at ``max(tau(u), d)``, in ``[d, tau_hi]``.
This is the case of the switch-window forks that the region maps left along lines of
starts (a crossing of a wedge line 1.6 s after the avoidance switch, ``T_D1`` = 1.6 s).

:func:`dwell_crossing` checks that it is one switch to the same zone for every start:

* before the crossing (the row on its old side, any state of the window) no zone allows
  a switch by ``tau_hi``;
* after it (the row on its new side, any state of the window) the zone is the target's
  only, so an early crosser waits in it and is still in it at ``d``;
* a late crosser reads the target's zone just after its crossing (the crossing's own
  enclosure, as for an ordinary switch).

Then every start's state at its switch is the mode's flow at some elapsed time of
``[d, tau_hi]`` (:func:`.events.window_state`), on the new side of the row (on it, for
the late crossers, with the slope of that side: :data:`~.phase.ON_ROW`).

Units: s, m.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (10), (11).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .affine import cell_sets, dist_lower, point_sets
from .events import Crossing, Enclosure, window_state
from .phase import DT, ON_ROW, Known, Phase

__all__ = ["DwellCrossing", "dwell_crossing"]


@dataclass(frozen=True)
class DwellCrossing:
    """Every start's state at its switch, what it knows there, and the window's
    clearance lower bound (m)."""

    enclosure: Enclosure
    known: tuple[Known, ...]
    lb: float


def dwell_crossing(ph: Phase, k: int, res: Crossing, to: tuple[int, int],
                   m_post: float = 1e-6) -> DwellCrossing | None:
    """The switch of a set that crosses row ``k`` (``res``) while the dwell of the zone
    ``to`` across it runs out (module docstring); None if it is not of that form."""
    d = ph.dz[to[0]]
    if not res.tau_lo - DT < d < res.tau_hi - DT or res.held > 0.0 or res.slow:
        return None
    rows, flow, enc, sgn = ph.rows, ph.flow, ph.enc, res.slope_sign
    want = frozenset({to})
    cs = cell_sets(flow, point_sets(flow, np.array([res.tau_lo, res.tau_hi]), enc.c, ph.G))
    S = ph.signs(cs.pos_c, cs.pos_g, cs.pos_err, 1e-9)
    ph.apply_known(S, cs.b)
    pre, mid = S[0].copy(), S[0].copy()
    pre[k], mid[k] = -sgn, sgn
    if ph.dmin(rows.possible(tuple(int(x) for x in pre))) <= res.tau_hi + DT:
        return None  # a switch possible before the crossing
    if rows.possible(tuple(int(x) for x in mid)) != want:
        return None  # an early crosser may be elsewhere when the dwell ends
    e1 = res.enclosure
    G1 = e1.generators()
    post = ph.signs(e1.c[None, :2], G1[None, :2], np.zeros(1), m_post)
    ph.apply_known(post, np.array([res.tau_hi + 1e-3]))
    post = post[0]
    post[k] = sgn
    if rows.possible(tuple(int(x) for x in post)) != want:
        return None  # a late crosser may read another zone
    lb = float(dist_lower(ph.zetas, cs.pos_c, cs.pos_g, cs.pos_err).min())
    return DwellCrossing(window_state(flow, enc, d, res.tau_hi), ((k, sgn, ON_ROW),), lb)
