"""Closed-loop simulation at the controller's rate (50 Hz).

The simulator talks to the controller only through its live API
(:class:`~takeover.control.types.Measurement` in,
:class:`~takeover.control.types.Command` out) and to the driver only through
:mod:`takeover.sim.interfaces`.
"""

from __future__ import annotations

import numpy as np

from takeover.control.controller import TakeoverController
from takeover.control.types import Measurement
from takeover.road.scenario import Scenario
from takeover.sim.config import SimConfig
from takeover.sim.interfaces import Driver, DriverObservation, NoDriver
from takeover.sim.trace import Trace
from takeover.vehicle.plant import PlantState, VehiclePlant

__all__ = ["simulate"]


def simulate(scenario: Scenario, strategy: str = "automation", driver: Driver | None = None,
             seed: int = 0, config: SimConfig | None = None, duration_s: float | None = None,
             controller: TakeoverController | None = None) -> Trace:
    """Run one trial and return its :class:`Trace`.

    Deterministic: the same arguments and seed give an identical trace. The
    seed feeds one generator, split into independent streams for the sensors
    and the driver.
    """
    cfg = config or SimConfig()
    dt = cfg.controller.control_period_s
    ctrl = controller or TakeoverController(
        cfg.controller.model_copy(update={"nominal_speed_m_s": scenario.speed_m_s}), strategy)
    ctrl.reset()
    drv = driver or NoDriver()
    ss = np.random.SeedSequence(seed)
    rng_sensor, rng_driver = (np.random.default_rng(s) for s in ss.spawn(2))
    drv.reset(scenario, rng_driver)

    T = scenario.duration_s if duration_s is None else duration_s
    n = int(round(T / dt)) + 1
    tr = Trace(n, {"scenario": scenario.summary(), "strategy": ctrl.strategy, "seed": seed, "dt_s": dt})
    col = tr.columns
    path, road = scenario.path, scenario.road
    path.reset()
    road.reset()
    v = scenario.speed_m_s
    plant = VehiclePlant(cfg.vehicle, v, dt)
    plant.reset(PlantState())
    s_state = plant.state
    preview_t = ctrl.preview_times_s
    tor_t = scenario.tor_time_s
    noise_frac, noise_floor = cfg.sensors.torque_noise_frac, cfg.sensors.torque_noise_floor_Nm
    torque_h, t_hpt, engaged = 0.0, 0.0, True
    hands_on = attention = False
    same_road = road is path or bool(np.array_equal(path.offset, road.offset))
    noise = rng_sensor.standard_normal(n)  # same stream as one normal() per step, drawn at once

    for k in range(n):
        t = k * dt
        tor = t >= tor_t
        pr = path.project(s_state.x_m, s_state.Y_m, s_state.psi_rad)
        rd = pr if same_road else road.project(s_state.x_m, s_state.Y_m, s_state.psi_rad)
        kappa = path.curvature_at(pr.station_m + v * preview_t)
        t_meas = torque_h + (noise_floor + noise_frac * abs(torque_h)) * noise[k]
        meas = Measurement(
            t_s=t, tor_active=tor, torque_driver_Nm=t_meas,
            sw_angle_rad=s_state.sw_angle_rad, sw_rate_rad_s=s_state.sw_rate_rad_s,
            yaw_rate_rad_s=s_state.yaw_rate_rad_s, lateral_velocity_m_s=s_state.vy_m_s,
            speed_m_s=v, lateral_error_m=pr.lateral_error_m, heading_error_rad=pr.heading_error_rad,
            curvature_1_m=kappa, hands_on=hands_on, attention_high=attention,
        )
        cmd = ctrl.step(meas)
        target = scenario.target_lane_offset(t)
        # record the state at t together with the command issued at t
        col["t_s"][k] = t
        col["tor_active"][k] = tor
        col["x_m"][k], col["y_m"][k], col["psi_rad"][k] = s_state.x_m, s_state.Y_m, s_state.psi_rad
        col["lateral_error_m"][k], col["heading_error_rad"][k] = pr.lateral_error_m, pr.heading_error_rad
        col["sw_angle_rad"][k], col["sw_rate_rad_s"][k] = s_state.sw_angle_rad, s_state.sw_rate_rad_s
        col["yaw_rate_rad_s"][k], col["lateral_velocity_m_s"][k] = s_state.yaw_rate_rad_s, s_state.vy_m_s
        col["lateral_accel_m_s2"][k] = plant.lateral_accel_m_s2
        col["torque_driver_Nm"][k], col["torque_driver_meas_Nm"][k] = torque_h, t_meas
        col["torque_haptic_Nm"][k] = cmd.torque_haptic_Nm
        col["torque_automation_Nm"][k] = cmd.torque_automation_Nm
        col["torque_ref_Nm"][k] = cmd.torque_ref_Nm
        col["alpha"][k], col["alpha_ref"][k] = cmd.alpha, cmd.alpha_ref
        col["phase"][k], col["ability"][k] = cmd.phase, cmd.ability
        col["attention_high"][k], col["hands_on"][k] = attention, hands_on
        col["stiffness_est_Nm_rad"][k] = cmd.stiffness_est_Nm_rad
        col["takeover_complete"][k] = cmd.takeover_complete
        col["station_m"][k], col["curvature_1_m"][k] = pr.station_m, pr.curvature_1_m
        col["lane_offset_m"][k], col["target_lane_offset_m"][k] = rd.lateral_error_m, target
        col["fault"][k] = bool(cmd.status)
        if k == n - 1:
            break
        engaged = not cmd.takeover_complete
        t_hpt = cmd.torque_haptic_Nm
        act = drv.step(DriverObservation(
            t_s=t, dt_s=dt, tor_active=tor, tor_time_s=tor_t, x_m=s_state.x_m, y_m=s_state.Y_m,
            psi_rad=s_state.psi_rad, speed_m_s=v, lateral_velocity_m_s=s_state.vy_m_s,
            yaw_rate_rad_s=s_state.yaw_rate_rad_s, lateral_accel_m_s2=plant.lateral_accel_m_s2,
            sw_angle_rad=s_state.sw_angle_rad, sw_rate_rad_s=s_state.sw_rate_rad_s,
            torque_haptic_Nm=t_hpt, torque_driver_Nm=torque_h, lane_offset_m=rd.lateral_error_m,
            target_lane_offset_m=target, automation_engaged=engaged, path_station_m=pr.station_m,
        ))
        hands_on, attention = act.hands_on, act.attention_high
        torque_h = plant.step(cmd.torque_automation_Nm + t_hpt, act.hands)
    return tr
