"""The switching law Eq. (11) / Table I: the paper's Scenario 1 timeline and properties."""

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from mapof_hybrid import DwellTimes, Mode, ParameterError
from mapof_hybrid.model.supervisor import (
    Rules,
    earliest_switch_time,
    initial_state,
    required_dwell,
    step,
)

D = DwellTimes(T_D1=1.60, T_D2=6.25)


@pytest.mark.parametrize("rules", list(Rules))
def test_scenario_1_timeline(rules):
    # Section V-A: mode 1 until 0.33 s (avoidance), zone 1 again at 1.71 s but held,
    # attraction at 1.93 s = 0.33 + T_D1.
    s = initial_state(Mode.ATTRACTION)
    s = step(s, Mode.AVOID_2, 0.33, D, rules)
    assert s.mode is Mode.AVOID_2  # first switch is not held: no earlier t_k
    assert step(s, Mode.ATTRACTION, 1.71, D, rules).mode is Mode.AVOID_2
    assert step(s, Mode.ATTRACTION, 1.92, D, rules).mode is Mode.AVOID_2
    assert step(s, Mode.ATTRACTION, 0.33 + 1.60, D, rules).mode is Mode.ATTRACTION


def test_dwell_from_start_holds_the_initial_mode():
    s = initial_state(1, 0.0, dwell_from_start=True)
    assert step(s, 3, 0.33, D).mode is Mode.ATTRACTION
    assert step(s, 3, 1.60, D).mode is Mode.AVOID_2


def test_rules_into_mode_4():
    s = step(initial_state(1), 2, 1.0, D)  # a first switch at t = 1
    assert step(s, 4, 1.1, D, Rules.COROLLARY).mode is Mode.REPULSION
    assert step(s, 4, 1.1, D, Rules.THEOREM).mode is Mode.AVOID_1
    assert step(s, 4, 2.6, D, Rules.THEOREM).mode is Mode.REPULSION


def test_after_mode_4_td2_applies_to_stable_switches():
    s = step(step(initial_state(1), 2, 1.0, D), 4, 1.1, D, Rules.COROLLARY)
    s = step(s, 2, 1.3, D, Rules.COROLLARY)  # out of 4: at once
    assert s.mode is Mode.AVOID_1 and s.from_repulsion
    assert step(s, 1, 1.3 + 1.61, D).mode is Mode.AVOID_1  # T_D1 passed, T_D2 not
    assert step(s, 1, 1.3 + 6.25, D).mode is Mode.ATTRACTION
    # back into 4: at once (COROLLARY), after T_D1 (THEOREM)
    assert step(s, 4, 1.31, D, Rules.COROLLARY).mode is Mode.REPULSION
    assert step(s, 4, 1.31, D, Rules.THEOREM).mode is Mode.AVOID_1
    assert required_dwell(s, 4, D, Rules.THEOREM) == 1.60
    assert earliest_switch_time(s, 1, D, Rules.THEOREM) == pytest.approx(1.3 + 6.25)


def test_bad_input():
    with pytest.raises(ParameterError, match="mode 1..4"):
        initial_state(5)
    s = initial_state(1)
    with pytest.raises(ParameterError, match="rules"):
        step(s, 2, 0.0, D, "lenient")
    with pytest.raises(ParameterError, match="finite"):
        step(s, 2, math.nan, D)
    s2 = step(s, 2, 1.0, D)
    with pytest.raises(ParameterError, match="precedes"):
        step(s2, 1, 0.5, D)


events = st.lists(
    st.tuples(st.integers(1, 4), st.floats(0.0, 3.0, allow_nan=False)), min_size=1, max_size=60
)


@given(events, st.sampled_from(list(Rules)))
def test_dwell_never_violated(seq, rules):
    s = initial_state(1)
    t = 0.0
    history = [(0.0, s.mode, False)]  # (time of switch, mode entered, entered from 4)
    for sigma_s, dt in seq:
        t += dt
        prev = s
        s = step(s, sigma_s, t, D, rules)
        if s is not prev:
            assert s.mode == sigma_s  # a switch always goes to the current zone
            if prev.switches > 0 and prev.mode is not Mode.REPULSION:
                elapsed = t - prev.t_switch
                if rules is Rules.PROMPT and prev.mode is Mode.ATTRACTION:
                    need = 0.0  # PROMPT: avoidance out of mode 1 at once
                elif s.mode is Mode.REPULSION:
                    need = D.T_D1 if rules is Rules.THEOREM else 0.0
                else:
                    need = D.T_D2 if prev.from_repulsion else D.T_D1
                assert elapsed >= need - 1e-9
            history.append((t, s.mode, prev.mode is Mode.REPULSION))
        if prev.mode is Mode.REPULSION and sigma_s != 4:
            assert s.mode == sigma_s  # mode 4 is left at once
        if rules is not Rules.THEOREM and sigma_s == 4:
            assert s.mode is Mode.REPULSION
    assert s.switches == len(history) - 1


@given(events)
def test_no_switch_without_zone_change(seq):
    s = initial_state(2)
    t = 0.0
    for _, dt in seq:
        t += dt
        assert step(s, s.mode, t, D) is s
