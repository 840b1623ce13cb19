"""Vehicle and steering-system parameters (Supplementary Table 3)."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

__all__ = ["VehicleParams"]


class VehicleParams(BaseModel):
    """Single-track vehicle with a steering column.

    Cornering stiffnesses follow the paper's sign convention: negative numbers,
    so that a positive slip angle gives a negative lateral force.
    Defaults are the paper's experimental SUV.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    mass_kg: float = Field(2040.0, gt=0, description="vehicle mass m [kg]")
    lf_m: float = Field(1.18, gt=0, description="CoG to front axle l_f [m]")
    lr_m: float = Field(1.72, gt=0, description="CoG to rear axle l_r [m]")
    cf_N_rad: float = Field(-1.396e5, lt=0, description="front cornering stiffness K_f [N/rad], negative")
    cr_N_rad: float = Field(-1.401e5, lt=0, description="rear cornering stiffness K_r [N/rad], negative")
    iz_kgm2: float = Field(6242.0, gt=0, description="yaw moment of inertia I_z [kg m^2]")
    steer_ratio: float = Field(16.0, gt=0, description="steering transmission ratio i_sw [-]")
    isw_kgm2: float = Field(0.1, gt=0, description="steering-system inertia I_sw [kg m^2]")
    bsw_Nms_rad: float = Field(0.8, ge=0, description="steering-system damping B_sw [N m s/rad]")
    ksw_Nm_rad: float = Field(12.0, ge=0, description="steering-system stiffness K_sw [N m/rad]")
    kalig_Nm_rad: float = Field(-20.0, description="self-aligning torque gain K_alig [N m/rad]")
    width_m: float = Field(1.9, gt=0, description="vehicle width, for lane-departure checks [m]")
    max_road_wheel_angle_rad: float = Field(0.349, gt=0, description="front-wheel angle limit (20 deg) [rad]")

    @property
    def wheelbase_m(self) -> float:
        """Wheelbase L = l_f + l_r [m]."""
        return self.lf_m + self.lr_m
