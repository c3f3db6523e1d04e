"""What a dwell-time certificate claims, and the checks that tie the claim to the proof.

A :class:`~mapof_hybrid.certify.verify.DwellCertificate` states a claim: *rules* (a
name), the switching *graph* they run on, their parameters and the certified
``value``. The matrix inequalities prove stability under the certificate's clock
automaton; this module checks, before any exact arithmetic, that

* the certificate is well formed and of bounded size: every matrix square and of one
  dimension, every number finite, of bounded magnitude and bit length, breakpoints
  strictly increasing from 0 to the horizon with every guard on a breakpoint,
  Geromel-Colaneri jumps only at the horizon (:func:`check_structure`);
* the automaton is exactly the one the claim implies, rebuilt from the rules name,
  graph, parameters and ``value`` with the constructors of
  :mod:`~mapof_hybrid.certify.switching_graph` (:func:`check_claim`), so an edited
  value or a deleted switching edge is caught;
* with ``against=gains``, the stored modes are exactly the paper's matrices for those
  gains, as rationals of the floats (:func:`check_against`).

Rules names: ``"dwell"`` (minimum dwell ``value`` on the complete graph of the
modes), ``"dwell_mode_dependent"`` (one ``T_m`` per mode in ``params``, ``value``
their maximum), ``"unstable_dwell"`` (``params`` ``n_stable``, ``n_unstable``,
``T_min``; ``value = T_u``), ``"corollary1"``, ``"theorem1"``, ``"eq11"``,
``"prompt"``, ``"prompt_eq11"`` (the
MAPOF rules on the graph of Eq. 11; ``params`` ``T_D1``, ``T_t``; ``value = T_D2``)
and ``"fixed"`` (the automaton itself is the claim; ``value = 0``). A suffix
``"+graph"`` marks a graph other than the default one, named in the claim.

Every failure is a :class:`~mapof_hybrid.errors.CertificateError` whose
``condition`` names what failed.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from fractions import Fraction
from typing import TYPE_CHECKING, Any, Protocol

from ..errors import CertificateError, MapofError
from .arith import FMat
from .switching_graph import (
    ClockAutomaton,
    SwitchingGraph,
    dwell_automaton,
    mapof_automaton,
    mapof_graph,
    unstable_dwell_automaton,
)

if TYPE_CHECKING:
    from ..model.params import Gains

__all__ = [
    "QUANTITY",
    "check_against",
    "check_claim",
    "check_structure",
    "claim_text",
    "rational",
]


class Certificate(Protocol):
    """What the checks of this module read of a certificate: the claim and its proof.

    :class:`mapof_hybrid.certify.verify.DwellCertificate` is one (its attributes say what
    each means); this module does not import it, so that the certificate can call these
    checks from its own methods.
    """

    @property
    def method(self) -> str: ...
    @property
    def automaton(self) -> ClockAutomaton: ...
    @property
    def A(self) -> dict[int, FMat]: ...
    @property
    def P(self) -> dict[str, tuple[FMat, ...]]: ...
    @property
    def breakpoints(self) -> dict[str, tuple[Fraction, ...]]: ...
    @property
    def value(self) -> float: ...
    @property
    def quantity(self) -> str: ...
    @property
    def lower_bound(self) -> float | None: ...
    @property
    def upper_bound(self) -> float | None: ...
    @property
    def margin(self) -> float: ...
    @property
    def rules(self) -> str: ...
    @property
    def graph(self) -> SwitchingGraph | None: ...
    @property
    def params(self) -> dict[str, Any]: ...


#: Largest state dimension of a certificate.
MAX_DIM = 16
#: Largest number of locations, and of breakpoints per location.
MAX_LOCATIONS, MAX_BREAKPOINTS = 64, 1025
#: Largest bit length of a numerator or denominator (a float needs at most 1075).
MAX_BITS = 2200
#: Largest magnitude of a matrix entry and of a time (s).
MAX_ABS, MAX_TIME = Fraction(10**15), Fraction(10**6)

MAPOF_RULES = ("corollary1", "theorem1", "eq11", "prompt", "prompt_eq11")
#: The quantity each rules name certifies.
QUANTITY = {
    "dwell": "minimum dwell time",
    "dwell_mode_dependent": "minimum dwell time",
    "unstable_dwell": "maximum unstable dwell",
    "fixed": "fixed rules",
    **{r: "T_D2" for r in MAPOF_RULES},
}

_NUMBER = re.compile(r"[+-]?(\d+(/\d+)?|(\d+\.?\d*|\.\d+)([eE][+-]?\d{1,3})?)")


def _fail(condition: str, message: str) -> CertificateError:
    return CertificateError(f"certificate rejected ({condition}): {message}",
                            condition=condition)


def rational(v: Any, name: str, *, bound: Fraction = MAX_ABS) -> Fraction:
    """``v`` (Fraction, int, finite float or a ``"p/q"`` / decimal string) as an exact
    rational of bounded size, checked *before* any big-number arithmetic.

    Raises
    ------
    CertificateError
        ``condition="number"``: not a number, non-finite, too long, too large.
    """
    if isinstance(v, bool):
        raise _fail("number", f"{name} must be a number, got {v!r}")
    if isinstance(v, Fraction):
        q = v
    elif isinstance(v, int):
        if v.bit_length() > MAX_BITS:
            raise _fail("number", f"{name} has more than {MAX_BITS} bits")
        q = Fraction(v)
    elif isinstance(v, float):
        if not math.isfinite(v):
            raise _fail("number", f"{name} must be finite, got {v!r}")
        q = Fraction(v)
    elif isinstance(v, str):
        if len(v) > 1400 or not _NUMBER.fullmatch(v.strip()):
            raise _fail("number", f"{name} must be a rational 'p/q' or a decimal with an "
                        f"exponent of at most 3 digits, got {v[:40]!r}")
        try:
            q = Fraction(v.strip())
        except (ValueError, ZeroDivisionError):
            raise _fail("number", f"{name} is not a rational: {v[:40]!r}") from None
    else:
        raise _fail("number", f"{name} must be a number, got {type(v).__name__}")
    if q.numerator.bit_length() > MAX_BITS or q.denominator.bit_length() > MAX_BITS:
        raise _fail("number", f"{name} has more than {MAX_BITS} bits")
    if abs(q) > bound:
        raise _fail("number", f"{name} = {float(q):.6g} exceeds the bound {float(bound):g}")
    return q


def finite(v: Any, name: str, *, bound: float = 1e15) -> float:
    """A finite float of magnitude at most ``bound`` (``condition="number"``)."""
    if isinstance(v, bool) or not isinstance(v, (int, float, Fraction)):
        raise _fail("number", f"{name} must be a number, got {type(v).__name__}")
    f = float(v) if not isinstance(v, int) or v.bit_length() < 1000 else math.inf
    if not math.isfinite(f) or abs(f) > bound:
        raise _fail("number", f"{name} must be finite and at most {bound:g} in magnitude, "
                    f"got {v!r}")
    return f


def matrix(M: Any, name: str, n: int | None = None) -> FMat:
    """A square matrix of bounded rationals (``condition="shape"`` or ``"number"``)."""
    if isinstance(M, (str, bytes)) or not isinstance(M, Sequence) or not M:
        raise _fail("shape", f"{name} must be a non-empty list of rows")
    rows = []
    for r in M:
        if isinstance(r, (str, bytes)) or not isinstance(r, Sequence):
            raise _fail("shape", f"{name} must be a list of rows, found {type(r).__name__}")
        rows.append(r)
    k = len(rows)
    if k > MAX_DIM or any(len(r) != k for r in rows):
        raise _fail("shape", f"{name} must be square of size at most {MAX_DIM}")
    if n is not None and k != n:
        raise _fail("shape", f"{name} is {k}x{k}, the modes are {n}x{n}")
    return tuple(tuple(rational(v, f"{name}[{i}][{j}]") for j, v in enumerate(r))
                 for i, r in enumerate(rows))


def check_structure(c: Certificate) -> tuple[dict[int, FMat], dict[str, tuple[FMat, ...]],
                                                  dict[str, tuple[Fraction, ...]]]:
    """Well-formedness and bounded size (see the module docstring).

    Returns
    -------
    (A, P, breakpoints)
        The matrices and breakpoints, normalised to exact bounded rationals.
    """
    if c.method not in ("pwl", "expm"):
        raise _fail("method", f"method must be 'pwl' or 'expm', got {c.method!r}")
    aut = c.automaton
    if not isinstance(aut, ClockAutomaton) or not aut.locations:
        raise _fail("automaton", "the rules must be a ClockAutomaton with locations")
    if len(aut.locations) > MAX_LOCATIONS or len(aut.edges) > MAX_LOCATIONS**2:
        raise _fail("automaton", f"more than {MAX_LOCATIONS} locations")
    for v, name in ((c.value, "value"), (c.margin, "margin"), (c.lower_bound, "lower_bound"),
                    (c.upper_bound, "upper_bound")):
        if v is not None or name == "value":
            finite(v, name)
    if not 0.0 <= c.value <= float(MAX_TIME):
        raise _fail("value", f"value must be a time in [0, {float(MAX_TIME):g}] s, got {c.value}")
    if not isinstance(c.A, Mapping) or not c.A:
        raise _fail("modes", "A must map mode numbers to matrices")
    A: dict[int, FMat] = {}
    n: int | None = None
    for k, M in c.A.items():
        if isinstance(k, bool) or not isinstance(k, int):
            raise _fail("modes", f"mode numbers must be integers, got {k!r}")
        A[k] = matrix(M, f"A_{k}", n)
        n = len(A[k])
    assert n is not None  # c.A is non-empty
    names = [loc.name for loc in aut.locations]
    for kind, table in (("P", c.P), ("breakpoints", c.breakpoints)):
        if not isinstance(table, Mapping) or set(table) != set(names):
            got = sorted(map(str, table)) if isinstance(table, Mapping) else type(table).__name__
            raise _fail("locations", f"{kind} must have exactly the locations {names}, got {got}")
    P: dict[str, tuple[FMat, ...]] = {}
    bps: dict[str, tuple[Fraction, ...]] = {}
    for loc in aut.locations:
        if loc.mode not in A:
            raise _fail("modes", f"location {loc.name} uses mode {loc.mode}, not in the "
                        f"certificate's modes {sorted(A)}")
        H = rational(loc.horizon, f"horizon of {loc.name}", bound=MAX_TIME)
        if H < 0:
            raise _fail("automaton", f"horizon of {loc.name} is negative")
        raw_bp, raw_P = c.breakpoints[loc.name], c.P[loc.name]
        if not isinstance(raw_bp, Sequence) or not 1 <= len(raw_bp) <= MAX_BREAKPOINTS:
            raise _fail("breakpoints", f"{loc.name}: 1 to {MAX_BREAKPOINTS} breakpoints needed")
        bp = tuple(rational(t, f"breakpoint of {loc.name}", bound=MAX_TIME) for t in raw_bp)
        if bp[0] != 0 or any(b <= a for a, b in zip(bp, bp[1:], strict=False)):
            raise _fail("breakpoints", f"{loc.name}: breakpoints must increase strictly from 0, "
                        f"got {[str(t) for t in bp[:6]]}")
        if c.method == "pwl" and bp[-1] != H:
            raise _fail("breakpoints", f"{loc.name}: the last breakpoint {bp[-1]} is not the "
                        f"horizon {H}")
        if c.method == "expm":
            if len(bp) != 1 or not loc.tail:
                raise _fail("breakpoints", f"{loc.name}: an expm certificate has one matrix "
                            "per location and stable (tail) locations only")
            for e in aut.out_edges(loc.name):
                if e.after != H:
                    raise _fail("guard", f"edge {e.src}->{e.dst}: guard {e.after} differs from "
                                f"the dwell {H} used in exp(A T)")
        else:
            for e in aut.out_edges(loc.name):
                if e.after not in bp:
                    raise _fail("guard", f"edge {e.src}->{e.dst}: guard {e.after} is not a "
                                "breakpoint, so the jump condition is not checked from it")
        if isinstance(raw_P, (str, bytes)) or not isinstance(raw_P, Sequence) \
                or len(raw_P) != len(bp):
            raise _fail("shape", f"{loc.name}: need one matrix per breakpoint ({len(bp)})")
        P[loc.name] = tuple(matrix(M, f"P_{loc.name}[{k}]", n) for k, M in enumerate(raw_P))
        bps[loc.name] = bp
    return A, P, bps


def _check_bracket(c: Certificate) -> None:
    if c.lower_bound is not None and c.lower_bound > c.value:
        raise _fail("bracket", f"lower_bound {c.lower_bound} exceeds value {c.value}")
    if c.upper_bound is not None and c.upper_bound < c.value:
        raise _fail("bracket", f"upper_bound {c.upper_bound} is below value {c.value}")


def _graph(c: Certificate) -> SwitchingGraph:
    if not isinstance(c.graph, SwitchingGraph):
        raise _fail("rules", f"rules {c.rules!r} need the switching graph they run on")
    return c.graph


def _param(c: Certificate, key: str) -> Fraction:
    if not isinstance(c.params, Mapping) or key not in c.params:
        raise _fail("rules", f"rules {c.rules!r} need the parameter {key!r}")
    return rational(c.params[key], key, bound=MAX_TIME)


def expected_automaton(c: Certificate) -> ClockAutomaton | None:
    """The automaton the claim implies (None for ``"fixed"`` rules)."""
    base, _, suffix = str(c.rules).partition("+")
    if base not in QUANTITY or suffix not in ("", "graph"):
        raise _fail("rules", f"unknown rules {c.rules!r}; known: {sorted(QUANTITY)} "
                    "(optionally with '+graph')")
    if c.quantity != QUANTITY[base]:
        raise _fail("quantity", f"rules {base!r} certify {QUANTITY[base]!r}, the certificate "
                    f"says {c.quantity!r}")
    value = Fraction(c.value)
    if base == "fixed":
        if suffix or value != 0:
            raise _fail("value", "a certificate of fixed rules claims no value (value 0)")
        return None
    if base == "unstable_dwell":
        ns, nu = (c.params.get(k) if isinstance(c.params, Mapping) else None
                  for k in ("n_stable", "n_unstable"))
        if not (isinstance(ns, int) and isinstance(nu, int) and 1 <= ns and 1 <= nu
                and ns + nu <= MAX_LOCATIONS) or suffix:
            raise _fail("rules", "unstable_dwell rules need integer n_stable, n_unstable >= 1")
        return unstable_dwell_automaton(ns, nu, T_min=_param(c, "T_min"), T_u=value)
    g = _graph(c)
    default = (mapof_graph() if base in MAPOF_RULES else SwitchingGraph.complete(g.modes))
    if not suffix and (g.modes, g.edges) != (default.modes, default.edges):
        missing = sorted(default.edges - g.edges)
        raise _fail("graph", f"rules {c.rules!r} claim the graph {sorted(default.edges)}; the "
                    f"certificate's graph misses {missing} (a custom graph is named "
                    f"'{base}+graph')")
    if base == "dwell":
        return dwell_automaton(g, value)
    if base == "dwell_mode_dependent":
        Ts = {m: _param(c, f"T_{m}") for m in g.modes}
        if max(Ts.values()) != value:
            raise _fail("value", f"value {c.value} is not the largest mode dwell "
                        f"{float(max(Ts.values()))}")
        return dwell_automaton(g, Ts)
    if value < _param(c, "T_D1"):
        raise _fail("value", f"T_D2 = {c.value} s is below T_D1 = {float(_param(c, 'T_D1'))} s")
    return mapof_automaton(T_D1=_param(c, "T_D1"), T_D2=value, T_t=_param(c, "T_t"),
                           rules=base, graph=g)


def used_params(c: Certificate) -> frozenset[str]:
    """The parameters the certificate's rules read (the rest would be claimed unproved)."""
    base = str(c.rules).partition("+")[0]
    if base == "unstable_dwell":
        return frozenset({"n_stable", "n_unstable", "T_min"})
    if base in MAPOF_RULES:
        return frozenset({"T_D1", "T_t"})
    if base == "dwell_mode_dependent" and isinstance(c.graph, SwitchingGraph):
        return frozenset(f"T_{m}" for m in c.graph.modes)
    return frozenset()  # "dwell", "fixed": the value (and the automaton) say it all


