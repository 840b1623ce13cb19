"""Online estimate of the driver's arm stiffness K (eq. 1), for the physical state.

Two models, selected by ``StiffnessEstimatorParams.model``:

* ``"interaction"`` (default, described below): the torque input is the hand torque
  a rim torque sensor reads, as in the simulator's plant (``vehicle/plant.py``). K
  shows only in wheel motion caused by the motor torques, hence :func:`probe_torque`.
* ``"applied"``: the torque input is the driver's *applied* torque driving arms and
  column together, eq. 1 read literally (the paper's assumption, refs. 32-35);
  implemented in :mod:`takeover.control.stiffness_applied`. On an interaction-torque
  sensor it reads K near 0 (the column alone explains the data), so the controller
  keeps ``"interaction"``.

Model (interaction)
-------------------
The torque sensor reads the hand torque on the rim,
``T_H = V - K theta - B theta_dot - J theta_ddot`` with ``V = T_act + K theta_eq``
the driver's voluntary part (unknown, mostly below ~1 Hz), and the column obeys
``I_sw theta_ddot + B_sw theta_dot + K_sw theta = T_H + T_ext`` (the self-aligning
torque, ~0.01 N m at 10 m/s, is neglected). Differentiating the measured angle twice
would amplify encoder noise by ``1/dt^2``; instead ``theta_ddot`` is eliminated with
the column equation. With ``c = J / I_sw``::

    T_H (1 + c) = V - (K - c K_sw) theta - (B - c B_sw) theta_dot - c T_ext

an algebraic relation, exact at every sample instant when ``T_ext`` is the torque
held over the last period. Dividing by ``1 + c`` (``g = c / (1 + c)``) makes it
linear in ``beta = [(K - c K_sw)(1 - g), (B - c B_sw)(1 - g), g]``::

    T_H = (1 - g) V - beta_1 theta - beta_2 theta_dot - g T_ext

Only ``T_H`` carries sensor noise, so least squares is unbiased. ``K`` is recovered
as ``K = (beta_1 + g K_sw) / (1 - g)``.

Estimator
---------
All four signals pass through the same high-pass filter (Butterworth, cascaded
biquads, 1.3 Hz), which removes most of the slow voluntary part ``V`` while
leaving the relation intact (a linear filter commutes with constant
coefficients). What ``V`` leaves above the corner is correlated with the wheel
motion it causes, which would bias plain least squares towards ``-K_sw``; so the
estimate is an instrumental-variable least squares: the instruments are the
high-passed angle and rate of a nominal wheel+arms model driven by ``T_ext``
alone, which are uncorrelated with ``V``. Exponentially forgotten sums in
information form, ``R <- lam R + z phi^T + (1 - lam) R_0`` and ``r <- lam r + z y
+ (1 - lam) R_0 beta_0``, solved as a 3x3 system each sample; the ``R_0`` term is
a weak prior (``k_initial``, ``b_prior``, ``j_prior``) that keeps ``R``
invertible in unexcited directions. The forgetting scales with the recent
instrument power, so fading excitation cannot drift the estimate, and updates
freeze while the instrument RMS is below ``min_angle_rms_rad`` (poor
excitation: the estimate is held and flagged). A burst of residual power
(``change_ratio``) is read as a change of the arms: the past information is
discounted and the filters restart, because a change of K at ``theta !=
theta_eq`` steps the arm torque like a step of ``V``. At hands-on the filters
restart from the current values and the least squares from the prior.
``valid`` needs recent updates and a standard error of K (IV covariance from the
residual variance) below ``max_rel_std`` of the estimate.

Excitation
----------
The signal that identifies K is the wheel motion caused by ``T_ext`` above the
high-pass corner, relative to the torque-sensor noise: the standard error is about
``sigma_TH (K + K_sw) / (theta_rms sqrt(N))`` for an exogenous wheel motion
``theta_rms`` and ``N`` effective samples, so a small K next to ``K_sw = 12`` is
hard. The slow torques of lane keeping (< 1 Hz) are removed with ``V``;
:func:`probe_torque` is a multisine the haptic motor can add (deviation E1).
The hot path is pure-float arithmetic (no arrays), ~10 us per update.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator
from scipy.linalg import expm

from takeover.vehicle.params import VehicleParams

__all__ = [
    "StiffnessEstimatorParams",
    "StiffnessEstimate",
    "StiffnessEstimator",
    "ProbeParams",
    "probe_torque",
    "highpass_sections",
]


class StiffnessEstimatorParams(BaseModel):
    """Settings of :class:`StiffnessEstimator`."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    model: Literal["interaction", "applied"] = Field(
        "interaction",
        description="what the torque input is: the hand torque a rim sensor reads ('interaction'), "
        "or the driver's applied torque of eq. 1 ('applied'; see takeover.control.stiffness_applied)",
    )
    instruments: Literal["external", "probe"] = Field(
        "external",
        description="interaction model: instruments from the whole motor torque T_ext through a nominal wheel+arms "
        "model ('external', for an open loop), or from the probe torque alone through the column without the arms "
        "('probe', for a loop whose T_A compensates T_H, so that T_ext carries the driver's own torque)",
    )
    k_threshold_Nm_rad: float = Field(2.5, ge=0, description="K1: physical state high above it [N m/rad]")
    forgetting: float = Field(0.96, gt=0.5, lt=1.0, description="forgetting factor per sample [-] (memory dt/(1-lam))")
    highpass_hz: float = Field(1.3, gt=0, le=10.0, description="high-pass corner removing the voluntary torque [Hz]")
    highpass_sections: int = Field(3, ge=1, le=4, description="cascaded 2nd-order Butterworth sections [-]")
    k_initial_Nm_rad: float = Field(2.0, ge=0, le=50.0, description="estimate before any data, and prior K [N m/rad]")
    b_prior_Nms_rad: float = Field(0.5, ge=0, le=10.0, description="prior arm damping B [N m s/rad]")
    j_prior_kgm2: float = Field(0.05, ge=0, le=1.0, description="prior arm inertia J [kg m^2]")
    prior_weight: float = Field(
        0.05, gt=0, description="prior information, in samples of a 0.01 rad / 0.1 rad/s / 0.5 N m excitation [-]"
    )
    min_angle_rms_rad: float = Field(
        1.5e-3, gt=0, description="filtered wheel-angle RMS below which updates freeze (poor excitation) [rad]"
    )
    full_forgetting_rms_rad: float = Field(
        6e-3, gt=0, description="instrument RMS above which the full forgetting applies; less forgets less [rad]"
    )
    excitation_window_s: float = Field(0.3, gt=0, description="time constant of the excitation RMS [s]")
    max_rel_std: float = Field(0.1, gt=0, description="valid only if std(K)/K is below this [-]")
    min_samples: int = Field(10, ge=1, description="updates after hands-on before an estimate can be valid [-]")
    hold_s: float = Field(0.5, gt=0, description="estimate stays valid this long after the last update [s]")
    change_ratio: float = Field(
        6.0, gt=1.0, description="residual power over its running mean that signals a change of K [-]"
    )
    change_discount: float = Field(0.05, gt=0, le=1.0, description="share of the past information kept at a change [-]")
    change_cooldown_s: float = Field(0.4, ge=0, description="minimum time between two change discounts [s]")
    k_max_Nm_rad: float = Field(50.0, gt=0, description="estimates are clipped into [0, k_max] [N m/rad]")
    torque_limit_Nm: float = Field(50.0, gt=0, description="torque inputs are clipped to +- this [N m]")
    angle_limit_rad: float = Field(20.0, gt=0, description="angle input clipped to +- this [rad]")
    rate_limit_rad_s: float = Field(50.0, gt=0, description="rate input clipped to +- this [rad/s]")
    # -- 'applied' model only
    torque_sampling: Literal["instant", "hold"] = Field(
        "instant",
        description="applied model: torque samples are instantaneous values of a continuous torque ('instant') "
        "or held over each period ('hold', a ZOH-discretised simulation)",
    )
    applied_forgetting: float = Field(
        0.99, gt=0.5, lt=1.0, description="applied model: forgetting factor per sample [-] (memory dt/(1-lam))"
    )
    torque_noise_rel: float = Field(
        0.03, ge=0, le=1.0, description="applied model: torque-sensor noise SD as a share of |T| [-] (weights)"
    )
    torque_noise_floor_Nm: float = Field(
        0.01, gt=0, description="applied model: torque-sensor noise SD at zero torque [N m] (weights)"
    )
    applied_change_discount: float = Field(
        0.002, gt=0, le=1.0, description="applied model: share of the past information kept at a change of K [-]"
    )
    j_prior_sd_kgm2: float = Field(0.1, gt=0, description="applied model: prior SD of the arm inertia J [kg m^2]")
    b_prior_sd_Nms_rad: float = Field(1.0, gt=0, description="applied model: prior SD of the arm damping B [N m s/rad]")
    k_prior_sd_Nm_rad: float = Field(30.0, gt=0, description="applied model: prior SD of the arm stiffness K [N m/rad]")

    @model_validator(mode="after")
    def _prior_in_range(self) -> "StiffnessEstimatorParams":
        if self.k_initial_Nm_rad > self.k_max_Nm_rad:
            raise ValueError("k_initial_Nm_rad must not exceed k_max_Nm_rad")
        return self


