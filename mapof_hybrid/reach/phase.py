"""The checks of one phase of a box's run: a mode, its dwell table, the enclosure at its start.

Within a phase (mode ``p``, clock started at the phase start) the states at any fixed
elapsed time are an exact affine image of the enclosure; over a grid of elapsed times
the positions are enclosed step by step (:func:`mapof_hybrid.reach.affine.cell_sets`).
:class:`Phase` certifies the sign of every zone-boundary row on each step
(:mod:`mapof_hybrid.reach.zonetable`; a row without a certified sign counts both ways),
that no zone the step may be in allows a switch before the phase's own (the dwells of
Eq. (11) under the rules), and accumulates the clearance bounds
(:class:`Acc`). Rows whose sign every start has at the phase start (the guard just
crossed, the rows a fork cut the set by) keep it while their slope does; the row just
crossed also while its second derivative, or ``g'' + k_d g'`` (:mod:`.noreturn`), has
the new side's sign.

Units: m, s.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (10), (11), (16)-(19).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..sim.flow import ModeFlow
from .affine import ABS, REL, CellSets, cell_sets, dist_lower, dist_upper, line_range, point_sets
from .events import Enclosure, GuardRow, curvature_range
from .noreturn import damped_range
from .zonetable import ALL, Rows

__all__ = ["Acc", "DT", "Known", "ON_ROW", "Phase", "Straddle", "Undecided", "guard_row"]

Array = NDArray[np.float64]

#: Coarse step of the time grid within a phase, s; failing steps are refined.
H0 = 0.02
#: Refinement levels (each splits a step in 4).
LEVELS = 3
#: Time margin on dwell comparisons, s (the supervisor's own tolerance is 1e-12 t).
DT = 1e-9
#: A row whose sign every start of a set has: ``(row, sign)`` while its slope keeps
#: the sign, ``(row, sign, until)`` also up to elapsed ``until`` (a branch's definition;
#: ``until =`` :data:`ON_ROW`: every start sits on the row at elapsed 0, having crossed
#: it to the side ``sign``).
Known = tuple[int, int] | tuple[int, int, float]
#: ``until`` of a row just crossed (:data:`Known`).
ON_ROW = -1.0


def guard_row(rows: Rows, k: int) -> GuardRow:
    """Row ``k`` of the zone boundaries as a :class:`~.events.GuardRow`."""
    if rows.is_line[k]:
        return GuardRow(False, rows.n[k], float(rows.k[k]), np.zeros(2), 0.0)
    return GuardRow(True, np.zeros(2), 0.0, rows.c[k], float(rows.r[k]))


class Undecided(Exception):
    def __init__(self, reason: str, enc: Enclosure | None = None,
                 score: Array | None = None) -> None:
        super().__init__(reason)
        self.reason, self.enc = reason, enc
        self.ub: float | None = None
        #: per box coordinate of the set's width: how much it moves the rows that were
        #: not certified (:func:`.branch.straddle_score`); None: not known
        self.score = score


class Straddle(Undecided):
    """A phase's zone not certified on the step ``[tau, tau2]`` of elapsed time (the
    first such step of a scan; :mod:`.graze` may still split the set there)."""

    def __init__(self, reason: str, enc: Enclosure, tau: float, tau2: float) -> None:
        super().__init__(reason, enc)
        self.tau, self.tau2 = tau, tau2


@dataclass
class Acc:
    """Bounds accumulated along the run."""

    lb: float = math.inf
    ub: float = math.inf
    alive: bool = True  # no start can have reached the target yet


class Phase:
    """Checks of one phase: mode, dwell table, enclosure at its start."""

    def __init__(self, rows: Rows, flow: ModeFlow, enc: Enclosure, mode: int,
                 dz: dict[int, float], zetas: Array, eta: Array, tol_pos: float,
                 known: tuple[Known, ...] = ()) -> None:
        self.rows, self.flow, self.enc, self.mode, self.dz = rows, flow, enc, mode, dz
        self.G = enc.generators()
        # rows whose sign every start of the set has at elapsed 0: the guard just crossed
        # (every start sits on it and leaves it to the side ``sign``) and the rows a fork
        # cut the set by (every start of the branch is on the side ``sign``); the sign
        # holds while the row's slope keeps it (up to ``tau_g``), and, for a branch
        # defined by the row (the starts that do not cross it, :mod:`.graze`), up to
        # the ``until`` it gives
        self.known = tuple(
            (e[0], e[1], max(self._leave_time(e[0], e[1], len(e) > 2 and e[2] == ON_ROW),
                             e[2] if len(e) > 2 else 0.0))
            for e in known)
        self.given = known
        self.zetas, self.eta, self.tol_pos = zetas, eta, tol_pos
        self._dmin: dict[frozenset[tuple[int, int]], float] = {}

    def hold(self, k: int, sign: int, until: float) -> None:
        """Row ``k`` keeps ``sign`` for every start up to elapsed ``until`` (proved by the
        caller, e.g. a return crossing's window)."""
        self.known = (*self.known, (k, sign, until))

    def apply_known(self, S: NDArray[np.int8], b: Array) -> None:
        """Set the known rows' signs in ``S`` (N, K) on the steps ending by ``b`` (N,)."""
        for k, sgn, tau_g in self.known:
            S[(b <= tau_g) & (S[:, k] == 0), k] = sgn

    def dmin(self, poss: frozenset[tuple[int, int]]) -> float:
        """Smallest dwell among the zones ``poss`` allows other than the mode (inf: none)."""
        if poss not in self._dmin:
            zs = {1, 2, 3, 4} if poss == ALL else {z for z, _ in poss}
            self._dmin[poss] = min((self.dz[z] for z in zs if z != self.mode),
                                   default=math.inf)
        return self._dmin[poss]

    def signs(self, cen: Array, gen: Array, err: Array, margin: float = 0.0) -> NDArray[np.int8]:
        """Certified signs ``(N, K)`` of every row over the sets (0: not certified)."""
        R = self.rows
        S = np.zeros((len(cen), len(R.k)), dtype=np.int8)
        L, C = np.flatnonzero(R.is_line), np.flatnonzero(~R.is_line)
        if len(L):
            lo, hi = line_range(R.n[L], R.k[L], cen, gen, err + margin)
            S[:, L] = np.where(lo > 0, 1, np.where(hi < 0, -1, 0))
        if len(C):
            # the triangle inequality decides most circles (far from the set); the
            # separating-direction bounds only run on the sets near one
            r = R.r[C]
            e = err + margin
            dw = np.hypot(cen[:, None, 0] - R.c[C][None, :, 0],
                          cen[:, None, 1] - R.c[C][None, :, 1])
            ext = (np.hypot(gen[:, 0], gen[:, 1]).sum(-1) + e)[:, None]
            slack = REL * (dw + ext) + ABS
            sc = np.where(dw - ext - slack > r, 1, np.where(dw + ext + slack < r, -1, 0))
            near = np.flatnonzero((sc == 0).any(axis=1))
            if len(near):
                dl = dist_lower(R.c[C], cen[near], gen[near], e[near])
                du = dist_upper(R.c[C], cen[near], gen[near], e[near])
                sc[near] = np.where(dl > r, 1, np.where(du < r, -1, 0))
            S[:, C] = sc
        return S

    def _slopes(self, k: int, cs: CellSets) -> tuple[Array, Array]:
        """Range of ``d g_k / dt`` over each step (interval arithmetic)."""
        R = self.rows
        vr = np.abs(cs.vel_g).sum(-1) + cs.vel_err[:, None]
        if R.is_line[k]:
            lo, hi = line_range(R.n[k][None], np.zeros(1), cs.vel_c, cs.vel_g, cs.vel_err)
            return lo[:, 0], hi[:, 0]
        pr = np.abs(cs.pos_g).sum(-1) + cs.pos_err[:, None]
        w = cs.pos_c - R.c[k]
        cands = np.stack([(w - pr) * (cs.vel_c - vr), (w - pr) * (cs.vel_c + vr),
                          (w + pr) * (cs.vel_c - vr), (w + pr) * (cs.vel_c + vr)])
        lo, hi = 2.0 * cands.min(0).sum(-1), 2.0 * cands.max(0).sum(-1)
        return lo - REL * np.abs(lo) - 1e-12, hi + REL * np.abs(hi) + 1e-12

    def known_until(self, k: int) -> float:
        """Elapsed time up to which row ``k``'s sign is known (0: not known)."""
        return max((t for r, _, t in self.known if r == k), default=0.0)

    def _leave_time(self, k: int, sign: int, on_row: bool = False) -> float:
        """Elapsed time up to which row ``k`` provably keeps ``sign`` on the set: while
        its slope has the sign on every step; for a row just crossed (``on_row``: every
        start on it at elapsed 0, its slope there of the sign or 0), also while the
        second derivative has the sign (``sign g`` starts at 0, non-decreasing, then
        strictly convex: positive after 0), or while ``g'' + k_d g'`` has it
        (:mod:`.noreturn`: the slope then keeps the sign)."""
        # fine steps first: a short visit to r_m turns back within milliseconds
        tau = np.concatenate([np.linspace(0.0, 0.01, 21), np.linspace(0.0125, 0.2, 16),
                              np.linspace(0.25, 1.0, 16)])
        cs = cell_sets(self.flow, point_sets(self.flow, tau, self.enc.c, self.G))
        lo, hi = self._slopes(k, cs)
        good = lo > 0 if sign > 0 else hi < 0
        n_ok = len(good) if good.all() else int(np.argmin(good))
        if on_row:
            row = guard_row(self.rows, k)
            for lo2, hi2 in (curvature_range(row, cs), damped_range(row, self.flow, cs)):
                good2 = lo2 > 0 if sign > 0 else hi2 < 0
                n_ok = max(n_ok, len(good2) if good2.all() else int(np.argmin(good2)))
        return float(tau[n_ok])

    def _fails(self, tau: Array) -> tuple[NDArray[np.bool_], Array, NDArray[np.bool_]]:
        """Per step of ``tau``: premature switch possible; clearance lb; target-reachable."""
        ps = point_sets(self.flow, tau, self.enc.c, self.G)
        cs = cell_sets(self.flow, ps)
        S = self.signs(cs.pos_c, cs.pos_g, cs.pos_err)
        self.apply_known(S, cs.b)
        bits = (S.astype(np.int64) + 1) @ (3 ** np.arange(S.shape[1], dtype=np.int64) % (2**62))
        uniq, first, inv = np.unique(bits, return_index=True, return_inverse=True)
        dm = np.array([self.dmin(self.rows.possible(tuple(int(x) for x in S[i])))
                       for i in first])[inv.ravel()]
        fail = np.asarray(dm <= cs.b + DT, dtype=bool)
        lb = dist_lower(self.zetas, cs.pos_c, cs.pos_g, cs.pos_err, min_only=True).min(axis=1)
        near_t = np.asarray(dist_lower(self.eta[None], cs.pos_c, cs.pos_g,
                                       cs.pos_err)[:, 0] <= self.tol_pos, dtype=bool)
        return fail, lb, near_t

    def scan(self, a: float, b: float, acc: Acc, t_hi0: float, horizon: float) -> None:
        """Check ``[a, b]`` of elapsed time; update the bounds; raise if undecided."""
        if b <= a:
            return
        n = max(1, math.ceil((b - a) / H0))
        tau = np.linspace(a, b, n + 1)
        fail, lb, near_t = self._fails(tau)
        for _ in range(LEVELS):
            if not fail.any():
                break
            idx = np.flatnonzero(fail)
            sub = (tau[idx, None] + (tau[idx + 1] - tau[idx])[:, None] * np.linspace(0, 1, 5))
            f2, lb2, nt2 = self._fails(sub.ravel())
            keep = np.ones(len(f2), dtype=bool)
            keep[4::5] = False  # steps that join two refined steps
            f2, lb2, nt2 = f2[keep].reshape(-1, 4), lb2[keep].reshape(-1, 4), nt2[keep].reshape(
                -1, 4)
            lb[idx] = np.maximum(lb[idx], lb2.min(1))
            near_t[idx] = near_t[idx] & nt2.any(1)
            if not f2.any():
                fail[idx] = False
                break
            # keep refining the failing sub-steps only
            new_tau = [tau[0]]
            new_fail, new_lb, new_nt = [], [], []
            j = 0
            for i in range(len(fail)):
                if j < len(idx) and idx[j] == i:
                    new_tau.extend(sub[j, 1:].tolist())
                    new_fail.extend(f2[j].tolist())
                    new_lb.extend(lb2[j].tolist())
                    new_nt.extend(nt2[j].tolist())
                    j += 1
                else:
                    new_tau.append(tau[i + 1])
                    new_fail.append(bool(fail[i]))
                    new_lb.append(float(lb[i]))
                    new_nt.append(bool(near_t[i]))
            tau, fail = np.array(new_tau), np.array(new_fail)
            lb, near_t = np.array(new_lb), np.array(new_nt)
        acc.lb = min(acc.lb, float(lb.min()))
        # upper bound: at grid times, while every start is still running
        ps = point_sets(self.flow, tau, self.enc.c, self.G, order=1)
        pc, pg = ps.pos(self.flow.q)
        ub = dist_upper(self.zetas, pc, pg, np.zeros(len(tau))).min(axis=1)
        # only up to the first step that may hold a switch: later sets are not the runs
        last = int(np.argmax(fail)) if fail.any() else len(tau) - 1
        for i in range(last + 1):
            if i > 0 and near_t[i - 1]:
                acc.alive = False
            if not acc.alive or t_hi0 + tau[i] > horizon:
                break
            acc.ub = min(acc.ub, float(ub[i]))
        if fail.any():
            i = int(np.argmax(fail))
            raise Straddle(f"mode {self.mode}: zone not certified on elapsed "
                           f"[{tau[i]:.4g}, {tau[i + 1]:.4g}] s", self.enc, float(tau[i]),
                           float(tau[i + 1]))
