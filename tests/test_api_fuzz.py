# mypy: disable-error-code="arg-type"
"""Fuzz round over the public API's entry points (issue 21): only the package's errors.

Every entry point gets, argument by argument, either a valid value or junk (``None``,
strings, booleans, huge and non-finite numbers, complex numbers, ragged and nested
lists, dicts, bare objects). A call may succeed or raise a
:class:`~mapof_hybrid.errors.MapofError`; any other exception (AttributeError,
TypeError, ZeroDivisionError, OverflowError, RecursionError, numpy's ValueError, ...)
or a numpy RuntimeWarning fails the test with its input. Valid values are kept cheap
(short horizons, tiny budgets) so that the round takes well under a minute; numbers
that would be *valid but expensive* (a horizon of 1e11 s, a budget of 1e9) are not
drawn.
"""

from __future__ import annotations

import json
import math
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st

from mapof_hybrid.bounds.expbounds import transient_constant
from mapof_hybrid.certify.lmi import min_dwell_time
from mapof_hybrid.cli._common import read_scenario
from mapof_hybrid.errors import MapofError
from mapof_hybrid.model import paper
from mapof_hybrid.model.files import scenario_from_dict
from mapof_hybrid.model.modes import block_matrix
from mapof_hybrid.model.params import DwellTimes, Gains, Scenario
from mapof_hybrid.safety.certify import certify_start_set
from mapof_hybrid.safety.falsify import falsify
from mapof_hybrid.safety.space import load_space, preset_space, space_from_dict
from mapof_hybrid.sim.batch import simulate_batch
from mapof_hybrid.sim.clearance import trajectory_clearance
from mapof_hybrid.sim.exact import simulate
from mapof_hybrid.studies.compare import compare_dwell_times

