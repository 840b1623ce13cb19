"""Steady-state cornering: from the model, and from the single-track relation."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from takeover.vehicle.model import coefficients
from takeover.vehicle.params import VehicleParams

__all__ = ["SteadyState", "steady_state", "understeer_gradient", "single_track_sw_angle"]


class SteadyState(NamedTuple):
    """Steady cornering on constant curvature (left turn positive)."""

    vy_m_s: float          # body lateral velocity
    yaw_rate_rad_s: float  # = vx * kappa
    sw_angle_rad: float    # steering-wheel angle
    torque_Nm: float       # column torque that holds it (hands-free automation torque)
    heading_error_rad: float  # path heading error = -vy / vx (body sideslip)


def steady_state(p: VehicleParams, vx: float, kappa: float) -> SteadyState:
    """Solve eq. 2 for ``vy_dot = r_dot = theta_ddot = 0`` at yaw rate ``vx*kappa``."""
    c = coefficients(p, vx)
    r = vx * kappa
    # [a1 a3; a4 a6] [vy; theta] = -[a2; a5] r
    M = np.array([[c.a1, c.a3], [c.a4, c.a6]])
    vy, th = np.linalg.solve(M, -np.array([c.a2, c.a5]) * r)
    torque = -(c.a7 * vy + c.a8 * r + c.a9 * th) / c.inv_isw
    return SteadyState(float(vy), float(r), float(th), float(torque), float(-vy / vx))


def understeer_gradient(p: VehicleParams) -> float:
    """Understeer gradient ``K_us = m/L (l_r/C_f - l_f/C_r)`` [rad/(m/s^2)], ``C = -K``."""
    cf, cr = -p.cf_N_rad, -p.cr_N_rad
    return p.mass_kg / p.wheelbase_m * (p.lr_m / cf - p.lf_m / cr)


def single_track_sw_angle(p: VehicleParams, vx: float, radius_m: float) -> float:
    """Textbook steady steering-wheel angle ``i_sw (L/R + K_us vx^2/R)`` [rad]."""
    return p.steer_ratio * (p.wheelbase_m / radius_m + understeer_gradient(p) * vx**2 / radius_m)
