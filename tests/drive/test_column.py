"""The rendered column: the passivity bound of the sampled coupling, and a drive through it."""

import json
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from takeover.cli import main
from takeover.drive.device import SimulatedDevice
from takeover.drive.dynamics import WheelDynamics
from takeover.drive.limits import TorqueLimits
from takeover.drive.stability import column_designs, max_passive_stiffness, required_damping
from takeover.drive.wheel import WheelReading
from takeover.road.library import load_scenario
from takeover.sim.trace import Trace

from .conftest import column_rig


@settings(max_examples=100, deadline=None)
@given(st.floats(0, 500), st.floats(0, 2), st.floats(0.0005, 0.02))
def test_required_damping_is_colgate_schenkel(K, B, T):
    """b > K T / 2 + |B| (Colgate & Schenkel 1997) for the undelayed spring-damper."""
    assert required_damping(K, B, T) == pytest.approx(K * T / 2 + B, rel=1e-6, abs=1e-12)


@pytest.mark.parametrize("d", [0, 1, 2, 3, 5])
def test_a_delay_of_d_samples_divides_the_bound_by_1_plus_2d(d):
    """The low-frequency limit of the criterion: b > K T (1 + 2 d) / 2 (to the frequency grid)."""
    assert max_passive_stiffness(0.05, 0.002, d) == pytest.approx(2 * 0.05 / (0.002 * (1 + 2 * d)), rel=1e-4)


def _free_rim(K, d, seconds=5.0):
    """A frictionless rim, hands off, with a host-rendered spring about 0; returns |angle| over the last second."""
    dev = SimulatedDevice(WheelDynamics(friction_Nm=0.0), latency_samples=d, counts_per_rev=10**9, max_torque_Nm=1e3)
    dev.angle_rad = dev._last_angle = 0.1
    amp = []
    for _ in range(int(seconds / dev.sample_s)):
        dev.tick()
        dev.command(-K * dev.read().angle_rad)
        amp.append(abs(dev.angle_rad))
    return max(amp[-500:])


@pytest.mark.parametrize("d", [0, 1, 2])
def test_hands_off_the_bound_is_where_the_sampled_rim_turns_unstable(d):
    km = max_passive_stiffness(WheelDynamics().damping_Nms_rad, 0.002, d)
    assert _free_rim(0.9 * km, d) < 0.1 < _free_rim(1.1 * km, d)   # measured 0.07 / 0.12-0.13 from 0.1
    assert _free_rim(2.0 * km, d) > 1.0


def _free_rim_device_spring(K, seconds=5.0):
    """The same rim with the device's own spring about 0 (sampled by the device, no transport delay)."""
    dev = SimulatedDevice(WheelDynamics(friction_Nm=0.0), latency_samples=1, counts_per_rev=10**9, max_torque_Nm=1e3)
    dev.angle_rad = dev._last_angle = 0.1
    dev.set_spring(0.0, K, 1e3)
    amp = []
    for _ in range(int(seconds / dev.sample_s)):
        dev.tick()
        amp.append(abs(dev.angle_rad))
    return max(amp[-500:])


def test_the_device_spring_turns_unstable_at_its_own_bound_without_delay():
    km = max_passive_stiffness(WheelDynamics().damping_Nms_rad, 0.002, 0)
    assert km == pytest.approx(50.0, rel=1e-4)
    near = _free_rim_device_spring(0.9 * km)
    assert near < 0.1 < _free_rim_device_spring(1.1 * km)
    # at the host design's bound (one sample of delay: a third of it) the device spring is well damped
    assert _free_rim_device_spring(max_passive_stiffness(0.05, 0.002, 1)) < 0.5 * near


