"""Set-based bound on the clearance of every start of a box: :func:`box_bound`.

The box centre's exact run (:func:`mapof_hybrid.sim.simulate_batch`, the numba copy of
:func:`mapof_hybrid.sim.simulate`) gives the switching
sequence to follow. Every start of the box is enclosed, phase by phase, as an affine form
at its own switch time (:mod:`mapof_hybrid.reach.events`). Within a phase (mode ``p``,
clock started at the phase start) the states at any fixed elapsed time are an exact
affine image; over a grid of elapsed times the positions are enclosed step by step
(:func:`mapof_hybrid.reach.affine.cell_sets`) and checked:

* *no premature switch*: on every step, every (zone, active obstacle) the enclosure may
  be in (:mod:`mapof_hybrid.reach.zonetable`; a row without a certified sign counts both
  ways) is the current mode, or a zone whose dwell of Eq. (11) has provably not elapsed
  (the rules decide: THEOREM, COROLLARY, PROMPT);
* *the switch itself*: a guard crossing whose window has every other row certified and
  the zone after it equal for all starts (and its dwell elapsed for all), or a dwell
  expiry at whose instant the zone is certified for the whole enclosure;
* *clearance*: lower bound = min over the steps of the distance from each obstacle to
  the step's enclosure; upper bound = min over grid times (while no start can have
  reached the target) of the largest distance from an obstacle to the enclosure.

After the last switch (mode 1), once the mode-1 energy ``E = |xi'|^2/2 +
k_eta |xi - eta|^2/2`` (non-increasing: ``E' = -k_d |xi'|^2``) of every start is below a
level whose disk ``|xi - eta| <= sqrt(2 E / k_eta)`` lies outside every detection disk,
the zone is 1 forever, mode 1 holds, every start converges to the target, and the
clearance of the tail is at least ``min_j |eta - zeta_j| - sqrt(2 E / k_eta)``.

A crossing the one-window argument refuses (a shallow entry into or exit from a
security disk) is certified as the return of a short visit where every start sat on the
row at the phase start (:func:`mapof_hybrid.reach.events.cross_return`: the root of the
guard's mean slope since then), else start by start near each start's own predicted
root (:func:`mapof_hybrid.reach.band.cross_band`). A phase whose set straddles one row
(some starts graze a circle, some pass it) is split at the window in which that row is
uncertain (:mod:`mapof_hybrid.reach.graze`): the starts that switch there, each at its own
crossing, and those that keep the mode. Where the zone after a switch differs
inside the box but each possibility is a switch allowed at once (a wedge line at an
``r_d`` entry), every possibility is followed on the whole enclosure, its sequence
proposed by a start of the box that takes it (``BoxBound.branches``, at most
:data:`MAX_BRANCHES`). What is still not the same for the whole box (a straddle over two
rows at once, a zone ambiguous where it matters) leaves the result undecided, with a
``split_hint``: where the set straddles rows, the start coordinate that moves them most
(:func:`mapof_hybrid.reach.branch.straddle_score`, when the box's own spread across them
dominates), else the one that contributes most to the enclosure.

Units: m, s.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (10)-(13), (16)-(19), Section V (mu = 5 cm).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import ParameterError
from ..model.geometry import Reading, as_reading
from ..model.params import DwellTimes, Gains, Geometry, Mode, Scenario
from ..model.partition import Partition
from ..model.supervisor import Rules, SupervisorState, _rules, required_dwell
from ..sim.batch import simulate_batch
from ..sim.flow import ModeFlow, mode_flow
from ..sim.trajectory import HybridTrajectory, Termination
from .affine import REL, cell_sets, dist_lower, point_sets
from .band import cross_band
from .branch import Ctx, Outcome, Starts, across, cut_by, own_starts, straddle_score, witness
from .dwellcross import dwell_crossing
from .events import Enclosure, cross, cross_return, expire, window_state
from .frozen import frozen_lines
from .graze import window
from .phase import DT, ON_ROW, Acc, Known, Phase, Straddle, Undecided, guard_row
from .proposal import Run, Sim, continued
from .result import BoxBound
from .zonetable import ALL, Rows, rows_of

__all__ = ["box_bound"]

Array = NDArray[np.float64]

#: Most switching sequences followed for one box (forks at a zone boundary).
MAX_BRANCHES = 4
#: Root remainder of a one-window crossing above which the start-by-start band is tried, s.
RT_BAND = 1e-3


def _box4(name: str, v: ArrayLike) -> Array:
    try:
        a = np.asarray(v, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be 4 numbers (x, y, vx, vy), got {v!r}") from None
    if a.shape != (4,) or not np.all(np.isfinite(a)):
        raise ParameterError(f"{name} must be 4 finite numbers (x, y, vx, vy), got {v!r}")
    return a


def _flows(gains: Gains, geometry: Geometry, scenario: Scenario,
           reading: Reading | Partition) -> dict[tuple[int, int], ModeFlow]:
    from ..model.geometry import virtual_goals
    from ..model.modes import closed_loop_modes
    from ..sim.flow import flow_from_affine

    eta = scenario.eta
    out = {(1, -1): mode_flow(gains, Mode.ATTRACTION, eta)}
    for j, zeta in enumerate(scenario.zetas):
        g1, g2 = virtual_goals(zeta, eta, geometry, reading)
        ams = closed_loop_modes(gains, eta, zeta, g1, g2)
        for md in (Mode.AVOID_1, Mode.AVOID_2, Mode.REPULSION):
            out[(int(md), j)] = flow_from_affine(gains, ams[md], eta, obstacle=j)
    return out


def _all_in_target(flow: ModeFlow, enc: Enclosure, tau0: float, t_hi0: float,
                   horizon: float, tol_pos: float, tol_vel: float) -> bool:
    """Whether every start is inside the target test before the horizon (mode 1 for ever)."""
    G = enc.generators()
    tau = np.arange(tau0, max(tau0, horizon - t_hi0), 0.05)
    if len(tau) == 0:
        return False
    ps = point_sets(flow, tau, enc.c, G, order=2)
    q = (ps.norm[:, 0] / tol_pos) ** 2 + (ps.norm[:, 1] / tol_vel) ** 2
    return bool(np.any(q * (1 + 1e-6) < 1.0))


def _dwell_table(mode: int, from_rep: bool, first: bool, dwell: DwellTimes,
                 rules: Rules) -> dict[int, float]:
    if first:
        return {z: 0.0 for z in (1, 2, 3, 4)}
    st = SupervisorState(Mode(mode), 0.0, from_rep)
    return {z: (math.inf if z == mode else required_dwell(st, z, dwell, rules))
            for z in (1, 2, 3, 4)}


def _extent(enc: Enclosure) -> float:
    """Size of an enclosure's positions: sum of its generators' lengths and the rest's."""
    return float(np.hypot(enc.X[0], enc.X[1]).sum() + np.hypot(enc.rad[0], enc.rad[1]))


