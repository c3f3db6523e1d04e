"""Solver-free verification: exact definiteness, rigorous exp enclosures, JSON, tampering.

Certificates here are written by hand (no cvxpy): for the pair
``A_1 = diag(-1, -2)``, ``A_2 = [[-2, 1], [0, -1]]`` (both with ``A + A' < 0``),
``P(tau) = (1 + tau) I`` on ``[0, 1]`` satisfies every piecewise-linear condition
(checked by hand in the docstring of each test), and ``P = I`` every
Geromel-Colaneri condition.
"""

from __future__ import annotations

import subprocess
import sys
from dataclasses import replace
from fractions import Fraction as F

import mpmath
import numpy as np
import pytest

from mapof_hybrid.certify.switching_graph import SwitchingGraph, dwell_automaton
from mapof_hybrid.certify.verify import (
    DwellCertificate,
    expm_enclosure,
    is_positive_definite,
    to_fractions,
)
from mapof_hybrid.certify.verify import verify_witness as _verify_witness
from mapof_hybrid.errors import CertificateError, ParameterError

A1 = [[-1, 0], [0, -2]]
A2 = [[-2, 1], [0, -1]]
I2 = ((F(1), F(0)), (F(0), F(1)))


def _scaled(c):
    return ((F(c), F(0)), (F(0), F(c)))


def hand_pwl() -> DwellCertificate:
    """P_l(0) = I, P_l(1) = 2 I: flow (1 + tau)(A + A') + I < 0 since
    lambda_max(A + A') <= -3 + sqrt(2) < -1; jump P_m(0) - P_l(1) = -I < 0."""
    aut = dwell_automaton(SwitchingGraph.complete((1, 2)), 1.0)
    bp = {"1": (F(0), F(1)), "2": (F(0), F(1))}
    return DwellCertificate(
        method="pwl",
        automaton=aut,
        A={1: to_fractions(A1), 2: to_fractions(A2)},
        P={"1": (I2, _scaled(2)), "2": (I2, _scaled(2))},
        breakpoints={k: bp[k] for k in bp},
        value=1.0,
        rules="dwell",
        graph=SwitchingGraph.complete((1, 2)),
    )


def hand_expm() -> DwellCertificate:
    """P = I: ||exp(A)||_2 < 1 because A + A' < 0, so exp(A')exp(A) - I < 0."""
    aut = dwell_automaton(SwitchingGraph.complete((1, 2)), 1.0)
    return DwellCertificate(
        method="expm",
        automaton=aut,
        A={1: to_fractions(A1), 2: to_fractions(A2)},
        P={"1": (I2,), "2": (I2,)},
        breakpoints={"1": (F(0),), "2": (F(0),)},
        value=1.0,
        rules="dwell",
        graph=SwitchingGraph.complete((1, 2)),
    )


def test_positive_definite_exact():
    hilbert = tuple(tuple(F(1, i + j + 1) for j in range(5)) for i in range(5))
    assert is_positive_definite(hilbert)  # Hilbert matrices are PD (Cauchy determinant)
    # subtracting the whole (1,1) entry leaves a zero pivot: not PD
    shifted = tuple(tuple(v - (1 if i == j == 0 else 0) for j, v in enumerate(r))
                    for i, r in enumerate(hilbert))
    assert not is_positive_definite(shifted)
    assert not is_positive_definite(((F(1), F(2)), (F(0), F(1))))  # not symmetric
    assert not is_positive_definite(((F(1), F(0)), (F(0), F(0))))  # semidefinite only


def test_to_fractions_rejects_bad_input():
    with pytest.raises(ParameterError, match="finite"):
        to_fractions([[1.0, float("nan")], [0.0, 1.0]])
    with pytest.raises(ParameterError, match="square"):
        to_fractions([[1.0, 2.0]])
    assert to_fractions([[0.1]])[0][0] == F(0.1)  # exact binary value, not 1/10


@pytest.mark.parametrize(
    "A, T",
    [([[0, 1], [-2, -1]], F(1, 2)), ([[0, 1], [20, -4.37]], F(1, 2)), ([[0, 1], [-9, -1]], F(20))],
)
def test_expm_enclosure_contains_mpmath_reference(A, T):
    mpmath.mp.dps = 50
    ref = mpmath.expm(mpmath.matrix([[mpmath.mpf(F(v).numerator) / F(v).denominator
                                       for v in r] for r in to_fractions(A)]) * (
        mpmath.mpf(T.numerator) / T.denominator))
    E = expm_enclosure(to_fractions(A), T)
    for i in range(2):
        for j in range(2):
            a, b = E[i][j].a, E[i][j].b
            assert a <= ref[i, j] <= b
            assert float(b - a) < 1e-20 * max(1.0, abs(float(ref[i, j])))


def test_expm_enclosure_rotation_closed_form():
    E = expm_enclosure(to_fractions([[0, 1], [-1, 0]]), F(1))
    mpmath.mp.dps = 40
    assert E[0][0].a <= mpmath.cos(1) <= E[0][0].b
    assert E[0][1].a <= mpmath.sin(1) <= E[0][1].b


