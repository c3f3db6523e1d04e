"""LMI dwell-time certificates: brackets, convergence of the PWL method, faults.

Independent checks: residual eigenvalues of the LMIs recomputed with numpy /
scipy.linalg.expm from the returned matrices, the spectral radius of each
destabilising witness recomputed with scipy, a common quadratic Lyapunov
function checked by hand, and the Kronecker identity for the 4x4 modes.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from scipy.linalg import expm

import mapof_hybrid.certify.lmi as lmi
from mapof_hybrid.certify.lmi import (
    certify,
    max_unstable_dwell,
    min_dwell_time,
    min_recovery_dwell,
)
from mapof_hybrid.certify.switching_graph import SwitchingGraph, dwell_automaton, mapof_graph
from mapof_hybrid.certify.verify import DwellCertificate, to_fractions
from mapof_hybrid.errors import CertificateError, ParameterError
from mapof_hybrid.model.modes import block_matrix, mode_matrices
from mapof_hybrid.model.paper import GAINS

PAIR_1 = [[[0, 1], [-2, -1]], [[0, 1], [-9, -1]]]
PAIR_2 = [[[0, 1], [-10, -1]], [[0, 1], [-0.1, -0.5]]]
A_S = [[-2, 1], [5, -3]]
A_U = [[0.1, 0], [0.1, 0.2]]


def _f(M):
    return np.array([[float(v) for v in r] for r in M])


def _rho(cert, wit):
    M = np.eye(len(cert.A[1]))
    for name, t in zip(wit["locations"], wit["dwells"], strict=True):
        M = expm(_f(cert.A[cert.automaton.location(name).mode]) * t) @ M
    return max(abs(np.linalg.eigvals(M)))


def _gc_residuals(cert):
    """Largest eigenvalue of every Geromel-Colaneri inequality, recomputed in floats."""
    worst = -np.inf
    for e in cert.automaton.edges:
        src = cert.automaton.location(e.src)
        A = _f(cert.A[src.mode])
        E = expm(A * float(src.horizon))
        Pi, Pj = _f(cert.P[e.src][0]), _f(cert.P[e.dst][0])
        worst = max(worst, np.linalg.eigvalsh(E.T @ Pj @ E - Pi)[-1],
                    np.linalg.eigvalsh(A.T @ Pi + Pi @ A)[-1])
    return worst


@pytest.mark.parametrize("pair", [PAIR_1, PAIR_2], ids=["pair1", "pair2"])
def test_expm_bracket(pair):
    cert = min_dwell_time(pair, tol=1e-4)
    cert.verify()
    assert _gc_residuals(cert) < 0.0
    assert cert.witness is not None and _rho(cert, cert.witness) > 1.0
    assert cert.witness["rigorous"]  # interval arithmetic proves rho > 1
    assert 0.0 < cert.lower_bound <= cert.value
    # both pairs have a tight bracket; a loose one would mean a broken search
    assert cert.value - cert.lower_bound < 0.1 * cert.value


def test_pwl_approaches_expm():
    ref = min_dwell_time(PAIR_1, tol=1e-3, lower_bound=False).value
    vals = [
        min_dwell_time(PAIR_1, method="pwl", segments=K, tol=1e-3, lower_bound=False).value
        for K in (1, 4, 16)
    ]
    assert vals[0] > vals[1] > vals[2] >= ref - 2e-3
    assert vals[2] - ref < 0.05 * ref


def test_common_quadratic_lyapunov_gives_zero_dwell():
    pair = [[[-1, 0], [0, -2]], [[-2, 1], [0, -1]]]
    # P = I is common: A + A' < 0 for both (eigenvalues -2, -4 and -3 +- sqrt(2))
    assert all(np.linalg.eigvalsh(np.add(A, np.transpose(A)))[-1] < 0 for A in pair)
    cert = min_dwell_time(pair, tol=1e-4)
    assert cert.value <= 2e-4
    assert cert.lower_bound == 0.0 and cert.witness is None


def test_mode_dependent_not_worse():
    common = min_dwell_time(PAIR_1, tol=1e-3, lower_bound=False)
    md = min_dwell_time(PAIR_1, tol=1e-3, mode_dependent=True)
    Ts = [float(loc.horizon) for loc in md.automaton.locations]
    assert max(Ts) <= common.value + 1e-12
    md.verify()


def test_unstable_pair_bracket_and_convergence():
    c4 = max_unstable_dwell([A_S], [A_U], T_min=1.0, segments=4, lower_bound=False)
    c16 = max_unstable_dwell([A_S], [A_U], T_min=1.0, segments=16)
    c16.verify()
    assert 0.0 < c4.value < c16.value <= c16.upper_bound
    assert _rho(c16, c16.witness) > 1.0 and c16.witness["rigorous"]
    assert max(c16.witness["dwells"][k] for k, n in enumerate(c16.witness["locations"])
               if n.startswith("u")) == pytest.approx(c16.upper_bound)


def test_kron_certificate_is_one_for_the_4x4_modes():
    blocks = {m: block_matrix(GAINS, m) for m in (1, 2)}
    cert = min_dwell_time(blocks, tol=1e-3, lower_bound=False)
    lifted = cert.kron(2)
    lifted.verify()
    As4 = mode_matrices(GAINS)
    assert all(lifted.A[m] == to_fractions(As4[m]) for m in (1, 2))
    direct = min_dwell_time({m: As4[m] for m in (1, 2)}, tol=1e-3, lower_bound=False)
    assert direct.value == pytest.approx(cert.value, abs=2e-3)


def test_recovery_dwell_paper_gains():
    cert = min_recovery_dwell(GAINS, T_D1=1.6, T_t=0.5, segments=8)
    cert.verify()
    assert 1.6 <= cert.lower_bound <= cert.value
    assert _rho(cert, cert.witness) > 1.0 and cert.witness["rigorous"]
    # the witness respects the rules it refutes: mode 4 at most T_t
    for name, t in zip(cert.witness["locations"], cert.witness["dwells"], strict=True):
        if name == "4":
            assert t <= 0.5 + 1e-12


def test_eq11_rules_cannot_be_certified():
    with pytest.raises(CertificateError, match="divergent cycle .* whatever T_D2"):
        min_recovery_dwell(GAINS, T_D1=1.6, T_t=0.5, segments=2, rules="eq11", T_max=8.0,
                           tol=0.5, lower_bound=False)


# ----------------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "As, match",
    [
        ([[[0, 1], [2, -1]], [[0, 1], [-9, -1]]], "Hurwitz"),
        ([[[0, 1], [-2, -1]], [[-1.0]]], "same shape"),
        ([[[0, 1], [-2, float("nan")]]], "finite"),
        ([[[0, 1, 2], [-2, -1, 0]]], "square"),
        ([], "at least one"),
    ],
)
def test_bad_matrices(As, match):
    with pytest.raises(ParameterError, match=match):
        min_dwell_time(As)


def test_bad_options():
    with pytest.raises(ParameterError, match="method"):
        min_dwell_time(PAIR_1, method="sos")
    with pytest.raises(ParameterError, match="tol"):
        min_dwell_time(PAIR_1, tol=0.0)
    with pytest.raises(ParameterError, match="Hurwitz; pass it among the stable"):
        max_unstable_dwell([A_S], [A_S], T_min=1.0)
    with pytest.raises(ParameterError, match="T_min"):
        max_unstable_dwell([A_S], [A_U], T_min=-1.0)
    with pytest.raises(ParameterError, match="stable modes only"):
        certify([A_S, A_U], lmi.unstable_dwell_automaton(1, 1, T_min=1, T_u=1), method="expm")


def test_no_dwell_time_within_range():
    with pytest.raises(CertificateError, match="T_max = 1 s") as exc:
        min_dwell_time(PAIR_2, T_max=1.0)
    assert exc.value.status is not None


def test_solver_failure_is_a_certificate_error(monkeypatch):
    import cvxpy as cp

    import mapof_hybrid.certify.cvx_model as cvx_model

    def broken(prob):
        raise cp.error.SolverError("injected failure")

    monkeypatch.setattr(cvx_model, "_solve_problem", broken)
    with pytest.raises(CertificateError, match="injected failure") as exc:
        min_dwell_time(PAIR_1, route="reference")
    assert exc.value.status == "solver_error"


def _fake_clarabel(kind):
    """A Clarabel stand-in: raises, fails, or claims success with NaN / inf / garbage."""
    import mapof_hybrid.certify.conic as conic

    real = conic._clarabel_solve

    def fake(P, q, A, b, cones):
        if kind == "raise":
            raise RuntimeError("injected crash")
        if kind == "fail":
            return "NumericalError", np.zeros(len(q))
        status, x = real(P, q, A, b, cones)
        if kind == "nan":
            x = x.copy()
            x[1] = np.nan
        elif kind == "inf":
            x = x.copy()
            x[-1] = np.inf
        elif kind == "identity":  # keep the margin, replace every P by I
            x = x.copy()
            x[1:] = np.tile([1.0, 0.0, 1.0], (len(x) - 1) // 3)
        return status, x

    return fake


@pytest.mark.parametrize("kind", ["raise", "fail", "nan", "inf"])
@pytest.mark.parametrize("fn", ["dwell", "recovery", "certify"])
def test_solver_faults_are_certificate_errors(monkeypatch, kind, fn):
    import mapof_hybrid.certify.conic as conic

    monkeypatch.setattr(conic, "_clarabel_solve", _fake_clarabel(kind))
    with pytest.raises(CertificateError) as exc:
        if fn == "dwell":
            min_dwell_time(PAIR_1, tol=0.1, lower_bound=False)
        elif fn == "recovery":
            min_recovery_dwell(GAINS, T_D1=1.6, T_t=0.5, segments=4, tol=0.5, T_max=8.0,
                               lower_bound=False)
        else:
            certify(PAIR_1, dwell_automaton(SwitchingGraph.complete((1, 2)), 1.0), segments=2)
    assert not isinstance(exc.value, ParameterError)
    want = {"raise": "solver_error", "fail": "NumericalError", "nan": "optimal",
            "inf": "optimal"}[kind]
    assert exc.value.status is not None and exc.value.status.startswith(want), exc.value.status


def test_reference_route_nan_is_a_certificate_error(monkeypatch):
    import mapof_hybrid.certify.cvx_model as cvx_model

    real = cvx_model._solve_problem

    def nan(prob):
        real(prob)
        for v in prob.variables():
            if v.shape == (2, 2):
                v.save_value(np.full((2, 2), np.nan))  # bypass cvxpy's own check

    monkeypatch.setattr(cvx_model, "_solve_problem", nan)
    with pytest.raises(CertificateError) as exc:
        min_dwell_time(PAIR_2, tol=0.1, lower_bound=False, route="reference")
    assert not isinstance(exc.value, ParameterError) and exc.value.status == "optimal"


@pytest.mark.parametrize("route", ["fast", "reference"])
def test_lying_solver_never_yields_a_certificate(monkeypatch, route):
    import mapof_hybrid.certify.conic as conic
    import mapof_hybrid.certify.cvx_model as cvx_model

    real = cvx_model._solve_problem

    def lying(prob):
        real(prob)
        for v in prob.variables():  # claim optimal, return garbage P (margin kept)
            if v.shape == (2, 2):
                v.value = np.array([[1.0, 0.0], [0.0, 1.0]])

    monkeypatch.setattr(cvx_model, "_solve_problem", lying)
    monkeypatch.setattr(conic, "_clarabel_solve", _fake_clarabel("identity"))
    with pytest.raises(CertificateError) as exc:
        min_dwell_time(PAIR_2, tol=0.1, lower_bound=False, route=route)
    # the failure reported is a verification condition, not solver infeasibility
    assert exc.value.condition not in (None, "feasibility", "solve")
    assert exc.value.condition.startswith(("flow", "jump", "P_"))


def test_cvxpy_missing(monkeypatch):
    """The reference route needs cvxpy; the fast route does not."""
    monkeypatch.setitem(sys.modules, "cvxpy", None)
    with pytest.raises(CertificateError, match="cvxpy is not installed") as exc:
        min_dwell_time(PAIR_1, route="reference")
    assert exc.value.status == "not installed"
    assert min_dwell_time(PAIR_1, tol=1e-2, lower_bound=False).value > 0.5


@pytest.mark.parametrize("method", ["expm", "pwl"])
def test_fast_and_reference_routes_agree_within_tol(method):
    """Same problem, two solver routes: brackets equal up to the bisection tolerance."""
    tol = 1e-3
    kw = dict(tol=tol, method=method, segments=4, lower_bound=False)
    fast = min_dwell_time(PAIR_1, **kw)
    ref = min_dwell_time(PAIR_1, route="reference", **kw)
    assert abs(fast.value - ref.value) <= tol
    fast.verify(arithmetic="fractions")
    ref.verify()


def test_fast_and_reference_routes_agree_recovery_dwell():
    tol = 1e-2
    kw = dict(T_D1=1.6, T_t=0.5, segments=4, tol=tol, lower_bound=False)
    fast = min_recovery_dwell(GAINS, **kw)
    ref = min_recovery_dwell(GAINS, route="reference", **kw)
    assert abs(fast.value - ref.value) <= tol


def test_common_lyapunov_probe_takes_one_step():
    steps = []
    cqlf = [[[-1, 0], [0, -2]], [[-2, 1], [0, -1]]]
    c = min_dwell_time(cqlf, tol=1e-4, lower_bound=False, progress=steps.append)
    assert len(steps) == 1 and c.value == pytest.approx(1e-4)
    ref = min_dwell_time(cqlf, tol=1e-4, lower_bound=False, route="reference")
    assert abs(ref.value - c.value) <= 1e-4


@pytest.mark.parametrize("bad, match", [
    ([[[1j, 0], [0, -1]]], "real matrix"),
    ([[[0, 1], [-1, -1]], [[0, 1], [np.nan, -1]]], "finite"),
    ([[[0, 1, 2], [-1, -1, 0]]], "square"),
    ([[["a", "b"], ["c", "d"]]], "real square matrix"),
    ("not matrices", "sequence or mapping"),
])
def test_bad_matrices_are_parameter_errors(bad, match):
    with pytest.raises(ParameterError, match=match):
        min_dwell_time(bad)


def test_solver_certificate_verifies_in_process_without_cvxpy(tmp_path):
    cert = certify(
        {m: block_matrix(GAINS, m) for m in (1, 2, 3)},
        dwell_automaton(mapof_graph(unstable=False), 1.6),
        method="expm",
    )
    path = tmp_path / "c.json"
    path.write_text(cert.to_json())
    code = (
        "import sys; from mapof_hybrid.certify.verify import DwellCertificate as D; "
        f"D.from_json(open({str(path)!r}).read()).verify(); "
        "assert 'cvxpy' not in sys.modules"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
    assert DwellCertificate.from_dict(json.loads(path.read_text())).P == cert.P


def test_paper_stable_modes_share_a_quadratic_lyapunov_function():
    """Independent of the solver: a grid over P = [[a, b], [b, 1]] finds a common P,
    checked exactly, so T_D1 is not needed for stability of the linear part."""
    from fractions import Fraction

    from mapof_hybrid.certify.verify import is_positive_definite

    blocks = [block_matrix(GAINS, m) for m in (1, 2)]  # A_3 = A_2 (Eq. 17)
    found = None
    for a in np.arange(1.0, 20.0, 0.5):
        for b in np.arange(0.0, 3.0, 0.25):
            P = np.array([[a, b], [b, 1.0]])
            if all(np.linalg.eigvalsh(A.T @ P + P @ A)[-1] < -1e-3 for A in blocks):
                found = P
                break
        if found is not None:
            break
    assert found is not None
    Pq = to_fractions(found)
    for A in blocks:
        Aq = to_fractions(A)
        L = tuple(tuple(-sum((Aq[k][i] * Pq[k][j] + Pq[i][k] * Aq[k][j] for k in range(2)),
                             Fraction(0)) for j in range(2)) for i in range(2))
        assert is_positive_definite(Pq) and is_positive_definite(L)
    cert = min_dwell_time({m: block_matrix(GAINS, m) for m in (1, 2, 3)}, tol=1e-4)
    assert cert.value <= 2e-4 and cert.witness is None


@pytest.mark.slow
def test_cli_certify_json_verifies_without_cvxpy(tmp_path):
    from mapof_hybrid.cli import main

    path = tmp_path / "certify.json"
    assert main(["certify", "--gains", "paper", "--segments", "6", "--json", str(path)]) == 0
    d = json.loads(path.read_text())
    for key in ("T_D1", "T_D2"):
        assert {"certified", "lower_bound", "method", "paper", "theorem_tight"} <= set(d[key])
        assert d[key]["lower_bound"] <= d[key]["certified"]
    assert d["T_D2"]["paper_printed"] == 6.25
    code = (
        "import json, sys; from mapof_hybrid.certify.verify import DwellCertificate as D; "
        f"d = json.load(open({str(path)!r})); "
        "[D.from_dict(c).verify() for c in d['certificates'].values()]; "
        "assert 'cvxpy' not in sys.modules"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


@pytest.mark.slow
def test_recovery_dwell_4x4_equals_2x2_blocks():
    """Same bisection on the 4x4 modes of Eq. (17) and on their 2x2 blocks."""
    kw = dict(T_D1=1.6, T_t=0.5, segments=4, lower_bound=False, tol=1e-2)
    blocks = min_recovery_dwell(GAINS, **kw)
    full = min_recovery_dwell(GAINS, full=True, **kw)
    full.verify()
    assert full.value == pytest.approx(blocks.value, abs=1e-2)
