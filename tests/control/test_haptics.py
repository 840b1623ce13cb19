"""Phase switch with hysteresis, eq. 7, eq. 3 and the limiters."""

from hypothesis import given, settings
from hypothesis import strategies as st

from takeover.control.haptics import HapticsParams, PhaseSwitch, assistance_torque, clip, slew, torque_split
from takeover.control.types import Phase


def test_phase_switch_at_alpha2_with_hysteresis():
    ps = PhaseSwitch(HapticsParams(alpha2=0.6, hysteresis=0.1, exit_hold_s=0.04), 0.02)
    assert ps.update(0.59) == Phase.GUIDANCE
    assert ps.update(0.60) == Phase.ASSISTANCE          # alpha >= alpha_2
    assert ps.update(0.55) == Phase.ASSISTANCE          # inside the hysteresis band
    assert ps.update(0.49) == Phase.ASSISTANCE          # below, first period
    assert ps.update(0.52) == Phase.ASSISTANCE          # back in the band: counter restarts
    assert ps.update(0.49) == Phase.ASSISTANCE
    assert ps.update(0.49) == Phase.GUIDANCE            # below for exit_hold_s


def test_no_chatter_on_noisy_alpha_at_the_boundary():
    import numpy as np

    ps = PhaseSwitch(HapticsParams(), 0.02)
    rng = np.random.default_rng(0)
    phases = [ps.update(0.6 + 0.02 * rng.standard_normal()) for _ in range(500)]
    switches = sum(a != b for a, b in zip(phases, phases[1:]))
    assert switches <= 1 and phases[-1] == Phase.ASSISTANCE


def test_eq7_assistance():
    assert assistance_torque(0.9, 3.0, 2.0) == 0.9 * 3.0 - 2.0


@settings(max_examples=1000, deadline=None)
@given(st.floats(-10, 10), st.floats(-10, 10), st.floats(-10, 10))
def test_torque_split_identity(tref, th, thpt):
    ta = torque_split(tref, th, thpt)
    assert abs((th + ta + thpt) - tref) <= 1e-12 * (1 + abs(tref) + abs(th) + abs(thpt))


def test_limiters():
    assert clip(12.0, 10.0) == 10.0 and clip(-12.0, 10.0) == -10.0 and clip(3.0, 10.0) == 3.0
    assert slew(0.0, 1.0, 0.2) == 0.2 and slew(0.0, -1.0, 0.2) == -0.2 and slew(0.0, 0.1, 0.2) == 0.1
