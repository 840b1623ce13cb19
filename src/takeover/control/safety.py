"""Input validation with bounded hold, and the safe state.

Every measurement field is checked each period: finite, inside its physical
range, booleans exactly 0/1, a time stamp that advances. A bad field is
replaced by its last valid value (the whole frame when the time stamp is
stale), so a bad sample never moves an output. A field bad for longer than
``hold_max_s`` raises ``sensor_fault`` and puts the controller in the safe
state (automation keeps the lane, haptics off) until every field has been
valid again for ``recover_s``.
"""

from __future__ import annotations

import math

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from takeover.control.types import Measurement

__all__ = ["SafetyParams", "InputGuard", "FLOAT_FIELDS", "BOOL_FIELDS"]

FLOAT_FIELDS = ("torque_driver_Nm", "sw_angle_rad", "sw_rate_rad_s", "yaw_rate_rad_s",
                "lateral_velocity_m_s", "speed_m_s", "lateral_error_m", "heading_error_rad")
BOOL_FIELDS = ("tor_active", "hands_on", "attention_high")


class SafetyParams(BaseModel):
    """Valid ranges, hold and recovery times, the takeover budget."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    hold_max_s: float = Field(0.1, ge=0, le=2, description="a bad input is bridged by its last valid value this long [s]")
    recover_s: float = Field(0.5, ge=0, le=10, description="all inputs valid this long leave the safe state [s]")
    max_time_step_s: float = Field(1.0, gt=0, le=60, description="a time stamp further ahead than this is stale until the clock is consistent again [s]")
    takeover_budget_s: float = Field(20.0, gt=0, le=600, description="no completed takeover this long after the TOR -> MRM request [s]")
    torque_driver_max_Nm: float = Field(30.0, gt=0, description="|T_H| above this is a sensor fault [N m]")
    sw_angle_max_rad: float = Field(10.0, gt=0, description="|theta| above this is a sensor fault [rad]")
    sw_rate_max_rad_s: float = Field(30.0, gt=0, description="|theta_dot| above this is a sensor fault [rad/s]")
    yaw_rate_max_rad_s: float = Field(2.0, gt=0, description="|r| above this is a sensor fault [rad/s]")
    lateral_velocity_max_m_s: float = Field(10.0, gt=0, description="|v_y| above this is a sensor fault [m/s]")
    speed_min_m_s: float = Field(0.0, ge=0, description="speed below this is a sensor fault [m/s]")
    speed_max_m_s: float = Field(70.0, gt=0, description="speed above this is a sensor fault [m/s]")
    lateral_error_max_m: float = Field(5.0, gt=0, description="|e_y| above this is a sensor fault [m]")
    heading_error_max_rad: float = Field(1.0, gt=0, description="|e_psi| above this is a sensor fault [rad]")
    curvature_max_1_m: float = Field(0.2, gt=0, description="|kappa| above this is a sensor fault [1/m]")


def _valid_bool(v) -> int:
    """1 / 0 for a valid boolean (bool, or a number equal to 0 or 1), else -1."""
    if v is True or v is False:
        return int(v)
    try:
        if v == 1:
            return 1
        if v == 0:
            return 0
    except Exception:  # noqa: BLE001 - any unusable object is a bad sample
        return -1
    return -1


def _finite_float(v) -> float:
    try:
        x = float(v)
    except (TypeError, ValueError, OverflowError):
        return math.nan
    return x


class InputGuard:
    """Sanitises one :class:`Measurement` per period.

    After :meth:`check`, the attributes named like the measurement fields hold
    usable values, ``kappa`` the curvature preview (length ``n_preview``),
    ``codes`` the fault codes of this period, ``safe_state`` whether the
    controller must be in the safe state.
    """

    def __init__(self, params: SafetyParams, dt_s: float, n_preview: int, nominal_speed_m_s: float):
        self.params = params
        self.n_preview = n_preview
        self.hold_steps = int(round(params.hold_max_s / dt_s))
        self.recover_steps = int(round(params.recover_s / dt_s))
        p = params
        self._limits = {
            "torque_driver_Nm": (-p.torque_driver_max_Nm, p.torque_driver_max_Nm),
            "sw_angle_rad": (-p.sw_angle_max_rad, p.sw_angle_max_rad),
            "sw_rate_rad_s": (-p.sw_rate_max_rad_s, p.sw_rate_max_rad_s),
            "yaw_rate_rad_s": (-p.yaw_rate_max_rad_s, p.yaw_rate_max_rad_s),
            "lateral_velocity_m_s": (-p.lateral_velocity_max_m_s, p.lateral_velocity_max_m_s),
            "speed_m_s": (p.speed_min_m_s, p.speed_max_m_s),
            "lateral_error_m": (-p.lateral_error_max_m, p.lateral_error_max_m),
            "heading_error_rad": (-p.heading_error_max_rad, p.heading_error_max_rad),
        }
        self._limit_items = tuple(self._limits.items())
        self._codes_invalid = {f: f"invalid_{f}" for f in FLOAT_FIELDS + BOOL_FIELDS + ("curvature_1_m",)}
        self._nominal_speed = nominal_speed_m_s
        self.kappa = np.zeros(n_preview)
        self._kappa_new = np.zeros(n_preview)
        self.reset()

    def reset(self) -> None:
        """Back to the defaults of :class:`Measurement` with no history."""
        d = Measurement(t_s=0.0, speed_m_s=self._nominal_speed)
        for f in FLOAT_FIELDS:
            setattr(self, f, float(getattr(d, f)))
        for f in BOOL_FIELDS:
            setattr(self, f, False)
        self.kappa[:] = 0.0
        self.t_s = -math.inf
        self._t_raw = -math.inf
        self._resync = 0
        self._bad = {f: 0 for f in FLOAT_FIELDS + BOOL_FIELDS + ("curvature_1_m", "t_s")}
        self._clean_steps = 0
        self.safe_state = False
        self.torque_ok = False
        self.codes: list[str] = []

    def _check_kappa(self, c) -> bool:
        n, lim, k = self.n_preview, self.params.curvature_max_1_m, self._kappa_new
        try:
            if isinstance(c, (int, float)) and not isinstance(c, bool):
                x = float(c)
                if not (-lim <= x <= lim):  # False for NaN
                    return False
                k[:] = x
            else:
                a = c if type(c) is np.ndarray and c.shape == (n,) else np.asarray(c, dtype=float).ravel()
                if a.size == 0:
                    return False
                if a.size >= n:
                    k[:] = a[:n]
                else:
                    k[:a.size] = a
                    k[a.size:] = a[-1]
                if not (float(np.abs(k).max()) <= lim):  # False for NaN
                    return False
        except (TypeError, ValueError, OverflowError):
            return False
        self.kappa[:] = k
        return True

    def check(self, m: Measurement) -> "InputGuard":
        codes: list[str] = []
        bad = self._bad
        t = _finite_float(getattr(m, "t_s", math.nan))
        fresh = math.isfinite(t) and self.t_s < t <= self.t_s + self.params.max_time_step_s
        if not fresh and math.isfinite(t):
            # a clock that jumped: accept its new time base once it advances steadily again
            steady = self._t_raw < t <= self._t_raw + self.params.max_time_step_s
            self._resync = self._resync + 1 if steady else 0
            fresh = self.t_s == -math.inf or self._resync > self.recover_steps
        self._t_raw = t if math.isfinite(t) else self._t_raw
        if fresh:
            self._resync = 0
        any_bad = False
        if fresh:
            self.t_s = t
            bad["t_s"] = 0
            for f, (lo, hi) in self._limit_items:
                x = _finite_float(getattr(m, f, math.nan))
                if lo <= x <= hi:  # False for NaN
                    setattr(self, f, x)
                    bad[f] = 0
                else:
                    bad[f] += 1
                    codes.append(self._codes_invalid[f])
            for f in BOOL_FIELDS:
                b = _valid_bool(getattr(m, f, None))
                if b >= 0:
                    setattr(self, f, bool(b))
                    bad[f] = 0
                else:
                    bad[f] += 1
                    codes.append(self._codes_invalid[f])
            if self._check_kappa(getattr(m, "curvature_1_m", None)):
                bad["curvature_1_m"] = 0
            else:
                bad["curvature_1_m"] += 1
                codes.append(self._codes_invalid["curvature_1_m"])
            any_bad = bool(codes)
        else:
            bad["t_s"] += 1
            codes.append("stale_t_s")
            any_bad = True
        worst = max(bad.values()) if any_bad else 0
        if worst > self.hold_steps:
            self.safe_state = True
            self._clean_steps = 0
        elif any_bad:
            self._clean_steps = 0
        elif self.safe_state:
            self._clean_steps += 1
            if self._clean_steps >= self.recover_steps:
                self.safe_state = False
        self.torque_ok = bad["torque_driver_Nm"] <= self.hold_steps and bad["t_s"] <= self.hold_steps
        if any_bad and worst <= self.hold_steps:
            codes.append("holding")
        if self.safe_state:
            codes.append("sensor_fault")
        self.codes = codes
        return self
