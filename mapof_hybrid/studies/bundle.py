"""Design bundles: the evidence of one certified design, and its solver-free re-check.

:func:`bundle_files` turns a certified record of :func:`mapof_hybrid.studies.design.design_search`
into the files of one bundle directory (name -> text; the CLI writes them):

``design.json``
    ``gains`` (``k_eta``, ``k_zeta``, ``k_d``, ``k_g``), ``dwell`` (``T_D1``, ``T_D2``),
    ``rules``, ``geometry``, ``scenario_class``, ``safety`` (``verdict``,
    ``area_fractions``, ``clearance_lower_bound``), ``time_to_target`` (``median``,
    ``worst`` over the fixed sample of starts), ``stability`` (``certificates``: file
    names, ``verified``).
``stability_T_D2.json``
    The LMI dwell certificate of the design's rule and dwell times
    (:class:`~mapof_hybrid.certify.verify.DwellCertificate`, verifies ``against=`` the
    gains; ``T_t`` is in its claim).
``safety_map.json``
    The region certificate: verdict, leaves (box, label, bounds), area fractions.
``sample.json``, ``worst_run.json``
    The starts of the objective with their times; the slowest run as a scenario file
    (``simulate --scenario worst_run.json`` replays it for the corollary / theorem
    rules; every rule set through the Python API, see the README).
``README.md``
    The numbers, in words.

:func:`verify_bundle` re-checks a bundle without the solver: every certificate against
the bundle's gains, rule and dwell times, every safe leaf re-certified through the
injected ``certify_leaf``, the safety summary against the map, the time to target by
re-simulating the sample. Any failure is a :class:`BundleError` naming what failed.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from ..errors import CertificateError, MapofError
from .design_screen import sample_runs
from .design_space import (
    CERTIFIED_RULES,
    DEFAULT_CERTIFY_LEAF,
    Design,
    ScenarioClass,
    resolve_certifier,
)

__all__ = ["BUNDLE_FILES", "BundleError", "BundleReport", "bundle_files", "verify_bundle"]

#: Files every bundle has.
BUNDLE_FILES = ("design.json", "stability_T_D2.json", "safety_map.json", "sample.json",
                "worst_run.json", "README.md")
DESIGN_KEYS = ("gains", "dwell", "rules", "geometry", "scenario_class", "safety",
               "time_to_target", "stability")
#: Relative tolerance of a re-simulated time to target (the same exact runs).
TIME_RTOL = 1e-9


class BundleError(CertificateError):
    """A bundle that does not re-verify; ``condition`` names the part."""


def _fail(condition: str, msg: str) -> BundleError:
    return BundleError(f"bundle rejected ({condition}): {msg}", condition=condition)


def bundle_files(record: Mapping[str, Any], sclass: ScenarioClass) -> dict[str, str]:
    """The files of one bundle from a certified record (see the module docstring)."""
    from ..safety.evaluate import scenario_record

    d = Design.from_dict(record["design"])
    stab, safety, sample = record["stability"], record["safety"], record["sample"]
    g = sclass.geometry
    sm = {} if safety is None else dict(safety)
    design = {
        "gains": d.as_dict()["gains"],
        "dwell": d.as_dict()["dwell"],
        "rules": d.rules.value,
        "geometry": {"r_m": g.r_m, "r_d": g.r_d, "goal_offset": g.goal_offset},
        "scenario_class": sclass.as_dict(),
        "safety": {"verdict": sm.get("verdict", "not certified"),
                   "area_fractions": sm.get("area_fractions"),
                   "clearance_lower_bound": sm.get("clearance_lower_bound")},
        "time_to_target": {"median": sample["median"], "worst": sample["worst"]},
        "stability": {"certificates": ["stability_T_D2.json"] if stab["certificate"] else [],
                      "verified": bool(stab["verified"])},
    }
    starts = sclass.sample(sample["n"])
    worst = sclass.scenario_at(sample["worst_start"], f"{sclass.name} worst start")
    wr = scenario_record(worst)
    wr["replay"] = {"design": d.as_dict(), "horizon": sclass.horizon,
                    "time_to_target": sample["times"][sample["worst_index"]]}
    safety_map = {**sm, "rules": d.rules.value, "radius": sclass.radius,
                  "horizon": sclass.horizon} if safety is not None else {
        "verdict": "not certified", "leaves": []}
    out = {
        "design.json": json.dumps(design, indent=2),
        "stability_T_D2.json": json.dumps(stab["certificate"], indent=1)
        if stab["certificate"] else json.dumps({"error": stab["error"]}),
        "safety_map.json": json.dumps(safety_map, indent=1),
        "sample.json": json.dumps({
            "starts": [list(s) for s in starts], "time_to_target": sample["times"],
            "min_clearance": sample["min_clearance"],
            "max_mode4_stay": sample["max_mode4_stay"],
            "runs_outside_certified_rules": sample.get("runs_outside_certified_rules")},
            indent=1),
        "worst_run.json": json.dumps(wr, indent=2),
    }
    out["README.md"] = _readme(design, stab, d, sample)
    return out


def _fmt(v: Any) -> str:
    return "-" if v is None else f"{v:.4g}" if isinstance(v, float) else str(v)


def _readme(design: Mapping[str, Any], stab: Mapping[str, Any], d: Design,
            sample: Mapping[str, Any]) -> str:
    g, w, s, t = design["gains"], design["dwell"], design["safety"], design["time_to_target"]
    fr = s["area_fractions"] or {}
    lines = [
        f"# Design bundle: rules {d.rules.value}",
        "",
        f"Gains k_eta = {g['k_eta']:.6g}, k_zeta = {g['k_zeta']:.6g}, k_d = {g['k_d']:.6g}, "
        f"k_g = {g['k_g']:.6g}; T_D1 = {w['T_D1']:.6g} s, T_D2 = {w['T_D2']:.6g} s; "
        f"T_t = {d.T_t:g} s assumed in mode 4 by the stability certificate.",
        "",
        f"- Reach-avoid over the start box {design['scenario_class']['start_lo']} .. "
        f"{design['scenario_class']['start_hi']}: **{s['verdict']}**, certified clearance "
        f">= {_fmt(s['clearance_lower_bound'])} m (radius "
        f"{design['scenario_class']['radius']} m); area fractions "
        + ", ".join(f"{k} {v:.4g}" for k, v in fr.items()) + ".",
        f"- Stability (LMI, rules {CERTIFIED_RULES[d.rules]}): "
        f"{'verified' if stab['verified'] else 'NOT certified: ' + stab['error']}.",
        f"- Time to target over the fixed sample of starts: median {_fmt(t['median'])} s, "
        f"worst {_fmt(t['worst'])} s (exact runs; a sample, not a bound).",
        f"- Over the sample: longest mode-4 stay {_fmt(sample['max_mode4_stay'])} s (the "
        f"certificate assumes <= T_t = {d.T_t:g} s); "
        f"{_fmt(sample.get('runs_outside_certified_rules'))} of {sample['n']} runs make a "
        "switch the certified rules do not allow (Eq. 11 lets a mode entered from 4 "
        "re-enter 4 before T_D2; docs/design.md), so the stability certificate covers "
        "the others.",
        "",
        "Re-check without the solver: `mapof-hybrid design --verify DIR`.",
        "Replay the slowest run: `simulate --scenario worst_run.json` with the gains above "
        "(corollary / theorem rules), or in Python: "
        "`SimSettings(gains, geometry, dwell, rules=...).simulate(scenario)` "
        "(`mapof_hybrid.safety.evaluate`).",
        "",
    ]
    return "\n".join(lines)


# --------------------------------------------------------------------------- verify
@dataclass(frozen=True)
class BundleReport:
    """What :func:`verify_bundle` checked."""

    certificates: int
    conditions: int
    leaves_recertified: int
    runs_resimulated: int
    verdict: str

    def summary(self) -> str:
        return (f"{self.certificates} certificate(s) ({self.conditions} conditions), "
                f"{self.leaves_recertified} safe leaves re-certified, "
                f"{self.runs_resimulated} runs re-simulated; reach-avoid {self.verdict}")


def _load(files: Mapping[str, str], name: str) -> Any:
    if name not in files:
        raise _fail("format", f"{name} is missing")
    try:
        return json.loads(files[name])
    except (json.JSONDecodeError, RecursionError, ValueError) as exc:
        raise _fail("format", f"{name} is not JSON: {exc}") from None


def _same(a: Any, b: Any) -> bool:
    if a is None or b is None:
        return a is b
    if isinstance(a, Mapping) and isinstance(b, Mapping):
        return set(a) == set(b) and all(_same(a[k], b[k]) for k in a)
    try:
        return math.isclose(float(a), float(b), rel_tol=TIME_RTOL, abs_tol=1e-12)
    except (TypeError, ValueError):
        return bool(a == b)


def _check_stability(dj: Mapping[str, Any], files: Mapping[str, str],
                     design: Design) -> tuple[int, int]:
    from ..certify.verify import DwellCertificate

    st = dj["stability"]
    names = st.get("certificates") if isinstance(st, Mapping) else None
    if not isinstance(names, list):
        raise _fail("format", "stability.certificates must list the certificate files")
    if st.get("verified") and not names:
        raise _fail("stability", "verified is true but no certificate file is listed")
    n = 0
    for name in names:
        if not isinstance(name, str) or "/" in name or "\\" in name or name.startswith("."):
            raise _fail("format", f"certificate file names must be plain names in the bundle, "
                        f"got {name!r:.60}")
        try:
            c = DwellCertificate.from_dict(_load(files, name))
            rep = c.verify(against=design.gains)
        except BundleError:
            raise
        except CertificateError as exc:
            raise _fail(f"certificate:{exc.condition or '?'}",
                        f"{name} against the bundle's gains: {exc}") from None
        want = CERTIFIED_RULES[design.rules]
        if c.rules != want:
            raise _fail("rules", f"{name} certifies the rules {c.rules!r}; the bundle's rule "
                        f"{design.rules.value!r} is certified under {want!r}")
        T_D1 = c.params.get("T_D1") if isinstance(c.params, Mapping) else None
        if T_D1 != Fraction(design.dwell.T_D1) or Fraction(c.value) != Fraction(
                design.dwell.T_D2):
            raise _fail("dwell", f"{name} certifies T_D1 = {float(T_D1 or 0):.6g} s, "
                        f"T_D2 = {c.value:.6g} s; the bundle says {design.dwell.T_D1:.6g}, "
                        f"{design.dwell.T_D2:.6g} s")
        n += rep.n_conditions
    if not st.get("verified") and names:
        raise _fail("stability", "certificates are listed but verified is false")
    return len(names), n


def _volume(lo: np.ndarray, hi: np.ndarray, free: np.ndarray) -> float:
    return float(np.prod((hi - lo)[free])) if free.any() else 1.0


def _check_safety(dj: Mapping[str, Any], files: Mapping[str, str], design: Design,
                  sclass: ScenarioClass,
                  certify_leaf: str | Callable[..., Any] | None) -> int:
    sm = _load(files, "safety_map.json")
    s = dj["safety"]
    if not isinstance(sm, Mapping) or not isinstance(s, Mapping):
        raise _fail("format", "safety and safety_map.json must be objects")
    for k in ("verdict", "area_fractions", "clearance_lower_bound"):
        if not _same(s.get(k), sm.get(k)):
            raise _fail("safety", f"design.json safety.{k} = {s.get(k)!r} differs from the "
                        f"safety map's {sm.get(k)!r}")
    if s.get("verdict") == "not certified":
        return 0
    if sm.get("rules") != design.rules.value:
        raise _fail("rules", f"the safety map was certified for the rules {sm.get('rules')!r}, "
                    f"the bundle says {design.rules.value!r}")
    leaves = sm.get("leaves")
    if not isinstance(leaves, list) or not leaves:
        raise _fail("safety", "the safety map has no leaves")
    R_lo, R_hi = np.array(sclass.lo), np.array(sclass.hi)
    free = R_hi > R_lo
    total = _volume(R_lo, R_hi, free)
    areas: dict[str, float] = {"safe": 0.0, "unsafe": 0.0, "mixed": 0.0, "unknown": 0.0}
    boxes = []
    for i, lf in enumerate(leaves):
        try:
            lo, hi = np.array(lf["lo"], float), np.array(lf["hi"], float)
            label = lf["label"]
        except (KeyError, TypeError, ValueError):
            raise _fail("format", f"leaf {i} needs lo, hi and label") from None
        if lo.shape != (4,) or hi.shape != (4,) or np.any(lo > hi) or np.any(lo < R_lo) \
                or np.any(hi > R_hi) or label not in areas:
            raise _fail("safety", f"leaf {i} ({lf.get('lo')} .. {lf.get('hi')}, {label!r}) is "
                        "not a labelled box inside the region")
        areas[label] += _volume(lo, hi, free) / total
        boxes.append((lo, hi))
    for k, v in areas.items():
        if not math.isclose(v, float((s["area_fractions"] or {}).get(k, 0.0)), abs_tol=1e-9):
            raise _fail("safety", f"the leaves give the {k} fraction {v:.12g}, the bundle "
                        f"says {(s['area_fractions'] or {}).get(k)!r}")
    if not math.isclose(sum(areas.values()), 1.0, abs_tol=1e-9):
        raise _fail("safety", f"the leaves cover {sum(areas.values()):.12g} of the region")
    lo_all = np.array([b[0] for b in boxes])[:, free]
    hi_all = np.array([b[1] for b in boxes])[:, free]
    for i in range(len(boxes)):
        ov = np.all((np.minimum(hi_all[i], hi_all) - np.maximum(lo_all[i], lo_all)) > 1e-12,
                    axis=1)
        ov[i] = False
        if ov.any():
            raise _fail("safety", f"leaves {i} and {int(np.argmax(ov))} overlap")
    verdict = s["verdict"]
    if verdict == "proved" and areas["safe"] < 1.0 - 1e-9:
        raise _fail("safety", "verdict proved but not every leaf is safe")
    safe = [(i, lf) for i, lf in enumerate(leaves) if lf["label"] == "safe"]
    stored = [lf.get("clearance_lower_bound") for _, lf in safe]
    if safe and s["clearance_lower_bound"] is not None and \
            s["clearance_lower_bound"] > min(float(v) for v in stored) + 1e-12:
        raise _fail("safety", f"clearance_lower_bound {s['clearance_lower_bound']} exceeds the "
                    "smallest leaf bound")
    if not safe:
        return 0
    fn = resolve_certifier(DEFAULT_CERTIFY_LEAF if certify_leaf is None else certify_leaf)
    method = sm.get("method", "set")
    for i, lf in safe:
        b = fn(sclass.scenario, design.gains, sclass.geometry, design.dwell,
               tuple(lf["lo"]), tuple(lf["hi"]), rules=design.rules.value,
               radius=sclass.radius, horizon=sclass.horizon, method=method)
        lb = b.clearance_lower_bound
        ok_time = b.reaches_target or (verdict == "proved_until"
                                       and b.t_claim >= float(sm.get("t_claim") or math.inf))
        if lb is None or lb <= sclass.radius or not ok_time:
            raise _fail("leaf", f"safe leaf {i} {lf['lo']} .. {lf['hi']} does not re-certify: "
                        f"lower bound {lb}, reaches_target {b.reaches_target} ({b.reason})")
        if lf.get("clearance_lower_bound") is None or \
                lb < float(lf["clearance_lower_bound"]) - 1e-9:
            raise _fail("leaf", f"safe leaf {i}: re-certified lower bound {lb:.9g} m is below "
                        f"the stored {lf.get('clearance_lower_bound')!r}")
    return len(safe)


def _check_time(dj: Mapping[str, Any], files: Mapping[str, str], design: Design,
                sclass: ScenarioClass) -> int:
    sj = _load(files, "sample.json")
    try:
        starts = [tuple(float(v) for v in s) for s in sj["starts"]]
    except (KeyError, TypeError, ValueError):
        raise _fail("format", "sample.json needs starts") from None
    n = len(starts)
    if n == 0 or starts != [tuple(s) for s in sclass.sample(n)]:
        raise _fail("time_to_target", "sample.json's starts are not the fixed sample of the "
                    "scenario class")
    runs = sample_runs(design, sclass, n)
    t = dj["time_to_target"]
    for k in ("median", "worst"):
        if not _same(t.get(k), runs[k]):
            raise _fail("time_to_target", f"{k} {t.get(k)!r} s; re-simulated {runs[k]!r} s")
    wr = _load(files, "worst_run.json")
    if list(wr.get("start", [])) != list(runs["worst_start"][:2]):
        raise _fail("time_to_target", "worst_run.json is not the slowest sampled start")
    return n


def verify_bundle(files: Mapping[str, str], *,
                  certify_leaf: str | Callable[..., Any] | None = None) -> BundleReport:
    """Re-check one bundle (module docstring); ``files`` maps file name -> text.

    Parameters
    ----------
    files : mapping
    certify_leaf : callable or ``"module:function"``, optional
        The leaf method (signature of ``safety.region.certify_leaf``); default
        :data:`~mapof_hybrid.studies.design.DEFAULT_CERTIFY_LEAF`, needed only when the
        map has safe leaves.

    Raises
    ------
    BundleError
        Any part fails; ``condition`` is ``format``, ``rules``, ``dwell``,
        ``certificate:<condition>``, ``stability``, ``safety``, ``leaf`` or
        ``time_to_target``.
    CertifierUnavailableError
        Safe leaves but no leaf method installed.
    """
    dj = _load(files, "design.json")
    if not isinstance(dj, Mapping) or set(dj) != set(DESIGN_KEYS):
        got = sorted(dj) if isinstance(dj, Mapping) else type(dj).__name__
        raise _fail("format", f"design.json must have exactly the keys {list(DESIGN_KEYS)}, "
                    f"got {got}")
    for k in ("gains", "dwell", "scenario_class", "safety", "time_to_target", "stability",
              "geometry"):
        if not isinstance(dj[k], Mapping):
            raise _fail("format", f"design.json: {k} must be an object, got {dj[k]!r:.40}")
    try:
        design = Design.from_dict(dj)
        sclass = ScenarioClass.from_dict(dj["scenario_class"])
    except MapofError as exc:
        raise _fail("format", f"design.json: {exc}") from None
    g = sclass.geometry
    if not _same(dj["geometry"], {"r_m": g.r_m, "r_d": g.r_d, "goal_offset": g.goal_offset}):
        raise _fail("format", "geometry differs from the scenario class's")
    ncert, ncond = _check_stability(dj, files, design)
    nleaf = _check_safety(dj, files, design, sclass, certify_leaf)
    nrun = _check_time(dj, files, design, sclass)
    return BundleReport(ncert, ncond, nleaf, nrun, str(dj["safety"]["verdict"]))