@dataclass(slots=True)
class StiffnessEstimate:
    """One output of :meth:`StiffnessEstimator.update`."""

    k_Nm_rad: float  # current estimate (held when not valid)
    valid: bool  # excitation sufficient and estimate updated recently
    poor_excitation: bool  # True -> estimate held, flag raised
    physical_high: bool  # k_Nm_rad > k_threshold and hands on
    k_std_Nm_rad: float = math.inf  # standard error of the estimate


def highpass_sections(f_c_hz: float, dt_s: float, n_sections: int) -> list[tuple[float, float, float, float, float]]:
    """Biquad coefficients ``(b0, b1, b2, a1, a2)`` of a Butterworth high-pass.

    Bilinear transform with pre-warping; ``n_sections`` second-order sections give
    order ``2 n_sections``. Every section has unit gain at Nyquist and zero at DC.
    """
    f_c = min(f_c_hz, 0.45 / dt_s)
    w = math.tan(math.pi * f_c * dt_s)
    n = 2 * n_sections
    out = []
    for i in range(n_sections):
        q = 1.0 / (2.0 * math.sin(math.pi * (2 * i + 1) / (2 * n)))
        norm = 1.0 + w / q + w * w
        b0 = 1.0 / norm
        out.append((b0, -2.0 * b0, b0, 2.0 * (w * w - 1.0) / norm, (1.0 - w / q + w * w) / norm))
    return out


