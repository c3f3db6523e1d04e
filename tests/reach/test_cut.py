"""reach.cut: a fork branch's starts as a parallelotope of start parameters.

Independent references: scipy's HiGHS (:func:`scipy.optimize.linprog`) says whether the
box and half-space meet and how far each coordinate reaches in it; random points of the
polytope (rejection sampling) must be representable in the parallelotope; positions on
a row's side (sampled in the enclosure) must satisfy the constraint; and, end to end,
the wedge-line fork of Scenario 2 bounded with and without the cuts, against exact runs.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from mapof_hybrid.model import paper
from mapof_hybrid.reach import box_bound
from mapof_hybrid.reach import branch as bb
from mapof_hybrid.reach.cut import (
    Cut,
    circle_constraint,
    cut,
    half_space_parallelotope,
    line_constraint,
)
from mapof_hybrid.reach.events import Enclosure
from mapof_hybrid.sim import simulate_batch

P = (paper.GAINS, paper.GEOMETRY, paper.DWELL)


def _feasible(a, beta):
    n = len(a)
    r = linprog(np.zeros(n), A_ub=-a[None], b_ub=[-beta], bounds=[(-1, 1)] * n,
                method="highs")
    return r.status == 0


@settings(max_examples=80, deadline=None)
@given(st.integers(1, 4), st.integers(0, 2**31 - 1), st.floats(-1.3, 1.3))
def test_parallelotope_holds_the_polytope_and_is_empty_only_when_it_is(n, seed, frac):
    rng = np.random.default_rng(seed)
    a = rng.normal(size=n)
    if n > 1 and rng.random() < 0.3:
        a[rng.integers(n)] = 0.0
    beta = frac * float(np.abs(a).sum())
    got = half_space_parallelotope(a, beta)
    if got is None:
        assert not _feasible(a, beta)
        return
    w0, M = got
    # every point of {w in box, a.w >= beta} is w0 + M w' with |w'| <= 1
    W = rng.uniform(-1, 1, (4000, n))
    W = W[W @ a >= beta]
    if len(W):
        wp = np.linalg.lstsq(M, (W - w0).T, rcond=None)[0].T
        assert np.allclose(M @ wp.T + w0[:, None], W.T, atol=1e-9)
        assert np.all(np.abs(wp) <= 1 + 1e-9)
    # the parallelotope's extent in each coordinate is the polytope's (HiGHS)
    ext = np.abs(M).sum(1)
    for j in range(n):
        e = np.zeros(n)
        e[j] = 1.0
        lo = linprog(e, A_ub=-a[None], b_ub=[-beta], bounds=[(-1, 1)] * n, method="highs")
        if beta > -np.abs(a).sum():  # cuts something: the coordinate's range is exact
            assert w0[j] - ext[j] <= lo.fun + 1e-9


def test_a_constraint_that_cuts_nothing_leaves_the_set():
    w0, M = half_space_parallelotope(np.array([1.0, -2.0]), -3.0)
    assert np.array_equal(w0, np.zeros(2)) and np.array_equal(M, np.eye(2))


def _enclosure(rng, m=4):
    c = rng.normal(size=4) * np.array([5, 5, 2, 2])
    X = rng.normal(size=(4, m)) * 0.05
    rad = rng.uniform(0, 1e-3, 4)
    return Enclosure(c, X, rad, 1.0, rng.normal(size=m) * 1e-2, 1e-4)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**31 - 1), st.sampled_from(["line", "circle-out", "circle-in"]))
def test_positions_on_the_side_satisfy_the_constraint_and_stay_in_the_cut(seed, kind):
    rng = np.random.default_rng(seed)
    enc = _enclosure(rng)
    n_w, margin = 2, 1e-6
    Z = rng.uniform(-1, 1, (3000, enc.m))
    E = rng.uniform(-1, 1, (3000, 4)) * enc.rad
    X = enc.c + Z @ enc.X.T + E  # states of the enclosure
    p = X[:, :2] + rng.uniform(-margin, margin, (3000, 2)) / np.sqrt(2)
    if kind == "line":
        nrm = rng.normal(size=2)
        k = float(nrm @ enc.c[:2]) + rng.normal() * 0.02
        g = p @ nrm - k
        sgn = 1 if rng.random() < 0.5 else -1
        side = sgn * g > 0
        a, beta = line_constraint(enc, n_w, nrm, k, sgn, margin)
    else:
        cen = enc.c[:2] + rng.normal(size=2) * 3.0
        r = float(np.hypot(*(enc.c[:2] - cen))) + rng.normal() * 0.02
        sgn = 1 if kind == "circle-out" else -1
        side = sgn * (np.hypot(*(p - cen).T) - r) > 0
        a, beta = circle_constraint(enc, n_w, cen, r, sgn, margin)
    assert np.all(Z[side, :n_w] @ a >= beta - 1e-12)
    got = cut(enc, n_w, a, beta)
    if got is None:
        assert not side.any()
        return
    assert isinstance(got, Cut)
    new = got.enclosure
    # each such state is the new enclosure's form at w = (M^-1 (w - w0), rest)
    for z, e, x in list(zip(Z[side], E[side], X[side], strict=True))[:200]:
        wp = np.linalg.lstsq(got.M, z[:n_w] - got.w0, rcond=None)[0]
        assert np.all(np.abs(wp) <= 1 + 1e-7)
        zz = np.concatenate([wp, z[n_w:]])
        assert np.all(np.abs(new.c + new.X @ zz - (x - e)) <= new.rad - enc.rad + 1e-9)


def _sampled_min(lo, hi, rules, n, seed):
    rng = np.random.default_rng(seed)
    P0 = np.asarray(lo) + (np.asarray(hi) - np.asarray(lo)) * rng.random((n, 4))
    scs = [paper.SCENARIO_2.with_start((float(p[0]), float(p[1]))) for p in P0]
    rs = simulate_batch(scs, *P, rules=rules)
    return min(min(r.clearance) for r in rs), {tuple(int(e.to_mode) for e in r.events)
                                               for r in rs}


@pytest.mark.parametrize("rules", ["corollary", "prompt", "theorem"])
def test_cut_branches_bound_a_fork_tighter_and_soundly(rules, monkeypatch):
    """Scenario 2 at rest around (-5, 5.14): the wedge line of obstacle 0 at the r_d entry
    parts two sequences inside a 10 cm box. With each branch cut to its own starts the
    bound is closer to the sampled minimum than with both on the whole enclosure, and
    never above it."""
    lo, hi = (-5.05, 5.09, 0, 0), (-4.95, 5.19, 0, 0)
    smin, seqs = _sampled_min(lo, hi, rules, 200, 4)
    assert len(seqs) == 2
    b = box_bound(paper.SCENARIO_2, *P, lo, hi, rules=rules)
    assert b.branches == 2 and b.reaches_target
    # no cuts: each branch on the whole enclosure (the parameters left as they are)
    monkeypatch.setattr(bb, "cut", lambda enc, n_w, a, beta: Cut(enc, np.zeros(n_w),
                                                                  np.eye(n_w)))
    b0 = box_bound(paper.SCENARIO_2, *P, lo, hi, rules=rules)
    assert b0.branches == 2
    assert b0.clearance_lower_bound < b.clearance_lower_bound <= smin
    assert b.clearance_upper_bound >= smin


@pytest.mark.parametrize("rules", ["corollary", "prompt", "theorem"])
def test_starts_on_the_fork_line_keep_the_cut_bound(rules, fork_y):
    """The attack where the cuts are weakest: starts within 1e-7 m of the fork line (found
    by bisection at five x across the box, both sides), where the two sequences meet and
    each branch's cut leaves only its remainder. None may pass closer than the bound."""
    lo, hi = (-5.05, 5.09, 0, 0), (-4.95, 5.19, 0, 0)
    b = box_bound(paper.SCENARIO_2, *P, lo, hi, rules=rules)
    assert b.clearance_lower_bound is not None and b.branches == 2
    starts = []
    for x in np.linspace(lo[0], hi[0], 5):
        y = fork_y(paper.SCENARIO_2, x, np.arange(5.09, 5.2, 0.01), rules)
        starts += [(x, y - 1e-7), (x, y + 1e-7)]
    rs = simulate_batch([paper.SCENARIO_2.with_start(s) for s in starts], *P, rules=rules)
    assert len({tuple(int(e.to_mode) for e in r.events) for r in rs}) == 2
    cl = [min(r.clearance) for r in rs]
    assert min(cl) >= b.clearance_lower_bound
    assert max(cl) <= b.clearance_upper_bound
