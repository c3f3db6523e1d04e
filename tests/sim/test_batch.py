"""The batch simulator (mapof_hybrid.sim.batch) against the reference simulator.

Independent references: :func:`mapof_hybrid.sim.exact.simulate` (numpy closed form,
scipy Brent) run by run, the geometry of :mod:`mapof_hybrid.model.geometry` and the
event table of ``exact._problem``, dense sampling of the exact trajectory for the
clearance, and ``sim.clearance.trajectory_clearance`` where it exists.
"""

from dataclasses import replace

import numpy as np
import pytest

from mapof_hybrid import paper
from mapof_hybrid.errors import ParameterError
from mapof_hybrid.model.geometry import Reading
from mapof_hybrid.model.params import DwellTimes, Scenario, check_scenario
from mapof_hybrid.sim.batch import BatchResult, simulate_batch
from mapof_hybrid.sim.exact import HybridTrajectory, simulate
from mapof_hybrid.validate.campaigns import random_gains

G = paper.GEOMETRY
COMBOS = [(rd, rl) for rd in ("corrected", "literal", "minimal")
          for rl in ("corollary", "theorem", "prompt")]


def layouts(rng: np.random.Generator, n: int) -> list[Scenario]:
    """Scenario-2-like layouts: 1-3 obstacles between a start on the left and a target on
    the right, some starts moving; admissible (Section II, obstacles may be close)."""
    out: list[Scenario] = []
    while len(out) < n:
        k = int(rng.integers(1, 4))
        xs = np.sort(rng.uniform(3.0, 32.0, size=k))
        v0 = tuple(rng.normal(0.0, 0.5, 2)) if rng.random() < 0.3 else (0.0, 0.0)
        sc = Scenario(start=(float(rng.uniform(-8, -2)), float(rng.uniform(-7, 9))),
                      target=(float(rng.uniform(38, 46)), float(rng.uniform(-3, 5))),
                      obstacles=tuple((float(x), float(rng.uniform(-3, 5))) for x in xs),
                      start_velocity=v0, name=f"layout {len(out)}")
        try:
            check_scenario(sc, G, allow_close_obstacles=True)
        except ParameterError:
            continue
        out.append(sc)
    return out


def _max_dt(r: BatchResult, tr: HybridTrajectory) -> float:
    return max([abs(a.t - b.t) for a, b in zip(r.events, tr.events, strict=True)]
               + [abs(r.t_end - tr.t_end)])


def _same_decisions(r: BatchResult, tr: HybridTrajectory) -> None:
    assert [(e.from_mode, e.to_mode, e.zone, e.obstacle) for e in r.events] == [
        (e.from_mode, e.to_mode, e.zone, e.obstacle) for e in tr.events]
    assert r.termination is tr.termination
    assert (r.time_to_target is None) == (tr.time_to_target is None)
    if r.time_to_target is not None:
        assert abs(r.time_to_target - r.t_end) == 0.0


def _chaotic(r: BatchResult, tr: HybridTrajectory) -> bool:
    """Whether the two runs part only after their switch times have drifted apart by
    more than 1e-6 s: a long chatter through the saddle mode 4 (hundreds of switches)
    grows a 1e-16 difference of exp exponentially, so a later zone or obstacle choice may
    differ. The decisions before the drift must still agree."""
    a = [(e.from_mode, e.to_mode, e.zone, e.obstacle) for e in r.events]
    b = [(e.from_mode, e.to_mode, e.zone, e.obstacle) for e in tr.events]
    if a == b:
        return False
    k = next((j for j in range(min(len(a), len(b))) if a[j] != b[j]), min(len(a), len(b)))
    drift = max((abs(r.events[j].t - tr.events[j].t) for j in range(k)), default=0.0)
    return k >= 100 and drift > 1e-6


def _ulp_spread(sc: Scenario, gains, dwell, opts) -> float:
    """How far the reference's own switch times move when the start moves by one ulp."""
    x, y = sc.start
    other = replace(sc, start=(float(np.nextafter(x, np.inf)), float(np.nextafter(y, np.inf))))
    a, b = simulate(sc, gains, G, dwell, **opts), simulate(other, gains, G, dwell, **opts)
    if [e.to_mode for e in a.events] != [e.to_mode for e in b.events]:
        return np.inf
    return _max_dt(BatchResult(a.events, a.termination, a.t_end, (), None, None, True), b)


