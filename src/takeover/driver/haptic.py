"""The driver's true response to the haptic torque felt on the wheel.

The controller assumes eq. 5, ``lambda T_hpt = tau_H dT_H/dt + T_H``. A
synthetic driver follows a fraction ``compliance`` of the same first-order
law with its own ``lambda`` and ``tau_H``; the rest of the haptic torque it
simply yields to through its arm impedance (that part is physics, in the plant).
"""

from __future__ import annotations

import math

__all__ = ["HapticFollower"]


class HapticFollower:
    """First-order follower ``tau dF/dt = lambda T_hpt - F``; output ``compliance * F``."""

    def __init__(self, compliance: float, gain: float, tau_s: float):
        self.compliance, self.gain, self.tau_s = compliance, gain, tau_s
        self.state_Nm = 0.0

    def reset(self) -> None:
        self.state_Nm = 0.0

    def step(self, torque_haptic_Nm: float, dt_s: float) -> float:
        """Advance one period (exact for a constant input) and return the followed torque [N m]."""
        if self.compliance == 0.0:
            return 0.0
        a = math.exp(-dt_s / self.tau_s)
        self.state_Nm = a * self.state_Nm + (1.0 - a) * self.gain * torque_haptic_Nm
        return self.compliance * self.state_Nm
