"""Steering intention: two-point visual control (Salvucci & Gray 2004).

The driver looks at a near point and a far point on the centre of the lane it
wants to be in and changes the desired steering-wheel angle as

    d(theta_d)/dt = k_f dtheta_far/dt + g (k_n dtheta_near/dt + k_I theta_near)

where ``theta_near``, ``theta_far`` are the points' visual angles from the
heading, seen ``delay_s`` late (longer while unaware), and ``g >= 1`` is the
over-correction of the lane-position (near-point) correction by a driver whose
situation awareness has not yet recovered.
"""

from __future__ import annotations

import copy
import math
from collections import deque

import numpy as np

__all__ = ["PreviewPoints", "TwoPointSteering"]


class PreviewPoints:
    """Visual angles of the near and far points on the desired lane centre.

    Uses the road geometry a human sees through the windscreen: the start
    lane's centre line shifted by the lane offset the driver aims for.
    """

    def __init__(self, road, near_m: float, far_m: float):
        self.road = copy.copy(road)  # own projection hint; the arrays are shared read-only
        self.road.reset()
        self.near_m, self.far_m = near_m, far_m

    def angles(self, x: float, y: float, psi: float, lane_offset_m: float,
               station_m: float = math.nan) -> tuple[float, float]:
        """``(theta_near, theta_far)`` [rad], left positive.

        ``station_m`` is the vehicle's station on the road when already known
        (the simulator projects it anyway); otherwise the pose is projected here.
        """
        if not math.isfinite(station_m):
            station_m = self.road.project(x, y, psi).station_m
        s = np.array([station_m + self.near_m, station_m + self.far_m])
        px, py = self.road.point_at(s)
        hd = self.road.heading_at(s)
        px = px - lane_offset_m * np.sin(hd)
        py = py + lane_offset_m * np.cos(hd)
        dx, dy = px - x, py - y
        c, sn = math.cos(psi), math.sin(psi)
        ang = np.arctan2(-sn * dx + c * dy, c * dx + sn * dy)
        return float(ang[0]), float(ang[1])


class TwoPointSteering:
    """Delayed two-point controller producing a desired wheel angle [rad]."""

    def __init__(self, gain_far: float, gain_near: float, gain_int: float, delay_s: float, dt_s: float,
                 max_rate_rad_s: float = 6.0, max_delay_s: float | None = None):
        self.kf, self.kn, self.ki = gain_far, gain_near, gain_int
        self.dt = dt_s
        self.n_delay = max(int(round(delay_s / dt_s)), 0)
        self.n_max = max(int(round((max_delay_s if max_delay_s is not None else delay_s) / dt_s)), self.n_delay)
        self.max_rate = max_rate_rad_s
        self._buf: deque[tuple[float, float]] = deque(maxlen=self.n_max + 2)
        self.theta_d = 0.0

    def reset(self, theta0: float = 0.0) -> None:
        self._buf.clear()
        self.theta_d = theta0

    def perceive(self, near: float, far: float) -> None:
        """Store this period's percept (used ``delay_s`` later)."""
        self._buf.append((near, far))

    def step(self, gain_factor: float, delay_s: float | None = None) -> float:
        """Advance the desired wheel angle one period and return it [rad].

        ``delay_s`` (default: the constructor's) may change from period to
        period, up to ``max_delay_s``: an unaware driver reacts later.
        """
        n = self.n_delay if delay_s is None else min(max(int(round(delay_s / self.dt)), 0), self.n_max)
        if len(self._buf) < n + 2:
            return self.theta_d  # not enough (delayed) history yet
        (n0, f0), (n1, f1) = self._buf[-2 - n], self._buf[-1 - n]
        # over-correction acts on the compensatory (near-point) part; anticipation is not amplified
        rate = self.kf * (f1 - f0) / self.dt + gain_factor * (self.kn * (n1 - n0) / self.dt + self.ki * n1)
        rate = min(max(rate, -self.max_rate), self.max_rate)
        self.theta_d += rate * self.dt
        return self.theta_d
