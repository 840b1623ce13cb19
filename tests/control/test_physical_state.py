"""Physical state from stiffness evidence and grip (deviation C11)."""

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from takeover.control.assessment import AssessmentParams, DriverAssessment
from takeover.control.physical_state import PhysicalState, PhysicalStateParams
from takeover.control.stiffness import StiffnessEstimate
from takeover.control.types import Ability

DT = 0.02
K1 = 2.5


def make(**kw):
    return PhysicalState(PhysicalStateParams(**kw), K1, DT)


def test_stiffness_evidence_uses_the_standard_error():
    p = make(z_high=2.0, z_low=3.0)
    assert p.stiffness_evidence(5.0, 1.0, False) == 1          # 5 - 2 > 2.5
    assert p.stiffness_evidence(4.0, 1.0, False) == 0          # 4 - 2 < 2.5 < 4 + 3
    assert p.stiffness_evidence(1.0, 0.4, False) == -1         # 1 + 1.2 < 2.5
    assert p.stiffness_evidence(1.0, 0.6, False) == 0          # 1 + 1.8 > 2.5
    assert p.stiffness_evidence(9.0, 0.1, True) == 0           # poor excitation: no evidence
    assert p.stiffness_evidence(9.0, math.inf, False) == 0
    assert p.stiffness_evidence(math.nan, 0.1, False) == 0


def test_grip_raises_after_the_grip_time_and_holds_when_torque_fades():
    p = make(grip_time_s=0.5, grip_torque_Nm=0.3, grip_filter_s=0.1)
    states = [p.update(True, 2.0, math.inf, True, 1.0, 0.0) for _ in range(40)]
    first = states.index(True)
    assert first == 24  # the 25th period with the hands on: 0.5 s
    # torque and share gone, no stiffness evidence: the state is held
    assert all(p.update(True, 2.0, math.inf, True, 0.0, 0.0) for _ in range(200))


def test_straight_road_grip_through_the_share():
    p = make(grip_time_s=0.2)
    states = [p.update(True, 2.0, math.inf, True, 0.0, 1.0) for _ in range(20)]
    assert states.index(True) == 9


def test_conclusive_low_stiffness_lowers_and_vetoes_grip():
    p = make(grip_time_s=0.0, stiffness_off_s=1.0)
    assert p.update(True, 2.0, math.inf, True, 1.0, 1.0)
    low = [p.update(True, 0.5, 0.2, False, 1.0, 0.0) for _ in range(80)]
    assert all(low[:49]) and not any(low[49:])  # 50 periods of conclusive low
    # evidence gone: grip raises it again
    assert p.update(True, 0.5, math.inf, False, 1.0, 1.0)


def test_conclusive_high_stiffness_raises_without_grip():
    p = make(grip_time_s=10.0, stiffness_on_s=0.2)
    states = [p.update(True, 8.0, 0.5, False, 0.0, 0.0) for _ in range(12)]
    assert states.index(True) == 9


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.booleans(), st.floats(allow_nan=True, allow_infinity=True),
                          st.floats(allow_nan=True, allow_infinity=True), st.booleans(),
                          st.floats(allow_nan=True, allow_infinity=True), st.floats(0, 1)),
                min_size=1, max_size=200))
def test_hands_off_is_always_low_and_any_input_is_safe(stream):
    p = make()
    for hands, k, s, poor, tq, share in stream:
        out = p.update(hands, k, s, poor, tq, share)
        assert isinstance(out, bool)
        if not hands:
            assert out is False
        assert math.isfinite(p._lp)


def test_assessment_evidence_mode_versus_threshold_mode():
    est_low = StiffnessEstimate(k_Nm_rad=0.0, valid=False, poor_excitation=True, physical_high=False)
    for mode, expect in (("evidence", Ability.HIGH), ("threshold", Ability.MEDIUM)):
        a = DriverAssessment(AssessmentParams(attention_on_s=0.0, hands_on_s=0.0, physical_mode=mode), DT)
        for _ in range(60):  # 1.2 s of hands on with 1 N m, the estimate stuck at 0 (poor excitation)
            s = a.update(True, True, est_low.physical_high, est_low, 1.0, 0.3)
        assert s.ability == expect
