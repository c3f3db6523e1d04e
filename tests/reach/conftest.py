"""Shared by the reach tests: constructed forks, found on exact runs."""

import pytest

from mapof_hybrid.model import paper
from mapof_hybrid.sim import simulate

P = (paper.GAINS, paper.GEOMETRY, paper.DWELL)


def _seq(sc, x, y, rules):
    tr = simulate(sc.with_start((x, y)), *P, rules=rules)
    return tuple((int(e.to_mode), int(e.obstacle)) for e in tr.events)


def _fork_y(sc, x, ys, rules):
    """A y on the line of starts at rest at ``x`` where the switching sequence changes.

    The first change on the grid ``ys``, bisected to 1e-9 m: the start box around it
    straddles a fork (a glancing entry, a wedge line at an expiry, ...).
    """
    seqs = [_seq(sc, x, y, rules) for y in ys]
    i = next(i for i in range(len(ys) - 1) if seqs[i] != seqs[i + 1])
    a, b, sa = ys[i], ys[i + 1], seqs[i]
    while b - a > 1e-9:
        m = 0.5 * (a + b)
        if _seq(sc, x, m, rules) == sa:
            a = m
        else:
            b = m
    return 0.5 * (a + b)


@pytest.fixture
def fork_y():
    """:func:`_fork_y`: where the switching sequence changes on a line of starts."""
    return _fork_y