@pytest.mark.slow
def test_agrees_with_reference_on_random_layouts():
    """>= 500 runs, three readings x three rule sets, per-run gains: same switch sequence
    and termination, switch times within 1e-9 s, clearance exact (<= the reference's
    sampled minimum, and equal to it where that one finds the minimum)."""
    rng = np.random.default_rng(20261215)
    scs = layouts(rng, 504)
    gains = [paper.GAINS if rng.random() < 0.5 else random_gains(rng) for _ in scs]
    dwell = [paper.DWELL if rng.random() < 0.7 else DwellTimes(1.0, 4.0) for _ in scs]
    n_fb = n_cond = n_chaos = 0
    for c, (rd, rl) in enumerate(COMBOS):
        idx = list(range(c, len(scs), len(COMBOS)))
        opts = dict(reading=rd, rules=rl, horizon=40.0, allow_close_obstacles=True)
        rs = simulate_batch([scs[i] for i in idx], [gains[i] for i in idx], G,
                            [dwell[i] for i in idx], **opts)
        for i, r in zip(idx, rs, strict=True):
            tr = simulate(scs[i], gains[i], G, dwell[i], **opts)
            if _chaotic(r, tr):
                n_chaos += 1
                continue
            _same_decisions(r, tr)
            dt = _max_dt(r, tr)
            if dt > 1e-9:
                # a long chatter through the unstable mode 4 amplifies 1-ulp differences of
                # exp (numpy's SIMD exp vs libm): accept only as far as the reference itself
                # moves under a 1-ulp change of the start
                assert dt <= 10 * _ulp_spread(scs[i], gains[i], dwell[i], opts), (i, rd, rl, dt)
                n_cond += 1
            n_fb += r.fallback
            ref = [d for d, _ in tr.min_distance]
            assert len(r.clearance) == len(ref)
            for mine, theirs in zip(r.clearance, ref, strict=True):
                assert mine <= theirs + 1e-9
                assert mine > theirs - 1e-3  # the reference samples every 5 ms
    assert n_fb <= 0.05 * len(scs), n_fb  # the fallback is the exception
    assert n_cond <= 0.02 * len(scs), n_cond
    assert n_chaos <= 0.01 * len(scs), n_chaos


def test_clearance_exact_against_dense_sampling():
    """The clearance is the minimum over the exact trajectory: dense sampling never goes
    below it, and comes within the sampling resolution of it."""
    rng = np.random.default_rng(7)
    scs = layouts(rng, 12)
    rs = simulate_batch(scs, paper.GAINS, G, paper.DWELL, full=True,
                        allow_close_obstacles=True)
    for sc, r in zip(scs, rs, strict=True):
        assert r.trajectory is not None
        ts = np.linspace(0.0, r.t_end, 200001)
        xi, v = r.trajectory.state(ts)
        res = float(np.max(np.hypot(*v.T))) * (ts[1] - ts[0])
        for j, z in enumerate(sc.zetas):
            d = float(np.min(np.hypot(*(xi - z).T)))
            assert r.clearance[j] <= d + 1e-12
            assert d - r.clearance[j] <= res


def test_clearance_against_trajectory_clearance():
    clearance = pytest.importorskip("mapof_hybrid.sim.clearance")
    scs = [paper.SCENARIO_2.with_start(s) for s in paper.SCENARIO_2_STARTS] + layouts(
        np.random.default_rng(3), 10)
    rs = simulate_batch(scs, paper.GAINS, G, paper.DWELL, allow_close_obstacles=True)
    for sc, r in zip(scs, rs, strict=True):
        tr = simulate(sc, paper.GAINS, G, paper.DWELL, allow_close_obstacles=True)
        want = clearance.trajectory_clearance(tr).per_obstacle
        assert np.allclose(r.clearance, want, rtol=0, atol=1e-9)


def test_full_trajectory_is_the_reference():
    """``full=True``: segments, zone changes, crossings, message as the reference."""
    scs = [paper.SCENARIO_1] + [paper.SCENARIO_2.with_start(s)
                                for s in paper.SCENARIO_2_STARTS]
    for rd in ("corrected", "minimal"):
        rs = simulate_batch(scs, paper.GAINS, G, paper.DWELL, full=True, reading=rd)
        for sc, r in zip(scs, rs, strict=True):
            tr = simulate(sc, paper.GAINS, G, paper.DWELL, reading=rd)
            b = r.trajectory
            assert b is not None
            assert b.message == tr.message and b.crossings == tr.crossings
            assert [(z, a) for _, z, a in b.zone_changes] == [
                (z, a) for _, z, a in tr.zone_changes]
            assert np.allclose([t for t, _, _ in b.zone_changes],
                               [t for t, _, _ in tr.zone_changes], atol=1e-9, rtol=0)
            assert [(s.mode, s.obstacle) for s in b.segments] == [
                (s.mode, s.obstacle) for s in tr.segments]
            ts = np.linspace(0.0, min(b.t_end, tr.t_end), 97)
            for u, w in zip(b.state(ts), tr.state(ts), strict=True):
                assert np.max(np.abs(u - w)) < 1e-9
            assert _max_dt(r, tr) <= 1e-9
            sb, st = b.summary(), tr.summary()
            assert [{**e, "t": 0} for e in sb["events"]] == [{**e, "t": 0} for e in st["events"]]


