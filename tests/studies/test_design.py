"""Design search and bundles (studies.design, studies.bundle, ``mapof-hybrid design``).

The region certifier is injected: these tests use the FAKE of design_fakes.py (not
sound; the signature of safety.region), so what is tested is the search and the bundle
logic: screening, the Pareto front, the files, their verification and tamper detection.
Independent values: hand-made point sets for the front, the paper's printed starts for
the preset box, the reference simulator (sim.exact.simulate) for the time to target.
"""

from __future__ import annotations

import importlib.util
import json
import math
from dataclasses import replace

import numpy as np
import pytest
from design_fakes import CALLS, EXECUTORS, fake_certify_leaf, fake_certify_region

from mapof_hybrid.cli import main
from mapof_hybrid.errors import CertificateError, MapofError, ParameterError
from mapof_hybrid.model import paper
from mapof_hybrid.model.params import DwellTimes, Gains
from mapof_hybrid.model.supervisor import Rules
from mapof_hybrid.sim.exact import simulate
from mapof_hybrid.studies.bundle import BundleError, bundle_files, verify_bundle
from mapof_hybrid.studies.design import (
    DEFAULT_CERTIFY_REGION,
    CertifierUnavailableError,
    Design,
    DesignBudget,
    ScenarioClass,
    design_search,
    pareto_front,
    resolve_certifier,
)


# --------------------------------------------------------------------------- pure parts
def test_pareto_front_against_brute_force():
    pts = [(10.0, 1.0), (12.0, 2.0), (11.0, 0.5), (15.0, 2.0), (9.0, 0.2), (10.0, 1.0),
           (8.0, math.nan)]
    # (11, .5) dominated by (10, 1); (15, 2) by (12, 2); the duplicate (10, 1) is kept
    # twice (neither strictly dominates); nan is never on the front
    assert pareto_front(pts) == [4, 0, 5, 1]
    rng = np.random.default_rng(1)
    P = [tuple(p) for p in rng.random((40, 2))]
    want = [i for i, (t, c) in enumerate(P)
            if not any(t2 <= t and c2 >= c and (t2, c2) != (t, c) for t2, c2 in P)]
    assert sorted(pareto_front(P)) == want


def test_preset_box_is_the_papers_start_line_with_margins():
    xs = [s[0] for s in paper.SCENARIO_2_STARTS]
    ys = [s[1] for s in paper.SCENARIO_2_STARTS]
    sc = ScenarioClass.preset("scenario2")
    assert sc.lo == (min(xs) - 2, min(ys) - 1, 0.0, 0.0)
    assert sc.hi == (max(xs) + 2, max(ys) + 1, 0.0, 0.0)
    assert sc.scenario.obstacles == paper.SCENARIO_2.obstacles
    s = sc.sample(9)
    assert len(s) == 9 and s[0] == (sc.lo[0], sc.lo[1], 0.0, 0.0)
    assert s[-1] == (sc.hi[0], sc.hi[1], 0.0, 0.0)
    with pytest.raises(ParameterError, match="fixes them"):
        ScenarioClass.preset("scenario2-layouts")
    with pytest.raises(ParameterError, match="sample size"):
        sc.sample(0)


def test_design_record_round_trip_and_bad_input():
    d = Design(paper.GAINS, paper.DWELL, Rules.PROMPT, label="x")
    assert Design.from_dict(d.as_dict()) == d
    assert d.certified_rules == "prompt"
    with pytest.raises(ParameterError, match="rules"):
        Design(paper.GAINS, paper.DWELL, "quick")
    with pytest.raises(ParameterError, match="T_t"):
        Design(paper.GAINS, paper.DWELL, T_t=0.0)
    with pytest.raises(ParameterError, match="gains"):
        Design.from_dict({"dwell": {}})


def test_certifier_resolution():
    with pytest.raises(CertifierUnavailableError, match="not available"):
        resolve_certifier("mapof_hybrid.safety.no_such_module:certify_region")
    with pytest.raises(CertifierUnavailableError):
        resolve_certifier("mapof_hybrid.safety.space:no_such_function")
    with pytest.raises(ParameterError):
        resolve_certifier("no colon")
    assert resolve_certifier(fake_certify_region) is fake_certify_region
    if importlib.util.find_spec("mapof_hybrid.safety.region") is None:
        with pytest.raises(CertifierUnavailableError):
            resolve_certifier(DEFAULT_CERTIFY_REGION)
        with pytest.raises(CertifierUnavailableError):
            design_search(budget=DesignBudget.quick(), candidates=[])
    else:
        assert callable(resolve_certifier(DEFAULT_CERTIFY_REGION))