def _check_params(c: Certificate) -> None:
    """Every stored parameter is one the rules use (``condition="params"``): the claim
    printed would otherwise carry a number the inequalities never saw (issue 21)."""
    if not isinstance(c.params, Mapping):
        raise _fail("params", f"params must be a mapping, got {type(c.params).__name__}")
    used = used_params(c)
    unused = sorted(set(c.params) - used)
    if unused:
        raise _fail("params", f"parameter(s) {unused} are not used by the {c.rules!r} rules "
                    f"(they use {sorted(used) or 'none'}); a certificate may state only "
                    "what its inequalities prove")


def check_claim(c: Certificate) -> None:
    """The automaton verified is exactly the one the rules, graph, parameters and
    value imply (``condition`` ``"rules"``, ``"graph"``, ``"value"``, ``"quantity"``),
    and it carries no parameter its rules do not use (``"params"``)."""
    try:
        want = expected_automaton(c)
    except CertificateError:
        raise
    except MapofError as exc:
        raise _fail("rules", f"the claim does not define valid rules: {exc}") from None
    _check_params(c)
    if want is not None:
        _check_automaton(c, want)
    _check_bracket(c)


def _check_automaton(c: Certificate, want: ClockAutomaton) -> None:
    have = c.automaton
    if set(have.locations) != set(want.locations):
        same_shape = ({(x.name, x.mode, x.tail) for x in have.locations}
                      == {(x.name, x.mode, x.tail) for x in want.locations})
        raise _fail("value" if same_shape else "rules",
                    f"the locations {sorted(map(_loc, have.locations))} are not those "
                    f"of the claimed rules at value {c.value}: "
                    f"{sorted(map(_loc, want.locations))}")
    missing = set(want.edges) - set(have.edges)
    extra = set(have.edges) - set(want.edges)
    if missing or extra:
        cond = "rules" if {(e.src, e.dst) for e in missing} - {(e.src, e.dst) for e in extra} \
            else "value"
        raise _fail(cond, f"the verified switching edges differ from the claimed rules: "
                    f"missing {sorted(map(_edge, missing))}, not claimed "
                    f"{sorted(map(_edge, extra))}")


