"""Switching graphs, the MAPOF rules as clock automata, destabilising signals.

Expected values: the rules as Eq. (11) / Table I and Theorem 1 / Corollary 1 state
them, and an independent brute-force grid (scipy.linalg.expm) for the lower bounds.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from scipy.linalg import expm

from mapof_hybrid.certify.switching_graph import (
    ClockAutomaton,
    Edge,
    Location,
    SwitchingGraph,
    closed_walks,
    critical_dwell,
    dwell_automaton,
    mapof_automaton,
    mapof_graph,
    unstable_dwell_automaton,
)
from mapof_hybrid.errors import ParameterError
from mapof_hybrid.model.modes import block_matrix
from mapof_hybrid.model.paper import GAINS

PAIR_1 = {1: np.array([[0.0, 1.0], [-2.0, -1.0]]), 2: np.array([[0.0, 1.0], [-9.0, -1.0]])}


def _rho(mats, ts):
    M = np.eye(2)
    for A, t in zip(mats, ts, strict=True):
        M = expm(A * t) @ M
    return max(abs(np.linalg.eigvals(M)))


def test_mapof_graph_matches_eq11():
    g = mapof_graph()
    stable = {(i, j) for i in (1, 2, 3) for j in (1, 2, 3) if i != j}
    assert g.edges == stable | {(i, 4) for i in (1, 2, 3)} | {(4, i) for i in (1, 2, 3)}
    r = mapof_graph(restricted=True)
    assert (1, 4) not in r.edges and (4, 1) not in r.edges and (2, 4) in r.edges
    assert mapof_graph(unstable=False).edges == stable


def test_bad_graphs():
    with pytest.raises(ParameterError, match="self-loop"):
        SwitchingGraph((1, 2), frozenset({(1, 1)}))
    with pytest.raises(ParameterError, match="not in"):
        SwitchingGraph((1, 2), frozenset({(1, 3)}))
    with pytest.raises(ParameterError, match="maximum dwell but no exit"):
        ClockAutomaton((Location("u", 1, Fraction(1), tail=False),), ())
    with pytest.raises(ParameterError, match="exceeds the horizon"):
        ClockAutomaton(
            (Location("a", 1, Fraction(1)), Location("b", 2, Fraction(1))),
            (Edge("a", "b", Fraction(2)),),
        )


def _guards(aut):
    return {(e.src, e.dst): float(e.after) for e in aut.edges}


@pytest.mark.parametrize("rules", ["theorem1", "corollary1", "eq11"])
def test_mapof_rules(rules):
    a = mapof_automaton(T_D1=1.6, T_D2=6.25, T_t=0.5, rules=rules)
    g = _guards(a)
    assert g[("1", "2")] == 1.6 and g[("2*", "1")] == 6.25  # stable -> stable
    assert all(g[("4", f"{p}*")] == 0.0 for p in (1, 2, 3))  # 4 -> stable at any time
    assert not a.location("4").tail and float(a.location("4").horizon) == 0.5
    to4_from_p = {"theorem1": 1.6, "corollary1": 0.0, "eq11": 0.0}[rules]
    to4_from_pstar = {"theorem1": 6.25, "corollary1": 6.25, "eq11": 0.0}[rules]
    assert g[("2", "4")] == to4_from_p
    assert g[("2*", "4")] == to4_from_pstar


def test_mapof_rules_bad_input():
    with pytest.raises(ParameterError, match="T_D2 must be >= T_D1"):
        mapof_automaton(T_D1=2.0, T_D2=1.0, T_t=0.5)
    with pytest.raises(ParameterError, match="rules"):
        mapof_automaton(T_D1=1.0, T_D2=2.0, T_t=0.5, rules="paper")
    with pytest.raises(ParameterError, match="finite time"):
        mapof_automaton(T_D1=float("nan"), T_D2=2.0, T_t=0.5)


def test_breakpoints_contain_guards():
    a = mapof_automaton(T_D1=1.0, T_D2=3.0, T_t=0.5, rules="theorem1")
    bp = a.breakpoints("2*", 4)
    assert bp[0] == 0 and bp[-1] == 3 and len(bp) == 5
    assert all(e.after in a.breakpoints(e.src, 3) for e in a.edges)


def test_closed_walks_two_modes():
    walks = closed_walks(dwell_automaton(SwitchingGraph.complete((1, 2)), 1.0), 4)
    assert sorted(len(w) for w in walks) == [2, 4]


def test_lower_bound_pair_1_against_brute_force():
    g = SwitchingGraph.complete((1, 2))
    lb, wit = critical_dwell(lambda T: dwell_automaton(g, T), PAIR_1, kind="min", theta_ref=1.0)
    assert wit is not None
    mats = [PAIR_1[int(name)] for name in wit.locations]
    assert _rho(mats, wit.dwells) > 1.0  # the witness really diverges
    assert min(wit.dwells) == pytest.approx(lb)
    # independent brute force over the 2-cycle on a 0.01 s grid
    ts = np.arange(0.3, 1.5, 0.01)
    E1 = [expm(PAIR_1[1] * t) for t in ts]
    E2 = [expm(PAIR_1[2] * t) for t in ts]
    best = max(
        min(t1, t2)
        for t1, a in zip(ts, E1, strict=True)
        for t2, b in zip(ts, E2, strict=True)
        if max(abs(np.linalg.eigvals(b @ a))) > 1.0 + 1e-7
    )
    assert lb >= best - 0.01


def test_eq11_rules_diverge_for_any_T_D2():
    A = {m: block_matrix(GAINS, m) for m in (1, 2, 3, 4)}
    # closed form: exp(A_4 T_t) has the eigenvalue exp(lambda_+ T_t) > 1
    lam = max(np.linalg.eigvals(A[4]).real)
    assert math.exp(lam * 0.5) > 1.0

    def make(T):
        return mapof_automaton(T_D1=1.6, T_D2=max(T, 1.6), T_t=0.5, rules="eq11")

    lb, wit = critical_dwell(make, A, kind="min", theta_ref=5.0, max_len=2)
    assert lb == math.inf and wit is not None and "4" in wit.locations


def test_unstable_automaton_bad_kind():
    a = unstable_dwell_automaton(1, 1, T_min=1.0, T_u=1.0)
    assert [loc.tail for loc in a.locations] == [True, False]
    with pytest.raises(ParameterError, match="kind"):
        critical_dwell(lambda T: a, PAIR_1, kind="median", theta_ref=1.0)