# --------------------------------------------------------------------------- the search
SC = ScenarioClass.preset("scenario2")
BUDGET = DesignBudget(n_sample=9, falsify_budget=8, refine=1, max_certify=2,
                      k_eta=(2.4, 3.0), k_d=(4.37,), k_g=(paper.GAINS.k_g,), T_D2=(6.25,),
                      rules=(Rules.COROLLARY,))


@pytest.fixture(scope="module")
def search(tmp_path_factory):
    out = tmp_path_factory.mktemp("design")
    CALLS["region"] = 0
    res = design_search(SC, budget=BUDGET, certify_region=fake_certify_region,
                        executor={"out": str(out / "search")}, certified_store={},
                        segments=8)
    return res, out


def test_search_screens_refines_and_certifies(search):
    res, out = search
    keys = [s["key"] for s in res.screened]
    assert len(keys) == len(set(keys))
    assert set(res.references) == {"paper", "prompt", "k_eta limit"}
    assert any(k.startswith("corollary|") and "|2.4|" not in k and "|3.0|" not in k
               and "|3.77|" not in k for k in keys)  # a refined k_eta
    assert (out / "search.coarse.jsonl").exists()
    assert 1 <= len(res.certified) <= BUDGET.max_certify
    assert CALLS["region"] == len(res.certified)  # only survivors reach the certifier
    # the region's boxes run on the search's executor (its "out" is the search's own)
    assert EXECUTORS and all(e == {} for e in EXECUTORS[-CALLS["region"]:])
    for rec in res.certified.values():
        assert next(s for s in res.screened if s["key"] == rec["key"])["passed"]
    assert res.front
    for k in res.front:
        assert res.certified[k]["stability"]["verified"]
        assert res.certified[k]["safety"]["verdict"] == "proved"


def test_designs_that_stay_out_of_security_disks_are_certified_first(search):
    res, _ = search
    ok = [s for s in res.screened if s["passed"] and res.stability[s["key"]]["verified"]]
    assert any(s["sample"]["max_mode4_stay"] > 0 for s in ok)  # both kinds survive
    want = sorted(ok, key=lambda s: (s["sample"]["max_mode4_stay"] > 0,
                                     s["sample"]["median"]))[:BUDGET.max_certify]
    assert set(res.certified) == {s["key"] for s in want}


def test_order_fastest_certifies_the_fastest_survivors_whatever_they_visit(search):
    res, _ = search
    ok = [s for s in res.screened if s["passed"] and res.stability[s["key"]]["verified"]]
    # plus two slow designs whose sampled runs stay out of the security disks
    calm = [Design(replace(paper.GAINS, k_eta=ke, k_d=7.5, k_g=3.0), paper.DWELL,
                   Rules.PROMPT, paper.T_T) for ke in (2.4, 3.0)]
    cands = [Design.from_dict(s["design"]) for s in ok] + calm
    runs = {o: design_search(SC, budget=replace(BUDGET, refine=0, order=o),
                             certify_region=fake_certify_region, candidates=cands,
                             segments=8)
            for o in ("cheap", "fastest")}
    ok2 = [s for s in runs["fastest"].screened
           if s["passed"] and runs["fastest"].stability[s["key"]]["verified"]]
    assert any(s["sample"]["max_mode4_stay"] == 0.0 for s in ok2)
    for o, key in (("fastest", lambda s: s["sample"]["median"]),
                   ("cheap", lambda s: (s["sample"]["max_mode4_stay"] > 0,
                                        s["sample"]["median"]))):
        want = sorted(ok2, key=key)[:BUDGET.max_certify]
        assert set(runs[o].certified) == {s["key"] for s in want}
    assert set(runs["fastest"].certified) != set(runs["cheap"].certified)


def test_an_unknown_order_is_refused():
    with pytest.raises(ParameterError, match="order must be one of cheap, fastest"):
        DesignBudget(order="slowest")


def test_the_region_certificate_gets_the_budgets_box_count_unless_given(search):
    res, _ = search
    cands = [Design.from_dict(rec["design"]) for rec in res.certified.values()]
    seen = []

    def cert(*a, max_boxes=None, **kw):
        seen.append(max_boxes)
        return fake_certify_region(*a, max_boxes=max_boxes, **kw)

    one = replace(BUDGET, max_certify=1, max_boxes=1234, refine=0)
    design_search(SC, budget=one, certify_region=cert, candidates=cands, segments=8)
    design_search(SC, budget=one, certify_region=cert, candidates=cands, segments=8,
                  region_options={"max_boxes": 77})
    assert seen == [1234, 77]


