"""Neuromuscular arms (eq. 1): stiffness build-up after hands-on, damping, inertia."""

from __future__ import annotations

import math

from takeover.vehicle.plant import HandImpedance

__all__ = ["stiffness", "arm_impedance"]

# The plant caches its exact discretisation per impedance; a coarse grid keeps
# the cache hit rate high while K rises (0.05 N m/rad is far below what the
# controller's estimator resolves).
_K_STEP, _B_STEP = 0.05, 0.01


def stiffness(t_since_hands_s: float, k_relaxed: float, k_active: float, tau_s: float) -> float:
    """Arm stiffness K [N m/rad] ``t`` seconds after hands-on: first-order rise."""
    if t_since_hands_s <= 0:
        return k_relaxed
    return k_active - (k_active - k_relaxed) * math.exp(-t_since_hands_s / tau_s)


def arm_impedance(k: float, damping_ratio: float, inertia_kgm2: float, angle_eq_rad: float,
                  torque_active_Nm: float) -> HandImpedance:
    """Hand impedance with damping ``B = 2 zeta sqrt(K J)`` (co-contraction raises both)."""
    kq = round(k / _K_STEP) * _K_STEP
    b = 2.0 * damping_ratio * math.sqrt(kq * max(inertia_kgm2, 0.02))
    bq = round(b / _B_STEP) * _B_STEP
    return HandImpedance(stiffness_Nm_rad=kq, damping_Nms_rad=bq, inertia_kgm2=inertia_kgm2,
                         angle_eq_rad=angle_eq_rad, torque_active_Nm=torque_active_Nm)
