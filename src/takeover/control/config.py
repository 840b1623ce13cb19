"""Configuration of the live controller (TOML section ``[controller]`` of a sim config)."""

from __future__ import annotations

import math

from pydantic import BaseModel, ConfigDict, Field, model_validator

from takeover.control.assessment import AssessmentParams
from takeover.control.authority import AuthorityParams
from takeover.control.guidance_mpc import GuidanceMPCParams
from takeover.control.haptics import HapticsParams
from takeover.control.lane_mpc import LaneMPCParams
from takeover.control.safety import SafetyParams
from takeover.control.stiffness import ProbeParams, StiffnessEstimatorParams
from takeover.control.strategies.baseline import BaselineParams
from takeover.control.strategies.simple import RampParams
from takeover.vehicle.params import VehicleParams

__all__ = ["ControllerConfig", "probe_peak_rate_Nm_s"]


class ControllerConfig(BaseModel):
    """Everything the controller needs; nothing about the simulator or driver model."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    control_period_s: float = Field(0.02, gt=0, le=0.1, description="control period [s] (50 Hz)")
    nominal_speed_m_s: float = Field(10.0, gt=1.0, le=40.0, description="speed the MPC is built for [m/s]")
    vehicle: VehicleParams = Field(default_factory=VehicleParams, description="model the controller assumes")
    lane_mpc: LaneMPCParams = Field(default_factory=LaneMPCParams)
    stiffness: StiffnessEstimatorParams = Field(
        default_factory=lambda: StiffnessEstimatorParams(instruments="probe"),
        description="arm-stiffness estimator; under the torque split only the probe is exogenous")
    assessment: AssessmentParams = Field(default_factory=AssessmentParams)
    authority: AuthorityParams = Field(default_factory=AuthorityParams)
    guidance: GuidanceMPCParams = Field(default_factory=GuidanceMPCParams)
    haptics: HapticsParams = Field(default_factory=HapticsParams)
    baseline: BaselineParams = Field(default_factory=BaselineParams)
    ramp: RampParams = Field(default_factory=RampParams)
    probe: ProbeParams = Field(default_factory=lambda: ProbeParams(amplitude_Nm=0.1),
                               description="probing torque added to the haptic torque while the haptics are on")
    safety: SafetyParams = Field(default_factory=SafetyParams)

    @model_validator(mode="after")
    def _probe_fits(self) -> "ControllerConfig":
        if self.haptics.probe_enabled and self.haptics.probe_channel == "haptic" and probe_peak_rate_Nm_s(self.probe, self.haptics.probe_fade_s) >= 0.9 * self.guidance.rate_max_Nm_s:
            raise ValueError("probe: its peak rate amplitude_Nm (2 pi sum(frequencies_hz) + n / fade) must stay below "
                             "90 % of guidance.rate_max_Nm_s")
        return self


def probe_peak_rate_Nm_s(probe: ProbeParams, fade_s: float = 1.0) -> float:
    """Upper bound of the faded probe's rate, ``A (2 pi sum(f) + n / fade_s)`` [N m/s]."""
    n = len(probe.frequencies_hz)
    return probe.amplitude_Nm * (2.0 * math.pi * sum(probe.frequencies_hz) + n / fade_s)
