"""alpha_ref (Supplementary eq. 3), alpha (eq. 2) made safe, and the completion detector."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from takeover.control.authority import CompletionDetector, alpha_ref_table, driver_share
from takeover.control.types import Ability


@pytest.mark.parametrize("alpha", np.round(np.linspace(0.0, 1.0, 101), 10))
def test_alpha_ref_table_exhaustive(alpha):
    assert alpha_ref_table(Ability.LOW, alpha) == 0.3
    assert alpha_ref_table(Ability.MEDIUM, alpha) == 0.6
    assert alpha_ref_table(Ability.HIGH, alpha) == (1.0 if alpha >= 0.9 else 0.9)
    assert alpha_ref_table(Ability.UNKNOWN, alpha) == 0.0


def test_alpha_ref_high_edges():
    assert alpha_ref_table(Ability.HIGH, 0.9) == 1.0
    assert alpha_ref_table(Ability.HIGH, np.nextafter(0.9, 0)) == 0.9
    assert alpha_ref_table(Ability.HIGH, 1.0) == 1.0


def test_eq2_share_is_the_torque_ratio():
    share, fb = driver_share(1.5, 3.0, 0.5, True, 0.0, 0.035)
    assert share == 0.5 and not fb
    assert min(0.3, share) == 0.3  # alpha = min(alpha_ref, T_H / T_ref)


def test_share_sign_change_and_excess():
    assert driver_share(-1.0, 3.0, 0.5, True, 0.0, 0.035) == (0.0, False)
    assert driver_share(1.0, -3.0, 0.5, True, 0.0, 0.035) == (0.0, False)
    assert driver_share(-6.0, -3.0, 0.5, True, 0.0, 0.035) == (1.0, False)


def test_small_t_ref_uses_angle_band_fallback():
    assert driver_share(5.0, 1e-9, 0.5, True, 0.01, 0.035) == (1.0, True)
    assert driver_share(5.0, 0.0, 0.5, True, 0.05, 0.035) == (0.0, True)
    assert driver_share(0.0, 0.2, 0.5, False, 0.0, 0.035) == (0.0, True)


@settings(max_examples=2000, deadline=None)
@given(st.floats(allow_nan=True, allow_infinity=True), st.floats(allow_nan=True, allow_infinity=True),
       st.booleans(), st.floats(-1, 1))
def test_share_is_always_in_unit_interval(th, tref, hands, err):
    share, _ = driver_share(th, tref, 0.5, hands, err, 0.035)
    assert math.isfinite(share) and 0.0 <= share <= 1.0


def test_completion_at_the_edges_of_1p5_s():
    dt = 0.02
    d = CompletionDetector(0.9, 1.5, dt)
    # 76 in-band samples span exactly 1.5 s (t0 .. t0 + 75 dt)
    res = [d.update(0.95) for _ in range(76)]
    assert not any(res[:75]) and res[75]
    d.reset()
    res = [d.update(0.95) for _ in range(75)] + [d.update(0.89)] + [d.update(0.95) for _ in range(75)]
    assert not any(res)


def test_completion_band_bounds_inclusive():
    d = CompletionDetector(0.9, 0.04, 0.02)
    assert [d.update(a) for a in (0.9, 1.0, 0.9)] == [False, False, True]
    d.reset()
    assert [d.update(a) for a in (0.9, 1.0 + 1e-12, 0.9)] == [False, False, False]