def _row_at(rows: Rows, xi: Array, v: Array) -> int:
    """The row the state crosses: smallest distance over normal speed (time to the row)."""
    lin = np.abs(xi @ rows.n.T - rows.k)
    w = xi - rows.c
    dw = np.hypot(*w.T)
    circ = np.abs(dw - rows.r)
    sl = np.abs(np.where(rows.is_line, rows.n @ v, (w @ v) / np.maximum(dw, 1e-300)))
    return int(np.argmin(np.where(rows.is_line, lin, circ) / np.maximum(sl, 1e-300)))


def _hint(enc: Enclosure | None, cols: list[int], score: Array | None = None) -> int | None:
    if score is not None and len(score) == len(cols):
        return cols[int(np.argmax(score))]  # across the rows straddled (straddle_score)
    if enc is None or not cols:
        return cols[0] if cols else None
    k = len(cols)  # the start offsets (later columns are factors of switch remainders)
    score = np.hypot(enc.X[0, :k], enc.X[1, :k]) + np.abs(enc.T[:k]) * float(
        np.hypot(*enc.c[2:]))
    return cols[int(np.argmax(score))]


def box_bound(
    scenario: Scenario,
    gains: Gains,
    geometry: Geometry,
    dwell: DwellTimes,
    lo: ArrayLike,
    hi: ArrayLike,
    *,
    rules: Rules | str,
    radius: float = 0.05,
    horizon: float = 60.0,
    reading: Reading | Partition | str = Reading.CORRECTED,
    tol_pos: float = 0.05,
    tol_vel: float = 0.05,
) -> BoxBound:
    """Sound bounds on the clearance of every start of the box ``[lo, hi]`` (module docstring).

    Parameters
    ----------
    scenario : Scenario
        Target and obstacles (its start is ignored).
    gains, geometry, dwell
        The loop (Eq. 8, 10, 11).
    lo, hi : 4 floats
        Box of starts ``(x, y, vx, vy)`` (m, m/s); ``lo == hi`` on a side is allowed.
    rules : Rules or str
        Dwell rules of the supervisor (required).
    radius : float, default 0.05
        The clearance that matters (m); only validated here (the bounds do not use it).
    horizon : float, default 60
        Final time of every run, s.
    reading : Reading or Partition
    tol_pos, tol_vel : float
        Target test of the runs (m, m/s).

    Returns
    -------
    BoxBound
        ``t_claim = inf`` and ``reaches_target`` when the whole run of every start is
        covered; an undecided bound (``clearance_lower_bound=None``, ``split_hint``)
        when the box does not take one switching sequence provably.

    Raises
    ------
    ParameterError
        ``lo``/``hi`` not 4 finite numbers, ``lo > hi``, non-positive radius or horizon,
        unknown rules or reading; a box centre the simulator refuses (inside a security
        disk).

    Examples
    --------
    >>> from mapof_hybrid.model import paper
    >>> b = box_bound(paper.SCENARIO_1, paper.GAINS, paper.GEOMETRY, paper.DWELL,
    ...               (-5.25, 1.75, 0, 0), (-4.75, 2.25, 0, 0), rules="corollary")
    >>> b.reaches_target, b.clearance_lower_bound > 3.0, b.t_claim
    (True, True, inf)
    """
    lo_, hi_ = _box4("lo", lo), _box4("hi", hi)
    if np.any(lo_ > hi_):
        raise ParameterError(f"lo {lo_.tolist()} exceeds hi {hi_.tolist()} on some side")
    for name, v in (("radius", radius), ("horizon", horizon)):
        if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
            raise ParameterError(f"{name} must be a finite number > 0, got {v!r}")
    rl, rd = _rules(rules), as_reading(reading)
    centre = 0.5 * (lo_ + hi_)
    half = 0.5 * (hi_ - lo_)
    cols = [i for i in range(4) if half[i] > 0]
    X0 = np.zeros((4, len(cols)))
    for j, i in enumerate(cols):
        X0[i, j] = half[i]
    rad0 = REL * np.abs(centre) + 1e-12
    sc = replace(scenario, start=(float(centre[0]), float(centre[1])),
                 start_velocity=(float(centre[2]), float(centre[3])))
    # the centre's run only proposes the sequence (every event is re-derived and checked
    # for the whole box below), so the batch engine's copy of the reference serves
    tr = cast(HybridTrajectory, simulate_batch(
        [sc], gains, geometry, dwell, full=True, reading=rd, rules=rl, horizon=horizon,
        tol_pos=tol_pos, tol_vel=tol_vel)[0].trajectory)
    enc = Enclosure(centre, X0, rad0, 0.0, np.zeros(len(cols)), 0.0)
    try:
        return _run(tr, sc, gains, geometry, dwell, rl, rd, enc, horizon, tol_pos, tol_vel,
                    cols, lo_, hi_)
    except Undecided as u:
        return BoxBound(None, u.ub, False, 0.0,
                        split_hint=_hint(u.enc, cols, u.score), reason=u.reason)


