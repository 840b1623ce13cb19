"""The arm's answer to the torque it feels: the voluntary haptic correction and the stretch reflex."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from takeover.driver.core import DriverCore, awareness
from takeover.driver.haptic import HAPTIC_CORRECTION_MAX_NM, HapticCorrection, StretchReflex
from takeover.driver.human import HumanDriver
from takeover.driver.params import DriverParams
from takeover.sim.interfaces import DriverObservation

DT = 0.02


def _obs(t, haptic, angle=lambda t: 0.05 * np.sin(t)):
    return DriverObservation(t_s=t, dt_s=DT, tor_active=t >= 1.0, tor_time_s=1.0, x_global_m=10.0 * t, y_global_m=0.0,
                             psi_rad=0.0, speed_m_s=10.0, lateral_velocity_m_s=0.0, yaw_rate_rad_s=0.0,
                             lateral_accel_m_s2=0.0, sw_angle_rad=angle(t), sw_rate_rad_s=0.05 * np.cos(t),
                             torque_haptic_Nm=haptic, torque_driver_Nm=0.0, lane_offset_m=0.0,
                             target_lane_offset_m=0.0, automation_engaged=True)


def _actions(params, haptic, scenario, **kw):
    d = HumanDriver(params)
    d.reset(scenario, np.random.default_rng(4))
    return [d.step(_obs(k * DT, haptic(k * DT), **kw)) for k in range(500)]


def test_a_driver_without_the_haptic_channel_ignores_the_haptic_torque(task_a):
    p = DriverParams(haptic_gain_1_s=0.0, eyes_on_road_s=0.5, hands_on_s=1.0)
    quiet = _actions(p, lambda t: 0.0, task_a)
    pushed = _actions(p, lambda t: 3.0 * np.sin(2 * t), task_a)
    assert any(a.hands_on for a in quiet)
    assert quiet == pushed


def test_a_steady_push_is_taken_over_at_the_correction_rate(task_a):
    """Felt 1 N m for long enough, the driver's own torque grows by k_h per second of grip, in the push's
    direction, until the correction saturates."""
    p = DriverParams(haptic_gain_1_s=2.0, haptic_delay_s=0.1, eyes_on_road_s=0.5, hands_on_s=1.0, haptic_felt="motor")
    quiet = _actions(p, lambda t: 0.0, task_a)
    pushed = _actions(p, lambda t: 1.0, task_a)
    d = np.array([b.hands.torque_active_Nm - a.hands.torque_active_Nm for a, b in zip(quiet, pushed)])
    assert np.all(d >= -1e-12) and d[-1] == pytest.approx(HAPTIC_CORRECTION_MAX_NM)  # 9 s of grip: saturated
    k0 = next(k for k, a in enumerate(pushed) if a.hands_on)  # the grab
    assert np.all(d[k0:k0 + 5] == 0.0)  # nothing is felt before one haptic reaction time (0.1 s = 5 periods)


FEEL = 4.0  # N m/rad, the internal model's centring stiffness in these tests


def _corrections(p, inputs):
    """The voluntary correction's state over ``inputs`` of ``(wheel angle, T_hpt, own T_H)`` per period."""
    c = DriverCore(p, p.eyes_on_road_s, p.hands_on_s, FEEL, DT, 10.0)
    out = []
    for k, (sw, hpt, t_h) in enumerate(inputs):
        c.step(k * DT, 0.0, DT, 0.0, 0.0, sw, hpt, t_h, 0.0)
        out.append(c.haptic.state_Nm)
    return np.array(out)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), feel_error=st.floats(-0.5, 0.5), tau=st.floats(0.3, 4.0))
def test_the_effort_form_feels_the_internal_models_torque_less_the_hands_own(seed, feel_error, tau):
    """H23: the help the hands infer is ``K_hat theta - T_H``, ``K_hat`` the internal model's stiffness
    (mis-scaled by ``feel_error`` until awareness has recovered); the motor's torque itself is not felt."""
    rng = np.random.default_rng(seed)
    n = 200
    sw, hpt, t_h = rng.normal(0.2, 0.05, n), rng.normal(0.0, 1.0, n), rng.normal(0.7, 0.3, n)
    kw = dict(eyes_on_road_s=0.5, hands_on_s=1.0, feel_error=feel_error, awareness_tau_s=tau,
              haptic_gain_1_s=2.0, haptic_delay_s=0.1, remnant_Nm=0.0, remnant_unaware_Nm=0.0, signal_noise_cv=0.0)
    effort = DriverParams(haptic_felt="effort", **kw)
    motor = DriverParams(haptic_felt="motor", **kw)
    got = _corrections(effort, zip(sw, hpt, t_h))
    assert np.array_equal(got, _corrections(effort, zip(sw, -hpt, t_h)))  # the motor's torque is not felt
    th = np.arange(n) * DT - 1.0  # since hands-on
    u = np.array([1.0 - awareness(x, tau, effort.awareness_stages) if x >= 0 else 1.0 for x in th])
    inferred = FEEL * (1.0 + feel_error * u) * sw - t_h
    # the same integral as the motor form fed that inferred help as if it were the motor's torque
    np.testing.assert_allclose(got, _corrections(motor, zip(sw, inferred, t_h)), rtol=1e-12, atol=1e-12)
    assert np.any(got != 0.0)


