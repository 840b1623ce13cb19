"""takeover: safe, smooth handover of steering from automation to a human driver.

Implements the two-phase haptic takeover method of Lv et al. (lane-keeping MPC,
driver-state assessment, authority allocation, predictive guidance and assistance)
together with a closed-loop simulator, synthetic drivers and study tooling.
"""

import os as _os

# The dense problems here are tiny (<= 20 x 20): BLAS threads only add latency,
# and on a loaded machine they oversubscribe the cores (seen: 7 ms per expm).
for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    _os.environ.setdefault(_v, "1")

__version__ = "0.1.0"
__all__ = ["__version__"]