def _run(tr: HybridTrajectory, sc: Scenario, gains: Gains, geometry: Geometry,
         dwell: DwellTimes,
         rules: Rules, reading: Reading | Partition, enc: Enclosure, horizon: float,
         tol_pos: float, tol_vel: float, cols: list[int], lo: Array, hi: Array) -> BoxBound:
    rows = rows_of(sc, geometry, reading)
    flows = _flows(gains, geometry, sc, reading)
    zetas, eta = np.asarray(sc.zetas, dtype=float).reshape(-1, 2), np.asarray(sc.eta)
    sim = Sim(sc, gains, geometry, dwell, rules, reading, horizon, tol_pos, tol_vel)
    ctx = Ctx(sim, rows, flows, zetas, eta, lo, hi, cols, [MAX_BRANCHES - 1])
    acc = Acc()
    if tr.termination not in (Termination.TARGET_REACHED, Termination.HORIZON):
        raise Undecided(f"centre run ended by {tr.termination.value}", enc)
    # the zone of the start box
    ph0 = Phase(rows, flows[(1, -1)], enc, 1, {}, zetas, eta, tol_pos)
    G0 = enc.generators()
    S0 = ph0.signs(enc.c[None, :2], G0[None, :2], np.zeros(1))
    poss0 = rows.possible(tuple(int(x) for x in S0[0]))
    if poss0 == ALL or len({z for z, _ in poss0}) != 1:
        raise Undecided("zone of the start box not certified", enc)
    mode, obs = next(iter(poss0))
    if mode != 1 and len(poss0) != 1:
        raise Undecided("active obstacle of the start box not certified", enc)
    n = len(cols)
    out = _follow(ctx, tr, 0, enc, mode, obs, False, True, (), acc, False,
                  Starts(np.zeros(n), np.eye(n)))
    ub = out.ub if math.isfinite(out.ub) else None
    if ub is not None:
        ub = max(ub, out.lb)
    return BoxBound(out.lb, ub, out.reaches, out.t_claim, branches=out.branches,
                    reason=out.reason)


def _joined(acc: Acc, outs: list[Outcome]) -> Outcome:
    """The outcome of branches that share out every start of a set: lower bounds meet
    (with what was accumulated before the split), upper bounds join, the target is
    certified if every branch certifies it."""
    return Outcome(min([acc.lb, *(o.lb for o in outs)]),
                   min(acc.ub, max(o.ub for o in outs)), all(o.reaches for o in outs),
                   min(o.t_claim for o in outs), sum(o.branches for o in outs),
                   next((o.reason for o in outs if o.reason), ""))