def test_event_table_and_goals_match_the_reference():
    """The kernel's problem data are ``exact._problem``'s (all three readings)."""
    from mapof_hybrid.model.geometry import virtual_goals
    from mapof_hybrid.sim import _batch_run
    from mapof_hybrid.sim.exact import _problem

    code = {"corrected": 0, "literal": 1, "minimal": 2}
    for sc in layouts(np.random.default_rng(11), 8) + [paper.SCENARIO_2]:
        for rd in code:
            key = replace(sc, start=(0.0, 0.0), start_velocity=(0.0, 0.0), name="")
            p = _problem(key, paper.GAINS, G, Reading(rd), 0.05, 0.05)
            ev, _, geo, _, ok = _batch_run._setup(sc.zetas, *sc.target, G.r_m, G.r_d,
                                                  G.goal_offset, code[rd], 0.05, 0.05)
            f = p.funcs
            assert ok and ev.shape[0] == len(f)
            assert np.allclose(ev[:, 0], f.w_p, atol=1e-12)
            assert np.allclose(ev[:, 1:3], f.c, atol=1e-12)
            assert np.allclose(ev[:, 3:5], f.n, atol=1e-12)
            assert np.allclose(ev[:, 5], f.w_v, atol=1e-12)
            assert np.allclose(ev[:, 6], f.k, atol=1e-9)
            for j, z in enumerate(sc.zetas):
                g1, g2 = virtual_goals(z, sc.eta, G, rd)
                assert np.allclose(geo[j, 4:6], g1, atol=1e-12)
                assert np.allclose(geo[j, 6:8], g2, atol=1e-12)


def test_boundary_start_and_unsupported_method_fall_back():
    # a start exactly on the detection circle r_d: the reference decides its zone
    on_r_d = Scenario(start=(6.0 - 8.0, 0.0), target=(18.0, -1.0), obstacles=((6.0, 0.0),))
    scs = [on_r_d, paper.SCENARIO_1]
    rs = simulate_batch(scs, paper.GAINS, G, paper.DWELL)
    assert [r.fallback for r in rs] == [True, False]
    for sc, r in zip(scs, rs, strict=True):
        _same_decisions(r, simulate(sc, paper.GAINS, G, paper.DWELL))
    rs = simulate_batch([paper.SCENARIO_1], paper.GAINS, G, paper.DWELL, method="solve_ivp",
                        rtol=1e-10)
    assert rs[0].fallback and [int(e.to_mode) for e in rs[0].events] == [3, 1]


def test_prompt_runs_in_the_kernel_and_matches_the_reference():
    """PROMPT (mode 1 left at once, docs/safety.md) is coded in the kernel: no fallback,
    the reference's decisions, switch times within 1e-9 s; on Scenario 2's starts the
    sequences differ from COROLLARY's (so the rule is really read)."""
    scs = [paper.SCENARIO_2.with_start(s) for s in paper.SCENARIO_2_STARTS]
    rs = simulate_batch(scs, paper.GAINS, G, paper.DWELL, rules="prompt")
    cor = simulate_batch(scs, paper.GAINS, G, paper.DWELL, rules="corollary")
    assert not any(r.fallback for r in rs)
    for sc, r in zip(scs, rs, strict=True):
        tr = simulate(sc, paper.GAINS, G, paper.DWELL, rules="prompt")
        _same_decisions(r, tr)
        assert _max_dt(r, tr) <= 1e-9
    assert any([e.to_mode for e in a.events] != [e.to_mode for e in b.events]
               for a, b in zip(rs, cor, strict=True))


def test_per_run_gains_and_dwell():
    gs = [paper.GAINS, replace(paper.GAINS, k_zeta=30.0)]
    ds = [paper.DWELL, DwellTimes(0.5, 2.0)]
    rs = simulate_batch([paper.SCENARIO_1] * 2, gs, G, ds)
    for g, d, r in zip(gs, ds, rs, strict=True):
        tr = simulate(paper.SCENARIO_1, g, G, d)
        _same_decisions(r, tr)
        assert _max_dt(r, tr) <= 1e-9


def test_input_errors():
    assert simulate_batch([], paper.GAINS, G, paper.DWELL) == []
    with pytest.raises(ParameterError, match="2 of them"):
        simulate_batch([paper.SCENARIO_1] * 2, [paper.GAINS], G, paper.DWELL)
    bad = Scenario(start=(6.0, 1.0), target=(18.0, -1.0), obstacles=((6.0, 0.0),))
    with pytest.raises(ParameterError, match="scenario 1"):
        simulate_batch([paper.SCENARIO_1, bad], paper.GAINS, G, paper.DWELL)
    with pytest.raises(ParameterError, match="horizon"):
        simulate_batch([paper.SCENARIO_1], paper.GAINS, G, paper.DWELL, horizon=-1.0)
    with pytest.raises(ParameterError, match="reading"):
        simulate_batch([paper.SCENARIO_1], paper.GAINS, G, paper.DWELL, reading="other")
