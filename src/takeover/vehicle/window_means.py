"""Window means of eq. 2: the yaw rate and the column torque a mean steering angle allows.

The lateral rows of eq. 2, ``x = [vy, r]``, are linear in the road-side steering angle:
``x_dot = A x + b theta``. Integrating over any window of length ``T`` gives
``x(T) - x(0) = A int(x) + b int(theta)``, so exactly

    mean(r) = G0 mean(theta) + [A^-1 (x(T) - x(0))]_r / T,   G0 = -[A^-1 b]_r,

whatever the driver, the controller or the road did in between. ``G0`` is the
steady-state yaw-rate gain (``v / (i_sw (L + K_us v^2))``); the second term only
depends on the states at the window's ends and shrinks as ``1/T``. The column row,
averaged the same way, gives the mean total torque on the column (``T_H + T_A + T_hpt``
in hand-wheel units) as ``k_T mean(theta)`` plus end terms, ``k_T`` the steady torque
per angle. At a constant speed a window's mean yaw rate, mean steering angle and mean
column torque therefore lie on lines, up to those terms.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from takeover.vehicle.model import coefficients
from takeover.vehicle.params import VehicleParams

__all__ = ["WindowGains", "window_gains", "window_mean_yaw_rate", "window_mean_torque", "scatter_about_line"]


class WindowGains(NamedTuple):
    """Coefficients of the window-mean identities at one speed."""

    yaw_per_angle_1_s: float    # G0: steady yaw rate per road-side steering-wheel angle [1/s]
    torque_per_angle_Nm: float  # k_T: steady column torque per steering-wheel angle [N m/rad]
    end_vy_s_m: float           # yaw rate: weight of the change of vy over the window [s/m], divided by T
    end_r_s: float              # yaw rate: weight of the change of r over the window [s], divided by T

    @property
    def torque_per_yaw_rate_Nms(self) -> float:
        """k_T / G0: steady column torque per yaw rate [N m s/rad]."""
        return self.torque_per_angle_Nm / self.yaw_per_angle_1_s


def _rows(p: VehicleParams, vx: float):
    """Eq. 2's coefficients, the inverse of its lateral rows and their steering column, and the gains."""
    c = coefficients(p, vx)
    a_inv = np.linalg.inv(np.array([[c.a1, c.a2], [c.a4, c.a5]]))
    b = np.array([c.a3, c.a6])
    g0 = -(a_inv @ b)[1]
    k_t = (np.array([c.a7, c.a8]) @ (a_inv @ b) - c.a9) / c.inv_isw
    return c, a_inv, WindowGains(float(g0), float(k_t), float(a_inv[1, 0]), float(a_inv[1, 1]))


def window_gains(p: VehicleParams, vx: float) -> WindowGains:
    """The identities' coefficients for vehicle ``p`` at ``vx`` [m/s]."""
    return _rows(p, vx)[2]


def _check(duration_s: float) -> None:
    if not duration_s > 0:
        raise ValueError(f"duration_s must be > 0 s, got {duration_s}")


def window_mean_yaw_rate(mean_angle_rad: float, delta_vy_m_s: float, delta_r_rad_s: float, duration_s: float,
                         p: VehicleParams, vx: float) -> float:
    """Mean yaw rate [rad/s] over a window, from the mean road-side angle and the end states' changes."""
    _check(duration_s)
    g = window_gains(p, vx)
    return g.yaw_per_angle_1_s * mean_angle_rad + (g.end_vy_s_m * delta_vy_m_s + g.end_r_s * delta_r_rad_s) / duration_s


def window_mean_torque(mean_angle_rad: float, delta_vy_m_s: float, delta_r_rad_s: float, delta_angle_rad: float,
                       delta_rate_rad_s: float, duration_s: float, p: VehicleParams, vx: float) -> float:
    """Mean total column torque [N m] over a window of the rigid column (eq. 2), from the mean angle and the
    changes of the end states (lateral velocity, yaw rate, angle, angle rate)."""
    _check(duration_s)
    c, a_inv, g = _rows(p, vx)
    ends = (delta_rate_rad_s - c.a10 * delta_angle_rad
            - np.array([c.a7, c.a8]) @ (a_inv @ np.array([delta_vy_m_s, delta_r_rad_s]))) / c.inv_isw
    return g.torque_per_angle_Nm * mean_angle_rad + float(ends) / duration_s


def scatter_about_line(x: np.ndarray, y: np.ndarray, slope: float) -> tuple[float, float, float, float]:
    """For paired window means: their correlation, the mean and SD of ``y - slope x``, and the least SD of
    ``y - s x`` over every ``s >= 0`` (a vehicle that turns, or needs torque, the way it is steered)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    c = np.cov(x, y, ddof=1)
    res = y - slope * x
    s_best = max(c[0, 1] / c[0, 0], 0.0)
    return (float(c[0, 1] / np.sqrt(c[0, 0] * c[1, 1])), float(res.mean()), float(res.std(ddof=1)),
            float(np.std(y - s_best * x, ddof=1)))
