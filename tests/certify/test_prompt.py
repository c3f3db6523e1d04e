"""LMI dwell certificates for the PROMPT rule (``mapof_automaton(rules="prompt")``).

Independent values: the supervisor's own step function (model.supervisor) enumerated over
zones and clocks gives the switching edges; numpy eigenvalues of the certificate's
matrix inequalities (not its verify()); scipy's expm for the destabilising cycles.
"""

from __future__ import annotations

import json
import math
from fractions import Fraction

import numpy as np
import pytest
from scipy.linalg import expm

from mapof_hybrid.certify.lmi import min_recovery_dwell, recovery_certificate
from mapof_hybrid.certify.switching_graph import mapof_automaton
from mapof_hybrid.certify.verify import DwellCertificate
from mapof_hybrid.cli import main
from mapof_hybrid.errors import CertificateError, ParameterError
from mapof_hybrid.model.modes import block_matrix
from mapof_hybrid.model.paper import GAINS
from mapof_hybrid.model.params import DwellTimes, Gains, Mode
from mapof_hybrid.model.supervisor import Rules, SupervisorState, step

D1, D2, TT = 1.6, 6.25, 0.5


def _name(mode: Mode, from_rep: bool) -> str:
    return f"{int(mode)}*" if from_rep and mode is not Mode.REPULSION else str(int(mode))


def supervisor_edges(rules: Rules) -> set[tuple[str, str, Fraction]]:
    """(src, dst, guard) of every switch ``step`` makes, the guard being the smallest
    clock (time since the last switch) at which it switches; found by scanning the
    clock over [0, 10] s on a grid that contains 0, T_D1, T_D2 and points just below."""
    dwell = DwellTimes(D1, D2)
    clocks = sorted({0.0, D1, D2, D1 - 1e-6, D2 - 1e-6, *np.linspace(0, 10, 101)})
    out = set()
    states = [(m, f) for m in (Mode(1), Mode(2), Mode(3)) for f in (False, True)]
    states.append((Mode.REPULSION, False))
    for m, f in states:
        for z in Mode:
            if z is m:
                continue
            s = SupervisorState(mode=m, t_switch=0.0, from_repulsion=f, switches=1)
            hits = [(tau, step(s, z, tau, dwell, rules)) for tau in clocks]
            switched = [(tau, n) for tau, n in hits if n is not s]
            assert switched, (m, f, z)
            tau0, new = switched[0]
            # once allowed, allowed at every later clock (a guard, not a window)
            assert all(n is not s for tau, n in hits if tau >= tau0)
            out.add((_name(m, f), _name(new.mode, new.from_repulsion), Fraction(tau0)))
    return out


def automaton_edges(rules: str) -> set[tuple[str, str, Fraction]]:
    aut = mapof_automaton(T_D1=D1, T_D2=D2, T_t=TT, rules=rules)
    return {(e.src, e.dst, e.after) for e in aut.edges}


@pytest.mark.parametrize("auto, sup", [("prompt_eq11", Rules.PROMPT),
                                       ("eq11", Rules.COROLLARY)])
def test_literal_automaton_is_exactly_the_supervisor(auto, sup):
    assert automaton_edges(auto) == supervisor_edges(sup)


def test_prompt_is_the_supervisor_with_the_hold_after_mode_4():
    """``prompt`` = the supervisor's PROMPT on every location not entered from mode 4;
    a location entered from 4 (``p*``) waits T_D2 for every switch (the hold the text
    after Corollary 1 prescribes, which the supervisor does not implement for p* -> 4
    and 1* -> anything)."""
    sup = supervisor_edges(Rules.PROMPT)
    aut = automaton_edges("prompt")
    plain = {e for e in sup if not e[0].endswith("*")}
    assert {e for e in aut if not e[0].endswith("*")} == plain
    starred_sup = {(s, d) for s, d, _ in sup if s.endswith("*")}
    starred_aut = {(s, d, g) for s, d, g in aut if s.endswith("*")}
    assert starred_aut == {(s, d, Fraction(D2)) for s, d in starred_sup}
    # prompt differs from corollary1 exactly by 1 -> 2, 1 -> 3 becoming immediate
    cor = automaton_edges("corollary1")
    assert cor - aut == {("1", "2", Fraction(D1)), ("1", "3", Fraction(D1))}
    assert aut - cor == {("1", "2", Fraction(0)), ("1", "3", Fraction(0))}


def test_unknown_rules_named():
    with pytest.raises(ParameterError, match="prompt"):
        mapof_automaton(T_D1=D1, T_D2=D2, T_t=TT, rules="promptly")
    with pytest.raises(ParameterError, match="rules"):
        recovery_certificate(GAINS, T_D1=D1, T_D2=D2, T_t=TT, rules="corollary")


# --------------------------------------------------------------------------- certificates
@pytest.fixture(scope="module")
def prompt_cert() -> DwellCertificate:
    return recovery_certificate(GAINS, T_D1=D1, T_D2=D2, T_t=TT, rules="prompt", segments=8)


@pytest.fixture(scope="module")
def prompt_min() -> DwellCertificate:
    return min_recovery_dwell(GAINS, T_D1=D1, T_t=TT, segments=8, rules="prompt", tol=0.02)


def _f(M):
    return np.array([[float(v) for v in r] for r in M])


