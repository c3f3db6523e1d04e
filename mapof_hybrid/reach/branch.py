"""What a branch of a box shares and owns: the loop, its starts, the run proposing it.

:func:`mapof_hybrid.reach.box_bound` follows a box's switching sequence and, at a fork
or a window switch, each branch's own (:mod:`.boxbound`, :mod:`.graze`). A branch is
its set of starts (:class:`Starts`: box offsets re-parameterised by the cuts so far,
:mod:`.cut`), the run proposing its sequence (:func:`witness`, :mod:`.proposal`) and the
bounds it returns (:class:`Outcome`); every branch of one box shares :class:`Ctx`.

Units: m, s.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (10)-(13).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..sim.flow import ModeFlow
from .affine import cell_sets, point_sets
from .cut import Cut, circle_constraint, cut, line_constraint
from .events import Enclosure
from .phase import Phase
from .proposal import Run, Sim, continued, sampled
from .zonetable import Rows

__all__ = ["Ctx", "Outcome", "Starts", "across", "cut_by", "own_starts", "straddle_score",
           "witness"]

Array = NDArray[np.float64]


@dataclass
class Ctx:
    """What every branch of one box shares: the closed loop (``sim``) and its scene."""

    sim: Sim
    rows: Rows
    flows: dict[tuple[int, int], ModeFlow]
    zetas: Array
    eta: Array
    lo: Array
    hi: Array
    cols: list[int]  # the start coordinates the box is wide in (its first factors)
    budget: list[int]  # branches still allowed (a shared counter)

    @property
    def n_w(self) -> int:
        return len(self.cols)


@dataclass(frozen=True)
class Outcome:
    """What a branch returns: clearance bounds (m), target reached by every start,
    the time covered (s), sequences followed, the reason a claim is limited."""

    lb: float
    ub: float  # inf: none
    reaches: bool
    t_claim: float
    branches: int
    reason: str


@dataclass(frozen=True)
class Starts:
    """The starts a branch follows: box offsets ``u = u0 + M w``, ``w in [-1, 1]^n``
    (the enclosure's first ``n`` factors; a fork's cuts re-parameterise them)."""

    u0: Array
    M: Array

    def then(self, c: Cut) -> Starts:
        return Starts(self.u0 + self.M @ c.w0, self.M @ c.M)


def witness(ctx: Ctx, tr: Run, i: int, to: tuple[int, int] | None, sp: Starts,
             sub: Enclosure, mode: int, grow: bool = True,
             not_before: float = -np.inf) -> Run | None:
    """A run proposing the branch of switch ``i`` to ``to`` (``None``: the branch that
    keeps ``mode``), :mod:`.proposal`: batch-kernel runs of the branch's own starts (the
    centre and corners of its parameter set, seeded random ones), the run continued from
    the branch enclosure's centre at the switch (``sub``), then runs of the box's
    corners, edge midpoints and random starts, then of boxes 2, 4 and 8 times as wide
    around its centre (``grow``). None if none takes the branch. A branch keeping the
    mode is not proposed by a run that switches before ``not_before`` s."""
    from itertools import product

    sim = ctx.sim
    mid, half = 0.5 * (ctx.lo + ctx.hi), 0.5 * (ctx.hi - ctx.lo)
    seed = i * 7919 + (0 if to is None else 17 * to[0] + to[1])
    rng = np.random.default_rng(seed)
    # the branch's own starts draw from their own stream (the box's draws stay as before)
    own = own_starts(ctx, sp, np.random.default_rng([seed, 1]))
    got: Run | None = sampled(sim, tr, i, to, [own], not_before)
    if got is None:
        got = continued(sim, tr, i, sub.c, sub.t, mode, to)
        if (got is not None and to is None and i < len(got.events)
                and got.events[i].t < not_before):
            got = None
    if got is not None or not grow:
        return got
    tries: list[list[Array]] = []
    for f in (1.0, 2.0, 4.0, 8.0):
        lo, hi = mid - f * half, mid + f * half
        sides = [sorted({float(a), float(b), float(0.5 * (a + b))})
                 for a, b in zip(lo, hi, strict=True)]
        tries.append([np.array(p) for p in product(*sides)] + list(
            lo + (hi - lo) * rng.random((32, 4))))
    return sampled(sim, tr, i, to, tries, not_before)


def own_starts(ctx: Ctx, sp: Starts, rng: np.random.Generator) -> list[Array]:
    """Starts ``(x, y, vx, vy)`` of a branch's parameter set: its centre, its corners
    pulled in to 0.9 and 24 draws of ``rng`` (box offsets ``u = u0 + M w``)."""
    from itertools import product

    mid, half, n = 0.5 * (ctx.lo + ctx.hi), 0.5 * (ctx.hi - ctx.lo), ctx.n_w
    W = np.vstack([np.zeros(n), 0.9 * np.array(list(product((-1.0, 1.0), repeat=n))),
                   rng.uniform(-1.0, 1.0, (24, n))])
    out = []
    for w in W:
        p = mid.copy()
        p[ctx.cols] += half[ctx.cols] * (sp.u0 + sp.M @ w)
        out.append(p)
    return out


def cut_by(ctx: Ctx, enc: Enclosure, sp: Starts, rows_: list[int],
            signs: tuple[int, ...] | list[int], margin: float
            ) -> tuple[Enclosure, Starts] | None:
    """``enc`` cut to the starts on the side ``signs`` of each row (:mod:`.cut`);
    ``None`` if no start is."""
    R = ctx.rows
    sub = enc
    for r, sgn in zip(rows_, signs, strict=True):
        if R.is_line[r]:
            a, beta = line_constraint(sub, ctx.n_w, R.n[r], float(R.k[r]), sgn, margin)
        else:
            a, beta = circle_constraint(sub, ctx.n_w, R.c[r], float(R.r[r]), sgn, margin)
        ct = cut(sub, ctx.n_w, a, beta)
        if ct is None:
            return None
        sub, sp = ct.enclosure, sp.then(ct)
    return sub, sp


def across(rows: Rows, k: int, side: int, x: Array, eps: float = 1e-4) -> Array:
    """State ``x`` with its position moved to ``eps`` m on the side ``side`` of row ``k``."""
    y = np.asarray(x, dtype=float).copy()
    p = y[:2]
    if rows.is_line[k]:
        n = rows.n[k]
        y[:2] = p - (float(n @ p) - float(rows.k[k]) - side * eps) * n / float(n @ n)
    else:
        d = p - rows.c[k]
        y[:2] = rows.c[k] + (float(rows.r[k]) + side * eps) * d / max(float(np.hypot(*d)),
                                                                       1e-300)
    return y


def straddle_score(ctx: Ctx, ph: Phase, tau: float, tau2: float, sp: Starts) -> Array | None:
    """Which box coordinate moves the rows ``ph``'s set straddles on the step
    ``[tau, tau2]`` of elapsed time: per column of ``ctx.cols``, ``|dg_k/du_i|`` (m)
    summed over the uncertain rows ``k`` (``g_k`` a line's offset or a circle's
    distance, linearised at the set's centre; ``u`` the box offsets, through the
    branch's cuts ``sp``). Halving the box across the coordinate with the largest score
    separates the starts on either side of a row; halving along a row leaves both
    halves straddling it. None if no row is uncertain there, or if the rest of the
    set's spread across the rows (the factors of earlier switches, the remainder, the
    step's length) is larger than the largest score: halving the box then does not
    narrow the straddle much, whichever coordinate it halves."""
    n = ctx.n_w
    if n == 0:
        return None
    cs = cell_sets(ph.flow, point_sets(ph.flow, np.array([tau, max(tau2, tau + 1e-9)]),
                                       ph.enc.c, ph.G))
    S = ph.signs(cs.pos_c, cs.pos_g, cs.pos_err)
    ph.apply_known(S, cs.b)
    R = ctx.rows
    # d(position)/d(box offset u): the set's first n factors are w, u = u0 + M w
    P = cs.pos_g[0][:, :n] @ np.linalg.pinv(sp.M)
    rest_g = cs.pos_g[0][:, n:]
    score, rest = np.zeros(n), 0.0
    for k in np.flatnonzero(S[0] == 0):
        if R.is_line[k]:
            grad = R.n[k] / float(np.hypot(*R.n[k]))
        else:
            d = cs.pos_c[0] - R.c[k]
            nd = float(np.hypot(*d))
            if nd == 0.0:
                continue
            grad = d / nd
        score += np.abs(grad @ P)
        rest += float(np.abs(grad @ rest_g).sum() + cs.pos_err[0])
    return score if score.any() and score.max() >= rest else None
