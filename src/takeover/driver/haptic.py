"""The arm's answer to the torque it feels on the wheel: stretch reflex and direct haptic control.

The controller assumes eq. 5, ``lambda T_hpt = tau_H dT_H/dt + T_H``. A synthetic driver instead
answers the felt torque through two loops of its own, on top of the arm's intrinsic impedance
(physics, integrated by the plant):

* a **stretch reflex**: a delayed stiffness against the wheel's departure from the angle the arm
  holds, of low gain (Hoult & Cole 2008: a high reflex gain destabilises the driver-steering loop,
  the reflex rejects torque disturbances; loop delay 25-50 ms);
* a **voluntary correction of the help felt on the wheel** ("direct" haptic control, Zhao, Chevrel,
  Claveau & Mars 2020): the driver adds torque in the direction the wheel is helped until the help
  vanishes, integrating what it felt one haptic reaction time ago. Informed that the wheel would
  guide them (as the paper's participants were), drivers go with the guidance; the integral makes a
  driver who feels a steady assistance take over its share. What is felt (``haptic_felt``, H23):
  by default the torque the internal model expects for the wheel's angle less the hands' own, the
  help that proprioception and an efference copy reveal, whichever motor gives it; or the haptic
  motor's torque itself, as the rounds before H23 had it.

Both are written once, in :mod:`takeover.driver.core`.
"""

from takeover.driver.core import HAPTIC_CORRECTION_MAX_NM, HapticCorrection, StretchReflex

__all__ = ["StretchReflex", "HapticCorrection", "HAPTIC_CORRECTION_MAX_NM"]
