"""Robust semantics of STL on an exact run, in dense time, exact where the signals allow.

The robustness ``rho(phi, t)`` (Donze and Maler 2010) of a formula on the signals of an
exact run (:class:`~mapof_hybrid.spec.signals.RunSignals`), with the finite-trace
convention: a temporal window is clipped to ``[0, t_end]``; an empty window makes ``G``
vacuously true (``+inf``) and ``F`` / ``U`` false (``-inf``). Atoms ``s >= c`` have
robustness ``s - c`` (``<=``: ``c - s``; strict and non-strict alike); discrete
propositions (mode, zone, ...) and ``true`` / ``false`` have ``+inf`` / ``-inf``;
``not`` negates, ``and`` / ``or`` are min / max, ``a -> b`` is ``max(-a, b)``.

What is exact (the *exact fragment*)
-----------------------------------
``rho(phi, 0)`` is computed without sampling when every temporal operator's operands
are state formulas (no temporal operator below it), i.e. boolean combinations of
``G[a,b] psi``, ``F[a,b] psi`` and ``psi_1 U[a,b] psi_2`` with temporal-free ``psi``:

* the window is cut at the cells of :attr:`RunSignals.breaks` (segments, switches,
  zone changes); on a cell the propositions are constant, so ``psi`` reduces to a
  min/max tree of affine atoms ``+-(s - c)``;
* ``inf`` over a cell of a *min* of atoms is the min of the atoms' infima, of
  ``max(k, atom)`` it is ``max(k, inf atom)``; each atom's infimum is the signal's
  exact extremum (:meth:`RunSignals.extremum`: certified bracketing on the closed-form
  arc); ``sup`` alike;
* ``inf`` of a max of several varying atoms (``G (a -> b)`` with two real atoms; dually
  ``sup`` of a min) by branch and bound: bisection with the certified lower bound "max
  of the atoms' exact infima on the piece" against the values at sample points, until
  the gap is below :data:`BB_TOL` (1e-9 in the robustness's unit); the lower bound is
  returned, so it is never above the exact infimum (if :data:`BB_MAX_SPLITS` is reached
  first, the result says so);
* ``psi_1 U psi_2``: the running infimum of ``psi_1`` is constant on a cell where
  ``psi_1`` reduces to a constant, and non-increasing, so its supremum over a cell where
  ``psi_2`` is constant is at the cell's left end: both cases are exact.

Approximated (and said so in :attr:`Robustness.approximations`): the supremum of
``dist_obstacle`` over several obstacles (samples every 1 ms), ``U`` where both operands
are non-constant on one cell, and any temporal operator nested under another (its inner
robustness is evaluated at the cell ends and every :data:`NESTED_STEP`). An
approximation samples: an approximated ``inf`` is never below the exact one.

References
----------
Donze and Maler, "Robust satisfaction of temporal logic over real-valued signals",
FORMATS 2010; Fainekos and Pappas, "Robustness of temporal logic specifications for
continuous-time signals", TCS 2009.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..sim.trajectory import HybridTrajectory
from .formula import (
    Always,
    And,
    Atom,
    Const,
    Eventually,
    Formula,
    Implies,
    Not,
    Or,
    Prop,
    Until,
    is_state_formula,
    parse,
)
from .signals import RunSignals

__all__ = ["BB_TOL", "NESTED_STEP", "Robustness", "robustness"]

#: Sampling step of the approximated cases (nested temporal operators, max-of-atoms), s.
NESTED_STEP = 0.01
#: Samples per cell, at least, in the approximated cases.
_MIN_SAMPLES = 64
#: Gap of the branch and bound for an inf of a max of atoms (a sup of a min), in the
#: robustness's unit; the returned bound is within it of the exact value.
BB_TOL = 1e-9
#: Bisections before the branch and bound gives up (and says so).
BB_MAX_SPLITS = 4000

INF = math.inf


@dataclass(frozen=True)
class Robustness:
    """The robustness of a formula on one run at time ``t``.

    Attributes
    ----------
    value : float
        ``rho(phi, t)`` in the unit of the atoms (m, m/s, s); ``+-inf`` when the verdict
        rests on propositions only. Negative: the run violates the formula.
    exact : bool
        True if no step was approximated (the exact fragment, module docstring).
    approximations : tuple of str
        What was approximated, and how.
    formula : str
    """

    value: float
    exact: bool
    approximations: tuple[str, ...]
    formula: str

    @property
    def satisfied(self) -> bool:
        return self.value >= 0.0

    def as_dict(self) -> dict[str, Any]:
        v = self.value
        return {"formula": self.formula, "robustness": v if math.isfinite(v) else str(v),
                "exact": self.exact, "approximations": list(self.approximations)}


# reduced state formulas on one cell: ("c", v) | ("a", a, b, signal, index) | ("min"|"max", [..])
_Tree = tuple[Any, ...]


def _fold(op: str, kids: list[_Tree]) -> _Tree:
    consts = [k[1] for k in kids if k[0] == "c"]
    rest = [k for k in kids if k[0] != "c"]
    if consts:
        k = min(consts) if op == "min" else max(consts)
        if (op == "min" and k == -INF) or (op == "max" and k == INF):
            return ("c", k)
        if not ((op == "min" and k == INF) or (op == "max" and k == -INF)):
            rest.append(("c", k))
    if not rest:
        return ("c", INF if op == "min" else -INF)
    return rest[0] if len(rest) == 1 else (op, rest)


class _Eval:
    def __init__(self, sig: RunSignals) -> None:
        self.sig = sig
        self.notes: list[str] = []

    def note(self, text: str) -> None:
        if text not in self.notes:
            self.notes.append(text)

    # -- state formulas on a cell -------------------------------------------------
    def reduce(self, f: Formula, t_rep: float, neg: bool = False) -> _Tree:
        if isinstance(f, Atom):
            a = 1.0 if f.op in (">", ">=") else -1.0
            b = -a * f.value
            return ("a", -a, -b, f.signal, f.index) if neg else ("a", a, b, f.signal, f.index)
        if isinstance(f, Prop):
            ok = f.holds(self.sig.discrete(f.signal, t_rep))
            return ("c", INF if ok != neg else -INF)
        if isinstance(f, Const):
            return ("c", INF if f.value != neg else -INF)
        if isinstance(f, Not):
            return self.reduce(f.arg, t_rep, not neg)
        if isinstance(f, Implies):
            return self.reduce(Or((Not(f.lhs), f.rhs)), t_rep, neg)
        if isinstance(f, And | Or):
            op = "min" if isinstance(f, And) != neg else "max"
            return _fold(op, [self.reduce(a, t_rep, neg) for a in f.args])
        raise ParameterError(f"not a state formula: {f}")

    def point(self, tree: _Tree, t: float) -> float:
        if tree[0] == "c":
            return float(tree[1])
        if tree[0] == "a":
            _, a, b, name, idx = tree
            return float(a * self.sig.value(name, idx, t) + b)
        vals = [self.point(k, t) for k in tree[1]]
        return min(vals) if tree[0] == "min" else max(vals)

    def ext(self, tree: _Tree, lo: float, hi: float, maximum: bool) -> float:
        """``inf`` (``sup``) of a reduced tree over ``[lo, hi]`` inside one cell."""
        if tree[0] == "c":
            return float(tree[1])
        if tree[0] == "a":
            _, a, b, name, idx = tree
            v, exact = self.sig.extremum(name, idx, lo, hi, maximum == (a > 0))
            if not exact:
                self.note(f"sup of {name} over several obstacles: dense samples every "
                          "1 ms (a lower bound of the sup)")
            return float(a * v + b)
        op, kids = tree
        if (op == "min") != maximum:  # inf of a min, sup of a max: exact
            vals = [self.ext(k, lo, hi, maximum) for k in kids]
            return min(vals) if op == "min" else max(vals)
        var = [k for k in kids if k[0] != "c"]
        if len(var) == 1:  # inf max(k, f) = max(k, inf f)
            rest = [float(k[1]) for k in kids if k[0] == "c"]
            v = self.ext(var[0], lo, hi, maximum)
            return max([v] + rest) if op == "max" else min([v] + rest)
        return self.branch_and_bound(tree, lo, hi, maximum)

    def bound(self, tree: _Tree, lo: float, hi: float, maximum: bool) -> float:
        """A certified lower bound of ``inf`` (upper bound of ``sup``) over ``[lo, hi]``:
        exact for atoms, ``min``/``max`` of the children's bounds for the nodes."""
        if tree[0] in ("c", "a"):
            return self.ext(tree, lo, hi, maximum)
        vals = [self.bound(k, lo, hi, maximum) for k in tree[1]]
        return min(vals) if tree[0] == "min" else max(vals)

    def branch_and_bound(self, tree: _Tree, lo: float, hi: float, maximum: bool) -> float:
        """``inf`` of a max of atoms (``sup`` of a min) to :data:`BB_TOL`, certified.

        Bisection: each piece has the lower bound :meth:`bound` (the max of the atoms'
        exact infima on the piece) and the upper bound of its values at its ends and
        middle; pieces whose lower bound is not below the best value found less
        :data:`BB_TOL` are dropped. The lower bound of the remaining pieces is returned,
        so the exact infimum lies in ``[returned, returned + BB_TOL]``.
        """
        import heapq

        s = -1.0 if maximum else 1.0  # work on inf of s * tree

        def val(t: float) -> float:
            return s * self.point(tree, t)

        def low(a: float, b: float) -> float:
            return s * self.bound(tree, a, b, maximum)

        best = min(val(lo), val(hi), val(0.5 * (lo + hi)))
        heap = [(low(lo, hi), lo, hi)]
        splits = 0
        while heap:
            lb, a, b = heap[0]
            if lb >= best - BB_TOL:
                break
            heapq.heappop(heap)
            if splits >= BB_MAX_SPLITS or b - a <= 1e-12:
                heapq.heappush(heap, (lb, a, b))
                self.note(f"{'sup of a min' if maximum else 'inf of a max'} of several atoms: "
                          f"branch and bound stopped after {splits} splits with a gap of "
                          f"{best - lb:.3g} (the bound is returned)")
                break
            m = 0.5 * (a + b)
            best = min(best, val(m), val(0.5 * (a + m)), val(0.5 * (m + b)))
            splits += 1
            for x, y in ((a, m), (m, b)):
                lxy = low(x, y)
                if lxy < best - BB_TOL:
                    heapq.heappush(heap, (lxy, x, y))
        result = min([best] + [h[0] for h in heap[:1]])
        return s * result

    @staticmethod
    def _grid(lo: float, hi: float) -> list[float]:
        n = max(_MIN_SAMPLES, math.ceil((hi - lo) / NESTED_STEP) + 1)
        return list(np.linspace(lo, hi, n)) if hi > lo else [lo]

    def pieces(self, w0: float, w1: float, extra: tuple[float, ...] = ()) -> list[
            tuple[float, float, float]]:
        """``(lo, hi, t_rep)``: the cells met by ``[w0, w1]``, each with a time inside it."""
        b = self.sig.breaks
        cuts = np.unique(np.concatenate([b[(b > w0) & (b < w1)], [w0, w1],
                                         [x for x in extra if w0 < x < w1]]))
        out = []
        if len(cuts) == 1:
            return [(w0, w0, w0)]
        for lo, hi in zip(cuts[:-1], cuts[1:], strict=True):
            out.append((float(lo), float(hi), 0.5 * (float(lo) + float(hi))))
        if w1 < self.sig.t_end and w1 in set(b.tolist()):
            out.append((w1, w1, w1))  # right-continuous value at a cut closing the window
        return out

    def state_ext(self, f: Formula, w0: float, w1: float, maximum: bool) -> float:
        vals = [self.ext(self.reduce(f, rep), lo, hi, maximum)
                for lo, hi, rep in self.pieces(w0, w1)]
        return max(vals) if maximum else min(vals)

    # -- formulas at a time ------------------------------------------------------
    def at(self, f: Formula, t: float) -> float:
        if is_state_formula(f):
            return self.point(self.reduce(f, t), t)
        if isinstance(f, Not):
            return -self.at(f.arg, t)
        if isinstance(f, And):
            return min(self.at(a, t) for a in f.args)
        if isinstance(f, Or):
            return max(self.at(a, t) for a in f.args)
        if isinstance(f, Implies):
            return max(-self.at(f.lhs, t), self.at(f.rhs, t))
        if isinstance(f, Always | Eventually):
            mx = isinstance(f, Eventually)
            w0, w1 = t + f.lo, min(t + f.hi, self.sig.t_end)
            if w0 > self.sig.t_end:
                return -INF if mx else INF
            if is_state_formula(f.arg):
                return self.state_ext(f.arg, w0, w1, mx)
            self.note(f"temporal operator nested in another: inner robustness sampled every "
                      f"{NESTED_STEP:g} s and at the cell ends")
            vals = [self.at(f.arg, s) for s in self._window_grid(w0, w1)]
            return max(vals) if mx else min(vals)
        if isinstance(f, Until):
            return self.until(f, t)
        raise ParameterError(f"unknown formula node {f!r}")

    def _window_grid(self, w0: float, w1: float) -> list[float]:
        b = self.sig.breaks
        n = max(2, math.ceil((w1 - w0) / NESTED_STEP) + 1)
        g = np.union1d(np.linspace(w0, w1, n), b[(b >= w0) & (b <= w1)])
        return [float(x) for x in g]

    def until(self, f: Until, t: float) -> float:
        a0, w1 = t + f.lo, min(t + f.hi, self.sig.t_end)
        if a0 > self.sig.t_end:
            return -INF
        if not (is_state_formula(f.lhs) and is_state_formula(f.rhs)):
            self.note(f"U over temporal operands: sampled every {NESTED_STEP:g} s")
            grid = self._window_grid(t, w1)
            lhs = np.minimum.accumulate([self.at(f.lhs, s) for s in grid])
            vals = [min(self.at(f.rhs, s), m) for s, m in zip(grid, lhs, strict=True)
                    if s >= a0]
            return max(vals, default=-INF)
        m, best = INF, -INF
        if a0 >= w1:  # a one-point window {a0}: rhs at a0, lhs on [t, a0]
            rl, rr = self.reduce(f.lhs, a0), self.reduce(f.rhs, a0)
            before = self.state_ext(f.lhs, t, a0, False) if a0 > t else INF
            return min(self.point(rr, a0), self.point(rl, a0), before)
        for lo, hi, rep in self.pieces(t, w1, (a0,)):
            rl, rr = self.reduce(f.lhs, rep), self.reduce(f.rhs, rep)
            if lo >= a0:
                if rl[0] == "c":
                    cand = min(m, float(rl[1]), self.ext(rr, lo, hi, True))
                elif rr[0] == "c":
                    cand = min(float(rr[1]), m, self.point(rl, lo))
                else:
                    self.note(f"U with both operands varying on one cell: sampled every "
                              f"{NESTED_STEP:g} s")
                    run, cand = m, -INF
                    for s in self._grid(lo, hi):
                        run = min(run, self.point(rl, s))
                        cand = max(cand, min(self.point(rr, s), run))
                best = max(best, cand)
            m = min(m, self.ext(rl, lo, hi, False))
            if m == -INF:
                break
        return best


