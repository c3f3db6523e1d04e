"""The paper's behavioural claims as named STL requirements (one registry).

Each :class:`Requirement` is a formula over the signals of :mod:`~mapof_hybrid.spec.formula`
built from the printed constants (Section V), with the place in the paper it states:

``clearance``
    Section V: the UAV keeps ``mu = 5 cm`` from every obstacle:
    ``G (dist_obstacle >= mu)`` (robustness in m).
``reach``
    Section V-B: every start reaches the target. The paper prints no time; the bound is
    the simulator's default horizon (60 s) and "reached" is within 0.1 m (twice the
    simulator's target tolerance, so that a run the target test stops is not on the
    boundary): ``F[0, 60] (dist_target <= 0.1)`` (m).
``mode4_time``
    Eq. (25)-(26): every activation of mode 4 lasts at most ``T_t = 0.5 s``:
    ``G (mode == 4 -> since_switch <= T_t)`` (robustness ``T_t`` minus the longest stay
    in mode 4, s).
``dwell_T_D1`` / ``dwell_T_D2``
    Eq. (11), Corollary 1: a stay in a stable mode, entered from a stable mode (from mode
    4) and left to a stable mode, lasts at least ``T_D1`` (``T_D2``); the initial stay is
    exempt (the paper's Scenario 1 leaves it after 0.33 s). At the start of the next stay
    ``last_stay`` is the stay's length, ``prev_mode`` its mode and ``prev_entry`` the
    mode it was entered from. The bound is ``T (1 - 1e-9)``: the supervisor accepts an
    elapsed dwell to a relative 1e-12 (s).
``scenario1_narrative``
    Section V-A: avoidance entered at 0.33 s, the attraction zone re-entered at 1.71 s,
    the attraction mode at 1.93 s, only stable modes; each time within half a unit of
    its last printed digit (+-0.005 s). Propositions only: robustness ``+-inf``.

References
----------
Archila, Vande Wouwer, Schiffer, Eq. (11), (25), (26); Section V, V-A, V-B.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any

from ..errors import ParameterError
from ..model import paper
from ..model.params import DwellTimes
from .formula import Formula, parse

__all__ = ["REQUIREMENT_NAMES", "Requirement", "get_requirement", "requirements"]

#: Names of the registry, in order.
REQUIREMENT_NAMES = ("clearance", "reach", "mode4_time", "dwell_T_D1", "dwell_T_D2",
                     "scenario1_narrative")


@dataclass(frozen=True)
class Requirement:
    """A named STL requirement.

    Attributes
    ----------
    name : str
    text : str
        The formula (:func:`~mapof_hybrid.spec.formula.parse`).
    where : str
        Equation or section of the claim.
    claim : str
        The claim in words.
    unit : str
        Unit of the robustness ("m", "s", or "boolean" for +-inf).
    scenario : str
        ``"any"`` or the one scenario the requirement is about (``"scenario1"``).
    """

    name: str
    text: str
    where: str
    claim: str
    unit: str
    scenario: str = "any"

    @cached_property
    def formula(self) -> Formula:
        return parse(self.text)


def _r(x: float) -> str:
    return repr(float(x))


def requirements(*, mu: float = paper.MU_MIN, T_t: float = paper.T_T,
                 dwell: DwellTimes = paper.DWELL, horizon: float = 60.0,
                 reach_radius: float = 0.1) -> dict[str, Requirement]:
    """The registry, with the paper's constants by default (Section V).

    Examples
    --------
    >>> requirements()["mode4_time"].text
    'G (mode == 4 -> since_switch <= 0.5)'
    """
    stable = "prev_mode <= 3 and mode <= 3 and switches >= 2"
    t1, t2 = dwell.T_D1 * (1 - 1e-9), dwell.T_D2 * (1 - 1e-9)
    nar = paper.SCENARIO_1_NARRATIVE
    # half a unit of the last printed digit (0.33, 1.71, 1.93: two decimals)
    lo = {k: _r(round(v - 0.005, 3)) for k, v in nar.items()}
    hi = {k: _r(round(v + 0.005, 3)) for k, v in nar.items()}
    narrative = (f"G[0, {lo['t_avoid']}] (mode == 1) and F[0, {hi['t_avoid']}] (mode == 2 "
                 f"or mode == 3) and G[{hi['t_avoid']}, {lo['t_zone1']}] (zone != 1) and "
                 f"F[{lo['t_zone1']}, {hi['t_zone1']}] (zone == 1) and G[{hi['t_avoid']}, "
                 f"{lo['t_attract']}] (mode != 1) and F[{lo['t_attract']}, {hi['t_attract']}] "
                 f"(mode == 1) and G (mode != 4)")
    reqs = [
        Requirement("clearance", f"G (dist_obstacle >= {_r(mu)})", "Section V",
                    f"the UAV keeps mu = {mu:g} m from every obstacle", "m"),
        Requirement("reach", f"F[0, {_r(horizon)}] (dist_target <= {_r(reach_radius)})",
                    "Section V-B", f"every start reaches the target (within "
                    f"{reach_radius:g} m, by {horizon:g} s)", "m"),
        Requirement("mode4_time", f"G (mode == 4 -> since_switch <= {T_t!r})",
                    "Eq. (25)-(26)", f"every activation of mode 4 lasts at most "
                    f"T_t = {T_t:g} s", "s"),
        Requirement("dwell_T_D1", f"G (({stable} and prev_entry <= 3) -> last_stay >= "
                    f"{_r(t1)})", "Eq. (11), Corollary 1",
                    f"a stable mode entered from a stable mode is held T_D1 = "
                    f"{dwell.T_D1:g} s", "s"),
        Requirement("dwell_T_D2", f"G (({stable} and prev_entry == 4) -> last_stay >= "
                    f"{_r(t2)})", "Eq. (11), Corollary 1",
                    f"a stable mode entered from mode 4 is held T_D2 = {dwell.T_D2:g} s",
                    "s"),
        Requirement("scenario1_narrative", narrative, "Section V-A",
                    "Scenario 1: avoidance at 0.33 s, attraction zone at 1.71 s, attraction "
                    "mode at 1.93 s, stable modes only", "boolean", "scenario1"),
    ]
    return {r.name: r for r in reqs}


def get_requirement(name: str, **constants: Any) -> Requirement:
    """One requirement of :func:`requirements` by name.

    Raises
    ------
    ParameterError
        Unknown name.
    """
    reg = requirements(**constants)
    if name not in reg:
        raise ParameterError(f"unknown requirement {name!r}; known: "
                             f"{', '.join(REQUIREMENT_NAMES)}")
    return reg[name]