def pwl_margins(c: DwellCertificate) -> dict[str, float]:
    """Largest eigenvalue of each family of the clock-dependent conditions, recomputed
    with numpy from the certificate's P (the math of docs/certificates.md)."""
    aut = c.automaton
    out = {"P>0": -math.inf, "flow": -math.inf, "tail": -math.inf, "jump": -math.inf}
    for loc in aut.locations:
        A = _f(c.A[loc.mode])
        Ps = [_f(M) for M in c.P[loc.name]]
        bp = [float(t) for t in c.breakpoints[loc.name]]
        out["P>0"] = max(out["P>0"], max(-np.linalg.eigvalsh(P).min() for P in Ps))
        for k in range(len(bp) - 1):
            dP = (Ps[k + 1] - Ps[k]) / (bp[k + 1] - bp[k])
            for P in (Ps[k], Ps[k + 1]):
                out["flow"] = max(out["flow"], np.linalg.eigvalsh(A.T @ P + P @ A + dP).max())
        if loc.tail:
            P = Ps[-1]
            out["tail"] = max(out["tail"], np.linalg.eigvalsh(A.T @ P + P @ A).max())
        for e in aut.out_edges(loc.name):
            P0 = _f(c.P[e.dst][0])
            for t, P in zip(bp, Ps, strict=True):
                if t >= float(e.after):
                    out["jump"] = max(out["jump"], np.linalg.eigvalsh(P0 - P).max())
    return out


def test_prompt_certificate_residuals(prompt_cert):
    assert prompt_cert.rules == "prompt" and prompt_cert.value == D2
    m = pwl_margins(prompt_cert)
    assert all(v < 0 for v in m.values()), m
    # the modes are the paper's 2x2 blocks (Eq. 17), independently of check_against
    for k in (1, 2, 3, 4):
        np.testing.assert_array_equal(_f(prompt_cert.A[k]), block_matrix(GAINS, k))
    # prompt's immediate 1 -> 2 edge is in the certified automaton, so its jump
    # condition was checked from tau = 0
    assert any(e.src == "1" and e.dst == "2" and e.after == 0
               for e in prompt_cert.automaton.edges)


def test_prompt_certificate_round_trip(prompt_cert):
    back = DwellCertificate.from_json(prompt_cert.to_json())
    rep = back.verify(against=GAINS)
    assert rep.n_conditions > 0
    assert "prompt" in back.claim
    with pytest.raises(CertificateError, match="against"):
        back.verify(against=Gains(3.0, 20.0, 4.37, 1.9))


def _tampered(c: DwellCertificate, edit) -> DwellCertificate:
    d = json.loads(c.to_json())
    edit(d)
    return DwellCertificate.from_dict(d)


@pytest.mark.parametrize("what", ["value", "P", "T_D1", "T_t"])
def test_prompt_certificate_tampering(prompt_cert, what):
    def edit(d):
        if what == "value":
            d["value"] = 3.0
        elif what == "P":
            name = next(iter(d["P"]))
            d["P"][name][0][0][0] = "1/1000"
        else:
            d["params"][what] = "1/10"
    with pytest.raises(CertificateError):
        _tampered(prompt_cert, edit).verify(against=GAINS)


def test_cross_rule_refusal(prompt_cert):
    """A prompt certificate does not verify as corollary1 (nor theorem1, eq11), and a
    corollary1 certificate does not verify as prompt."""
    for other in ("corollary1", "theorem1", "eq11", "prompt_eq11"):
        with pytest.raises(CertificateError):
            _tampered(prompt_cert, lambda d, o=other: d.update(rules=o)).verify()
    cor = recovery_certificate(GAINS, T_D1=D1, T_D2=D2, T_t=TT, rules="corollary1",
                               segments=8)
    cor.verify(against=GAINS)
    with pytest.raises(CertificateError):
        _tampered(cor, lambda d: d.update(rules="prompt")).verify()


def test_prompt_bracket(prompt_min):
    c = prompt_min
    assert c.rules == "prompt" and c.lower_bound is not None
    assert c.lower_bound <= c.value <= D2
    w = c.witness
    assert w is not None and w["rigorous"]
    # the witness cycle diverges (scipy expm), and its guarded visit lasts >= lower bound
    A = {k: block_matrix(GAINS, k) for k in (1, 2, 3, 4)}
    aut = mapof_automaton(T_D1=D1, T_D2=c.value, T_t=TT, rules="prompt")
    M = np.eye(2)
    for name, t in zip(w["locations"], w["dwells"], strict=True):
        M = expm(A[aut.location(name).mode] * t) @ M
    assert max(abs(np.linalg.eigvals(M))) > 1.0
    # below the lower bound nothing certifies
    with pytest.raises(CertificateError):
        recovery_certificate(GAINS, T_D1=D1, T_D2=0.95 * c.lower_bound, T_t=TT,
                             rules="prompt", segments=8)


def test_prompt_eq11_has_no_certificate():
    """The supervisor's PROMPT read literally allows 4, 1*, 4, ... with a vanishing
    stay in 1*: exp(A_4 T_t) alone has spectral radius > 1 (scipy), so no T_D2 helps."""
    A4 = block_matrix(GAINS, 4)
    assert max(abs(np.linalg.eigvals(expm(A4 * TT)))) > 1.0
    assert ("1*", "4", Fraction(0)) in automaton_edges("prompt_eq11")
    with pytest.raises(CertificateError):
        recovery_certificate(GAINS, T_D1=D1, T_D2=D2, T_t=TT, rules="prompt_eq11",
                             segments=4)


def test_certify_cli_rules_prompt(tmp_path, capsys):
    out = tmp_path / "c.json"
    assert main(["certify", "--gains", "paper", "--rules", "prompt", "--segments", "4",
                 "--quiet", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "rules prompt" in text
    d = json.loads(out.read_text())
    assert d["certificates"]["T_D2"]["rules"] == "prompt"
    assert main(["certify", "--verify", str(out), "--gains", "paper"]) == 0
    assert "prompt rules" in capsys.readouterr().out
