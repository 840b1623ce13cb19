"""Configuration of the live controller."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from takeover.control.lane_mpc import LaneMPCParams
from takeover.vehicle.params import VehicleParams

__all__ = ["ControllerConfig"]


class ControllerConfig(BaseModel):
    """Everything the controller needs; nothing about the simulator or driver model."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    control_period_s: float = Field(0.02, gt=0, le=0.1, description="control period [s] (50 Hz)")
    nominal_speed_m_s: float = Field(10.0, gt=1.0, le=40.0, description="speed the MPC is built for [m/s]")
    vehicle: VehicleParams = Field(default_factory=VehicleParams, description="model the controller assumes")
    lane_mpc: LaneMPCParams = Field(default_factory=LaneMPCParams)