FUZZ = settings(deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


class _Opaque:
    def __repr__(self) -> str:
        return "<opaque>"


#: Values of every type a hostile caller might pass.
JUNK = st.one_of(
    st.none(), st.text(max_size=4), st.booleans(), st.integers(-2**70, 2**70),
    st.floats(), st.complex_numbers(max_magnitude=1e3),
    st.lists(st.floats(), max_size=3), st.lists(st.lists(st.integers(), max_size=3), max_size=3),
    st.dictionaries(st.text(max_size=2), st.integers(), max_size=2), st.builds(_Opaque),
)
#: Numbers and non-numbers that no positive, bounded option accepts (no valid values).
BAD_NUMBER = st.one_of(
    st.none(), st.text(max_size=4), st.just(math.nan), st.just(math.inf), st.just(-math.inf),
    st.floats(max_value=0.0, allow_nan=False), st.complex_numbers(min_magnitude=1e-3,
                                                                  max_magnitude=1e3),
    st.lists(st.floats(), min_size=1, max_size=2), st.builds(_Opaque),
)
#: Counts no budget accepts.
BAD_COUNT = st.one_of(st.none(), st.text(max_size=3), st.sampled_from([0, -1, -2**70, 2.5,
                                                                      math.nan]),
                      st.builds(_Opaque))


Spec = dict[str, tuple[st.SearchStrategy[Any], st.SearchStrategy[Any]]]


@st.composite
def arguments(draw: st.DrawFn, spec: Spec, most_bad: int = 2) -> dict[str, Any]:
    """Keyword arguments: a drawn set of at most ``most_bad`` names get a bad value (from
    the second strategy of ``spec[name]``), the others a valid one (from the first)."""
    bad = draw(st.sets(st.sampled_from(sorted(spec)), max_size=most_bad))
    event(f"bad arguments: {len(bad)}")
    return {k: draw(b if k in bad else v) for k, (v, b) in spec.items()}


def _v(value: Any) -> st.SearchStrategy[Any]:
    return st.just(value)


def _calls(fn: Callable[..., Any], *args: Any, **kw: Any) -> None:
    """Call; a MapofError is an answer, anything else (or a RuntimeWarning) fails."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        try:
            fn(*args, **kw)
        except MapofError as exc:
            event(f"{getattr(fn, '__name__', 'call')}: {type(exc).__name__}")
        else:
            event(f"{getattr(fn, '__name__', 'call')}: ok")


COORD = st.floats(-60.0, 60.0)
POINT = st.tuples(COORD, COORD)
GAINS_OK = st.builds(Gains, *(st.floats(0.5, 25.0) for _ in range(4)))
DWELL_OK = st.builds(lambda t1, extra: DwellTimes(t1, t1 + extra), st.floats(0.05, 3.0),
                    st.floats(0.0, 3.0))


@st.composite
def scenarios(draw: st.DrawFn) -> Any:
    """A valid Scenario (the paper's or a random layout; Scenario 2's if the random one
    breaks Section II's assumptions)."""
    if draw(st.booleans()):
        return paper.SCENARIO_1
    try:
        return Scenario(start=draw(POINT), target=draw(POINT),
                        obstacles=draw(st.lists(POINT, max_size=2)),
                        start_velocity=draw(st.tuples(st.floats(-5, 5), st.floats(-5, 5))))
    except MapofError:
        return paper.SCENARIO_2


SCENARIO_FIELDS: Spec = {
    "start": (POINT, JUNK), "target": (POINT, JUNK),
    "obstacles": (st.lists(POINT, max_size=2), JUNK),
    "start_velocity": (st.tuples(st.floats(-5, 5), st.floats(-5, 5)),
                       JUNK | st.just((1e300, 0.0))),
    "name": (st.text(max_size=3), JUNK),
}


@given(args=arguments(SCENARIO_FIELDS))
@settings(FUZZ, max_examples=40)
def test_scenario_constructor(args: dict[str, Any]) -> None:
    _calls(Scenario, **args)


SIM: Spec = {
    "scenario": (scenarios(), JUNK),
    "gains": (_v(paper.GAINS) | GAINS_OK, JUNK),
    "geometry": (_v(paper.GEOMETRY), JUNK),
    "dwell": (_v(paper.DWELL) | DWELL_OK, JUNK),
    "reading": (st.sampled_from(["corrected", "literal", "minimal"]), JUNK),
    "rules": (st.sampled_from(["corollary", "theorem", "prompt"]), JUNK),
    "horizon": (st.floats(0.5, 8.0), BAD_NUMBER | st.just(1e13)),
    "tol_pos": (_v(0.05), BAD_NUMBER),
    "method": (_v("exact"), JUNK),
    "max_switches": (_v(500), BAD_COUNT),
}


@given(args=arguments(SIM))
@settings(FUZZ, max_examples=60)
def test_simulate_and_clearance(args: dict[str, Any]) -> None:
    _calls(simulate, **args)
    try:
        tr = simulate(**args)
    except MapofError:
        return
    _calls(trajectory_clearance, tr)


@given(tr=JUNK)
@settings(FUZZ, max_examples=20)
def test_trajectory_clearance_junk(tr: Any) -> None:
    _calls(trajectory_clearance, tr)


BATCH: Spec = {
    **SIM,
    "scenarios": (st.lists(scenarios(), max_size=3), JUNK | st.lists(JUNK, min_size=1,
                                                                      max_size=2)),
    "gains": (_v(paper.GAINS) | st.lists(GAINS_OK, min_size=3, max_size=3),
              JUNK | st.lists(GAINS_OK, max_size=2)),
    "dwell": (_v(paper.DWELL) | st.lists(DWELL_OK, min_size=3, max_size=3),
              JUNK | st.lists(DWELL_OK, max_size=2)),
}
del BATCH["scenario"]


@given(args=arguments(BATCH))
@settings(FUZZ, max_examples=40)
def test_simulate_batch(args: dict[str, Any]) -> None:
    if isinstance(args["scenarios"], list) and len(args["scenarios"]) != 3:
        # per-run gains and dwell are drawn for three runs
        args["scenarios"] = (args["scenarios"] * 3 + [paper.SCENARIO_1] * 3)[:3]
    _calls(simulate_batch, **args)


BOX = st.tuples(st.floats(-5.01, -5.0), st.floats(-4.99, -4.98), st.floats(1.99, 2.0),
                st.floats(2.0, 2.01))
# scenario and radius only valid or bad-but-typed here: their junk is in
# test_gaps_found_in_safety
CERTIFY: Spec = {
    "scenario": (_v(paper.SCENARIO_1), _v(paper.SCENARIO_1)),
    "gains": (_v(paper.GAINS), JUNK), "geometry": (_v(paper.GEOMETRY), JUNK),
    "dwell": (_v(paper.DWELL), JUNK), "start_box": (BOX, JUNK),
    "radius": (_v(0.05), st.sampled_from([-1.0, math.nan, math.inf])),
    "max_boxes": (st.sampled_from([1, 3]), BAD_COUNT),
    "max_depth": (st.sampled_from([0, 1]), BAD_COUNT),
    "horizon": (_v(10.0), BAD_NUMBER),
    "reading": (_v("corrected"), JUNK), "rules": (_v("corollary"), JUNK),
}


@given(args=arguments(CERTIFY))
@settings(FUZZ, max_examples=30)
def test_certify_start_set(args: dict[str, Any]) -> None:
    _calls(certify_start_set, **args)


# space, seed, radius and workers: their junk is in test_gaps_found_in_safety
FALSIFY: Spec = {
    "space": (_v(preset_space("scenario2")), _v(preset_space("scenario2"))),
    "optimizer": (st.sampled_from(["random", "de"]), JUNK),
    "budget": (_v(5), BAD_COUNT), "seed": (st.sampled_from([0, 7]), st.sampled_from([0, 7])),
    "radius": (_v(0.05), st.sampled_from([-1.0, math.nan, math.inf])),
    "keep": (_v(1), BAD_COUNT), "backend": (st.sampled_from(["reference", "auto"]), JUNK),
    "workers": (_v(1), _v(1)),
}


@given(args=arguments(FALSIFY))
@settings(FUZZ, max_examples=25)
def test_falsify(args: dict[str, Any]) -> None:
    _calls(falsify, **args)


STABLE = {m: block_matrix(paper.GAINS, m) for m in (1, 2, 3)}
MATRIX = st.lists(st.lists(st.floats(), min_size=1, max_size=3), min_size=1, max_size=3)
DWELL_LMI: Spec = {
    "As": (_v(STABLE), JUNK | MATRIX | st.lists(MATRIX, max_size=2)),
    "tol": (_v(0.2), BAD_NUMBER), "method": (st.sampled_from(["expm", "pwl"]), JUNK),
    "segments": (_v(2), BAD_COUNT | st.just(10**6)), "T_max": (_v(4.0), BAD_NUMBER),
    "route": (st.sampled_from(["fast", "reference"]), JUNK),
    "lower_bound": (_v(False), _v(False)),
}


@given(args=arguments(DWELL_LMI))
@settings(FUZZ, max_examples=20)
def test_min_dwell_time(args: dict[str, Any]) -> None:
    _calls(min_dwell_time, **args)


@given(A=st.one_of(MATRIX, JUNK, st.lists(st.lists(st.sampled_from(
           [-3e16, -1e16, 1e308, -1e308, 5e-324, 0.0, 1.0]), min_size=2, max_size=2),
           min_size=2, max_size=2)),
       c=st.one_of(st.floats(), JUNK))
@settings(FUZZ, max_examples=120)
def test_transient_constant(A: Any, c: Any) -> None:
    _calls(transient_constant, A, c)


def _not_none(s: st.SearchStrategy[Any]) -> st.SearchStrategy[Any]:
    return s.filter(lambda v: v is not None)


COMPARE: Spec = {
    "gains": (_v(paper.GAINS), JUNK), "geometry": (_v(None), _not_none(JUNK)),
    "T_t": (_v(None), _not_none(BAD_NUMBER)), "T_D1": (_v(None), _not_none(BAD_NUMBER)),
    "segments": (_v(16), BAD_COUNT | st.just(100000)), "rules": (_v("corollary1"), JUNK),
    "rho": (_v(None), _not_none(BAD_NUMBER)), "mu": (_v(None), _not_none(BAD_NUMBER)),
    "route": (_v("fast"), JUNK), "progress": (_v(None), _not_none(JUNK)),
}


@given(args=arguments(COMPARE))
@settings(FUZZ, max_examples=30)
def test_compare_dwell_times_refuses_bad_arguments_at_once(args: dict[str, Any]) -> None:
    # every argument valid would run the minutes-long certificates: not drawn; a bad
    # one must be refused before the first stage
    assume(any(args[k] is not v for k, v in (("gains", paper.GAINS), ("geometry", None),
                                             ("T_t", None), ("T_D1", None), ("rho", None),
                                             ("mu", None), ("progress", None)))
           or (args["segments"], args["rules"], args["route"]) != (16, "corollary1", "fast"))
    with pytest.raises(MapofError):
        with warnings.catch_warnings():
            warnings.simplefilter("error", RuntimeWarning)
            compare_dwell_times(**args)


JSONISH = st.recursive(
    st.one_of(st.none(), st.booleans(), st.floats(), st.integers(-2**80, 2**80),
              st.text(max_size=4)),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=4), inner,
                                                                 max_size=3),
    max_leaves=12,
)
SCENARIO_KEYS = ["start", "target", "obstacles", "start_velocity", "name", "horizon"]
SPACE_KEYS = ["start", "target", "obstacles", "start_velocity", "name", "n_obstacles"]


