"""Starts exactly on a zone boundary (issue 15, items 1 and 2).

At rest on the detection circle r_d or the security circle r_m, the zone the flow
enters differs from the zone of the start point itself; the simulator must decide it
from the flow, not from a position that has not moved in floating point. The
expected zone is computed independently: the closed-form solution of the mode's
equation ``e'' + k_d e' + s e = 0`` (Eq. 13) from rest, evaluated in mpmath at 50
digits at a time where the state has clearly moved, then classified by ``zone_of``.
"""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest

from mapof_hybrid.model import paper
from mapof_hybrid.model.geometry import virtual_goals, zone_of
from mapof_hybrid.model.params import Mode, Scenario
from mapof_hybrid.sim.exact import Termination, simulate

ZETA = (10.0, 0.0)
ETA = (30.0, 0.0)
G = paper.GEOMETRY


def _scenario(start: tuple[float, float]) -> Scenario:
    return Scenario(start=start, target=ETA, obstacles=(ZETA,))


def _mp_position(start: tuple[float, float], mode: int, tau: float) -> tuple[float, float]:
    """Position at ``tau`` of mode ``mode``'s flow from rest at ``start`` (mpmath)."""
    mpmath.mp.dps = 50
    g1, g2 = virtual_goals(ZETA, ETA, G)
    q = {1: ETA, 2: tuple(g1), 3: tuple(g2), 4: ZETA}[mode]
    k = paper.GAINS
    s = {1: k.k_eta, 2: k.k_g, 3: k.k_g, 4: -k.k_zeta}[mode]
    kd = mpmath.mpf(k.k_d)
    root = mpmath.sqrt(mpmath.mpc(kd * kd / 4 - mpmath.mpf(s)))
    l1, l2 = -kd / 2 + root, -kd / 2 - root
    t = mpmath.mpf(tau)
    w = (l2 * mpmath.exp(l1 * t) - l1 * mpmath.exp(l2 * t)) / (l2 - l1)  # e(t)/e(0), e'(0)=0
    return tuple(  # type: ignore[return-value]
        float(mpmath.mpf(qi) + (mpmath.mpf(si) - mpmath.mpf(qi)) * mpmath.re(w))
        for si, qi in zip(start, q, strict=True)
    )


def _expected_entered(start: tuple[float, float]) -> tuple[int, int]:
    """(zone of the start point, zone its flow enters), independently of the simulator."""
    m0 = int(zone_of(start, ZETA, ETA, G))
    return m0, int(zone_of(_mp_position(start, m0, 1e-4), ZETA, ETA, G))


def test_rest_on_detection_circle_switches_at_once() -> None:
    # reproducer of issue 15: used to keep mode 1 and switch 1 -> 4 at 0.41 s
    tr = simulate(_scenario((2.0, 0.0)), paper.GAINS, G, paper.DWELL)
    assert _expected_entered((2.0, 0.0)) == (1, 3)
    first = tr.events[0]
    assert (first.t, int(first.from_mode), int(first.to_mode)) == (0.0, 1, 3)
    assert all(e.to_mode is not Mode.REPULSION for e in tr.events)
    assert tr.min_distance[0][0] > G.r_m
    ivp = simulate(_scenario((2.0, 0.0)), paper.GAINS, G, paper.DWELL, method="solve_ivp",
                   horizon=0.5)
    assert (ivp.events[0].t, int(ivp.events[0].to_mode)) == (0.0, 3)


def test_rest_on_security_circle_applies_repulsion() -> None:
    # used to stay in mode 3 inside the security disk for 2.2 s and report target_reached
    assert _expected_entered((7.0, 0.0)) == (3, 4)
    tr = simulate(_scenario((7.0, 0.0)), paper.GAINS, G, paper.DWELL)
    assert (tr.events[0].t, int(tr.events[0].to_mode)) == (0.0, 4)
    # mode 3 pushes in, mode 4 pushes out: the rules chatter at t = 0, and the run says so
    assert tr.termination is Termination.ZENO
    assert "zeno" in tr.message
    # Theorem 1's rules hold mode 3 for T_D1 after leaving mode 4: what they prescribe
    th = simulate(_scenario((7.0, 0.0)), paper.GAINS, G, paper.DWELL, rules="theorem")
    assert [int(e.to_mode) for e in th.events[:2]] == [4, 3]
    assert th.events[2].t == pytest.approx(paper.DWELL.T_D1)


def _ring(radius: float, n: int) -> list[tuple[float, float]]:
    pts = []
    for i in range(n):
        phi = 2 * math.pi * (i + 0.5) / n if i % 2 else 2 * math.pi * i / n
        p = np.array(ZETA) + radius * np.array([math.cos(phi), math.sin(phi)])
        # keep the rounded point on or just outside the circle (a start inside r_m is refused)
        while math.hypot(*(p - ZETA)) < radius:
            p = np.nextafter(p, p + (p - ZETA))
        pts.append((float(p[0]), float(p[1])))
    return pts


@pytest.mark.parametrize("radius", [G.r_d, G.r_m], ids=["r_d", "r_m"])
def test_rest_on_a_circle_enters_the_zone_of_the_flow(radius: float) -> None:
    mismatches = []
    entered_other = 0
    for start in _ring(radius, 64):
        m0, entered = _expected_entered(start)
        tr = simulate(_scenario(start), paper.GAINS, G, paper.DWELL, horizon=0.01)
        at0 = [e for e in tr.events if e.t == 0.0]
        got = int(at0[0].to_mode) if at0 else m0
        if int(tr.segments[0].mode) != m0 or got != entered:
            mismatches.append((start, m0, entered, got))
        entered_other += entered != m0
    assert not mismatches
    assert entered_other >= 8  # the ring does exercise starts whose zone changes at once
