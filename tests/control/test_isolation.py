"""The live controller stands alone: no simulator, scenario, driver or study code."""

import subprocess
import sys

FORBIDDEN = ("takeover.sim", "takeover.road", "takeover.driver", "takeover.study", "takeover.metrics",
             "takeover.plots", "pandas", "matplotlib")


def test_controller_imports_nothing_from_the_simulation_side():
    code = (
        "import sys\n"
        "from takeover.control.controller import TakeoverController\n"
        "from takeover.control.types import Measurement\n"
        "c = TakeoverController(strategy='proposed')\n"
        "c.step(Measurement(t_s=0.0))\n"
        "print('\\n'.join(sorted(sys.modules)))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout.split()
    loaded = [m for m in out if any(m == f or m.startswith(f + ".") for f in FORBIDDEN)]
    assert loaded == []
    assert "takeover.control.controller" in out
