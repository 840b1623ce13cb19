"""Hand-torque observer, hands-on rule and wheel identification on the simulated consumer wheel."""

import math

import numpy as np
import pytest

from takeover.app.simulate import resolve_trial
from takeover.drive.device import SimulatedDevice
from takeover.drive.dynamics import WheelDynamics
from takeover.drive.identify import fit_dynamics, identify_wheel
from takeover.drive.observer import HandsOnDetector, HandTorqueObserver, ObserverParams
from takeover.errors import TakeoverError
from takeover.road.library import load_scenario
from takeover.sim.simulator import simulate


@pytest.fixture(scope="module")
def participant_hands():
    """Participant 3's hand torque on the rim in Task A (proposed), as a function of time."""
    ts = resolve_trial("A", "proposed", participant=3)
    tr = simulate(ts.scenario, ts.strategy, driver=ts.driver, seed=ts.seed, config=ts.config)
    t, th = tr["t_s"].copy(), tr["torque_hands_Nm"].copy()
    return lambda tt, a=0.0, w=0.0: float(np.interp(tt, t, th))


def _run(dev, obs, seconds, detector=None):
    """A rendered spring-damper plus a 0.5 Hz torque on the motor; returns time, estimate, truth, hands-on."""
    out = []
    for _ in range(int(round(seconds / dev.sample_s))):
        dev.tick()
        r = dev.read()
        cmd = -1.0 * r.angle_rad - 0.1 * r.rate_rad_s + 0.3 * math.sin(2 * math.pi * 0.5 * r.t_s)
        cmd = max(-dev.max_torque_Nm, min(dev.max_torque_Nm, cmd))  # what the motor gives, as the column passes it
        dev.command(cmd)
        est = obs.update(r.angle_rad, cmd)
        on = detector.update(est) if detector else False
        out.append((r.t_s, est, dev.hands(r.t_s, 0, 0) if dev.hands else 0.0, on))
    return [np.array(x) for x in zip(*out)]


def test_observer_tracks_a_simulated_participants_hand_torque(participant_hands):
    dev = SimulatedDevice(hands=participant_hands)
    obs = HandTorqueObserver(dev.dyn, dev.sample_s, ObserverParams(cutoff_hz=10, latency_samples=dev.latency))
    t, est, true, _ = _run(dev, obs, 30.0)
    tor = load_scenario("A").tor_time_s
    m = (t > tor) & (t < tor + 15)     # from the TOR (6.6 s) on, the grab included; |T_H| RMS about 1.2 N m
    rms_true = np.sqrt(np.mean(true[m] ** 2))
    assert rms_true > 0.5
    err = np.sqrt(np.mean((est[m] - true[m]) ** 2)) / rms_true
    assert err < 0.10, err                            # measured: 5.7 %
    lags = np.arange(40)
    mse = [np.mean((est[m][L:] - true[m][:m.sum() - L]) ** 2) for L in lags]
    lag_s = lags[int(np.argmin(mse))] * dev.sample_s
    assert 0.015 <= lag_s <= 0.035                    # measured: 30 ms; nominal 2 / (2 pi 10 Hz) = 32 ms


def test_observer_is_quiet_hands_off_under_motor_torque():
    dev = SimulatedDevice()
    obs = HandTorqueObserver(dev.dyn, dev.sample_s, ObserverParams(latency_samples=dev.latency))
    t, est, _, _ = _run(dev, obs, 10.0)
    assert np.max(np.abs(est[t > 0.5])) < ObserverParams().hands_threshold_Nm


def test_hands_on_after_the_debounce_and_off_after_release(participant_hands):
    def hands(t, a, w):
        return participant_hands(t) if 10.0 <= t < 20.0 else 0.0
    dev = SimulatedDevice(hands=hands)
    p = ObserverParams(latency_samples=dev.latency)
    det = HandsOnDetector(p, dev.sample_s)
    t, est, true, on = _run(dev, HandTorqueObserver(dev.dyn, dev.sample_s, p), 24.0, det)
    assert not on[t < 10].any()
    first_big = t[(t >= 10) & (np.abs(true) > p.hands_threshold_Nm)][0]
    t_on = t[on][0]
    assert first_big <= t_on <= first_big + p.hands_on_s + 0.1   # debounce plus the observer's lag
    assert not on[t > 20 + p.hands_off_s + 0.1].any()


def test_detector_holds_through_short_dips_and_ignores_nan():
    p = ObserverParams(hands_threshold_Nm=0.2, hands_on_s=0.1, hands_off_s=0.5)
    det = HandsOnDetector(p, 0.01)
    seq = [0.5] * 9 + [0.5] + [0.0] * 49 + [math.nan] * 2
    got = [det.update(x) for x in seq]
    assert not any(got[:9]) and got[9] and all(got[9:59]) and not got[-1]


@pytest.mark.parametrize("dyn", [WheelDynamics(), WheelDynamics(inertia_kgm2=0.1, damping_Nms_rad=0.2, friction_Nm=0.15),
                                 WheelDynamics(inertia_kgm2=0.02, damping_Nms_rad=0.01, friction_Nm=0.03)])
@pytest.mark.parametrize("latency", [0, 2])
def test_identification_recovers_j_and_b_within_10_percent(dyn, latency):
    dev = SimulatedDevice(dyn, latency_samples=latency, max_torque_Nm=5.0)
    res = identify_wheel(dev, dev.tick, dev.sample_s, latency_samples=latency)
    got = res.dynamics
    assert got.inertia_kgm2 == pytest.approx(dyn.inertia_kgm2, rel=0.10)
    assert got.damping_Nms_rad == pytest.approx(dyn.damping_Nms_rad, rel=0.10)
    assert got.friction_Nm == pytest.approx(dyn.friction_Nm, rel=0.25)
    assert dev.applied_Nm == 0.0 or dev._queue[-1] == 0.0   # left at zero torque


def test_identification_refuses_a_wheel_that_does_not_move():
    with pytest.raises(TakeoverError, match="hardly moved"):
        fit_dynamics(np.zeros(500), np.full(500, 0.5), 0.002)


def test_identify_wheel_cli_writes_and_stores(tmp_path, capsys, monkeypatch):
    import json

    from takeover.cli import main
    from takeover.drive.identify import load_dynamics

    monkeypatch.setenv("TAKEOVER_WHEEL_DIR", str(tmp_path / "store"))
    assert main(["drive", "--identify-wheel", "--wheel", "simulated", "--out", str(tmp_path / "id")]) == 0
    assert "simulated-device: J = " in capsys.readouterr().out
    got = json.loads((tmp_path / "id" / "wheel.json").read_text())
    true = WheelDynamics()
    assert got["inertia_kgm2"] == pytest.approx(true.inertia_kgm2, rel=0.1)
    assert got["damping_Nms_rad"] == pytest.approx(true.damping_Nms_rad, rel=0.1)
    assert load_dynamics("simulated-device").inertia_kgm2 == pytest.approx(got["inertia_kgm2"])
    assert load_dynamics("never-seen") is None


def test_drive_without_task_is_an_error(tmp_path, capsys):
    from takeover.cli import main

    assert main(["drive", "--out", str(tmp_path / "o")]) == 2
    assert capsys.readouterr().err.startswith("error: task: required")