def _fork(ctx: Ctx, tr: Run, i: int, enc: Enclosure, sv: NDArray[np.int8],
          crossed: tuple[int, int] | None, mode: int, obs: int, from_rep: bool,
          dz: dict[int, float], tau_lo: float, tau_hi: float, margin: float, acc: Acc,
          why: str, sp: Starts) -> Outcome:
    """Follow every branch of a switch whose zone differs inside the box.

    ``enc``: every start's state at its own switch (a crossing of row ``crossed[0]`` to
    the side ``crossed[1]``, or a dwell expiry: ``crossed`` None), ``sv`` the rows' signs
    there (0: not certified). The rows left uncertain must be lines; each completion of
    their signs gives one (zone, obstacle), and the starts of each are cut out by the
    line signs the completions of that zone share (:mod:`.cut`). A branch into another
    zone switches (its dwell elapsed for every start); a branch that keeps the mode
    continues it from the switch instant (no dwell left pending at a crossing; at an
    expiry the clock is the same for every start, the dwells are shifted by it). Lower
    bounds meet, upper bounds join; ``why`` when something is not of this form.
    """
    from itertools import product

    rows = ctx.rows
    free = [r for r in range(len(sv)) if sv[r] == 0]
    groups: dict[tuple[int, int], list[tuple[int, ...]]] = {}
    cuttable = bool(free) and len(free) <= 3
    if cuttable:
        for comb in product((-1, 1), repeat=len(free)):
            if cut_by(ctx, enc, sp, free, comb, margin) is None:
                continue  # no start of the box has these signs
            full = sv.copy()
            full[free] = comb
            p = rows.possible(tuple(int(x) for x in full))
            if not p:
                continue  # signs no position has (the zone reading allows no zone)
            if len(p) != 1:
                cuttable = False
                break
            (z, j), = p
            groups.setdefault((z, j), []).append(comb)
    plans: list[tuple[int, int, bool, Enclosure, Starts, tuple[Known, ...],
                      dict[int, float] | None]] = []
    if not cuttable:
        # a circle's sign (or too many lines) decides the branch: no cut; every switch
        # branch is followed on the whole enclosure (the starts that take it are among
        # its states), a branch keeping the mode is not
        poss = rows.possible(tuple(int(x) for x in sv))
        lim = tau_lo - DT if crossed is not None else tau_lo + DT
        if (poss == ALL or any(z == mode or z not in (1, 2, 3, 4) or dz[z] > lim
                               for z, _ in poss)):
            raise Undecided(why, enc)
        known0: tuple[Known, ...] = () if crossed is None else ((*crossed, ON_ROW),)
        plans = [(z, j, False, enc, sp, known0, None) for z, j in sorted(poss)]
        groups = {}
    for (z, j), combs in sorted(groups.items()):
        stay = z == mode and (z == 1 or j == obs)
        if z == mode and not stay:
            raise Undecided(f"{why}; the active obstacle changes within mode {z}", enc)
        if z not in (1, 2, 3, 4):
            raise Undecided(why, enc)
        # cut the branch's starts out by the row signs its completions share
        shared = [(r, combs[0][col]) for col, r in enumerate(free)
                  if len({c[col] for c in combs}) == 1]
        got = cut_by(ctx, enc, sp, [r for r, _ in shared], [g for _, g in shared],
                      margin)
        if got is None:
            continue  # no start of the box takes this branch
        sub, spb = got
        known: list[Known] = ([] if crossed is None else [(*crossed, ON_ROW)])
        known += shared
        if stay:
            if crossed is None:  # at an expiry every start's clock reads tau_hi
                dz0 = {zz: (math.inf if zz == mode else max(0.0, d - tau_hi))
                       for zz, d in dz.items()}
            elif all(d <= tau_lo - DT or d == math.inf for zz, d in dz.items()
                     if zz != mode):
                dz0 = {zz: (math.inf if zz == mode else 0.0) for zz in dz}
            else:
                raise Undecided(f"{why}; a dwell is still running in the branch that "
                                 f"keeps mode {mode}", enc)
        else:
            lim = tau_lo - DT if crossed is not None else tau_lo + DT
            if dz[z] > lim:
                raise Undecided(why, enc)
            dz0 = None
        plans.append((z, j, stay, sub, spb, tuple(known), dz0))
    if not plans:
        raise Undecided(f"{why}; no branch holds a start", enc)
    if ctx.budget[0] < len(plans) - 1:
        raise Undecided(f"{why}; more branches than allowed", enc)
    ctx.budget[0] -= len(plans) - 1
    ev = tr.events[i]
    outs = []
    for z, j, stay, sub_b, sp_b, known_b, dz_b in plans:
        own = not stay and (z, j) == (int(ev.to_mode), int(ev.obstacle))
        run: Run | None = tr
        if not (own and len(plans) == 1):
            run = witness(ctx, tr, i, None if stay else (z, j), sp_b, sub_b, mode)
        if run is None:
            # the branch's centre state moved onto the side of each row that cuts it (a
            # proposal only: the branch may hold a sliver of starts no sample hits)
            x = sub_b.c
            for e in known_b:
                if len(e) == 2:
                    x = across(ctx.rows, int(e[0]), int(e[1]), x)
            run = continued(ctx.sim, tr, i, x, sub_b.t, mode, None if stay else (z, j))
        if run is None:
            where = f"keeping mode {mode}" if stay else f"to mode {z}"
            raise Undecided(f"{why}; no start of the box found taking its branch {where}",
                             sub_b)
        a_b = Acc(acc.lb, math.inf, acc.alive)
        if stay:
            # the elapsed time of the run's next switch counts from the fork: at an
            # expiry, the run's own clock start plus the dwell; at a crossing, about the
            # branch centre's crossing (a loose estimate: the root is found anew)
            if crossed is None:
                t0 = (run.events[i - 1].t if i > 0 else 0.0) + tau_hi
            else:
                t0 = sub_b.t
            outs.append(_follow(ctx, run, i, sub_b, mode, obs, from_rep, False, known_b,
                                a_b, True, sp_b, t_prev=t0, dz0=dz_b))
        else:
            outs.append(_follow(ctx, run, i + 1, sub_b, z, j, mode == 4, False, known_b,
                                a_b, run is not tr or sub_b is not enc, sp_b))
    return _joined(acc, outs)


