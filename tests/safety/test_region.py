"""The region driver (safety.region): labels, splitting, areas, budget, resume, executors.

The driver is tested with fake leaf methods whose labels are known by construction, so
every expected area and leaf count below is worked out by hand from the halving rule
(halves along the hint, else along the widest side relative to the region, ties to the
lower index), independently of the code; then with the exact tube on real boxes, where
the expected values come from exact runs (``simulate``, ``simulate_batch``) and the
falsifier's counterexample of docs/safety.md.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from mapof_hybrid import paper
from mapof_hybrid.errors import MapofError, ParameterError
from mapof_hybrid.reach import BoxBound
from mapof_hybrid.safety.region import Label, certify_leaf, certify_region, label_of
from mapof_hybrid.sim.batch import simulate_batch
from mapof_hybrid.sim.clearance import trajectory_clearance
from mapof_hybrid.sim.exact import simulate

S1 = paper.SCENARIO_1
ARGS = (paper.GAINS, paper.GEOMETRY, paper.DWELL)
#: the falsifier's CMA-ES counterexample in Scenario 2 (docs/safety.md, 1.4e-8 m)
CE = (-4.740403244765578, 0.9122261131619078)


# --------------------------------------------------------------- fake leaf methods
def stripes(sc, g, geo, dw, lo, hi, **kw):
    """safe where x <= 0.5, unsafe where x >= 0.75, unknown between (split along x)."""
    if hi[0] <= 0.5:
        return BoxBound(1.0, None, True, math.inf)
    if lo[0] >= 0.75:
        return BoxBound(None, 0.01, False, 0.0)
    return BoxBound(None, None, False, 0.0, split_hint=0, reason="fake: undecided")


def y_hint(sc, g, geo, dw, lo, hi, **kw):
    """unknown with split_hint y until the y side is at most 0.25 wide, then safe."""
    if hi[1] - lo[1] <= 0.25:
        return BoxBound(2.0, None, True, math.inf)
    return BoxBound(None, None, False, 0.0, split_hint=1)


def no_hint(sc, g, geo, dw, lo, hi, **kw):
    """unknown (no hint) until the y side is at most 0.5 wide, then safe up to 60 s."""
    if hi[1] - lo[1] <= 0.5:
        return BoxBound(2.0, None, False, 60.0)
    return BoxBound(None, None, False, 0.0)


CALLS = {"n": 0, "crash_after": None}


def counting(sc, g, geo, dw, lo, hi, **kw):
    """``stripes``, counting its calls, raising once ``crash_after`` calls are made."""
    if CALLS["crash_after"] is not None and CALLS["n"] >= CALLS["crash_after"]:
        raise KeyboardInterrupt("simulated kill")
    CALLS["n"] += 1
    return stripes(sc, g, geo, dw, lo, hi, **kw)


def _fake(leaf, lo=(0.0, 0.0, 0.0, 0.0), hi=(1.0, 0.05, 0.0, 0.0), **kw):
    kw.setdefault("min_width", 0.1)
    return certify_region(S1, *ARGS, lo, hi, rules="corollary", leaf=leaf, samples=None, **kw)


def test_known_labels_give_exact_area_fractions():
    # x in [0, 1] (y narrower than min_width): [0, .5] safe, [.75, 1] unsafe, [.5, .75]
    # halved (.25 -> .125 -> .0625) until narrower than min_width = 0.1
    m = _fake(stripes)
    assert m.area_fractions == {"safe": 0.5, "unsafe": 0.25, "mixed": 0.0, "unknown": 0.25}
    assert m.boxes == 1 + 2 + 2 + 2 + 4
    assert sorted(lf.label.value for lf in m.leaves) == ["safe", "unknown", "unknown",
                                                         "unknown", "unknown", "unsafe"]
    assert all(lf.hi[1] - lf.lo[1] == 0.05 for lf in m.leaves)
    assert m.verdict == "violated" and m.counterexample is None  # no exact runs asked for
    assert m.clearance_lower_bound is None


def test_split_follows_the_hint():
    # region 4 m x 1 m: without the hint x would be halved first; with it only y is
    m = _fake(y_hint, hi=(4.0, 1.0, 0.0, 0.0))
    assert len(m.leaves) == 4 and m.boxes == 7
    assert all(lf.hi[0] - lf.lo[0] == 4.0 and lf.hi[1] - lf.lo[1] == 0.25 for lf in m.leaves)
    assert m.verdict == "proved" and m.clearance_lower_bound == 2.0
    assert math.isinf(m.t_claim) and m.area_fractions["safe"] == 1.0


def test_split_without_hint_is_widest_relative_side():
    # relative widths (1, 1) -> x (tie to the lower index), then (0.5, 1) -> y: 2 x 0.5 m
    m = _fake(no_hint, hi=(4.0, 1.0, 0.0, 0.0))
    assert len(m.leaves) == 4
    assert {(lf.hi[0] - lf.lo[0], lf.hi[1] - lf.lo[1]) for lf in m.leaves} == {(2.0, 0.5)}
    assert m.verdict == "proved_until" and m.t_claim == 60.0  # safe up to the horizon only


def test_budget_exhaustion_leaves_unknown():
    m = _fake(stripes, max_boxes=1)
    assert m.boxes == 1 and m.verdict == "unknown"
    assert m.area_fractions["unknown"] == 1.0 and len(m.leaves) == 1
    m = _fake(stripes, max_boxes=5)  # root, its halves, the halves of [.5, 1]
    assert m.boxes == 5
    assert m.area_fractions == {"safe": 0.5, "unsafe": 0.25, "mixed": 0.0, "unknown": 0.25}
    m = _fake(stripes, max_depth=1)
    assert m.boxes == 3 and m.area_fractions["unknown"] == 0.5


def x_hint(sc, g, geo, dw, lo, hi, **kw):
    """Always undecided, split along x."""
    return BoxBound(None, None, False, 0.0, split_hint=0, reason="fake: undecided")


def test_boxes_seen_both_ways_wait_behind_the_others(monkeypatch):
    # the probe sees violating and safe starts left of x = 0.5 only: with budget for one
    # more split after the root's, [0.5, 1] is halved and [0, 0.5] (same size) waits
    from mapof_hybrid.safety import region_tasks

    monkeypatch.setattr(region_tasks, "_probe",
                        lambda task, *a: [1, 1] if task["hi"][0] <= 0.5 else [0, 1])
    m = certify_region(S1, *ARGS, (0.0, 0.0, 0.0, 0.0), (1.0, 0.05, 0.0, 0.0),
                       rules="corollary", leaf=x_hint, samples=0, min_width=0.01,
                       max_boxes=5)
    assert m.boxes == 5
    assert sorted((lf.lo[0], lf.hi[0]) for lf in m.leaves) == [(0.0, 0.5), (0.5, 0.75),
                                                              (0.75, 1.0)]
    # without probes (samples=None) the tie goes to the box met first: [0, 0.5]
    m = certify_region(S1, *ARGS, (0.0, 0.0, 0.0, 0.0), (1.0, 0.05, 0.0, 0.0),
                       rules="corollary", leaf=x_hint, samples=None, min_width=0.01,
                       max_boxes=5)
    assert sorted((lf.lo[0], lf.hi[0]) for lf in m.leaves) == [(0.0, 0.25), (0.25, 0.5),
                                                              (0.5, 1.0)]


def test_velocity_sides_count_in_the_volume():
    # x in [0, 1], vx in [0, 2]: stripes decides by x only, so the fractions stay
    m = _fake(stripes, hi=(1.0, 0.0, 2.0, 0.0))
    assert m.area_fractions == {"safe": 0.5, "unsafe": 0.25, "mixed": 0.0, "unknown": 0.25}


def test_resume_after_an_interrupted_run_gives_the_same_map(tmp_path):
    ref = _fake(counting).as_dict()
    total = CALLS["n"]
    CALLS["n"] = 0
    store = tmp_path / "map.jsonl"
    CALLS["crash_after"] = 6  # killed between the two width-.125 boxes of one round
    try:
        with pytest.raises(KeyboardInterrupt):
            _fake(counting, store=store)
    finally:
        CALLS["crash_after"] = None
    done_before = CALLS["n"]
    CALLS["n"] = 0
    again = _fake(counting, store=store).as_dict()
    assert again == ref
    assert CALLS["n"] == total - done_before  # nothing recomputed, nothing lost
    assert list(tmp_path.iterdir()) == [store]  # the round's partial file is gone
    CALLS["n"] = 0
    assert _fake(counting, store=store).as_dict() == ref and CALLS["n"] == 0
    lines = store.read_text().splitlines()
    assert json.loads(lines[0])["mapof_hybrid_region"] == 1 and len(lines) == 1 + total


def test_store_of_another_problem_is_refused(tmp_path):
    store = tmp_path / "map.jsonl"
    _fake(stripes, store=store)
    with pytest.raises(MapofError, match="another region map"):
        _fake(stripes, store=store, radius=0.1)


def test_region_store_refuses_foreign_and_damaged_files_and_drops_a_torn_line(tmp_path):
    from mapof_hybrid.runtime.store import ResultStore
    from mapof_hybrid.safety.region_store import RegionStore

    # a study's file is not a region map's, and the other way round
    study = tmp_path / "study.jsonl"
    with ResultStore(study, "fp", ["a"], fn="f") as st:
        st.open()
    foreign = "not a mapof_hybrid region map"
    with RegionStore(study, "fp", "set") as rs, pytest.raises(MapofError, match=foreign):
        rs.open()
    path = tmp_path / "map.jsonl"
    with RegionStore(path, "fp", "set") as rs:
        assert rs.open() == {}
        rs.write([("bound a", {"x": 1.0}), ("bound b", {"x": float("inf")})])
    with ResultStore(path, "fp", ["bound a"]) as st, pytest.raises(
            MapofError, match="not a mapof_hybrid study"):
        st.open()
    # a kill tears at most the last line: it is dropped, the rest is kept
    with open(path, "ab") as fh:
        fh.write(b'{"key": "bound c", "resu')
    with RegionStore(path, "fp", "set") as rs:
        assert rs.open() == {"bound a": {"x": 1.0}, "bound b": {"x": float("inf")}}
    assert path.read_bytes().endswith(b"}\n")
    # a damaged line inside the file is an error that names it
    lines = path.read_text().splitlines()
    path.write_text("\n".join([lines[0], "not json", lines[1]]) + "\n")
    with RegionStore(path, "fp", "set") as rs, pytest.raises(MapofError, match="line 2"):
        rs.open()
    with RegionStore(tmp_path / "x.jsonl", "fp", "set") as rs, pytest.raises(
            MapofError, match="before open"):
        rs.write([("k", 1)])


def test_pool_and_in_process_give_the_same_map():
    a = _fake(stripes).as_dict()
    b = _fake(stripes, executor={"workers": 2}).as_dict()
    assert a == b


def test_label_of():
    assert label_of(BoxBound(0.2, None, True, math.inf), 0.05, 60)[0] is Label.SAFE
    assert label_of(BoxBound(0.2, None, False, 60.0), 0.05, 60) == (Label.SAFE, 60.0)
    assert label_of(BoxBound(0.2, None, False, 5.0), 0.05, 60)[0] is Label.UNKNOWN
    assert label_of(BoxBound(0.2, None, True, 5.0), 0.05, 60)[0] is Label.UNKNOWN
    assert label_of(BoxBound(0.04, None, True, math.inf), 0.05, 60)[0] is Label.UNKNOWN
    assert label_of(BoxBound(None, 0.04, False, 0.0), 0.05, 60)[0] is Label.UNSAFE
    assert label_of(BoxBound(None, 0.06, False, 0.0), 0.05, 60)[0] is Label.UNKNOWN


@pytest.mark.parametrize("kw, match", [
    ({"radius": -1.0}, "radius"), ({"horizon": 0.0}, "horizon"),
    ({"max_boxes": 0}, "max_boxes"), ({"min_width": 0.0}, "min_width"),
    ({"samples": -1}, "samples"), ({"method": "nope"}, "method"),
    ({"max_depth": -1}, "max_depth"),
])
def test_bad_arguments_are_named(kw, match):
    with pytest.raises(ParameterError, match=match):
        certify_region(S1, *ARGS, (0, 0, 0, 0), (1, 1, 0, 0), rules="corollary", **kw)


def test_bad_box_and_local_leaf():
    with pytest.raises(ParameterError, match="lo"):
        certify_region(S1, *ARGS, (1, 0, 0, 0), (0, 1, 0, 0), rules="corollary", method="tube")
    with pytest.raises(ParameterError, match="4 finite"):
        certify_region(S1, *ARGS, (0, 0, 0), (1, 1, 0, 0), rules="corollary", method="tube")
    with pytest.raises(ParameterError, match="top-level"):
        certify_region(S1, *ARGS, (0, 0, 0, 0), (1, 1, 0, 0), rules="corollary",
                       leaf=lambda *a, **k: None)


# --------------------------------------------------------------- the tube, real boxes
def _sampled_min(sc, lo, hi, n, seed=0, rules="corollary"):
    rng = np.random.default_rng(seed)
    pts = np.asarray(lo) + rng.random((n, 4)) * (np.asarray(hi) - np.asarray(lo))
    scs = [sc.with_start(p[:2]) for p in pts]
    return min(min(r.clearance) for r in simulate_batch(scs, *ARGS, rules=rules))


def test_tube_proves_a_small_scenario1_box():
    lo, hi = (-5.01, 1.99, 0.0, 0.0), (-4.99, 2.01, 0.0, 0.0)
    m = certify_region(S1, *ARGS, lo, hi, rules="corollary", method="tube")
    assert m.verdict == "proved" and m.area_fractions["safe"] == 1.0
    assert m.counterexample is None and math.isinf(m.t_claim)
    # the bound is a lower bound of exact runs from the box, and clears the radius
    assert 0.05 < m.clearance_lower_bound <= _sampled_min(S1, lo, hi, 64)
    for lf in m.leaves:
        assert lf.clearance_lower_bound <= _sampled_min(S1, lf.lo, lf.hi, 16, seed=1)


def test_tube_leaf_bound_is_below_the_centre_run():
    lo, hi = (-5.005, 1.995, 0.0, 0.0), (-4.995, 2.005, 0.0, 0.0)
    b = certify_leaf(S1, *ARGS, lo, hi, rules="corollary", method="tube")
    centre = trajectory_clearance(simulate(S1, *ARGS)).distance
    assert b.clearance_upper_bound is None  # the tube never claims an upper bound
    assert b.reaches_target and math.isinf(b.t_claim)
    assert 0.05 < b.clearance_lower_bound <= centre


def _replay(w, rules="corollary"):
    sc = paper.SCENARIO_2.with_start(w[:2])
    sc = type(sc)(start=sc.start, target=sc.target, obstacles=sc.obstacles,
                  start_velocity=(w[2], w[3]))
    return trajectory_clearance(simulate(sc, *ARGS, rules=rules)).distance


def test_box_around_the_falsifier_counterexample_is_violated():
    lo, hi = (CE[0] - 0.01, CE[1] - 0.01, 0.0, 0.0), (CE[0] + 0.01, CE[1] + 0.01, 0.0, 0.0)
    m = certify_region(paper.SCENARIO_2, *ARGS, lo, hi, rules="corollary", method="tube",
                       max_boxes=8)
    assert m.verdict == "violated"
    assert all(lf.label in (Label.UNKNOWN, Label.MIXED) for lf in m.leaves)
    ce = m.counterexample
    assert all(lo[i] <= ce.start[i] <= hi[i] for i in (0, 1))
    d = trajectory_clearance(simulate(ce, *ARGS)).distance
    assert d < 0.05 and d == pytest.approx(m.sampled_min, abs=1e-12)


def test_mixed_leaf_has_two_replayable_witnesses():
    # y in [0, 4] at x = -5 crosses the violating band's upper edge (docs/safety.md)
    lo, hi = (-5.5, 0.0, 0.0, 0.0), (-4.5, 4.0, 0.0, 0.0)
    m = certify_region(paper.SCENARIO_2, *ARGS, lo, hi, rules="corollary", method="tube",
                       max_boxes=1, samples=8)
    (lf,) = m.leaves
    assert lf.label is Label.MIXED and m.verdict == "violated"
    assert m.area_fractions["mixed"] == 1.0
    for w, bad in ((lf.witness_unsafe, True), (lf.witness_safe, False)):
        assert all(lo[i] <= w[i] <= hi[i] for i in range(4))
        d = _replay(w)
        assert d == pytest.approx(w[4], abs=1e-12) and (d < 0.05) == bad


def test_deterministic():
    lo, hi = (-5.5, 0.0, 0.0, 0.0), (-4.5, 4.0, 0.0, 0.0)
    kw = dict(rules="corollary", method="tube", max_boxes=3, samples=3)
    a = certify_region(paper.SCENARIO_2, *ARGS, lo, hi, **kw).as_dict()
    b = certify_region(paper.SCENARIO_2, *ARGS, lo, hi, **kw).as_dict()
    assert a == b


def test_start_at_the_target_is_unknown_not_a_crash():
    # issue 21 item 2: the tube indexed an empty run; a box on the target is undecided
    t = S1.target
    b = certify_leaf(S1, *ARGS, (*t, 0.0, 0.0), (*t, 0.0, 0.0), rules="corollary",
                     method="tube")
    assert b.clearance_lower_bound is None and "target" in b.reason
    m = certify_region(S1, *ARGS, (*t, 0.0, 0.0), (*t, 0.0, 0.0), rules="corollary",
                       method="tube")
    assert m.verdict == "unknown" and m.area_fractions["unknown"] == 1.0


def test_set_method_dispatch_passes_the_problem(monkeypatch):
    # a stand-in for reach.box_bound: records its arguments, answers like stripes
    import mapof_hybrid.reach as reach
    from mapof_hybrid.model.geometry import Reading
    from mapof_hybrid.model.supervisor import Rules

    seen = []

    def fake_box_bound(scenario, gains, geometry, dwell, lo, hi, *, rules, radius, horizon,
                       reading):
        seen.append((scenario.target, gains, dwell, tuple(lo), tuple(hi), rules, radius,
                     horizon, reading))
        return stripes(scenario, gains, geometry, dwell, lo, hi)

    monkeypatch.setattr(reach, "box_bound", fake_box_bound, raising=False)
    m = certify_region(S1, *ARGS, (0.0, 0.0, 0.0, 0.0), (1.0, 0.05, 0.0, 0.0),
                       rules="prompt", radius=0.07, horizon=30.0, method="set",
                       min_width=0.1, samples=None)
    assert m.method == "set" and m.boxes == 11
    assert m.area_fractions == {"safe": 0.5, "unsafe": 0.25, "mixed": 0.0, "unknown": 0.25}
    t, g, dw, lo, hi, rules, radius, horizon, reading = seen[0]
    assert (t, g, dw, lo, hi) == (S1.target, paper.GAINS, paper.DWELL, (0.0, 0.0, 0.0, 0.0),
                                  (1.0, 0.05, 0.0, 0.0))
    assert rules is Rules.PROMPT and reading is Reading.CORRECTED
    assert (radius, horizon) == (0.07, 30.0)