def _records(keys: list[str]) -> st.SearchStrategy[Any]:
    value = st.one_of(JSONISH, st.lists(st.floats(-50, 50), min_size=2, max_size=2),
                      st.lists(st.lists(st.floats(-50, 50), min_size=2, max_size=2),
                               max_size=2))
    return st.one_of(JSONISH, st.dictionaries(st.sampled_from(keys), value, max_size=6))


@given(raw=_records(SCENARIO_KEYS))
@settings(FUZZ, max_examples=60)
def test_scenario_reader(raw: Any) -> None:
    _calls(scenario_from_dict, raw)


@given(raw=_records(SPACE_KEYS))
@settings(FUZZ, max_examples=60)
def test_space_reader(raw: Any) -> None:
    _calls(space_from_dict, raw)


@given(text=st.one_of(
    st.builds(lambda v: json.dumps(v, allow_nan=True), _records(SCENARIO_KEYS)),
    st.text(max_size=30),
    st.builds(lambda n, o: "[" * n + o + "]" * n, st.integers(0, 3000),
              st.sampled_from(["", "1", "NaN", "1" * 5000])),
))
@settings(FUZZ, max_examples=40, suppress_health_check=[HealthCheck.function_scoped_fixture])
def test_file_readers(text: str, tmp_path_factory: pytest.TempPathFactory) -> None:
    f = tmp_path_factory.mktemp("fuzz") / "f.json"
    f.write_text(text)
    _calls(read_scenario, f)
    _calls(load_space, f)


