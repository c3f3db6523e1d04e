"""Where a set of starts straddles one zone boundary: the window in which some switch.

A phase's scan (:meth:`mapof_hybrid.reach.phase.Phase.scan`) stops at the first step on
which the zone is not certified. Near a tangency (a run that grazes a detection circle
``r_d``, a short visit to a security circle ``r_m``) that is because *one* row ``k``
has no certified sign there: some starts of the set cross it, others do not, and the
crossing times of those that do are not differentiable in the start (they behave like
a square root at the tangency), so no crossing map of :mod:`.events` encloses them.

:func:`window` finds the whole stretch ``[tau_a, tau_b]`` of elapsed time on which row
``k`` is uncertain, on a grid of ``STEP`` s, and checks what makes it a *window
switch*: on it (and ``PEEK`` s beyond, where the simulator may read the zone after a
crossing), with every other row read three-valued (a row without a certified sign counts
both ways in ``possible``), on the side ``s0`` the set had before the window the zone
allows no switch (the mode itself, or dwells that provably run past the window); on the
other side it is one (zone, obstacle) ``(z, j)``, another mode, whose dwell has elapsed
by ``tau_a``. Then every start either

* crosses row ``k`` at some elapsed ``tau(u)`` in the window and switches there to
  ``(z, j)`` (the zone it reads after the crossing is ``(z, j)``), its state the flow
  of the phase's mode up to ``tau(u)``: :func:`mapof_hybrid.reach.events.window_state`
  encloses every such state with one new factor shared by state and time; or
* does not switch in the window (it does not cross, or its visit is too short for the
  simulator to read the other zone), keeps the mode, and its zone reading is the
  ``s0`` side: row ``k`` is *known* ``s0`` for that branch up to the window's end.

If the set is certified on the ``s0`` side after the window both branches exist; if it
is certified on the other side every start has crossed (``all_cross``): only the first.

Units: s.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (10), (11); Althoff and Krogh, HSCC 2012 (a guard
crossed over a time interval enclosed as a whole).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .affine import CellSets, cell_sets, dist_lower, point_sets
from .phase import DT, Phase

__all__ = ["PEEK", "STEP", "Window", "window"]

#: Grid step on which the window is found, s.
STEP = 2e-3
#: Grid first searched for the window, then the longest, s.
FIRST, SPAN = 0.3, 1.0
#: How a window still open at the grid's end is reported (then the longer grid is tried).
_OPEN = "window: row still uncertain"
#: How long after a crossing the simulator may read the zone (``leaving_time``'s
#: ``h_max``, 1e-3 s), with room, s.
PEEK = 2e-3


@dataclass(frozen=True)
class Window:
    """A window switch of a phase (module docstring).

    Attributes
    ----------
    k, s0 : int
        The row, and its sign before the window.
    tau_a, tau_b : float
        The window, elapsed s; every start that switches in it crosses row ``k`` there.
    until : float
        Up to this elapsed time row ``k`` keeps ``s0`` for the starts that do not switch.
    z, j : int
        The (zone, obstacle) on the other side of row ``k``.
    all_cross : bool
        Every start switches in the window (the set is on the other side after it).
    lb : float
        Lower bound on the clearance over the window, m.
    """

    k: int
    s0: int
    tau_a: float
    tau_b: float
    until: float
    z: int
    j: int
    all_cross: bool
    lb: float


def window(ph: Phase, tau_f: float) -> Window | str:
    """The window switch of ``ph`` around its first uncertain step at ``tau_f``, or why
    the straddle is not one (module docstring)."""
    t0 = max(0.0, tau_f - 0.05)
    why = ""  # the first refusal of the last grid tried
    for span in (FIRST, SPAN):  # most windows close within the first grid
        n = int(np.ceil(span / STEP))
        tau = t0 + STEP * np.arange(n + 1, dtype=float)
        cs = cell_sets(ph.flow, point_sets(ph.flow, tau, ph.enc.c, ph.G))
        S = ph.signs(cs.pos_c, cs.pos_g, cs.pos_err)
        ph.apply_known(S, cs.b)
        unc = S == 0
        f = min(int(np.searchsorted(tau, tau_f, side="right")) - 1, n - 1)
        rows_f = [int(r) for r in np.flatnonzero(unc[max(f - 1, 0):f + 2].any(axis=0))]
        if not 1 <= len(rows_f) <= 2:
            return (f"window: {len(rows_f)} rows uncertain at elapsed {tau_f:.4g} s, "
                    f"not one or two")
        why = ""
        for k in rows_f:
            got = _window_on(ph, tau, cs, S, unc, f, k, t0)
            if isinstance(got, Window):
                return got
            why = why or got
        if not why.startswith(_OPEN):
            break
    return why


def _window_on(ph: Phase, tau: np.ndarray, cs: CellSets, S: np.ndarray, unc: np.ndarray,
               f: int, k: int, t0: float) -> Window | str:
    n = len(tau) - 1
    col = unc[:, k]
    i_a = max(f - 1, 0)
    while i_a < n and not col[i_a]:
        i_a += 1
    if i_a > f + 1 or i_a >= n:
        return "window: row not uncertain at the failing step"
    while i_a > 0 and col[i_a - 1]:
        i_a -= 1
    if i_a > 0:
        s0 = int(S[i_a - 1, k])
    else:
        if t0 > 0.0:
            return "window: row uncertain back to the grid's start"
        given = [e[1] for e in ph.known if e[0] == k]
        if not given:
            return "window: row uncertain from the phase start and not known there"
        s0 = int(given[0])
    i_b = i_a
    while i_b < n - 1 and col[i_b + 1]:
        i_b += 1
    if i_b >= n - 1:
        return f"{_OPEN} {tau[-1] - tau[i_a]:.3g} s on"
    s1 = int(S[i_b + 1, k])
    tau_a, tau_b = float(tau[i_a]), float(tau[i_b + 1])
    # every step the window's crossings and zone readings touch
    last = min(n - 1, i_b + 1 + int(np.ceil(PEEK / STEP)))
    idx = np.arange(i_a, last + 1)
    # another row uncertain in the window (a far obstacle's line, a bisector, an r_d
    # circle through the same corner) stays 0 in the sign vectors: ``possible`` reads it
    # three-valued, so the checks below hold whichever sign it has for each start
    across: set[tuple[int, int]] = set()
    for i in idx:
        for side in ((s0, -s0) if i <= i_b else (s1,)):
            sv = S[i].copy()
            sv[k] = side
            p = ph.rows.possible(tuple(int(x) for x in sv))
            if side == s0:
                # no switch on this side while the window lasts (the mode itself, or a
                # held zone whose dwell runs past the step)
                if ph.dmin(p) <= tau[i + 1] + DT:
                    return "window: a switch is possible on the side before the row"
            else:
                across |= set(p) if p else {(0, -1)}
    if len(across) != 1:
        return f"window: the zone across the row not one ({sorted(across)})"
    (z, j), = across
    if z not in (1, 2, 3, 4) or z == ph.mode:
        return f"window: the zone across the row is {z}, not another mode"
    if ph.dz[z] > 0.0 and ph.dz[z] > tau_a - DT:
        return f"window: the switch to mode {z} is held by a dwell in the window"
    lb = float(dist_lower(ph.zetas, cs.pos_c[idx], cs.pos_g[idx], cs.pos_err[idx],
                          min_only=True).min())
    until = float(tau[min(n, i_b + 2)])
    return Window(k, s0, tau_a, tau_b, until, z, j, s1 != s0, lb)
