"""A verified certificate proves exactly the claim it states.

Tampered, forged and malformed certificates must fail with a CertificateError whose
``condition`` names what failed, never another exception, and in bounded time. The
certificates tampered with come from the solver (T_D2 for the paper's gains, a
two-mode minimum dwell) and from the hand-made ones of test_verify.py.
"""

from __future__ import annotations

import copy
import json
import time
from dataclasses import replace
from fractions import Fraction as F

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mapof_hybrid.certify.lmi import min_dwell_time, min_recovery_dwell
from mapof_hybrid.certify.switching_graph import (
    ClockAutomaton,
    SwitchingGraph,
    dwell_automaton,
    mapof_graph,
)
from mapof_hybrid.certify.verify import DwellCertificate
from mapof_hybrid.errors import CertificateError
from mapof_hybrid.model.paper import GAINS
from mapof_hybrid.model.params import Gains

PAIR_1 = [[[0, 1], [-2, -1]], [[0, 1], [-9, -1]]]
I2 = ((F(1), F(0)), (F(0), F(1)))
MINUS_I2 = ((F(-1), F(0)), (F(0), F(-1)))


@pytest.fixture(scope="module")
def td2() -> DwellCertificate:
    return min_recovery_dwell(GAINS, T_D1=1.6, T_t=0.5, segments=4, tol=0.05,
                              lower_bound=False)


@pytest.fixture(scope="module")
def td1() -> DwellCertificate:
    return min_dwell_time(PAIR_1, tol=1e-2)


def _condition(cert, **kw):
    with pytest.raises(CertificateError) as exc:
        cert.verify(**kw)
    assert exc.value.condition is not None
    return exc.value.condition


def _loaded_condition(d):
    t = time.perf_counter()
    with pytest.raises(CertificateError) as exc:
        DwellCertificate.from_dict(d).verify()
    assert time.perf_counter() - t < 1.0  # bounded work, whatever the input
    assert exc.value.condition is not None
    return exc.value.condition


def test_solver_certificates_state_and_prove_their_claims(td1, td2):
    td2.verify(against=GAINS)
    td1.verify()
    assert td2.rules == "corollary1" and td2.graph == mapof_graph()
    assert "corollary1" in td2.claim and "T_D2" in td2.claim
    back = DwellCertificate.from_json(td2.to_json())
    back.verify(against=GAINS)
    assert back.rules == td2.rules and back.graph == td2.graph and back.params == td2.params


def test_value_edited_to_zero(td1, td2):
    assert _condition(replace(td1, value=0.0)) == "value"
    assert _condition(replace(td2, value=0.0)) == "value"
    # a smaller value than the guards used, but not zero
    assert _condition(replace(td2, value=td2.value - 0.5)) == "value"


def test_switching_edges_deleted(td1, td2):
    aut = td2.automaton
    fewer = ClockAutomaton(tuple(aut.locations), tuple(e for e in aut.edges if e.dst != "4"),
                           aut.description)
    assert _condition(replace(td2, automaton=fewer)) == "rules"
    # ... and from the claimed graph as well: the rules name claims Eq. (11)'s graph
    g = SwitchingGraph((1, 2, 3, 4), frozenset(e for e in mapof_graph().edges if e[1] != 4))
    assert _condition(replace(td2, automaton=fewer, graph=g)) == "graph"
    a1 = td1.automaton
    one_way = ClockAutomaton(a1.locations, a1.edges[:1], a1.description)
    assert _condition(replace(td1, automaton=one_way)) == "rules"
    assert _condition(replace(td1, automaton=one_way,
                              graph=SwitchingGraph((1, 2), frozenset({(1, 2)})))) == "graph"


def test_rules_name_edited(td2):
    assert _condition(replace(td2, rules="theorem1")) in ("rules", "value")
    assert _condition(replace(td2, rules="anything")) == "rules"
    assert _condition(replace(td2, quantity="minimum dwell time")) == "quantity"


def _forged(T: float, value: float, method: str = "expm") -> DwellCertificate:
    aut = dwell_automaton(SwitchingGraph.complete((1, 2)), T)
    one = method == "expm"
    return DwellCertificate(
        method=method, automaton=aut, A={1: MINUS_I2, 2: MINUS_I2},
        P={"1": (I2,) if one else (I2, I2), "2": (I2,) if one else (I2, I2)},
        breakpoints={k: (F(0),) if one else (F(0), F(T)) for k in ("1", "2")},
        value=value, rules="dwell", graph=SwitchingGraph.complete((1, 2)),
    )


def test_forged_from_scratch():
    # modes -I, P = I, value 0 on rules whose inequalities use dwell 1: claim is not proof
    assert _condition(_forged(1.0, 0.0)) == "value"
    # value 0 and dwell 0: the jump condition P_j - P_i = 0 < 0 fails
    assert _condition(_forged(0.0, 0.0)).startswith("jump")
    # with a genuine proof for modes -I, it still is no certificate for the paper's gains
    honest = _forged(1.0, 1.0)
    honest.verify()
    assert _condition(honest, against=GAINS) == "against"
    pwl = _forged(1.0, 0.0, "pwl")
    assert _condition(pwl) == "value"


def test_against_other_gains_or_perturbed_modes(td2):
    other = Gains(k_eta=GAINS.k_eta * 1.01, k_zeta=GAINS.k_zeta, k_d=GAINS.k_d, k_g=GAINS.k_g)
    assert _condition(td2, against=other) == "against"
    A = dict(td2.A)
    M = [list(r) for r in A[2]]
    M[1][0] += F(1, 10**12)
    A[2] = tuple(tuple(r) for r in M)
    assert _condition(replace(td2, A=A), against=GAINS) == "against"
    td2.kron(2).verify(against=GAINS)  # the 4x4 modes of Eq. (17)