def _graze(ctx: Ctx, tr: Run, i: int, ph: Phase, st: Straddle, obs: int, from_rep: bool,
           first: bool, acc: Acc, sp: Starts, loose: bool, t_prev: float | None,
           prev: float) -> Outcome:
    """Split a phase whose set straddles one row at a window switch (:mod:`.graze`):
    the starts that switch in the window (each at its own crossing, enclosed by
    :func:`~.events.window_state`) and those that keep the mode (the row known on its
    side for them up to the window's end). ``i``: index of the run's next switch,
    ``prev``: the run's time of the phase start."""
    if i == 0:  # no switch yet: every start is on its first mode's run from t = 0
        split = _split_frozen(ctx, tr, ph, st, obs, from_rep, first, acc, sp, loose, t_prev)
        if split is not None:
            return split
    w = window(ph, st.tau)
    if isinstance(w, str):
        raise Undecided(f"{st.reason}; {w}", ph.enc,
                        straddle_score(ctx, ph, st.tau, st.tau2, sp))
    mode, enc = ph.mode, ph.enc
    acc.lb = min(acc.lb, w.lb)
    ev = tr.events[i] if i < len(tr.events) else None
    centre_to = None
    if ev is not None and w.tau_a - 1e-6 <= ev.t - prev <= w.tau_b + 1e-6:
        centre_to = (int(ev.to_mode), int(ev.obstacle))
    enc_in = window_state(ph.flow, enc, w.tau_a, w.tau_b)
    # (kept mode?, zone, enclosure, starts, known rows at the branch start)
    plans: list[tuple[bool, tuple[int, int], Enclosure, Starts, tuple[Known, ...]]] = [
        (False, (w.z, w.j), enc_in, sp, ((w.k, -w.s0, ON_ROW),))]
    if not w.all_cross:
        plans.append((True, (mode, obs), enc, sp, (*ph.given, (w.k, w.s0, w.until))))
    if ctx.budget[0] < len(plans) - 1:
        raise Undecided(f"{st.reason}; more branches than allowed", enc)
    ctx.budget[0] -= len(plans) - 1
    outs = []
    for stay, zj, sub, sp_b, known in plans:
        # the centre's run proposes the branch it takes (a proposal needs no guarantee)
        run: Run | None = tr if (centre_to is None if stay else zj == centre_to) else None
        if run is None:
            # starts around the box only for a branch that switches into a new row (a
            # sliver of the box grazing a disk): a kept mode no start of the box takes,
            # or a return across the row just crossed right after crossing it (the set
            # straddles it by its remainder), is seldom proposed by them (measured: 1 of
            # 150 unknown leaves decided, at a third of the time of the others)
            reentry = w.tau_a == 0.0 and any(
                e[0] == w.k and len(e) > 2 and e[2] == ON_ROW for e in ph.given)
            # a start keeping the mode does not switch before the window closes
            run = witness(ctx, tr, i, None if stay else zj, sp_b, sub, mode,
                          grow=not (stay or reentry), not_before=prev + w.tau_b)
        if run is None and not stay:
            # the window's middle state moved across the row (a proposal only: a part
            # of the enclosure no sampled start reaches, e.g. a remainder straddling)
            run = continued(ctx.sim, tr, i, across(ctx.rows, w.k, -w.s0, sub.c),
                            sub.t, mode, zj)
        if run is None:
            where = f"keeping mode {mode}" if stay else f"to mode {zj[0]}"
            raise Undecided(f"{st.reason}; window switch: no start of the box found taking "
                             f"its branch {where}", enc,
                             straddle_score(ctx, ph, st.tau, st.tau2, sp))
        a_b = Acc(acc.lb, math.inf, acc.alive)
        if stay:
            outs.append(_follow(ctx, run, i, enc, mode, obs, from_rep, first, known, a_b,
                                loose or run is not tr, sp, t_prev=t_prev, dz0=ph.dz))
        else:
            outs.append(_follow(ctx, run, i + 1, sub, zj[0], zj[1], mode == 4, False, known,
                                a_b, True, sp_b))
    return _joined(acc, outs)