def test_time_to_target_matches_the_reference_simulator(search):
    res, _ = search
    rec = res.certified[res.front[0]]
    d = Design.from_dict(rec["design"])
    ts = []
    for s in SC.sample(BUDGET.n_sample):
        tr = simulate(SC.scenario_at(s), d.gains, SC.geometry, d.dwell, rules=d.rules,
                      horizon=SC.horizon)
        ts.append(tr.time_to_target)
    assert rec["sample"]["median"] == pytest.approx(float(np.median(ts)), rel=1e-9)
    assert rec["sample"]["worst"] == pytest.approx(max(ts), rel=1e-9)


def test_resume_reuses_screening_and_certification(search):
    res, out = search
    store = dict(res.certified)
    calls = CALLS["region"]
    again = design_search(SC, budget=BUDGET, certify_region=fake_certify_region,
                          executor={"out": str(out / "search")}, certified_store=store,
                          segments=8)
    assert CALLS["region"] == calls
    assert again.front == res.front
    assert [s["key"] for s in again.screened] == [s["key"] for s in res.screened]


# --------------------------------------------------------------------------- bundles
@pytest.fixture(scope="module")
def bundle(search):
    res, _ = search
    return bundle_files(res.certified[res.front[0]], SC)


def test_bundle_layout(bundle):
    d = json.loads(bundle["design.json"])
    assert list(d) == ["gains", "dwell", "rules", "geometry", "scenario_class", "safety",
                       "time_to_target", "stability"]
    assert set(d["gains"]) == {"k_eta", "k_zeta", "k_d", "k_g"}
    assert set(d["dwell"]) == {"T_D1", "T_D2"}
    assert set(d["safety"]) == {"verdict", "area_fractions", "clearance_lower_bound"}
    assert set(d["time_to_target"]) == {"median", "worst"}
    assert d["stability"] == {"certificates": ["stability_T_D2.json"], "verified": True}
    assert "Design bundle" in bundle["README.md"]
    w = json.loads(bundle["worst_run.json"])
    assert {"start", "target", "obstacles", "start_velocity"} <= set(w)


def test_bundle_verifies(bundle):
    rep = verify_bundle(bundle, certify_leaf=fake_certify_leaf)
    assert rep.certificates == 1 and rep.conditions > 0
    assert rep.leaves_recertified == 4 and rep.runs_resimulated == BUDGET.n_sample


def _edit(bundle, name, fn):
    files = dict(bundle)
    d = json.loads(files[name])
    fn(d)
    files[name] = json.dumps(d)
    return files


TAMPER = {
    "k_eta": ("design.json", lambda d: d["gains"].update(k_eta=d["gains"]["k_eta"] + 0.01),
              "certificate:against"),
    "k_zeta": ("design.json", lambda d: d["gains"].update(k_zeta=21.0), "certificate:against"),
    "T_D1": ("design.json", lambda d: d["dwell"].update(T_D1=1.5), "dwell"),
    "T_D2": ("design.json", lambda d: d["dwell"].update(T_D2=7.0), "dwell"),
    "rules": ("design.json",
              lambda d: d.update(rules="theorem" if d["rules"] != "theorem" else "prompt"),
              "rules"),
    "cert value": ("stability_T_D2.json", lambda d: d.update(value=5.0), "certificate:value"),
    "cert P": ("stability_T_D2.json",
               lambda d: d["P"]["1"][0][0].__setitem__(0, "1/1000"), "certificate"),
    "cert rules": ("stability_T_D2.json",
                   lambda d: d.update(rules="theorem1" if d["rules"] != "theorem1"
                                      else "prompt"), "certificate"),
    "median": ("design.json", lambda d: d["time_to_target"].update(median=1.0),
               "time_to_target"),
    "verdict": ("design.json", lambda d: d["safety"].update(verdict="violated"), "safety"),
    "leaf bound": ("safety_map.json",
                   lambda d: d["leaves"][0].update(clearance_lower_bound=99.0), "leaf"),
    "fractions": ("safety_map.json", lambda d: d["area_fractions"].update(safe=0.5), "safety"),
    "extra key": ("design.json", lambda d: d.update(note="x"), "format"),
    "verified": ("design.json", lambda d: d["stability"].update(certificates=[]), "stability"),
}


