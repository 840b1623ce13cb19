"""The live takeover controller: measurement in, command out, at 50 Hz.

Imports nothing from the simulator, the scenarios or the driver model.
"""

from __future__ import annotations

import numpy as np

from takeover.control.config import ControllerConfig
from takeover.control.lane_mpc import LaneKeepingMPC
from takeover.control.types import Command, Measurement, Phase

__all__ = ["TakeoverController", "STRATEGIES"]

STRATEGIES = ("automation",)


class TakeoverController:
    """Lane keeping plus a takeover strategy.

    Parameters
    ----------
    config : ControllerConfig
    strategy : name of the takeover strategy (see :data:`STRATEGIES`).
    """

    def __init__(self, config: ControllerConfig | None = None, strategy: str = "automation"):
        self.config = config or ControllerConfig()
        if strategy not in STRATEGIES:
            raise ValueError(f"strategy must be one of {', '.join(STRATEGIES)}; got {strategy!r}")
        self.strategy = strategy
        self.lane_mpc = LaneKeepingMPC(self.config.lane_mpc, self.config.vehicle, self.config.nominal_speed_m_s)
        self._xi = np.zeros(6)
        self.reset()

    @property
    def preview_times_s(self) -> np.ndarray:
        """Look-ahead times at which ``Measurement.curvature_1_m`` is sampled [s]."""
        return self.lane_mpc.preview_times_s

    def reset(self) -> None:
        """Return to the initial state (automation engaged)."""
        self.lane_mpc.reset()

    def step(self, m: Measurement) -> Command:
        """One control period."""
        xi = self._xi
        xi[0], xi[1], xi[2] = m.lateral_error_m, m.lateral_velocity_m_s, m.heading_error_rad
        xi[3], xi[4], xi[5] = m.yaw_rate_rad_s, m.sw_angle_rad, m.sw_rate_rad_s
        res = self.lane_mpc.make_step(xi, m.curvature_1_m)
        status = frozenset({"lane_mpc_fallback"}) if res.fallback else frozenset()
        return Command(t_s=m.t_s, torque_haptic_Nm=0.0, torque_automation_Nm=res.torque_Nm,
                       torque_ref_Nm=res.torque_Nm, phase=Phase.NONE, status=status)