def _split_frozen(ctx: Ctx, tr: Run, ph: Phase, st: Straddle, obs: int, from_rep: bool,
                  first: bool, acc: Acc, sp: Starts, loose: bool,
                  t_prev: float | None) -> Outcome | None:
    """Split a phase before the run's first switch whose set straddles a line no start
    crosses (:mod:`.frozen`) by that line's sign: each branch is cut to its side and knows
    its sign for the span; None if no uncertain row at the straddle is such a line.

    Before the first switch every start is on its first mode's run from t = 0 (a fork
    that kept the mode re-follows index 0 from a later enclosure), so the lines are
    those of the box's own start velocities, and a start's sign is the same at every
    time of the span: the phase may start at a fork. A side a fork already gave the
    branch (its cut) is the only one followed."""
    fz = frozen_lines(ctx.rows, ph.flow, ctx.lo[2:], ctx.hi[2:])
    if not fz:
        return None
    cs = cell_sets(ph.flow, point_sets(ph.flow, np.array([st.tau, st.tau2]), ph.enc.c, ph.G))
    S = ph.signs(cs.pos_c, cs.pos_g, cs.pos_err)
    ph.apply_known(S, cs.b)
    cand = [int(r) for r in np.flatnonzero(S[0] == 0) if int(r) in fz]
    if not cand:
        return None
    row = cand[0]
    given = [int(e[1]) for e in ph.given if e[0] == row]
    branches = []
    for sgn in (given[0],) if given else (1, -1):
        got = cut_by(ctx, ph.enc, sp, [row], [sgn], 0.0)
        if got is not None:
            branches.append((sgn, *got))
    if ctx.budget[0] < len(branches) - 1:
        raise Undecided(f"{st.reason}; more branches than allowed", ph.enc)
    ctx.budget[0] -= len(branches) - 1
    outs = []
    g_c = float(ctx.rows.n[row] @ ph.enc.c[:2] - ctx.rows.k[row])
    for sgn, sub, sp_b in branches:
        run = tr if g_c * sgn > 0 else _own_run(ctx, sp_b, row, sgn)
        if run is None:
            raise Undecided(f"{st.reason}; no start found on side {sgn:+d} of "
                            f"{ctx.rows.labels[row]} (followed by the mode)", ph.enc,
                            straddle_score(ctx, ph, st.tau, st.tau2, sp))
        a_b = Acc(acc.lb, math.inf, acc.alive)
        known = (*ph.given, (row, sgn, fz[row]))
        outs.append(_follow(ctx, run, 0, sub, ph.mode, obs, from_rep, first, known, a_b,
                            loose or run is not tr, sp_b, t_prev=t_prev, dz0=ph.dz))
    return _joined(acc, outs)


def _own_run(ctx: Ctx, sp: Starts, row: int, sgn: int) -> Run | None:
    """The full run of a start of the branch ``sp`` strictly on the side ``sgn`` of line
    ``row`` (:func:`~.branch.own_starts`)."""
    for p in own_starts(ctx, sp, np.random.default_rng([row, sgn + 1])):
        if sgn * float(ctx.rows.n[row] @ p[:2] - ctx.rows.k[row]) <= 0.0:
            continue
        for sc in ctx.sim.scenarios([p]):
            r = ctx.sim.run(sc)
            if r.termination in (Termination.TARGET_REACHED, Termination.HORIZON):
                return r
    return None


