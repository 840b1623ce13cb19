"""takeover: safe, smooth handover of steering from automation to a human driver.

Implements the two-phase haptic takeover method of Lv et al. (lane-keeping MPC,
driver-state assessment, authority allocation, predictive guidance and assistance)
together with a closed-loop simulator, synthetic drivers and study tooling.
"""

__version__ = "0.1.0"
__all__ = ["__version__"]
