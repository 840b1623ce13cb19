"""Two-point steering: the perception-action delay, fixed or awareness dependent."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from takeover.driver.human import HumanDriver
from takeover.driver.params import DriverParams
from takeover.driver.steering import TwoPointSteering
from takeover.sim.simulator import simulate

from .conftest import RecordingDriver

DT = 0.02


def _first_response_step(delay_s: float, max_delay_s: float) -> int:
    """Periods until a step in the near-point angle first moves theta_d."""
    s = TwoPointSteering(0.0, 0.0, 1.0, delay_s=0.1, dt_s=DT, max_delay_s=max_delay_s)
    s.reset(0.0)
    for k in range(200):
        s.perceive(0.1 if k >= 10 else 0.0, 0.0)
        if s.step(1.0, delay_s) != 0.0:
            return k - 10
    return -1


@settings(max_examples=30, deadline=None)
@given(delay=st.floats(0.0, 0.6))
def test_varying_delay_shifts_the_response_by_whole_periods(delay):
    n = _first_response_step(delay, 0.6)
    assert n == int(round(delay / DT))


def test_delay_is_capped_at_its_maximum():
    assert _first_response_step(1.0, 0.3) == int(round(0.3 / DT))


def test_unaware_driver_oscillates_more_than_a_settled_one(task_a):
    """The over-correction, feel error and longer delay right after hands-on, decaying with awareness."""
    p = DriverParams(eyes_on_road_s=1.2, hands_on_s=2.5, overcorrection=5.0, feel_error=0.4, delay_unaware_s=0.3,
                     awareness_tau_s=2.0)
    rec = RecordingDriver(HumanDriver(p))
    tr = simulate(task_a, "baseline", driver=rec, seed=1, duration_s=task_a.tor_time_s + 16.0)
    t, sw = tr.columns["t_s"] - task_a.tor_time_s, np.degrees(tr.columns["sw_angle_rad"])
    early, late = sw[(t > 3.0) & (t < 8.0)], sw[(t > 12.0) & (t < 16.0)]
    assert np.std(early) > 3.0 * np.std(late)
    assert np.ptp(early) > 6.0  # several degrees of swing: the baseline's oscillations
    d = np.diff(early - early.mean())
    assert np.sum(np.sign(d[1:]) != np.sign(d[:-1])) >= 3  # more than one swing