_SPACE2 = preset_space("scenario2")
_BOX1 = (-5.01, -4.99, 1.99, 2.01)


@pytest.mark.parametrize("call", [
    "certify_start_set(None, ...)",  # AttributeError, safety/certify.py:224
    "certify_start_set(radius=None)",  # TypeError, safety/certify.py:226
    "falsify(None)",  # AttributeError, safety/falsify.py:381
    "falsify(radius='')",  # ValueError, safety/falsify.py:378
    "falsify(seed=None)",  # TypeError, safety/falsify.py:415
    "falsify(seed=-1)",  # ValueError from numpy.random.default_rng
    "falsify('de', workers=None)",  # scipy's RuntimeError wrapping the ParameterError
])
def test_gaps_found_in_safety(call: str) -> None:
    """Found by the fuzz round in safety/certify.py and safety/falsify.py: now named."""
    G, GE, DW = paper.GAINS, paper.GEOMETRY, paper.DWELL
    fn = {
        "certify_start_set(None, ...)": lambda: certify_start_set(None, G, GE, DW, _BOX1),
        "certify_start_set(radius=None)": lambda: certify_start_set(
            paper.SCENARIO_1, G, GE, DW, _BOX1, radius=None, max_boxes=1),
        "falsify(None)": lambda: falsify(None, budget=2),
        "falsify(radius='')": lambda: falsify(_SPACE2, budget=2, radius=""),
        "falsify(seed=None)": lambda: falsify(_SPACE2, budget=2, seed=None,
                                              backend="reference"),
        "falsify(seed=-1)": lambda: falsify(_SPACE2, budget=2, seed=-1, backend="reference"),
        "falsify('de', workers=None)": lambda: falsify(_SPACE2, optimizer="de", budget=5,
                                                       workers=None),
    }[call]
    from mapof_hybrid.errors import ParameterError

    with pytest.raises(ParameterError):
        fn()


