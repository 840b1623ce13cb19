"""Driver-state assessment: ability table (Supplementary Fig. 6a) and timing rules."""

from itertools import product

from takeover.control.assessment import AssessmentParams, Debounce, DriverAssessment, control_ability
from takeover.control.types import Ability


def test_control_ability_table_exhaustive():
    expected = {(False, False): Ability.LOW, (True, False): Ability.MEDIUM,
                (False, True): Ability.MEDIUM, (True, True): Ability.HIGH}
    for cog, phys in product([False, True], repeat=2):
        assert control_ability(cog, phys) == expected[(cog, phys)]


def test_debounce_needs_continuous_input():
    d = Debounce(on_steps=3, off_steps=2)
    assert [d.update(x) for x in [True, True, False, True, True, True]] == [False, False, False, False, False, True]
    assert [d.update(x) for x in [False, True, False, False]] == [True, True, True, False]


def test_attention_must_be_high_for_the_debounce_time():
    a = DriverAssessment(AssessmentParams(attention_on_s=0.3), 0.02)
    states = [a.update(True, False, False).cognitive_high for _ in range(16)]
    assert states.index(True) == 14  # the 15th sample: 15 periods = 0.3 s


def test_physical_state_needs_hands_on_and_stiffness():
    a = DriverAssessment(AssessmentParams(attention_on_s=0.0, hands_on_s=0.0, physical_on_s=0.0), 0.02)
    assert a.update(True, False, True).physical_high is False  # hands off: never high
    s = a.update(True, True, True)
    assert s.physical_high and s.ability == Ability.HIGH
    s = a.update(False, True, True)
    assert s.ability == Ability.HIGH  # attention drop is debounced (0.2 s)