def robustness(formula: str | Formula, run: HybridTrajectory | RunSignals,
               t: float = 0.0) -> Robustness:
    """Dense-time robustness of ``formula`` on an exact run at time ``t`` (module docstring).

    Parameters
    ----------
    formula : str or Formula
        Text (:func:`~mapof_hybrid.spec.formula.parse`) or a parsed tree.
    run : HybridTrajectory or RunSignals
        A run of the exact simulator.
    t : float, default 0
        s, in ``[0, t_end]``.

    Returns
    -------
    Robustness

    Raises
    ------
    ParameterError
        A syntax error, a run that is not exact, ``t`` outside the run, an obstacle
        index the run does not have.

    Examples
    --------
    >>> from mapof_hybrid import paper
    >>> from mapof_hybrid.sim.exact import simulate
    >>> from mapof_hybrid.sim.clearance import trajectory_clearance
    >>> tr = simulate(paper.SCENARIO_1, paper.GAINS, paper.GEOMETRY, paper.DWELL)
    >>> r = robustness("G (dist_obstacle >= 0.05)", tr)
    >>> r.exact, abs(r.value - trajectory_clearance(tr).robustness(0.05)) < 1e-12
    (True, True)
    """
    f = parse(formula) if isinstance(formula, str) else formula
    sig = run if isinstance(run, RunSignals) else RunSignals(run)
    tt = float(t)
    if not (0.0 <= tt <= sig.t_end):
        raise ParameterError(f"t must lie in [0, {sig.t_end:g}] s, got {t!r}")
    ev = _Eval(sig)
    v = ev.at(f, tt)
    return Robustness(float(v), not ev.notes, tuple(ev.notes),
                      formula if isinstance(formula, str) else str(formula))