@pytest.mark.parametrize("make", [hand_pwl, hand_expm])
def test_hand_certificates_verify(make):
    cert = make()
    rep = cert.verify()
    assert cert.verify(arithmetic="fractions") == rep
    # pwl: 2 locations x (2 P + 2 flow + 1 tail) + 2 edges x 1 vertex = 12
    # expm: 2 locations x (P + Lyapunov) + 2 edges = 6
    assert rep.n_conditions == (12 if cert.method == "pwl" else 6)
    assert rep.exact == (cert.method == "pwl")


def test_tampered_certificate_names_failing_condition():
    cert = hand_pwl()
    bad = replace(cert, P={"1": (_scaled(5), _scaled(6)), "2": cert.P["2"]})
    with pytest.raises(CertificateError) as exc:
        bad.verify()
    # P_1(0) - P_2(tau_1) = 5I - 2I is not negative definite
    assert exc.value.condition == "jump 2->1 from tau_1"
    bad2 = replace(hand_expm(), P={"1": (_scaled(-1),), "2": (I2,)})
    with pytest.raises(CertificateError, match="P_1"):
        bad2.verify()


@pytest.mark.parametrize("make", [hand_pwl, hand_expm])
def test_kron_lift_verifies_for_kronecker_modes(make):
    cert = make().kron(2)
    cert.verify()
    for m, A in ((1, A1), (2, A2)):
        assert cert.A[m] == to_fractions(np.kron(np.array(A, dtype=float), np.eye(2)))
    with pytest.raises(ParameterError):
        make().kron(0)


def test_json_round_trip_and_malformed():
    cert = hand_pwl()
    back = DwellCertificate.from_json(cert.to_json())
    assert back.P == cert.P and back.A == cert.A and back.breakpoints == cert.breakpoints
    back.verify()
    with pytest.raises(CertificateError, match="not JSON"):
        DwellCertificate.from_json("{")
    with pytest.raises(CertificateError, match="malformed"):
        DwellCertificate.from_json('{"method": "pwl"}')


def test_verify_in_fresh_process_without_cvxpy(tmp_path):
    path = tmp_path / "cert.json"
    path.write_text(hand_expm().to_json())
    code = (
        "import sys; from mapof_hybrid.certify.verify import DwellCertificate as D; "
        f"r = D.from_json(open({str(path)!r}).read()).verify(); "
        "assert 'cvxpy' not in sys.modules; print(r.n_conditions)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "6"


@pytest.mark.parametrize("arithmetic", ["flint", "fractions"])
def test_verify_witness_closed_form(arithmetic):
    """exp(A t) for A = diag(0.5, -1) has rho = exp(t / 2): > 1 for t > 0 only."""
    from functools import partial

    verify_witness = partial(_verify_witness, arithmetic=arithmetic)
    A = {1: [[0.5, 0.0], [0.0, -1.0]], 2: [[-1.0, 0.0], [0.0, -1.0]]}
    assert verify_witness(A, [1], [0.01])
    assert not verify_witness(A, [1], [0.0])  # rho = 1 exactly: not > 1
    # rho(exp(A_2 1) exp(A_1 1)) = exp(-1/2) < 1
    assert not verify_witness(A, [1, 2], [1.0, 1.0])
    # rotation-dominated: A = [[0.01, 1], [-1, 0.01]], rho = exp(0.01 t)
    assert verify_witness({3: [[0.01, 1.0], [-1.0, 0.01]]}, [3], [2.0])
    assert not verify_witness({4: np.eye(3).tolist()}, [4], [1.0])  # only 2x2 supported
    with pytest.raises(ParameterError, match="unknown mode"):
        verify_witness(A, [5], [1.0])
    with pytest.raises(ParameterError, match="equal length"):
        verify_witness(A, [1, 2], [1.0])


def test_flint_and_fraction_back_ends_decide_alike():
    """The two arithmetic back ends accept and reject the same certificates, with the
    same failing condition (solver-free: hand-made certificates and tampered ones)."""
    good = [hand_pwl(), hand_expm(), hand_pwl().kron(2), hand_expm().kron(2)]
    bad = [
        replace(hand_pwl(), P={"1": (_scaled(5), _scaled(6)), "2": hand_pwl().P["2"]}),
        replace(hand_expm(), P={"1": (_scaled(-1),), "2": (I2,)}),
        # exp(A) P_2 exp(A) - P_1 with P_2 = 10 I is not negative definite
        replace(hand_expm(), P={"1": (I2,), "2": (_scaled(10),)}),
    ]
    for c in good:
        assert c.verify() == c.verify(arithmetic="fractions")
    for c in bad:
        conds = []
        for arith in ("flint", "fractions"):
            with pytest.raises(CertificateError) as exc:
                c.verify(arithmetic=arith)
            conds.append(exc.value.condition)
        assert conds[0] == conds[1]
    with pytest.raises(ParameterError, match="arithmetic"):
        hand_pwl().verify(arithmetic="floats")