def test_simulated_ff_drive_with_the_device_spring(tmp_path, capsys):
    cfg = tmp_path / "spring.toml"
    cfg.write_text('[column]\ndesign = "device_spring"\nspring_full_scale_Nm_rad = 60.0\n')
    out = tmp_path / "ff"
    assert main(["drive", "--wheel", "simulated-ff", "--participant", "3", "--task", "A", "--strategy", "proposed",
                 "--pace", "fast", "--view", "none", "--drive-config", str(cfg), "--out", str(out)]) == 0
    capsys.readouterr()
    m = json.loads((out / "metrics.json").read_text())
    d = json.loads((out / "drive.json").read_text())
    assert m["completed"] and not m["lane_departure"] and m["max_abs_lateral_error_m"] < 0.5
    assert d["column"]["design"].startswith("device spring")
    assert d["column"]["stiffness_Nm_rad"] == pytest.approx(0.5 * 0.05 / 0.002 * 2, rel=0.05)   # half its bound
    tr = Trace.from_parquet(out / "trace.parquet")
    t, tor = tr["t_s"], load_scenario("A").tor_time_s
    assert not tr["hands_on"][t < tor + 0.5].any()           # the observer, given the spring's model, is quiet
    assert tr["hands_on"][t < tor + 3].any()


def test_column_designs_against_the_torsion_bar():
    dyn = WheelDynamics()
    r = column_designs(dyn, 0.002, 1, 0.002, 0, 16, 2 * np.pi / 26214, 143.24)
    assert r["host_max_Nm_rad"] == pytest.approx(50 / 3, rel=1e-6)
    assert r["device_max_Nm_rad"] == pytest.approx(50, rel=1e-6)
    assert r["host_max_Nm_rad"] < r["device_max_Nm_rad"] < r["torsion_bar_Nm_rad"] / 2   # both far below 143
    assert r["quantisation_max_Nm_rad"] > 10 * r["device_max_Nm_rad"]


def test_simulated_ff_drive_renders_the_column_and_detects_the_hands(tmp_path, capsys):
    out = tmp_path / "ff"
    assert main(["drive", "--wheel", "simulated-ff", "--participant", "3", "--task", "A", "--strategy", "proposed",
                 "--pace", "fast", "--view", "none", "--out", str(out)]) == 0
    capsys.readouterr()
    m = json.loads((out / "metrics.json").read_text())
    d = json.loads((out / "drive.json").read_text())
    assert m["completed"] and not m["lane_departure"] and m["max_abs_lateral_error_m"] < 0.5
    assert d["column"]["stiffness_Nm_rad"] == pytest.approx(0.5 * 0.05 / 0.002 * 2 / 3, rel=0.05)  # half the bound
    assert d["limiter"]["bound_Nm"] == 2.2
    tr = Trace.from_parquet(out / "trace.parquet")
    t = tr["t_s"]
    tor = t[np.argmax(tr["tor_active"])]
    tor_s = load_scenario("A").tor_time_s                  # 6.6 s, on a 50 Hz sample
    assert tor_s - 1e-9 <= tor < tor_s + (t[1] - t[0])
    assert not tr["hands_on"][t < tor + 0.5].any()         # hands off until after the TOR: the observer is quiet
    on = t[np.argmax(tr["hands_on"])]
    assert on < tor + 3            # measured: 7.96 s (TOR 6.6 s; the synthetic driver grips at 7.86 s)
    assert tr["hands_on"][t > on].mean() > 0.95
    assert np.all(np.isfinite(tr["torque_driver_Nm"]))


class _StillWheel:
    name, max_torque_Nm = "still", 2.0

    def __init__(self):
        self.log = []
        self.t0 = time.perf_counter()

    def read(self):
        return WheelReading(time.perf_counter() - self.t0, 0.05, 0.0)

    def command(self, torque_Nm):
        self.log.append(torque_Nm)


def test_column_thread_renders_the_spring_and_stops_at_zero():
    w = _StillWheel()
    col = column_rig(w, TorqueLimits(slew_Nm_s=1000), stiffness_Nm_rad=8.0, device_max_Nm=2.0)
    col.start()
    time.sleep(0.2)
    col.stop()
    assert col.ticks > 5 and col.error is None
    assert min(w.log[:-1]) == pytest.approx(-8.0 * 0.05)        # the rim 0.05 rad off the car's wheel at 0
    assert w.log[-1] == 0.0
