"""What the hands can feel of the phase-2 assistance (deviation H22): a step of the driver's torque is
answered by the haptic torque, so the wheel settles back; after the baseline's fade it keeps turning."""

import numpy as np
import pytest

from takeover.control.types import Phase
from takeover.driver.scripted import ScriptedDriver, ScriptedDriverParams
from takeover.road.library import load_scenario
from takeover.sim.simulator import simulate

DELTA = 0.1  # N m
AFTER_S = 0.3


def _stepped(strategy):
    sc = load_scenario("A")
    base = simulate(sc, strategy, driver=ScriptedDriver(), seed=0, duration_s=12.0).columns
    if strategy == "proposed":
        t_step = base["t_s"][np.argmax(base["phase"] == Phase.ASSISTANCE)] + AFTER_S
    else:
        released = np.flatnonzero((base["alpha_ref"] == 1.0) & (base["torque_automation_Nm"] == 0.0))
        t_step = base["t_s"][released[0]] + AFTER_S
    stepped = ScriptedDriver(ScriptedDriverParams(torque_step_Nm=DELTA, torque_step_at_s=t_step - sc.tor_time_s))
    run = simulate(sc, strategy, driver=stepped, seed=0, duration_s=12.0).columns
    return base, run, t_step


def _at(c, t_s, name):
    return c[name][np.searchsorted(c["t_s"], t_s - 1e-9)]


@pytest.fixture(scope="module")
def proposed():
    return _stepped("proposed")


def test_phase_2_answers_the_drivers_step_one_for_one(proposed):
    base, run, t_step = proposed
    for lag in (0.1, 0.2, 0.3, 0.4, 0.5):
        assert _at(run, t_step + lag, "alpha_ref") == _at(base, t_step + lag, "alpha_ref") == 0.9
        assert _at(run, t_step + lag, "phase") == Phase.ASSISTANCE
        d_hands = _at(run, t_step + lag, "torque_hands_Nm") - _at(base, t_step + lag, "torque_hands_Nm")
        d_haptic = _at(run, t_step + lag, "torque_haptic_Nm") - _at(base, t_step + lag, "torque_haptic_Nm")
        d_auto = _at(run, t_step + lag, "torque_automation_Nm") - _at(base, t_step + lag, "torque_automation_Nm")
        assert d_hands > 0.5 * DELTA  # the hands do push harder
        assert d_hands + d_haptic == pytest.approx(0.0, abs=0.005)  # the wheel carries alpha_ref T_ref still
        assert d_auto == pytest.approx(0.0, abs=0.002)  # moves only with T_ref, which the car barely changes


def test_the_wheel_settles_back_under_the_assistance_and_keeps_turning_after_the_fade(proposed):
    base, run, t_step = proposed
    sw = [np.degrees(_at(run, t_step + lag, "sw_angle_rad") - _at(base, t_step + lag, "sw_angle_rad"))
          for lag in (0.2, 0.4)]
    assert 0.0 < sw[0] < 0.3 and abs(sw[1]) < 0.05
    base_b, run_b, t_b = _stepped("baseline")
    moved = np.degrees(_at(run_b, t_b + 0.3, "sw_angle_rad") - _at(base_b, t_b + 0.3, "sw_angle_rad"))
    assert moved > 3 * sw[0]


def test_the_scripted_probe_adds_its_step_to_the_active_torque_from_its_time_on():
    sc = load_scenario("A")
    plain = simulate(sc, "baseline", driver=ScriptedDriver(), seed=0, duration_s=12.0).columns
    at = 3.0
    probe = ScriptedDriver(ScriptedDriverParams(torque_step_Nm=DELTA, torque_step_at_s=at))
    stepped = simulate(sc, "baseline", driver=probe, seed=0, duration_s=12.0).columns
    before = plain["t_s"] < sc.tor_time_s + at - 1e-9
    for name in ("torque_hands_Nm", "sw_angle_rad", "alpha"):
        np.testing.assert_array_equal(stepped[name][before], plain[name][before])
    k = np.searchsorted(plain["t_s"], sc.tor_time_s + at - 1e-9)
    # the hands' torque jumps by the step less what the arm's impedance takes back within the period
    assert 0.5 * DELTA < stepped["torque_hands_Nm"][k + 1] - plain["torque_hands_Nm"][k + 1] <= DELTA + 1e-9
