"""Scenario claims: statuses re-derived by an independent route (the solve_ivp baseline
on the original closed loop xi'' = F(xi) - k_d xi'), not by re-reading the code's rows."""

import pytest

from mapof_hybrid import Mode, paper
from mapof_hybrid.claims.registry import Status, check_claims
from mapof_hybrid.sim.exact import simulate

TOL = 0.005  # half a unit of the printed 0.33 / 1.71 / 1.93


@pytest.fixture(scope="module")
def claims():
    ids = ["scenario1_t_avoid", "scenario1_t_zone1", "scenario1_t_attract",
           "scenario1_stable_only"]
    return {c.id: c for c in check_claims(ids)}


@pytest.fixture(scope="module")
def baseline():
    return simulate(paper.SCENARIO_1, paper.GAINS, paper.GEOMETRY, paper.DWELL,
                    method="solve_ivp")


def _expected(value, printed):
    return Status.REPRODUCED if abs(value - printed) <= TOL else None


def test_t_avoid_status(claims, baseline):
    t = next(e.t for e in baseline.events if e.to_mode in (Mode.AVOID_1, Mode.AVOID_2))
    c = claims["scenario1_t_avoid"]
    if _expected(t, 0.33):
        assert c.status is Status.REPRODUCED
    else:
        assert c.status in (Status.AMBIGUOUS, Status.NOT_REPRODUCED)
    assert c.recomputed["corrected/corollary"] == pytest.approx(t, abs=1e-4)


def test_t_attract_status(claims, baseline):
    t_avoid = next(e.t for e in baseline.events if e.to_mode in (Mode.AVOID_1, Mode.AVOID_2))
    t = next(e.t for e in baseline.events if e.t > t_avoid and e.to_mode is Mode.ATTRACTION)
    c = claims["scenario1_t_attract"]
    if _expected(t, 1.93):
        assert c.status is Status.REPRODUCED
    else:
        assert c.status in (Status.AMBIGUOUS, Status.NOT_REPRODUCED)


def test_stable_only_status(claims, baseline):
    stable = all(Mode(int(m)).stable for m in baseline.mode_at(
        [s.t0 for s in baseline.segments]))
    assert (claims["scenario1_stable_only"].status is Status.REPRODUCED) == stable


def test_every_narrative_claim_is_registered():
    ids = {c.id for c in check_claims()}
    assert {"scenario1_t_avoid", "scenario1_t_zone1", "scenario1_t_attract",
            "scenario1_stable_only", "scenario2_all_reach", "scenario2_all_avoid",
            "scenario2_eight_switches"} <= ids