def _loc(x: Any) -> str:
    return f"{x.name}(mode {x.mode}, H={float(x.horizon):g}, tail={x.tail})"


def _edge(e: Any) -> str:
    return f"{e.src}->{e.dst} after {float(e.after):g}"


def check_against(c: Certificate, A: Mapping[int, FMat], gains: Gains) -> None:
    """The stored modes are exactly the paper's: the 2x2 blocks of Eq. (17)
    (``block_matrix``) or the 4x4 modes (``mode_matrices``), as rationals of the floats
    (``condition="against"``)."""
    from ..model.modes import block_matrix, mode_matrices

    if str(c.rules).startswith("unstable_dwell"):
        raise _fail("against", "unstable_dwell certificates number their modes 1..n, not as "
                    "the MAPOF modes; they cannot be checked against gains")
    n = len(next(iter(A.values())))
    if n not in (2, 4):
        raise _fail("against", f"the MAPOF modes are 2x2 blocks or 4x4; these are {n}x{n}")
    full = {int(m): M for m, M in mode_matrices(gains).items()}
    for loc in c.automaton.locations:
        m = loc.mode
        if m not in (1, 2, 3, 4):
            raise _fail("against", f"mode {m} is not a MAPOF mode")
        ref = block_matrix(gains, m) if n == 2 else full[m]
        want = tuple(tuple(Fraction(float(v)) for v in r) for r in ref)
        if A[m] != want:
            raise _fail("against", f"mode {m} is not mode_matrices(gains) for {gains}")


def claim_text(c: Certificate) -> str:
    """The claim in one sentence."""
    base, _, suffix = str(c.rules).partition("+")
    graph = ""
    if isinstance(c.graph, SwitchingGraph):
        graph = f" on the graph {sorted(c.graph.edges)}" if suffix else " (default graph)"
    params = ", ".join(f"{k} = {float(v):.6g}" if isinstance(v, Fraction) else f"{k} = {v}"
                       for k, v in (c.params.items() if isinstance(c.params, Mapping) else ()))
    if base == "fixed":
        return ("x' = A_sigma x is exponentially stable under the given rules "
                f"({c.automaton.description})")
    return (f"x' = A_sigma x is exponentially stable under the {base} rules{graph} with "
            f"{c.quantity} = {c.value:.6g} s" + (f" ({params})" if params else ""))
