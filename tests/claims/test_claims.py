"""Tests of mapof_hybrid.claims.registry: each status re-derived here by an independent route.

Independent route: eigenvalues from ``numpy.roots`` of the characteristic
polynomials, transient constants from a brute-force grid of ``scipy.linalg.expm``
on the 4x4 matrices built here, and Eq. (26)-(28) re-typed.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.linalg import expm

from mapof_hybrid.claims import registry as C
from mapof_hybrid.claims.registry import (
    ClaimResult,
    Status,
    check_claims,
    claim_ids,
    printed_tolerance,
    register,
    status_from_readings,
)
from mapof_hybrid.cli import main
from mapof_hybrid.errors import ParameterError

KE, KZ, KD, KG = 3.77, 20.0, 4.37, 1.90
I2 = np.eye(2)


def _A(k: float) -> np.ndarray:
    return np.kron(np.array([[0.0, 1.0], [k, -KD]]), I2)


def _grid_a(A: np.ndarray, c: float, T: float, n: int = 100) -> float:
    """Grid maximum of ln||e^{At}|| - c t on [0, T], refined by a bounded scalar search."""
    from scipy.optimize import minimize_scalar

    def f(t: float) -> float:
        return math.log(np.linalg.norm(expm(A * t), 2)) - c * t

    ts = np.linspace(0.0, T, n)
    vals = [f(t) for t in ts]
    i = int(np.argmax(vals))
    lo, hi = ts[max(i - 1, 0)], ts[min(i + 1, n - 1)]
    res = minimize_scalar(lambda t: -f(t), bounds=(lo, hi), method="bounded",
                          options={"xatol": 1e-10})
    return max(vals[i], -float(res.fun))


@pytest.fixture(scope="module")
def results() -> dict[str, ClaimResult]:
    return {r.id: r for r in check_claims()}


def test_required_ids_present(results):
    for cid in ("alpha_4", "T_t", "T_D1", "T_D2", "lemma1_equilibrium", "modes_hurwitz"):
        assert cid in results
    for r in results.values():
        assert isinstance(r.status, Status) and r.explanation and r.equation


def test_modes_hurwitz_status(results):
    stable = [np.all(np.roots([1, KD, k]).real < 0) for k in (KE, KG)]
    saddle = np.roots([1, KD, -KZ])
    expected = all(stable) and saddle.max() > 0 > saddle.min()
    assert (results["modes_hurwitz"].status is Status.REPRODUCED) == expected


def test_alpha_4_status(results):
    r = np.roots([1, KD, -KZ])
    printed = max(abs(r.real))  # Eq. (23) as printed
    growth = max(r.real)
    assert printed == pytest.approx(7.16237, abs=1e-5) and growth == pytest.approx(2.79237,
                                                                                     abs=1e-5)
    expected = Status.REPRODUCED if math.isclose(printed, growth) else Status.NOT_REPRODUCED
    assert results["alpha_4"].status is expected


def _independent_constants() -> dict[str, tuple[float, float, float]]:
    """(a, alpha^-, alpha^+) for the 'paper' and 'tight' readings, by grid search."""
    r1, r2, r4 = np.roots([1, KD, KE]), np.roots([1, KD, KG]), np.roots([1, KD, -KZ])
    al1, al2 = min(abs(r1.real)), min(abs(r2.real))
    al4_printed, growth = max(abs(r4.real)), max(r4.real)
    # at the abscissa the sup is a limit: evaluate far out (error e^{-2 w t} ~ 1e-10)
    a1_own = _grid_a(_A(-KE), -al1, 12.0)
    a2 = _grid_a(_A(-KG), -al2, 15.0)
    a4_printed = _grid_a(_A(KZ), al4_printed, 0.5)
    a1_shared = _grid_a(_A(-KE), -al2, 4.0)
    a4_growth = _grid_a(_A(KZ), growth, 3.0)
    am = min(al1, al2)
    return {
        "paper": (max(a1_own, a2, a4_printed), am, al4_printed),
        "tight": (max(a1_shared, a2, a4_growth), am, growth),
    }


@pytest.fixture(scope="module")
def consts():
    return _independent_constants()


def test_T_D1_status_and_values(results, consts):
    rec = results["T_D1"].recomputed
    for lab, (a, am, _) in consts.items():
        td1 = (a + 0.1) / am  # Eq. (27)
        assert rec[lab] == pytest.approx(td1, abs=2e-4)
    ok = {lab: abs((a + 0.1) / am - 1.60) <= 0.005 for lab, (a, am, _) in consts.items()}
    expected = (Status.REPRODUCED if ok["paper"] else
                Status.AMBIGUOUS if any(ok.values()) else None)
    if expected is None:  # neither of these two readings; another label may still match
        assert results["T_D1"].status in (Status.NOT_REPRODUCED, Status.AMBIGUOUS)
        others = [v for k, v in rec.items() if k not in consts]
        if not any(abs(v - 1.60) <= 0.005 for v in others):
            assert results["T_D1"].status is Status.NOT_REPRODUCED
    else:
        assert results["T_D1"].status is expected


def test_T_D2_values(results, consts):
    rec = results["T_D2"].recomputed
    for lab, (a, am, ap) in consts.items():
        assert rec[f"{lab}/theorem"] == pytest.approx((2 * a + ap * 0.5 + 0.1) / am, abs=5e-4)
        assert rec[f"{lab}/corollary"] == pytest.approx((3 * a + ap * 0.5 + 0.1) / am, abs=5e-4)
    if all(abs(v - 6.25) > 0.005 for v in rec.values() if math.isfinite(v)):
        assert results["T_D2"].status is Status.NOT_REPRODUCED


def test_T_t_values(results, consts):
    rec = results["T_t"].recomputed
    for lab, (a, _, ap) in consts.items():
        assert rec[lab] == pytest.approx((math.log(3.0 / 0.05) - a) / ap, abs=2e-4)
    # Eq. (26) under the paper's reading is 0.44, outside 0.5 +- 0.05
    assert abs(rec["paper"] - 0.5) > 0.05
    assert results["T_t"].status is not Status.REPRODUCED


def test_lemma1_equilibrium_status(results):
    from mapof_hybrid.model.geometry import virtual_goals
    from mapof_hybrid.model.paper import GEOMETRY

    eta, zeta = np.array([18.0, -1.0]), np.array([6.0, 0.0])
    g1, _ = virtual_goals(zeta, eta, GEOMETRY)
    b2 = np.concatenate([np.zeros(2), -KG * (g1 - eta)])  # Eq. (18)
    x2 = np.linalg.solve(_A(-KG), -b2)
    printed = np.concatenate([np.zeros(2), eta - g1])  # Eq. (19) as printed
    expected = Status.REPRODUCED if np.allclose(x2, printed) else Status.NOT_REPRODUCED
    assert results["lemma1_equilibrium"].status is expected
    assert np.allclose(x2[2:], 0.0)  # zero velocity, as an equilibrium must have


def test_corollary_constant(results):
    rho = 0.1
    differs = not math.isclose(2 * math.exp(-rho), math.exp(-2 * rho) + math.exp(-rho))
    assert (results["corollary1_constant_c"].status is Status.NOT_REPRODUCED) == differs


def test_printed_tolerance():
    assert printed_tolerance("1.60") == pytest.approx(0.005)
    assert printed_tolerance("0.5") == pytest.approx(0.05)
    assert printed_tolerance("20") == pytest.approx(0.5)
    with pytest.raises(ParameterError):
        printed_tolerance("abc")


def test_status_from_readings():
    assert status_from_readings("1.60", {"paper": 1.603}) is Status.REPRODUCED
    assert status_from_readings("1.60", {"paper": 1.7, "x": 1.596}) is Status.AMBIGUOUS
    assert status_from_readings("1.60", {"paper": 1.7, "x": math.inf}) is Status.NOT_REPRODUCED


def test_register_plugin_and_duplicate():
    @register("_test_claim", "nowhere")
    def _c() -> ClaimResult:
        return ClaimResult("_test_claim", "nowhere", 1.0, 1.0, Status.REPRODUCED, "test")

    try:
        assert "_test_claim" in claim_ids()
        assert check_claims(["_test_claim"])[0].status is Status.REPRODUCED
        with pytest.raises(ParameterError, match="already registered"):
            register("_test_claim", "x")(_c)
    finally:
        C._REGISTRY.pop("_test_claim")


def test_failing_check_becomes_not_checkable():
    @register("_test_broken", "nowhere")
    def _b() -> ClaimResult:
        raise ParameterError("no data")

    try:
        r = check_claims(["_test_broken"])[0]
        assert r.status is Status.NOT_CHECKABLE and "no data" in r.explanation
    finally:
        C._REGISTRY.pop("_test_broken")


def test_unknown_id_raises():
    with pytest.raises(ParameterError, match="unknown claim"):
        check_claims(["nope"])


def test_cli_check_paper(tmp_path, capsys):
    out = tmp_path / "c.json"
    assert main(["check-paper", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    ids = {c["id"] for c in data["claims"]}
    assert {"alpha_4", "T_D1", "T_D2", "T_t"} <= ids
    for c in data["claims"]:
        assert set(c) == {"id", "paper_value", "recomputed", "status", "equation",
                          "explanation"}
    any_bad = any(c["status"] != "reproduced" for c in data["claims"])
    assert main(["check-paper", "--strict"]) == (1 if any_bad else 0)
    assert "T_D1" in capsys.readouterr().out


def test_cli_bounds(tmp_path, capsys):
    out = tmp_path / "b.json"
    assert main(["bounds", "--gains", "paper", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    for lab in ("paper", "tight", "eigvec", "lognorm", "lyapunov"):
        assert lab in text
    data = json.loads(out.read_text())
    assert data["by_label"]["tight"]["alpha_plus"] == pytest.approx(max(np.roots([1, KD, -KZ])))
    assert main(["bounds", "--k-eta", "2.0", "--rho", "0.2"]) == 0
    assert main(["bounds", "--mu", "5.0"]) == 2  # mu >= r_m: ParameterError -> exit 2


def test_registered_plugin_claims_are_checked():
    @register("scenario_test_claim", "Section V-A")
    def _s() -> ClaimResult:
        return ClaimResult("scenario_test_claim", "Section V-A", 0.33, 0.33,
                           Status.REPRODUCED, "test")

    try:
        ids = [r.id for r in check_claims()]
        assert "scenario_test_claim" in ids and "scenario1_t_avoid" in ids
        with pytest.raises(ParameterError, match="already registered"):
            register("scenario_test_claim", "x")(_s)
    finally:
        C._REGISTRY.pop("scenario_test_claim")