def _follow(ctx: Ctx, tr: Run, i0: int, enc: Enclosure, mode: int, obs: int,
            from_rep: bool, first: bool, known: tuple[Known, ...], acc: Acc,
            loose: bool, sp: Starts, t_prev: float | None = None,
            dz0: dict[int, float] | None = None) -> Outcome:
    """Follow ``tr``'s switches from index ``i0`` (the enclosure is at switch ``i0 - 1``,
    or, with ``t_prev``, at a fork that kept the mode, centre time ``t_prev``, dwells
    ``dz0``).

    ``loose``: ``tr`` is another start's run proposing this branch, so its switch times
    are estimates for the enclosure's centre (Newton from them; every check still holds).
    ``known``: rows whose sign every start has at the enclosure (:class:`~.phase.Phase`).
    """
    rows, flows, zetas, eta = ctx.rows, ctx.flows, ctx.zetas, ctx.eta
    dwell, rules, horizon = ctx.sim.dwell, ctx.sim.rules, ctx.sim.horizon
    events = list(tr.events)
    for i in range(max(1, i0), len(events)):
        if events[i].t == events[i - 1].t:
            raise Undecided("centre run switches twice at one instant", enc)
    try:
        for i in range(i0, len(events)):
            ev = events[i]
            to = (int(ev.to_mode), int(ev.obstacle))
            obs_used = obs if mode != 1 else -1
            flow = flows[(mode, obs_used)]
            dz = dz0 if dz0 is not None else _dwell_table(mode, from_rep, first, dwell,
                                                            rules)
            ph = Phase(rows, flow, enc, mode, dz, zetas, eta, ctx.sim.tol_pos, known)
            t_hi0 = enc.t + enc.t_span
            # elapsed time since the run's own previous switch
            prev = t_prev if t_prev is not None else (events[i - 1].t if i > 0 else 0.0)
            tau_est = ev.t - prev
            tol = 0.25 * tau_est + 1e-3 if loose else None
            d_to = dz[to[0]]
            if not first and 0 < d_to < math.inf and abs(tau_est - d_to) < 1e-7:
                # dwell expiry at the fixed elapsed time d_to
                try:
                    ph.scan(0.0, d_to - 10 * DT, acc, t_hi0, horizon)
                except Straddle as st:
                    return _graze(ctx, tr, i, ph, st, obs, from_rep, first, acc, sp, loose,
                                  t_prev, prev)
                gap = cell_sets(flow, point_sets(flow, np.array([d_to - 10 * DT, d_to]),
                                                 enc.c, ph.G))
                acc.lb = min(acc.lb, float(dist_lower(zetas, gap.pos_c, gap.pos_g,
                                                      gap.pos_err).min()))
                nxt = expire(flow, enc, d_to)
                ps = point_sets(flow, np.array([d_to]), enc.c, ph.G, order=2)
                pc, pg = ps.pos(flow.q)
                margin = 1e-6 + 1e-8 * float(ps.norm[0, 1])
                S = ph.signs(pc, pg, np.zeros(1), margin)
                ph.apply_known(S, np.array([d_to]))
                poss = rows.possible(tuple(int(x) for x in S[0]))
                known = ()
                if poss != frozenset({to}):
                    # one row still being crossed when the dwell ends: every start
                    # switches at the later of the two (:mod:`.dwellcross`)
                    dc = None
                    unc = np.flatnonzero(S[0] == 0)
                    if len(unc) == 1:
                        r_x = cross(flow, enc, guard_row(rows, int(unc[0])), d_to,
                                    0.25 * d_to)
                        if not isinstance(r_x, str):
                            dc = dwell_crossing(ph, int(unc[0]), r_x, to)
                    if dc is None:
                        why = (f"zone at the dwell expiry t = {ev.t:.4g} s not certified "
                               f"for the whole box")
                        return _fork(ctx, tr, i, nxt, S[0], None, mode, obs, from_rep, dz,
                                     d_to, d_to, margin, acc, why, sp)
                    acc.lb = min(acc.lb, dc.lb)
                    nxt, known = dc.enclosure, dc.known
            else:
                seg = next(s for s in tr.segments if s.t0 <= ev.t <= s.t1)
                xi_sw, v_sw = (a[0] for a in seg.state(np.array([ev.t])))
                k = _row_at(rows, xi_sw, v_sw)
                res = cross(flow, enc, guard_row(rows, k), tau_est, tol)
                plain = res if not isinstance(res, str) else None
                on = [e[1] for e in ph.given if e[0] == k and len(e) > 2 and e[2] == ON_ROW]
                if on and isinstance(res, str):
                    # every start sits on row k at elapsed 0: its return (the exit of a
                    # short visit) is a root of g's mean slope since then, transversal
                    # where g itself leaves the row slowly
                    ret = cross_return(flow, enc, guard_row(rows, k), tau_est, -on[0], tol)
                    if not isinstance(ret, str):
                        res = ret
                        ph.hold(k, on[0], ret.held)
                if isinstance(res, str):  # certify the roots start by start instead
                    alt = cross_band(flow, enc, guard_row(rows, k), tau_est, tol,
                                     known=ph.known_until(k))
                    res = alt if not isinstance(alt, str) else f"{res}; {alt}"
                elif res.enclosure.T[-1] > RT_BAND and not res.held:
                    # a shallow crossing: one window's slope interval leaves a wide
                    # root remainder, which the next event pays for (a short visit to
                    # r_m whose exit is predicted before its entry); start by start
                    # may be tighter (kept if its positions are smaller: its window is
                    # longer, so its other remainders are larger)
                    alt = cross_band(flow, enc, guard_row(rows, k), tau_est, tol,
                                     known=ph.known_until(k),
                                     max_eps=float(res.enclosure.T[-1]))
                    if not isinstance(alt, str) and _extent(alt.enclosure) < _extent(
                            res.enclosure):
                        res = alt
                if isinstance(res, str):
                    # a graze: the set may straddle the guard (some starts cross it,
                    # some not, and no crossing map exists at the tangency)
                    probe = Acc(acc.lb, acc.ub, acc.alive)
                    try:
                        ph.scan(0.0, tau_est + 0.5, probe, t_hi0, horizon)
                    except Straddle as st:
                        acc.lb, acc.ub, acc.alive = probe.lb, probe.ub, probe.alive
                        return _graze(ctx, tr, i, ph, st, obs, from_rep, first, acc, sp,
                                      loose, t_prev, prev)
                    raise Undecided(f"switch at t = {ev.t:.4g} s: {res}", enc) from None
                try:
                    ph.scan(0.0, res.tau_lo, acc, t_hi0, horizon)
                except Straddle as st:
                    return _graze(ctx, tr, i, ph, st, obs, from_rep, first, acc, sp, loose,
                                  t_prev, prev)
                cs = cell_sets(flow, point_sets(flow, np.array([res.tau_lo, res.tau_hi]),
                                                enc.c, ph.G))
                S = ph.signs(cs.pos_c, cs.pos_g, cs.pos_err, 1e-9)
                ph.apply_known(S, cs.b)
                S = S[0]
                acc.lb = min(acc.lb, float(dist_lower(zetas, cs.pos_c, cs.pos_g,
                                                      cs.pos_err).min()))
                # before: any state of the window; after: the zone is read 1e-9 s after
                # each start's own crossing (normal speed >= 0.05 m/s), i.e. at the new
                # enclosure's positions within 1e-6 m, the crossed row on its new side
                G1 = res.enclosure.generators()
                m_post = 1e-6
                if res.slow:
                    # a return may leave its row slowly: the simulator then reads the
                    # zone up to 1e-3 s later (``leaving_time``)
                    e1 = res.enclosure
                    m_post += 1e-3 * float(np.hypot(*e1.c[2:]) + np.hypot(*e1.X[2:]).sum()
                                           + np.hypot(*e1.rad[2:]))
                post = ph.signs(res.enclosure.c[None, :2], G1[None, :2], np.zeros(1),
                                m_post)
                # rows each start keeps, up to the latest reading (1e-3 s after a crossing)
                ph.apply_known(post, np.array([res.tau_hi + 1e-3]))
                post = post[0]
                pre = S.copy()
                pre[k], post[k] = -res.slope_sign, res.slope_sign
                p_pre = rows.possible(tuple(int(x) for x in pre))
                p_post = rows.possible(tuple(int(x) for x in post))
                want = frozenset({to})
                if ph.dmin(p_pre) <= res.tau_hi + DT:
                    raise Undecided(f"switch at t = {ev.t:.4g} s: zone before the crossing "
                                     f"could switch earlier", enc)
                nxt = res.enclosure
                known = ((k, res.slope_sign, ON_ROW),)
                if p_post != want or dz[to[0]] > res.tau_lo - DT:
                    # the dwell of the zone across may end inside the crossing window
                    dc = dwell_crossing(ph, k, res, to, m_post) if res is plain else None
                    if dc is None:
                        why = (f"switch at t = {ev.t:.4g} s: zone after the crossing or "
                               f"its dwell not the same for the whole box")
                        return _fork(ctx, tr, i, res.enclosure, post, (k, res.slope_sign),
                                     mode, obs, from_rep, dz, res.tau_lo, res.tau_hi, 1e-6,
                                     acc, why, sp)
                    acc.lb = min(acc.lb, dc.lb)
                    nxt, known = dc.enclosure, dc.known
            from_rep = mode == 4
            mode, obs = to
            first = False
            enc = nxt
            t_prev, dz0 = None, None
        return _tail(ctx, tr, enc, mode, obs, from_rep, first, known, acc, sp, loose,
                     t_prev, dz0)
    except Undecided as u:
        u.ub = acc.ub if math.isfinite(acc.ub) else None
        raise