@pytest.mark.parametrize("what", sorted(TAMPER))
def test_tampered_bundle_fails_with_a_named_error(bundle, what):
    name, fn, cond = TAMPER[what]
    files = _edit(bundle, name, fn)
    if what == "fractions":  # keep the summary consistent so the leaves are what fails
        d = json.loads(files["design.json"])
        d["safety"]["area_fractions"]["safe"] = 0.5
        files["design.json"] = json.dumps(d)
    with pytest.raises(BundleError) as exc:
        verify_bundle(files, certify_leaf=fake_certify_leaf)
    assert isinstance(exc.value, CertificateError)
    assert exc.value.condition.startswith(cond), (exc.value.condition, str(exc.value))


def test_missing_file_is_a_format_error(bundle):
    files = dict(bundle)
    del files["stability_T_D2.json"]
    with pytest.raises(BundleError, match="missing"):
        verify_bundle(files, certify_leaf=fake_certify_leaf)


def test_unverified_stability_is_reported_not_hidden():
    """A design whose dwell times cannot be certified (T_D2 below the bracket) says so."""
    from mapof_hybrid.studies.design import certify_candidate

    d = Design(paper.GAINS, DwellTimes(1.6, 2.0), Rules.COROLLARY)
    rec = certify_candidate(d, SC, certify_region=None, segments=4)
    assert rec["stability"]["verified"] is False and rec["stability"]["error"]
    assert rec["safety"] is None


# --------------------------------------------------------------------------- CLI
def test_cli_design_and_verify(tmp_path, capsys):
    out = tmp_path / "bundles"
    argv = ["design", "--quick", "--out", str(out), "--certifier",
            "design_fakes:fake_certify_region", "--quiet"]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "reference paper" in text and "on the front" in text
    dirs = sorted(p for p in out.iterdir() if p.name.startswith("design_"))
    assert dirs
    assert main(["design", "--verify", str(out), "--certify-leaf",
                 "design_fakes:fake_certify_leaf"]) == 0
    assert "verified" in capsys.readouterr().out
    p = dirs[0] / "design.json"
    d = json.loads(p.read_text())
    d["gains"]["k_g"] += 0.1
    p.write_text(json.dumps(d))
    assert main(["design", "--verify", str(dirs[0]), "--certify-leaf",
                 "design_fakes:fake_certify_leaf"]) == 2
    err = capsys.readouterr().err
    assert "bundle rejected" in err and "Traceback" not in err


def test_cli_needs_out_or_verify(capsys):
    assert main(["design"]) == 2
    assert "--out" in capsys.readouterr().err


def test_errors_are_mapof_errors():
    assert issubclass(CertifierUnavailableError, MapofError)
    assert issubclass(BundleError, CertificateError)
    assert Gains  # the public values the records rebuild


def test_outside_rules_counts_switches_the_certificate_does_not_allow():
    from mapof_hybrid.model.geometry import Zone
    from mapof_hybrid.model.params import Mode
    from mapof_hybrid.sim.trajectory import SwitchEvent
    from mapof_hybrid.studies.design import outside_rules

    def ev(t, a, b):
        return SwitchEvent(t, Mode(a), Mode(b), Zone(b), 0)

    d = Design(paper.GAINS, paper.DWELL, Rules.COROLLARY)  # T_D1 1.6, T_D2 6.25
    ok = [ev(0.3, 1, 2), ev(0.8, 2, 4), ev(1.2, 4, 2), ev(7.5, 2, 1)]
    assert outside_rules(ok, d) == 0  # 2 -> 4 at once; 4 -> 2*; 2* held 6.3 s >= T_D2
    early = [ev(0.3, 1, 2), ev(0.8, 2, 4), ev(1.2, 4, 2), ev(2.0, 2, 4)]
    assert outside_rules(early, d) == 1  # 2* -> 4 after 0.8 s < T_D2 (Eq. 11 allows it)
    fast = [ev(0.3, 1, 3), ev(1.0, 3, 1), ev(1.5, 1, 2)]
    assert outside_rules(fast, d) == 2  # 3 -> 1 and 1 -> 2 before T_D1
    assert outside_rules(fast, Design(paper.GAINS, paper.DWELL, Rules.PROMPT)) == 1


def test_cli_screen_only_and_missing_certifier(tmp_path, capsys):
    out = tmp_path / "s"
    assert main(["design", "--quick", "--screen-only", "--out", str(out), "--quiet",
                 "--sample", "4", "--falsify-budget", "0"]) == 0
    summary = json.loads((out / "search_summary.json").read_text())
    assert summary["front"] == [] and summary["screened"]
    assert "no design on the front" in capsys.readouterr().out
    rc = main(["design", "--quick", "--out", str(out), "--quiet", "--certifier",
               "mapof_hybrid.safety.no_such_module:certify_region"])
    assert rc == 2 and "not available" in capsys.readouterr().err