def test_haptic_correction_integrates_the_delayed_felt_torque_exactly():
    h = HapticCorrection(gain_1_s=4.0, delay_s=0.06, dt_s=DT)  # 3 periods
    felt = [0.5, -1.0, 2.0, 0.25, 0.0, 1.5, -0.75]
    out = [h.step(v, grip=0.5, dt_s=DT) for v in felt]
    want, f = [], 0.0
    for k in range(len(felt)):
        f += DT * 4.0 * 0.5 * (felt[k - 3] if k >= 3 else 0.0)
        want.append(f)
    assert out == pytest.approx(want, abs=1e-15)


@settings(max_examples=200, deadline=None)
@given(pushes=st.lists(st.floats(-50.0, 50.0), min_size=1, max_size=400),
       gain=st.floats(0.0, 30.0), grip=st.floats(0.0, 1.0))
def test_haptic_correction_stays_within_its_bound(pushes, gain, grip):
    h = HapticCorrection(gain, 0.12, DT)
    for v in pushes:
        assert abs(h.step(v, grip, DT)) <= HAPTIC_CORRECTION_MAX_NM


def test_stretch_reflex_resists_the_stretch_one_loop_delay_later():
    r = StretchReflex(gain=0.25, delay_s=0.04, dt_s=DT)  # 2 periods
    stretch = [0.1, -0.2, 0.05, 0.0]
    out = [r.step(s, stiffness_Nm_rad=8.0) for s in stretch]
    assert out[:2] == [0.0, 0.0]
    assert out[2:] == pytest.approx([-0.25 * 8.0 * 0.1, -0.25 * 8.0 * -0.2])


def test_the_reflex_pulls_the_wheel_back_towards_the_aim(task_a):
    """A wheel displaced from the aim gives a reflex torque against the displacement."""
    p0 = DriverParams(reflex_gain=0.0, haptic_gain_1_s=0.0, eyes_on_road_s=0.5, hands_on_s=1.0, remnant_Nm=0.0,
                      remnant_unaware_Nm=0.0, signal_noise_cv=0.0)
    p1 = p0.model_copy(update={"reflex_gain": 0.5})
    angle = lambda t: 0.0 if t < 3.0 else 0.2  # noqa: E731  the wheel is pushed 0.2 rad left at 3 s
    a0 = _actions(p0, lambda t: 0.0, task_a, angle=angle)
    a1 = _actions(p1, lambda t: 0.0, task_a, angle=angle)
    k = int(3.2 / DT)
    d = a1[k].hands.torque_active_Nm - a0[k].hands.torque_active_Nm
    stretch = 0.2 - a1[k].hands.angle_eq_rad
    assert stretch > 0 and d < 0


def _held_wheel(felt, theta_rad=0.25, alpha_ref=0.9, periods=1500, **kw):
    """The hands' torque on a wheel that phase 2 holds still (H22) at ``theta_rad``, with
    ``T_hpt = alpha_ref T_ref - T_H`` and ``T_ref`` the torque that holds it, ``FEEL theta``."""
    p = DriverParams(haptic_felt=felt, eyes_on_road_s=0.5, hands_on_s=1.0, haptic_gain_1_s=2.0, remnant_Nm=0.0,
                     remnant_unaware_Nm=0.0, signal_noise_cv=0.0, overcorrection=1.0, **kw)
    c = DriverCore(p, p.eyes_on_road_s, p.hands_on_s, FEEL, DT, 10.0)
    t_ref, t_h = FEEL * theta_rad, 0.0
    out = []
    for k in range(periods):
        # no visual error: the aim stays where the hands grabbed the wheel (times the aim's scale error)
        if c.step(k * DT, 0.0, DT, 0.0, 0.0, theta_rad, alpha_ref * t_ref - t_h, t_h, 0.0) == 2:
            t_h = c.torque_active + c.hand_stiffness * (c.angle_eq - theta_rad)  # at rest: no damping torque
        out.append(t_h / t_ref)
    return np.array(out)


def test_on_a_held_wheel_the_effort_form_settles_on_T_ref_and_the_motor_form_on_the_band_edge():
    """An exact internal model of the feel, the aim under-scaled by 40 % at first: the effort form infers
    the help until the hands supply what holds the wheel, T_ref; the motor form, even once the aim is
    right, until the motor's torque vanishes, at alpha_ref T_ref, alpha's band's lower edge (H21, H23)."""
    kw = dict(steer_scale_error=-0.4, awareness_tau_s=2.0)  # the aim's error is gone by the end (29 s)
    effort, motor = _held_wheel("effort", **kw), _held_wheel("motor", **kw)
    assert effort[60] < 0.75 and motor[60] < 0.75  # both start short: the hands have just grabbed the wheel
    assert effort[-1] == pytest.approx(1.0, abs=1e-3)
    assert motor[-1] == pytest.approx(0.9, abs=1e-3)


def test_on_a_held_wheel_the_effort_form_keeps_the_internal_models_deficit():
    """The other side of the effort form: a mis-scaled internal model of the feel is what the hands go by,
    so the hands settle on its torque, ``(1 + feel_error u) T_ref``, while awareness recovers (H23)."""
    tau, fe = 30.0, -0.3
    share = _held_wheel("effort", feel_error=fe, awareness_tau_s=tau, awareness_stages=1)
    th = np.arange(share.size) * DT - 1.0
    u = np.exp(-th[-1] / tau)  # one stage: 1 - awareness
    assert share[-1] == pytest.approx(1.0 + fe * u, abs=0.01)
    assert share[-1] < 0.9 < _held_wheel("motor", feel_error=fe, awareness_tau_s=tau, awareness_stages=1)[-1] + 0.01