def _tail(ctx: Ctx, tr: Run, enc: Enclosure, mode: int, obs: int, from_rep: bool,
          first: bool, known: tuple[Known, ...], acc: Acc, sp: Starts, loose: bool,
          t_prev: float | None, dz0: dict[int, float] | None = None) -> Outcome:
    """The last phase (after ``tr``'s last switch): until the mode-1 energy certifies
    the tail, or the horizon; a straddle on the way is split (:func:`_graze`)."""
    gains, geometry, horizon = ctx.sim.gains, ctx.sim.geometry, ctx.sim.horizon
    zetas, eta = ctx.zetas, ctx.eta
    obs_used = obs if mode != 1 else -1
    flow = ctx.flows[(mode, obs_used)]
    dz = dz0 if dz0 is not None else _dwell_table(mode, from_rep, first, ctx.sim.dwell,
                                                    ctx.sim.rules)
    ph = Phase(ctx.rows, flow, enc, mode, dz, zetas, eta, ctx.sim.tol_pos, known)
    t_hi0 = enc.t + enc.t_span
    t_lo0 = enc.t - enc.t_span
    a, chunk = 0.0, 1.0
    d_eta = np.hypot(*(zetas - eta).T) if len(zetas) else np.array([math.inf])
    while True:
        b = a + chunk
        try:
            ph.scan(a, b, acc, t_hi0, horizon)
        except Straddle as st:
            n_ev = len(tr.events)
            prev = t_prev if t_prev is not None else (tr.events[-1].t if n_ev else 0.0)
            return _graze(ctx, tr, n_ev, ph, st, obs, from_rep, first, acc, sp, loose,
                          t_prev, prev)
        if mode == 1:
            tau = np.linspace(a, b, 21)[1:]
            ps = point_sets(flow, tau, enc.c, ph.G, order=2)
            E = 0.5 * ps.norm[:, 1] ** 2 + 0.5 * gains.k_eta * ps.norm[:, 0] ** 2
            R_E = np.sqrt(2.0 * E / gains.k_eta) * (1 + REL) + 1e-9
            ok = np.all(d_eta[None, :] - R_E[:, None] > geometry.r_d + 1e-6, axis=1)
            if ok.any():
                i = int(np.argmax(ok))
                # steps up to tau[i] are checked (they lie in [a, b])
                acc.lb = min(acc.lb, float((d_eta - R_E[i]).min()))
                t_in = _all_in_target(flow, enc, tau[i], t_hi0, horizon, ctx.sim.tol_pos,
                                      ctx.sim.tol_vel)
                return Outcome(acc.lb, acc.ub, t_in, math.inf, 1, "" if t_in else
                                "target not certified within the horizon")
        if t_lo0 + b >= horizon:
            t_claim = max(0.0, min(horizon, t_lo0 + b))
            return Outcome(acc.lb, acc.ub, False, t_claim, 1,
                            "horizon reached before the target was certified")
        a = b