class _HighPass:
    """Cascaded biquads (direct form II transposed) on one scalar signal."""

    __slots__ = ("_c", "_z")

    def __init__(self, coeffs: list[tuple[float, float, float, float, float]]):
        self._c = coeffs
        self._z = [0.0] * (2 * len(coeffs))

    def start(self, x: float) -> None:
        """Set the state as if ``x`` had been constant forever (output 0)."""
        z = self._z
        for i in range(len(z)):
            z[i] = 0.0
        b0, b1, _, _, _ = self._c[0]
        z[0], z[1] = -b0 * x, -(b0 + b1) * x

    def __call__(self, x: float) -> float:
        z = self._z
        j = 0
        for b0, b1, b2, a1, a2 in self._c:
            y = b0 * x + z[j]
            z[j] = b1 * x - a1 * y + z[j + 1]
            z[j + 1] = b2 * x - a2 * y
            x = y
            j += 2
        return x


def _inv3(a: list[float]) -> list[float] | None:
    """Inverse of the 3x3 matrix ``a`` (row-major) by cofactors; None if numerically singular."""
    c0 = a[4] * a[8] - a[5] * a[7]
    c1 = a[5] * a[6] - a[3] * a[8]
    c2 = a[3] * a[7] - a[4] * a[6]
    det = a[0] * c0 + a[1] * c1 + a[2] * c2
    scale = abs(a[0] * a[4] * a[8]) + abs(a[1] * a[5] * a[6]) + abs(a[2] * a[3] * a[7])
    if not (abs(det) > 1e-12 * scale and math.isfinite(det)):
        return None
    i = 1.0 / det
    return [
        c0 * i, (a[2] * a[7] - a[1] * a[8]) * i, (a[1] * a[5] - a[2] * a[4]) * i,
        c1 * i, (a[0] * a[8] - a[2] * a[6]) * i, (a[2] * a[3] - a[0] * a[5]) * i,
        c2 * i, (a[1] * a[6] - a[0] * a[7]) * i, (a[0] * a[4] - a[1] * a[3]) * i,
    ]


