"""Steering-wheel reversal rate on hand-made signals."""

import math

import numpy as np
from hypothesis import given, settings, strategies as st

from takeover.metrics.reversals import ReversalSettings, count_reversals, reversal_rate_per_min


def test_sine_gives_two_reversals_per_cycle():
    # 0.5 Hz sine of +-5 deg for 60 s: 30 cycles, 60 reversals, 60 per minute
    t = np.arange(0, 60.0 + 1e-9, 0.02)
    theta = np.radians(5.0) * np.sin(2 * np.pi * 0.5 * t + 0.3)
    rate = reversal_rate_per_min(t, theta)
    assert abs(rate - 60.0) <= 1.0


def test_sine_below_the_gap_gives_none():
    t = np.arange(0, 30.0, 0.02)
    theta = np.radians(0.9) * np.sin(2 * np.pi * 0.5 * t)   # 1.8 deg peak to peak < 2 deg
    assert reversal_rate_per_min(t, theta) == 0.0
    assert reversal_rate_per_min(t, theta, ReversalSettings(gap_deg=1.5)) > 50.0


def test_filter_removes_fast_jitter():
    t = np.arange(0, 30.0, 0.02)
    slow = np.radians(5.0) * np.sin(2 * np.pi * 0.25 * t)
    jitter = np.radians(1.5) * np.sin(2 * np.pi * 20.0 * t)     # 3 deg pp at 20 Hz
    with_filter = reversal_rate_per_min(t, slow + jitter)
    minutes = (t[-1] - t[0]) / 60.0
    assert abs(with_filter * minutes - 15) <= 1      # 7.5 cycles, within one reversal
    unfiltered = reversal_rate_per_min(t, slow + jitter, ReversalSettings(cutoff_Hz=24.0))
    assert unfiltered > 5 * with_filter


def test_count_hand_made_sequence():
    # up 3, down 1 (ignored), up 3 more, down 4: with a 2 deg gap -> 1 up (0->3),
    # 1 up (2->5), 1 down (5->1); the small dip 3->2 is not a reversal
    x = np.interp(np.linspace(0, 4, 401), [0, 1, 2, 3, 4], [0, 3, 2, 5, 1])
    assert count_reversals(x, 2.0) == 3


@settings(max_examples=40, deadline=None)
# values on a 1/8 deg grid: shifting by 7 deg is then exact, so ties at the gap stay ties
@given(st.lists(st.integers(-240, 240).map(lambda k: k / 8.0), min_size=3, max_size=200), st.floats(0.5, 10))
def test_larger_gap_never_counts_more(values, gap):
    x = np.array(values)
    assert count_reversals(x, gap * 2) <= count_reversals(x, gap)
    assert count_reversals(x + 7.0, gap) == count_reversals(x, gap)


def test_too_short_is_nan():
    assert math.isnan(reversal_rate_per_min(np.array([0.0]), np.array([0.0])))