def test_region_map_is_stored_as_plain_json():
    from mapof_hybrid.studies.design import _json_map

    class Map:
        def as_dict(self):
            return {"verdict": "violated", "clearance_lower_bound": np.float64(0.01),
                    "counterexample": paper.SCENARIO_2.with_start((-5.0, 0.5)),
                    "leaves": [{"lo": np.zeros(4), "hi": np.ones(4), "label": "unsafe"}],
                    "area_fractions": {"unsafe": 1.0}}

    d = _json_map(Map())
    assert json.loads(json.dumps(d)) == d
    assert d["counterexample"]["start"] == [-5.0, 0.5]
    assert d["leaves"][0]["hi"] == [1.0, 1.0, 1.0, 1.0]


def test_coarse_grid_is_the_product():
    from mapof_hybrid.studies.design import coarse_grid

    b = DesignBudget(k_eta=(2.0, 3.0), k_d=(4.0,), k_g=(1.9, 3.0), T_D1=(1.0, 2.0),
                     T_D2=(1.5, 6.0), rules=(Rules.PROMPT, Rules.THEOREM))
    g = coarse_grid(b)
    assert len(g) == 2 * 2 * 1 * 2 * 2 * 2 == len({d.key for d in g})
    assert all(d.dwell.T_D2 >= d.dwell.T_D1 for d in g)
    assert {d.gains.k_zeta for d in g} == {paper.GAINS.k_zeta}
    assert {d.gains.k_g for d in g} == {1.9, 3.0}


@pytest.mark.parametrize("key", ["gains", "dwell", "rules", "geometry", "scenario_class",
                                 "safety", "time_to_target", "stability"])
@pytest.mark.parametrize("bad", [None, "x", [], 5, {}])
def test_malformed_design_json_is_a_named_error(bundle, key, bad):
    files = _edit(bundle, "design.json", lambda d: d.update({key: bad}))
    with pytest.raises(BundleError):
        verify_bundle(files, certify_leaf=fake_certify_leaf)


@pytest.mark.parametrize("name", ["../design.json", "/etc/passwd", 3, ".hidden"])
def test_certificate_names_stay_in_the_bundle(bundle, name):
    files = _edit(bundle, "design.json", lambda d: d["stability"].update(certificates=[name]))
    with pytest.raises(BundleError, match="plain names"):
        verify_bundle(files, certify_leaf=fake_certify_leaf)


def test_screening_rejects_the_colliding_paper_design_and_raises_T_t():
    """On the 64-start grid the paper's design comes within mu of an obstacle (checked
    on the reference simulator); the k_eta limit's longest mode-4 stay exceeds 0.5 s, so
    its T_t is raised to the next ladder value."""
    from mapof_hybrid.studies.design import reference_designs, screen_task

    refs = {d.label: d for d in reference_designs()}
    task = {"scenario_class": SC.as_dict(), "n_sample": 64, "falsify_budget": 0,
            "T_t_ladder": [0.75, 1.0], "seed": 0}
    out = screen_task({**task, "key": "p", "design": refs["paper"].as_dict()})
    assert not out["passed"] and "within" in out["reason"]
    starts = SC.sample(64)
    worst = min(range(64), key=lambda i: _exact_clearance(starts[i], refs["paper"]))
    assert _exact_clearance(starts[worst], refs["paper"]) < SC.radius
    lim = screen_task({**task, "key": "l", "design": refs["k_eta limit"].as_dict()})
    assert lim["passed"] and lim["sample"]["max_mode4_stay"] > 0.5
    assert lim["design"]["T_t"] == 0.75


def _exact_clearance(s, d):
    from mapof_hybrid.sim.clearance import trajectory_clearance

    tr = simulate(SC.scenario_at(s), d.gains, SC.geometry, d.dwell, rules=d.rules,
                  horizon=SC.horizon)
    return trajectory_clearance(tr).distance


def test_region_progress_reaches_the_user_as_lines_not_box_counts():
    # the region certifier reports boxes decided (ints); certify_candidate's progress
    # prints lines (str): a certifier that ticks 300 boxes gives one line, no TypeError
    from mapof_hybrid.studies.design import certify_candidate

    def ticking(*a, progress=None, **k):
        for _ in range(3):
            progress(100)
        return fake_certify_region(*a, **k)

    said = []
    rec = certify_candidate(Design(paper.GAINS, paper.DWELL, Rules.PROMPT), SC,
                            certify_region=ticking, segments=8, progress=said.append)
    assert rec["safety"] is not None
    assert sum("boxes of the region map decided" in s for s in said) == 1
    assert "300 boxes" in next(s for s in said if "boxes" in s)