def _mul3(m: list[float], v: list[float]) -> list[float] | None:
    """``m v`` for a row-major 3x3 ``m``; None if not finite."""
    x0 = m[0] * v[0] + m[1] * v[1] + m[2] * v[2]
    x1 = m[3] * v[0] + m[4] * v[1] + m[5] * v[2]
    x2 = m[6] * v[0] + m[7] * v[1] + m[8] * v[2]
    if (x0 - x0) + (x1 - x1) + (x2 - x2) != 0.0:
        return None
    return [x0, x1, x2]


def _clip(x: float, lim: float) -> float:
    return lim if x > lim else (-lim if x < -lim else x)


class StiffnessEstimator:
    """Recursive estimate of the arm stiffness K; call :meth:`update` every period.

    Parameters
    ----------
    params : estimator settings.
    vehicle : the column parameters ``I_sw``, ``B_sw``, ``K_sw`` are taken from it.
    dt_s : update period [s].
    """

    def __init__(self, params: StiffnessEstimatorParams, vehicle: VehicleParams, dt_s: float):
        if not (math.isfinite(dt_s) and dt_s > 0):
            raise ValueError("dt_s must be a positive finite number")
        self.params, self.dt_s = params, float(dt_s)
        if params.model == "applied":
            from takeover.control.stiffness_applied import AppliedStiffnessEstimator

            # bind the other model's methods on the instance: no extra call per update
            impl = AppliedStiffnessEstimator(params, vehicle, self.dt_s)
            self.update, self.reset = impl.update, impl.reset
            return
        self._isw, self._bsw, self._ksw = vehicle.isw_kgm2, vehicle.bsw_Nms_rad, vehicle.ksw_Nm_rad
        coeffs = highpass_sections(params.highpass_hz, self.dt_s, params.highpass_sections)
        # filters: theta, theta_dot, T_ext, T_H, the auxiliary model's theta, theta_dot, and the probe
        self._filters = [_HighPass(coeffs) for _ in range(7)]
        self._probe_instr = params.instruments == "probe"
        self._lam = params.forgetting
        self._ex_a = math.exp(-self.dt_s / params.excitation_window_s)
        self._aux = self._auxiliary_model(params, vehicle, self.dt_s)
        self._beta0 = self._beta_from_physical(params.k_initial_Nm_rad, params.b_prior_Nms_rad, params.j_prior_kgm2)
        w = params.prior_weight
        self._r0 = (w * 0.01**2, w * 0.1**2, w * 0.5**2)
        self.reset()

    @staticmethod
    def _auxiliary_model(p: StiffnessEstimatorParams, v: VehicleParams, dt: float) -> tuple[float, ...]:
        """Exact ZOH of the nominal system that makes the instruments.

        ``"external"``: wheel+arms driven by ``T_ext``. ``"probe"``: the column alone
        driven by the probe (the split cancels the arms' torque on the column).
        """
        arms = p.instruments == "external"
        m = v.isw_kgm2 + (p.j_prior_kgm2 if arms else 0.0)
        k = v.ksw_Nm_rad + (p.k_initial_Nm_rad if arms else 0.0)
        b = v.bsw_Nms_rad + (p.b_prior_Nms_rad if arms else 0.0)
        a = np.array([[0.0, 1.0, 0.0], [-k / m, -b / m, 1.0 / m], [0.0, 0.0, 0.0]])
        e = expm(a * dt)
        return (float(e[0, 0]), float(e[0, 1]), float(e[0, 2]), float(e[1, 0]), float(e[1, 1]), float(e[1, 2]), 1.0 / k)

    # -- coordinates ----------------------------------------------------------------
    def _beta_from_physical(self, k: float, b: float, j: float) -> tuple[float, float, float]:
        c = j / self._isw
        g = c / (1.0 + c)
        return ((k - c * self._ksw) * (1.0 - g), (b - c * self._bsw) * (1.0 - g), g)

    def _k_from_beta(self, beta: list[float]) -> float:
        g = beta[2]
        if not -0.99 < g < 0.99:
            return math.nan
        return (beta[0] + g * self._ksw) / (1.0 - g)

    # -- state ----------------------------------------------------------------------
    def reset(self) -> None:
        """Forget everything; the estimate returns to ``k_initial_Nm_rad``."""
        self._k = self.params.k_initial_Nm_rad
        self._k_std = math.inf
        self._hands = False
        self._restart_ls()
        self._started = False
        self._since_update_s = math.inf
        self._aux_th = self._aux_om = 0.0

    def _restart_ls(self) -> None:
        r0, b0 = self._r0, self._beta0
        self._R = [r0[0], 0.0, 0.0, 0.0, r0[1], 0.0, 0.0, 0.0, r0[2]]
        self._r = [r0[0] * b0[0], r0[1] * b0[1], r0[2] * b0[2]]
        self._S = list(self._R)  # sum of z z^T, for the standard error
        self._beta = list(b0)
        self._ex_ms = 0.0
        self._ex_fast = 0.0
        self._res_ms = 0.0
        self._res_fast = 0.0
        self._n_upd = 0
        self._since_change_s = 0.0

    def _start_filters(self, th: float, om: float, text: float, tq: float, u: float) -> None:
        self._aux_th, self._aux_om = u * self._aux[6], 0.0
        for f, x in zip(self._filters, (th, om, text, tq, self._aux_th, 0.0, u)):
            f.start(x)
        self._started = True

    # -- hot path -------------------------------------------------------------------
    def update(
        self,
        torque_driver_Nm: float,
        sw_angle_rad: float,
        sw_rate_rad_s: float,
        torque_external_Nm: float,
        hands_on: bool,
        torque_probe_Nm: float = 0.0,
    ) -> StiffnessEstimate:
        """Process one sample; never raises, never returns NaN.

        ``torque_external_Nm`` is ``T_A + T_hpt`` held over the period that just
        ended, ``torque_probe_Nm`` the probe part of it (used by ``instruments =
        "probe"`` only). A non-finite input skips the sample and restarts the filters.
        """
        p = self.params
        self._since_update_s += self.dt_s
        hands = bool(hands_on)
        try:
            th, om = float(sw_angle_rad), float(sw_rate_rad_s)
            text, tq = float(torque_external_Nm), float(torque_driver_Nm)
            u = float(torque_probe_Nm) if self._probe_instr else text
        except (TypeError, ValueError):
            th = math.nan
        # x - x is 0 for finite x and NaN for NaN/inf: one test instead of five calls
        if (th - th) + (om - om) + (text - text) + (tq - tq) + (u - u) != 0.0:
            self._started = False
            self._hands = hands
            return self._estimate(poor=True)
        th = _clip(th, p.angle_limit_rad)
        om = _clip(om, p.rate_limit_rad_s)
        text = _clip(text, p.torque_limit_Nm)
        tq = _clip(tq, p.torque_limit_Nm)
        u = _clip(u, p.torque_limit_Nm)

        if hands and not self._hands:
            self._restart_ls()
            self._start_filters(th, om, text, tq, u)
        self._hands = hands
        if not self._started:
            self._start_filters(th, om, text, tq, u)
        # auxiliary model: the wheel motion the exogenous torque u alone would cause (instrument)
        a = self._aux
        ath, aom = self._aux_th, self._aux_om
        self._aux_th = a[0] * ath + a[1] * aom + a[2] * u
        self._aux_om = a[3] * ath + a[4] * aom + a[5] * u
        f = self._filters
        x0, x1, x2, y = -f[0](th), -f[1](om), -f[2](text), f[3](tq)
        z0, z1 = -f[4](self._aux_th), -f[5](self._aux_om)
        z2 = -f[6](u) if self._probe_instr else x2
        e = self._ex_a
        self._ex_ms = e * self._ex_ms + (1.0 - e) * z0 * z0
        self._ex_fast = 0.7 * self._ex_fast + 0.3 * z0 * z0  # ~50 ms window, sets the forgetting
        poor = self._ex_ms < p.min_angle_rms_rad**2
        if not hands or poor:
            return self._estimate(poor=poor)

        # forget only as fast as new information arrives, so fading excitation cannot drift the estimate
        # (full forgetting during the first memory length, so the hands-on transient is forgotten)
        scale = 1.0 if self._n_upd * (1.0 - self._lam) < 1.0 else min(1.0, self._ex_fast / p.full_forgetting_rms_rad**2)
        lam1 = (1.0 - self._lam) * scale
        lam = 1.0 - lam1
        r0, b0 = self._r0, self._beta0
        beta = self._beta
        res = y - (beta[0] * x0 + beta[1] * x1 + beta[2] * x2)
        R, r, S = self._R, self._r, self._S
        self._since_change_s += self.dt_s
        self._res_fast = 0.7 * self._res_fast + 0.3 * res * res  # ~50 ms window
        if (
            self._n_upd >= p.min_samples
            and self._since_change_s >= p.change_cooldown_s
            and self._res_fast > p.change_ratio * self._res_ms
        ):
            # the arms changed: discount the old information instead of waiting for forgetting
            d = p.change_discount
            for i in range(9):
                R[i] *= d
                S[i] *= d
            for i in range(3):
                r[i] *= d
            self._since_change_s = 0.0
            # a change of K at theta != theta_eq steps the arm torque like a step of V:
            # restart the filters so that step does not ring through them
            self._start_filters(th, om, text, tq, u)
            self._res_fast = self._res_ms
            return self._estimate(poor=False)
        R[0] = lam * R[0] + z0 * x0 + lam1 * r0[0]
        R[1] = lam * R[1] + z0 * x1
        R[2] = lam * R[2] + z0 * x2
        R[3] = lam * R[3] + z1 * x0
        R[4] = lam * R[4] + z1 * x1 + lam1 * r0[1]
        R[5] = lam * R[5] + z1 * x2
        R[6] = lam * R[6] + z2 * x0
        R[7] = lam * R[7] + z2 * x1
        R[8] = lam * R[8] + z2 * x2 + lam1 * r0[2]
        S[0] = lam * S[0] + z0 * z0 + lam1 * r0[0]
        S[1] = lam * S[1] + z0 * z1
        S[2] = lam * S[2] + z0 * z2
        S[4] = lam * S[4] + z1 * z1 + lam1 * r0[1]
        S[5] = lam * S[5] + z1 * z2
        S[8] = lam * S[8] + z2 * z2 + lam1 * r0[2]
        S[3], S[6], S[7] = S[1], S[2], S[5]
        r[0] = lam * r[0] + z0 * y + lam1 * r0[0] * b0[0]
        r[1] = lam * r[1] + z1 * y + lam1 * r0[1] * b0[1]
        r[2] = lam * r[2] + z2 * y + lam1 * r0[2] * b0[2]
        inv = _inv3(R)
        sol = None if inv is None else _mul3(inv, r)
        k = self._k_from_beta(sol) if sol is not None else math.nan
        if not math.isfinite(k):
            self._restart_ls()  # numerical trouble: start over, keep the held estimate
            return self._estimate(poor=True)
        self._beta = sol
        self._n_upd += 1
        self._res_ms = lam * self._res_ms + lam1 * res * res
        self._k = min(max(k, 0.0), p.k_max_Nm_rad)
        self._k_std = self._std_k(sol, lam, inv)
        self._since_update_s = 0.0
        return self._estimate(poor=False)

    def _std_k(self, beta: list[float], lam: float, inv: list[float]) -> float:
        """Standard error of K: ``sigma^2 dk^T R^-1 S R^-T dk`` (IV covariance, delta method)."""
        g = beta[2]
        d0, d2 = 1.0 / (1.0 - g), (self._ksw + beta[0]) / (1.0 - g) ** 2
        # w = R^-T dk with dk = (d0, 0, d2)
        w = (inv[0] * d0 + inv[6] * d2, inv[1] * d0 + inv[7] * d2, inv[2] * d0 + inv[8] * d2)
        S = self._S
        q = (
            S[0] * w[0] * w[0] + S[4] * w[1] * w[1] + S[8] * w[2] * w[2]
            + 2.0 * (S[1] * w[0] * w[1] + S[2] * w[0] * w[2] + S[5] * w[1] * w[2])
        )
        # exponentially weighted sums: Var = sigma^2 R^-1 (sum lam^2(k-i) z z^T) R^-T ~ S / (1 + lam)
        v = self._res_ms * q / (1.0 + lam)
        return math.sqrt(v) if v >= 0.0 and math.isfinite(v) else math.inf

    def _estimate(self, poor: bool) -> StiffnessEstimate:
        p = self.params
        k = self._k
        valid = (
            self._hands
            and not poor
            and self._n_upd >= p.min_samples
            and self._since_update_s <= p.hold_s
            and self._k_std <= p.max_rel_std * max(k, 0.1 * p.k_threshold_Nm_rad)
        )
        return StiffnessEstimate(
            k_Nm_rad=k,
            valid=valid,
            poor_excitation=poor,
            physical_high=self._hands and k > p.k_threshold_Nm_rad,
            k_std_Nm_rad=self._k_std,
        )


class ProbeParams(BaseModel):
    """Multisine probing torque for the haptic motor (see :func:`probe_torque`)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    amplitude_Nm: float = Field(1.0, ge=0, le=2.0, description="amplitude of each sine [N m]")
    frequencies_hz: tuple[float, ...] = Field((1.6, 2.3, 3.1), min_length=1, description="sine frequencies [Hz]")


def probe_torque(t_s: float, params: ProbeParams | None = None) -> float:
    """Probing torque [N m] at time ``t_s``: a sum of sines with spread phases.

    Non-commensurate frequencies above the estimator's high-pass corner; the
    Schroeder-like phases keep the peak near ``1.6 amplitude`` for three sines.
    Its rate peaks near ``2 pi amplitude sum(f)``, which the controller must fit
    inside its haptic rate budget. Returns 0 for non-finite ``t_s``.
    """
    p = params or ProbeParams()
    if not math.isfinite(t_s):
        return 0.0
    n = len(p.frequencies_hz)
    total = 0.0
    for i, f in enumerate(p.frequencies_hz):
        phase = -math.pi * i * (i + 1) / n
        total += math.sin(2.0 * math.pi * f * t_s + phase)
    return p.amplitude_Nm * total
