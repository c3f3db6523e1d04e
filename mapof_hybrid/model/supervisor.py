"""The dwell-time switching law (Eq. 11, Table I) as a pure state machine.

The supervisor turns the state switching signal ``sigma_s(t)`` (the zone of
Eq. 10) into the applied mode ``sigma(t)``. Two rule sets:

``Rules.THEOREM`` (Theorem 1, the bullets of Section III-C)
    every switch out of a stable mode (1, 2, 3), to any mode including 4, waits
    ``T_D1`` after the last switch; a switch out of mode 4 is immediate; a stable
    mode entered from mode 4 waits ``T_D2`` before switching to another stable
    mode (and ``T_D1`` before re-entering 4, as the first bullet says).
``Rules.COROLLARY`` (Corollary 1, and Eq. 11 as printed, whose first case is
    ``sigma = 4`` whenever ``sigma_s = 4``)
    a stable mode switches to 4 at once (``T_D1 = 0`` for that transition);
    mode 4 is left at once; a stable mode entered from 4 waits ``T_D2`` before
    the next stable-to-stable switch, any other stable mode ``T_D1``.
``Rules.PROMPT`` (not in the paper: an opt-in remedy studied in
    :mod:`mapof_hybrid.safety.remedy`)
    COROLLARY, except that a switch out of the attraction mode 1 into an avoidance
    mode (2, 3 or 4) is immediate: a newly detected obstacle is never ignored for
    ``T_D1``. Leaving an avoidance mode still waits ``T_D1`` / ``T_D2``, so each
    1 -> 2|3 -> 1 cycle lasts at least ``T_D1`` (no Zeno), but a stay in mode 1 can be
    shorter than ``T_D1``, outside the hypotheses of Theorem 1.

Before the first switch there is no "last switch" ``t_k``: by default the
initial mode may be left at once (this is what the paper's Scenario 1 does: it
leaves mode 1 at 0.33 s < T_D1 = 1.60 s). ``dwell_from_start=True`` counts the
dwell from the initial time instead.

A pending switch happens when its dwell has elapsed, ``t - t_k >= T`` (the
paper writes ``>``; the two differ only at the instant itself, and ``>=`` gives
a well-defined switching time for the simulator).

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (11), Table I, Theorem 1, Corollary 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from enum import Enum

from ..errors import ParameterError
from .params import DwellTimes, Mode

__all__ = [
    "Rules",
    "SupervisorState",
    "earliest_switch_time",
    "initial_state",
    "required_dwell",
    "step",
]


#: Relative tolerance on dwell comparisons, so that ``t_k + T`` computed in
#: floating point counts as "the dwell has elapsed".
_TIME_TOL = 1e-12


class Rules(str, Enum):
    """Which dwell-time rule set the supervisor applies (see module docstring)."""

    THEOREM = "theorem"
    COROLLARY = "corollary"
    PROMPT = "prompt"


def _rules(rules: Rules | str) -> Rules:
    try:
        return Rules(rules)
    except ValueError:
        raise ParameterError(
            f"rules must be one of {', '.join(repr(r.value) for r in Rules)}, got {rules!r}"
        ) from None


@dataclass(frozen=True)
class SupervisorState:
    """State of the switching law.

    Attributes
    ----------
    mode : Mode
        The applied mode ``sigma``.
    t_switch : float
        Time of the last switch ``t_k`` (``-inf`` before the first switch,
        unless the dwell counts from the start).
    from_repulsion : bool
        Whether the current mode was entered from mode 4 (then ``T_D2`` applies).
    switches : int
        Number of switches so far.
    """

    mode: Mode
    t_switch: float
    from_repulsion: bool = False
    switches: int = 0


def initial_state(
    sigma_s: Mode | int, t0: float = 0.0, *, dwell_from_start: bool = False
) -> SupervisorState:
    """State at the initial time: the mode is the zone there, ``sigma(t0) = sigma_s(t0)``."""
    if not math.isfinite(t0):
        raise ParameterError(f"t0 must be finite, got {t0!r}")
    return SupervisorState(
        mode=_mode(sigma_s), t_switch=t0 if dwell_from_start else -math.inf
    )


def _mode(m: Mode | int) -> Mode:
    try:
        return Mode(int(m))
    except (ValueError, TypeError):
        raise ParameterError(f"sigma_s must be a mode 1..4, got {m!r}") from None


def required_dwell(
    state: SupervisorState, target: Mode | int, dwell: DwellTimes, rules: Rules | str
) -> float:
    """Time that must elapse after ``state.t_switch`` before switching to ``target``.

    Returns
    -------
    float
        0 out of mode 4; for a switch into 4, ``T_D1`` (THEOREM) or 0
        (COROLLARY, PROMPT); stable to stable, ``T_D2`` if the current mode was
        entered from mode 4, else ``T_D1``; out of mode 1 under PROMPT, 0.
    """
    r = _rules(rules)
    tgt = _mode(target)
    if state.mode is Mode.REPULSION:
        return 0.0
    if r is Rules.PROMPT and state.mode is Mode.ATTRACTION:
        return 0.0
    if tgt is Mode.REPULSION:
        return dwell.T_D1 if r is Rules.THEOREM else 0.0
    return dwell.T_D2 if state.from_repulsion else dwell.T_D1


def earliest_switch_time(
    state: SupervisorState, target: Mode | int, dwell: DwellTimes, rules: Rules | str
) -> float:
    """First time at which a switch to ``target`` is allowed (``-inf`` if at once)."""
    return state.t_switch + required_dwell(state, target, dwell, rules)


def step(
    state: SupervisorState,
    sigma_s: Mode | int,
    t: float,
    dwell: DwellTimes,
    rules: Rules | str = Rules.COROLLARY,
) -> SupervisorState:
    """Apply Eq. (11) at time ``t`` given the zone ``sigma_s(t)``.

    Parameters
    ----------
    state : SupervisorState
    sigma_s : Mode or int
        The state switching signal of Eq. (10) at ``t``.
    t : float
        Current time, s; must not precede ``state.t_switch``.
    dwell : DwellTimes
    rules : Rules, default COROLLARY

    Returns
    -------
    SupervisorState
        ``state`` itself if no switch happens; else the new mode with
        ``t_switch = t``.

    Examples
    --------
    >>> from mapof_hybrid.model.params import DwellTimes
    >>> s = initial_state(1)
    >>> s = step(s, 3, 0.33, DwellTimes(1.6, 6.25))  # first switch: at once
    >>> s.mode, s.t_switch
    (<Mode.AVOID_2: 3>, 0.33)
    >>> step(s, 1, 1.71, DwellTimes(1.6, 6.25)).mode  # held by T_D1
    <Mode.AVOID_2: 3>
    >>> step(s, 1, 1.93, DwellTimes(1.6, 6.25)).mode
    <Mode.ATTRACTION: 1>
    """
    if not math.isfinite(t):
        raise ParameterError(f"t must be finite, got {t!r}")
    if t < state.t_switch:
        raise ParameterError(f"t = {t!r} precedes the last switch t_k = {state.t_switch!r}")
    tgt = _mode(sigma_s)
    if tgt is state.mode:
        return state
    # the dwell is measured to within floating-point rounding of t_k + T
    if t < earliest_switch_time(state, tgt, dwell, rules) - _TIME_TOL * max(1.0, abs(t)):
        return state
    return replace(
        state,
        mode=tgt,
        t_switch=t,
        from_repulsion=state.mode is Mode.REPULSION,
        switches=state.switches + 1,
    )