def test_bracket_and_numbers(td1):
    assert _condition(replace(td1, lower_bound=td1.value + 1.0)) == "bracket"
    assert _condition(replace(td1, value=float("nan"))) == "number"
    assert _condition(replace(td1, margin=float("inf"))) == "number"
    assert _condition(replace(td1, method="lmi")) == "method"


# ----------------------------------------------------------------------------- malformed
@pytest.fixture()
def d(td2):
    return copy.deepcopy(td2.to_dict())


def test_malformed_duplicate_breakpoint(d):
    bp = d["breakpoints"]["1"]
    bp.insert(1, bp[0])
    d["P"]["1"].insert(1, d["P"]["1"][0])
    assert _loaded_condition(d) == "breakpoints"


def test_malformed_breakpoints_not_from_zero_to_horizon(d):
    d["breakpoints"]["1"][-1] = "99"
    assert _loaded_condition(d) == "breakpoints"
    d2 = json.loads(json.dumps(d))
    d2["breakpoints"]["1"] = d2["breakpoints"]["1"][1:]
    d2["P"]["1"] = d2["P"]["1"][1:]
    assert _loaded_condition(d2) == "breakpoints"


def test_malformed_missing_location_or_mode(d):
    d1 = copy.deepcopy(d)
    del d1["P"]["4"]
    assert _loaded_condition(d1) == "locations"
    d2 = copy.deepcopy(d)
    del d2["A"]["4"]
    assert _loaded_condition(d2) == "modes"
    d3 = copy.deepcopy(d)
    del d3["breakpoints"]["2*"]
    assert _loaded_condition(d3) == "locations"
    d4 = copy.deepcopy(d)
    del d4["automaton"]
    assert _loaded_condition(d4) == "format"


def test_malformed_list_where_a_matrix_belongs(d):
    d1 = copy.deepcopy(d)
    d1["P"]["1"][0] = ["1", "0"]
    assert _loaded_condition(d1) == "shape"
    d2 = copy.deepcopy(d)
    d2["A"]["1"] = "1/2"
    assert _loaded_condition(d2) == "shape"
    d3 = copy.deepcopy(d)
    d3["P"]["1"] = d3["P"]["1"][0]  # a matrix where a list of matrices belongs
    assert _loaded_condition(d3) == "shape"


def test_malformed_3x3_P_against_2x2_modes(d):
    d["P"]["1"][0] = [["1", "0", "0"], ["0", "1", "0"], ["0", "0", "1"]]
    assert _loaded_condition(d) == "shape"


@pytest.mark.parametrize("number", ["1e5000000", "1" * 5000, "1/" + "3" * 3000, "inf", "nan",
                                    "1/0", "0x10"])
def test_malformed_huge_or_invalid_numbers_rejected_first(d, number):
    d1 = copy.deepcopy(d)
    d1["P"]["1"][0][0][0] = number
    assert _loaded_condition(d1) in ("number", "format")
    d2 = copy.deepcopy(d)
    d2["breakpoints"]["1"][1] = number
    assert _loaded_condition(d2) in ("number", "format")


def test_malformed_json_number_overflow():
    with pytest.raises(CertificateError) as exc:
        DwellCertificate.from_json('{"value": 1e5000000, "automaton": {}}')
    assert exc.value.condition in ("number", "format")


def test_guard_off_the_breakpoints(d):
    for e in d["automaton"]["edges"]:
        if e["src"] == "1" and e["after"] != "0":
            e["after"] = "1/3"
    assert _loaded_condition(d) in ("guard", "value", "rules")


# ----------------------------------------------------------------------------- fuzz
def _leaves(x, path=()):
    if isinstance(x, dict):
        for k, v in x.items():
            yield from _leaves(v, path + (k,))
    elif isinstance(x, list):
        for i, v in enumerate(x):
            yield from _leaves(v, path + (i,))
    else:
        yield path


_JUNK = st.one_of(
    st.none(), st.booleans(), st.integers(-10**6, 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from(["1e5000000", "0", "-1", "1/0", "abc", "1/3", "", "4", "2*"]),
    st.lists(st.integers(-2, 2), max_size=3), st.dictionaries(st.text(max_size=2),
                                                             st.integers(), max_size=2),
)


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_fuzz_mutated_json_is_verified_or_rejected_by_name(td2, data):
    d = copy.deepcopy(td2.to_dict())
    paths = list(_leaves(d))
    for _ in range(data.draw(st.integers(1, 3))):
        path = data.draw(st.sampled_from(paths))
        node = d
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = data.draw(_JUNK)
    t = time.perf_counter()
    try:
        DwellCertificate.from_json(json.dumps(d)).verify(against=GAINS)
    except CertificateError as exc:
        assert exc.condition is not None
    assert time.perf_counter() - t < 2.0


def test_witness_tampering(td1):
    assert td1.witness is not None and td1.witness["rigorous"]
    assert _condition(replace(td1, lower_bound=td1.lower_bound - 0.01)) == "witness"
    assert _condition(replace(td1, witness=None)) == "witness"
    w = dict(td1.witness, dwells=[0.01 for _ in td1.witness["dwells"]])
    w["dwells"][0] = td1.lower_bound  # the bound is a dwell, but the signal converges
    assert _condition(replace(td1, witness=w)) == "witness"
    assert _condition(replace(td1, witness={"locations": "12"})) == "witness"


def test_location_mode_swapped(td1):
    from mapof_hybrid.certify.switching_graph import Location

    a = td1.automaton
    swapped = tuple(Location(x.name, 3 - x.mode, x.horizon, x.tail) for x in a.locations)
    bad = replace(td1, automaton=ClockAutomaton(swapped, a.edges, a.description))
    assert _condition(bad) == "rules"
