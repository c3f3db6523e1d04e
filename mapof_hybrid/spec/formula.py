"""STL formulas: the frozen syntax tree, the signal catalogue and a recursive-descent parser.

Grammar (lowest precedence first; ``->`` is right-associative, ``U`` takes two unary
operands and does not chain: write parentheses)::

    formula  := or ( "->" formula )?
    or       := and ( ("or" | "|") and )*
    and      := until ( ("and" | "&") until )*
    until    := unary ( "U" interval? unary )?
    unary    := ("not" | "!") unary
              | ("G" | "F") interval? unary
              | "(" formula ")" | "true" | "false" | atom
    atom     := signal op number
    signal   := NAME ( "[" INT "]" )?
    op       := "<" | "<=" | ">" | ">=" | "==" | "!="
    interval := "[" number "," ( number | "inf" ) "]"

Without an interval a temporal operator is ``[0, inf]``. Quantitative signals
(:data:`QUANTITATIVE`) take ``< <= > >=``; discrete signals (:data:`DISCRETE`: the
applied mode, the zone of Eq. 10, ...) take every comparison with an integer.

A formula is parsed once into a tree of frozen dataclasses; the semantics
(:mod:`~mapof_hybrid.spec.exact`, :mod:`~mapof_hybrid.spec.discrete`) are visitors over
it. ``str(tree)`` prints a fully parenthesised formula that parses back to the same tree.

References
----------
Maler and Nickovic, "Monitoring temporal properties of continuous signals", FORMATS 2004
(STL); Donze and Maler, "Robust satisfaction of temporal logic over real-valued
signals", FORMATS 2010 (robustness).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from ..errors import ParameterError

__all__ = [
    "DISCRETE",
    "QUANTITATIVE",
    "Always",
    "And",
    "Atom",
    "Const",
    "Eventually",
    "Formula",
    "Implies",
    "Not",
    "Or",
    "Prop",
    "Until",
    "is_state_formula",
    "parse",
]

#: Real-valued signals of a run and their units (``dist_obstacle[j]``: obstacle ``j``,
#: 0-based; ``dist_obstacle``: the minimum over the obstacles).
QUANTITATIVE = {
    "t": "time, s",
    "x": "position x, m",
    "y": "position y, m",
    "vx": "velocity x, m/s",
    "vy": "velocity y, m/s",
    "speed": "||xi'||, m/s",
    "dist_obstacle": "min_j ||xi - zeta_j|| (or obstacle j with [j]), m",
    "dist_target": "||xi - eta||, m",
    "since_switch": "time since the last switch of the applied mode (0 at t = 0), s",
    "last_stay": "duration of the previous stay in a mode (inf before the first switch), s",
}

#: Integer-valued signals (piecewise constant, right-continuous at their changes).
DISCRETE = {
    "mode": "applied mode sigma (1..4, Eq. 11)",
    "zone": "zone sigma_s of Eq. (10) (1..4)",
    "prev_mode": "mode of the previous stay (0 before the first switch)",
    "prev_entry": "mode the previous stay was entered from (0 if none)",
    "switches": "number of switches so far",
}

_CMP = ("<", "<=", ">", ">=")
_ALL = _CMP + ("==", "!=")


@dataclass(frozen=True)
class Atom:
    """``signal op value`` for a quantitative signal; robustness ``value - s`` or ``s - value``."""

    signal: str
    index: int | None
    op: str
    value: float

    def __str__(self) -> str:
        idx = "" if self.index is None else f"[{self.index}]"
        return f"{self.signal}{idx} {self.op} {self.value!r}"


@dataclass(frozen=True)
class Prop:
    """``signal op value`` for a discrete signal: robustness ``+inf`` (true) or ``-inf``."""

    signal: str
    op: str
    value: int

    def __str__(self) -> str:
        return f"{self.signal} {self.op} {self.value}"

    def holds(self, v: int) -> bool:
        """Whether the proposition holds when the signal has the value ``v``."""
        return {"<": v < self.value, "<=": v <= self.value, ">": v > self.value,
                ">=": v >= self.value, "==": v == self.value,
                "!=": v != self.value}[self.op]


@dataclass(frozen=True)
class Const:
    """``true`` (robustness ``+inf``) or ``false`` (``-inf``)."""

    value: bool

    def __str__(self) -> str:
        return "true" if self.value else "false"


@dataclass(frozen=True)
class Not:
    arg: Formula

    def __str__(self) -> str:
        return f"(not {self.arg})"


@dataclass(frozen=True)
class And:
    args: tuple[Formula, ...]

    def __str__(self) -> str:
        return "(" + " and ".join(map(str, self.args)) + ")"


@dataclass(frozen=True)
class Or:
    args: tuple[Formula, ...]

    def __str__(self) -> str:
        return "(" + " or ".join(map(str, self.args)) + ")"


@dataclass(frozen=True)
class Implies:
    lhs: Formula
    rhs: Formula

    def __str__(self) -> str:
        return f"({self.lhs} -> {self.rhs})"


def _iv(lo: float, hi: float) -> str:
    return f"[{lo!r}, {'inf' if math.isinf(hi) else repr(hi)}]"


@dataclass(frozen=True)
class Always:
    """``G[lo, hi] arg``: ``inf_{s in [t+lo, t+hi]} rho(arg, s)``."""

    arg: Formula
    lo: float = 0.0
    hi: float = math.inf

    def __str__(self) -> str:
        return f"(G{_iv(self.lo, self.hi)} {self.arg})"


@dataclass(frozen=True)
class Eventually:
    """``F[lo, hi] arg``: ``sup_{s in [t+lo, t+hi]} rho(arg, s)``."""

    arg: Formula
    lo: float = 0.0
    hi: float = math.inf

    def __str__(self) -> str:
        return f"(F{_iv(self.lo, self.hi)} {self.arg})"


@dataclass(frozen=True)
class Until:
    """``lhs U[lo, hi] rhs``:
    ``sup_{s in [t+lo, t+hi]} min(rho(rhs, s), inf_{[t, s]} rho(lhs))``."""

    lhs: Formula
    rhs: Formula
    lo: float = 0.0
    hi: float = math.inf

    def __str__(self) -> str:
        return f"({self.lhs} U{_iv(self.lo, self.hi)} {self.rhs})"


Formula = Atom | Prop | Const | Not | And | Or | Implies | Always | Eventually | Until


def is_state_formula(f: Formula) -> bool:
    """True if ``f`` has no temporal operator (its robustness at ``t`` needs the state at ``t``)."""
    if isinstance(f, Atom | Prop | Const):
        return True
    if isinstance(f, Not):
        return is_state_formula(f.arg)
    if isinstance(f, And | Or):
        return all(is_state_formula(a) for a in f.args)
    if isinstance(f, Implies):
        return is_state_formula(f.lhs) and is_state_formula(f.rhs)
    return False


_TOKEN = re.compile(r"\s*(?:(?P<num>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)|"
                    r"(?P<name>[A-Za-z_][A-Za-z_0-9]*)|(?P<op><=|>=|==|!=|->|[<>()\[\],!&|-]))")


def _tokens(text: str) -> list[tuple[str, str, int]]:
    out, pos = [], 0
    text = text.rstrip()
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None or m.end() == pos:
            raise ParameterError(f"STL: unexpected character {text[pos:pos + 1]!r} at "
                                 f"column {pos + 1} of {text!r}")
        kind = m.lastgroup or "op"
        out.append((kind, m.group(kind), m.start(kind)))
        pos = m.end()
    return out


class _Parser:
    def __init__(self, text: str) -> None:
        self.text = text
        self.toks = _tokens(text)
        self.i = 0

    def peek(self) -> str | None:
        return self.toks[self.i][1] if self.i < len(self.toks) else None

    def fail(self, what: str) -> ParameterError:
        if self.i < len(self.toks):
            where = f"at column {self.toks[self.i][2] + 1} ({self.toks[self.i][1]!r})"
        else:
            where = "at the end"
        return ParameterError(f"STL: expected {what} {where} of {self.text!r}")

    def take(self, tok: str | None = None) -> str:
        t = self.peek()
        if t is None or (tok is not None and t != tok):
            raise self.fail(repr(tok) if tok else "more input")
        self.i += 1
        return t

    def number(self) -> float:
        neg = self.peek() == "-"
        if neg:
            self.i += 1
        if self.i >= len(self.toks) or self.toks[self.i][0] != "num":
            raise self.fail("a number")
        v = float(self.take())
        return -v if neg else v

    def formula(self) -> Formula:
        lhs = self.or_()
        if self.peek() == "->":
            self.take()
            return Implies(lhs, self.formula())
        return lhs

    def or_(self) -> Formula:
        args = [self.and_()]
        while self.peek() in ("or", "|"):
            self.take()
            args.append(self.and_())
        return args[0] if len(args) == 1 else Or(tuple(args))

    def and_(self) -> Formula:
        args = [self.until()]
        while self.peek() in ("and", "&"):
            self.take()
            args.append(self.until())
        return args[0] if len(args) == 1 else And(tuple(args))

    def until(self) -> Formula:
        lhs = self.unary()
        if self.peek() == "U":
            self.take()
            lo, hi = self.interval()
            return Until(lhs, self.unary(), lo, hi)
        return lhs

    def interval(self) -> tuple[float, float]:
        if self.peek() != "[":
            return 0.0, math.inf
        self.take("[")
        lo = self.number()
        self.take(",")
        if self.peek() == "inf":
            self.take()
            hi = math.inf
        else:
            hi = self.number()
        self.take("]")
        if not (math.isfinite(lo) and lo >= 0 and hi >= lo):
            raise ParameterError(f"STL: a time interval needs 0 <= lo <= hi, got [{lo:g}, "
                                 f"{hi:g}] in {self.text!r}")
        return lo, hi

    def unary(self) -> Formula:
        t = self.peek()
        if t in ("not", "!"):
            self.take()
            return Not(self.unary())
        if t in ("G", "F"):
            self.take()
            lo, hi = self.interval()
            arg = self.unary()
            return Always(arg, lo, hi) if t == "G" else Eventually(arg, lo, hi)
        if t == "(":
            self.take()
            f = self.formula()
            self.take(")")
            return f
        if t in ("true", "false"):
            self.take()
            return Const(t == "true")
        return self.atom()

    def atom(self) -> Formula:
        if self.i >= len(self.toks) or self.toks[self.i][0] != "name":
            raise self.fail("a signal, '(', 'not', 'G', 'F', 'true' or 'false'")
        name = self.take()
        index = None
        if self.peek() == "[":
            self.take("[")
            v = self.number()
            if v != int(v) or v < 0:
                raise ParameterError(f"STL: index of {name} must be an integer >= 0, got "
                                     f"{v:g} in {self.text!r}")
            index = int(v)
            self.take("]")
        op = self.peek()
        if op not in _ALL:
            raise self.fail(f"a comparison ({' '.join(_ALL)}) after {name!r}")
        self.take()
        value = self.number()
        if name in QUANTITATIVE:
            if op not in _CMP:
                raise ParameterError(f"STL: {name} is real-valued: compare it with "
                                     f"{', '.join(_CMP)}, not {op!r} (in {self.text!r})")
            if index is not None and name != "dist_obstacle":
                raise ParameterError(f"STL: only dist_obstacle takes an index, got "
                                     f"{name}[{index}] in {self.text!r}")
            return Atom(name, index, op, value)
        if name in DISCRETE:
            if index is not None or value != int(value):
                raise ParameterError(f"STL: {name} is integer-valued and takes no index; "
                                     f"got {name} {op} {value:g} in {self.text!r}")
            return Prop(name, op, int(value))
        raise ParameterError(f"STL: unknown signal {name!r} in {self.text!r}; known: "
                             f"{', '.join(sorted(QUANTITATIVE) + sorted(DISCRETE))}")


def parse(text: str) -> Formula:
    """Parse an STL formula (module docstring grammar) into its frozen tree.

    Raises
    ------
    ParameterError
        A syntax error (the message names the column), an unknown signal, a comparison
        that does not fit the signal's type, or a bad time interval.

    Examples
    --------
    >>> f = parse("G (dist_obstacle >= 0.05)")
    >>> f
    Always(arg=Atom(signal='dist_obstacle', index=None, op='>=', value=0.05), lo=0.0, hi=inf)
    >>> str(parse("mode == 4 -> since_switch <= 0.5"))
    '(mode == 4 -> since_switch <= 0.5)'
    """
    if not isinstance(text, str) or not text.strip():
        raise ParameterError(f"STL: expected a non-empty formula string, got {text!r}")
    p = _Parser(text)
    f = p.formula()
    if p.i != len(p.toks):
        raise p.fail("the end of the formula (an operator is missing?)")
    return f