def test_fuzz_inputs_named_in_the_issue() -> None:
    """The issue's exact inputs, each a ParameterError naming the argument."""
    from mapof_hybrid.errors import ParameterError

    sc, G, DW = paper.SCENARIO_1, paper.GAINS, paper.DWELL
    cases: list[tuple[Callable[[], Any], str]] = [
        (lambda: simulate(sc, G, "x", DW), "geometry must be a .*Geometry, got str"),
        (lambda: simulate("x", G, paper.GEOMETRY, DW), "scenario must be a .*Scenario"),
        (lambda: simulate(sc, None, paper.GEOMETRY, DW), "gains must be a .*Gains"),
        (lambda: simulate(sc, G, paper.GEOMETRY, 1.6), "dwell must be a .*DwellTimes"),
        (lambda: simulate_batch(None, G, paper.GEOMETRY, DW),
         "scenarios must be a sequence of Scenario, got NoneType"),
        (lambda: simulate_batch(sc, G, paper.GEOMETRY, DW), "scenarios must be a sequence"),
        (lambda: simulate_batch([sc], G, "x", DW), "geometry must be a"),
        (lambda: compare_dwell_times(G, geometry="x"), "geometry must be a"),
        (lambda: trajectory_clearance(None), "HybridTrajectory"),
        (lambda: transient_constant([[1, 2], [3]], 0.05), "rows of one length"),
        (lambda: transient_constant("ab", 0.05), "string"),
        (lambda: transient_constant([[0, 1], [-2, -3]], "1"), "rate c must be a real"),
    ]
    for fn, msg in cases:
        with pytest.raises(ParameterError, match=msg):
            fn()


def test_transient_constant_extreme_entries() -> None:
    """Answers, not exceptions, with values from closed forms."""
    # rank one, eigenvalues 0 and -4e16: e^{At} -> I + A / 4e16 = [[1/4, -1/4], [-3/4, 3/4]],
    # whose norm is sqrt(5/4); at c = 0.05 the sup of ln||e^{At}|| - c t is that limit
    a = transient_constant([[-3e16, -1e16], [-3e16, -1e16]], 0.05)
    assert a == pytest.approx(0.5 * math.log(1.25), rel=1e-9)
    # symmetric with eigenvalues +-sqrt(2) 1e308 > c: no finite constant
    assert transient_constant([[1e308, 1e308], [1e308, -1e308]], 0.05) == math.inf
    # -1e308 I: ||e^{At}|| = e^{-1e308 t} <= e^{c t}
    assert transient_constant([[-1e308, 0.0], [0.0, -1e308]], 0.05) == 0.0
    # scaling by a power of two is exact: the same as the unit-scale matrix
    B = np.array([[0.0, 1.0], [-2.0, -3.0]])
    assert transient_constant(B * 2.0**1000, -2.0**1000) == pytest.approx(
        transient_constant(B, -1.0), rel=1e-12)
