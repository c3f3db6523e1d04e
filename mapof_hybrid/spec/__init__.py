"""Specifications: STL requirements and their exact robustness on hybrid runs.

An engine beside :mod:`~mapof_hybrid.sim`: a small STL (``G``, ``F``, ``U`` with time
bounds, ``not``, ``and``, ``or``, ``->``, comparisons of a run's signals with constants)
parsed once into a frozen tree (:mod:`~mapof_hybrid.spec.formula`); its robust
semantics as visitors: dense-time and exact on runs of the exact simulator where the
formula lies in the exact fragment (:mod:`~mapof_hybrid.spec.exact`, extrema of the
closed-form arcs by certified bracketing in :mod:`~mapof_hybrid.spec.extrema`, the
signals in :mod:`~mapof_hybrid.spec.signals`), discrete-time on sampled runs
(:mod:`~mapof_hybrid.spec.discrete`); and the paper's behavioural claims as named
requirements (:mod:`~mapof_hybrid.spec.requirements`). ``safety`` falsifies them and
``claims`` takes its verdicts from them. Uses the model and ``sim``.
"""

from __future__ import annotations

from .discrete import SampledTrace, sampled_robustness, sampled_trace, trace_from_arrays
from .exact import BB_TOL, NESTED_STEP, Robustness, robustness
from .extrema import arc_extremum
from .formula import (
    DISCRETE,
    QUANTITATIVE,
    Always,
    And,
    Atom,
    Const,
    Eventually,
    Formula,
    Implies,
    Not,
    Or,
    Prop,
    Until,
    is_state_formula,
    parse,
)
from .requirements import REQUIREMENT_NAMES, Requirement, get_requirement, requirements
from .signals import RunSignals

__all__ = [
    "BB_TOL",
    "DISCRETE",
    "NESTED_STEP",
    "QUANTITATIVE",
    "REQUIREMENT_NAMES",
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
    "Requirement",
    "Robustness",
    "RunSignals",
    "SampledTrace",
    "Until",
    "arc_extremum",
    "get_requirement",
    "is_state_formula",
    "parse",
    "requirements",
    "robustness",
    "sampled_robustness",
    "sampled_trace",
    "trace_from_arrays",
]
