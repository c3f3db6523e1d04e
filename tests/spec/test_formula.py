"""The STL parser: the tree of each construct, precedence, round trip, and its errors."""

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mapof_hybrid.errors import ParameterError
from mapof_hybrid.spec import (
    Always,
    And,
    Atom,
    Const,
    Eventually,
    Implies,
    Not,
    Or,
    Prop,
    Until,
    is_state_formula,
    parse,
)

A = Atom("dist_obstacle", None, ">=", 0.05)


def test_each_construct_parses_to_its_node():
    assert parse("G (dist_obstacle >= 0.05)") == Always(A, 0.0, math.inf)
    assert parse("F[1, 2.5] speed < 3") == Eventually(Atom("speed", None, "<", 3.0), 1.0, 2.5)
    assert parse("dist_obstacle[2] >= 1e-1") == Atom("dist_obstacle", 2, ">=", 0.1)
    assert parse("mode == 4") == Prop("mode", "==", 4)
    assert parse("!(x > -1)") == Not(Atom("x", None, ">", -1.0))
    assert parse("true & false") == And((Const(True), Const(False)))
    assert parse("mode == 1 U[0, inf] zone != 1") == Until(Prop("mode", "==", 1),
                                                          Prop("zone", "!=", 1), 0.0, math.inf)


def test_precedence_not_and_or_implies():
    # and binds tighter than or, or tighter than ->, -> is right-associative
    f = parse("mode == 1 or mode == 2 and x > 0 -> y > 0 -> t > 1")
    assert isinstance(f, Implies) and isinstance(f.rhs, Implies)
    assert isinstance(f.lhs, Or) and isinstance(f.lhs.args[1], And)
    # a temporal operator takes one unary operand
    g = parse("G x > 0 and y > 0")
    assert isinstance(g, And) and isinstance(g.args[0], Always)


def test_state_formula():
    assert is_state_formula(parse("not (x > 0 -> mode == 2)"))
    assert not is_state_formula(parse("x > 0 and F y > 0"))


@pytest.mark.parametrize("text, match", [
    ("G (dist_obstacle >= )", "a number"),
    ("G (dist_obstacle >= 0.05", r"'\)' at the end"),
    ("foo > 1", "unknown signal 'foo'"),
    ("speed == 1", "real-valued"),
    ("mode > 1.5", "integer-valued"),
    ("G[2, 1] x > 0", "0 <= lo <= hi"),
    ("x > 0 y > 0", "the end of the formula"),
    ("x > 0 $", "unexpected character"),
    ("speed[1] > 0", "only dist_obstacle takes an index"),
    ("", "non-empty"),
])
def test_bad_input_names_the_problem(text, match):
    with pytest.raises(ParameterError, match=match):
        parse(text)


_sig = st.sampled_from(["x", "y", "speed", "dist_obstacle", "dist_target", "since_switch"])
_num = st.floats(-50, 50, allow_nan=False).map(lambda v: round(v, 3))
_atoms = st.one_of(
    st.builds(Atom, _sig, st.none(), st.sampled_from(["<", "<=", ">", ">="]), _num),
    st.builds(Prop, st.sampled_from(["mode", "zone"]),
              st.sampled_from(["==", "!=", "<=", ">"]), st.integers(1, 4)),
    st.builds(Const, st.booleans()))
_iv = st.tuples(st.floats(0, 5).map(lambda v: round(v, 2)),
                st.one_of(st.just(math.inf), st.floats(0, 5).map(lambda v: round(v, 2)))
                ).map(lambda p: (p[0], max(p)) if math.isfinite(p[1]) else p)


def _extend(children):
    return st.one_of(
        st.builds(Not, children),
        st.builds(lambda a, b: And((a, b)), children, children),
        st.builds(lambda a, b: Or((a, b)), children, children),
        st.builds(Implies, children, children),
        st.builds(lambda a, i: Always(a, *i), children, _iv),
        st.builds(lambda a, i: Eventually(a, *i), children, _iv),
        st.builds(lambda a, b, i: Until(a, b, *i), children, children, _iv))


@settings(max_examples=200, deadline=None)
@given(st.recursive(_atoms, _extend, max_leaves=8))
def test_printing_parses_back_to_the_same_tree(f):
    assert parse(str(f)) == f
