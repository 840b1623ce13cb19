"""The paper's qualitative claims for the proposed arm, and whether a set of paired statistics bears them out.

The claims are the test of the model, never its input: nothing is fitted to them.
"""

from __future__ import annotations

import pandas as pd

from takeover.study.paper import METRIC_LABELS
from takeover.study.stats import ALPHA

__all__ = ["CLAIMS", "claim_holds", "claims_rows"]

#: The paper's qualitative results for the proposed arm (Results; Discussion), per task:
#: (metric, what it says). "lower": proposed - baseline < 0 with paired p < 0.01;
#: "similar": |mean difference| at most half the baseline's across-participant SD.
CLAIMS = (
    ("takeover_time_s", "lower"), ("torque_sd_Nm", "lower"), ("sw_angle_sd_deg", "lower"),
    ("yaw_rate_sd_deg_s", "lower"), ("torque_mean_Nm", "similar"), ("sw_angle_mean_deg", "similar"),
)


def claim_holds(row: pd.Series, what: str) -> bool:
    """Whether one paired comparison (a row of ``stats.csv``, a = baseline, b = proposed) bears out ``what``."""
    if what == "lower":
        return bool(row["diff_mean"] < 0 and row["p"] < ALPHA)
    return bool(abs(row["diff_mean"]) <= 0.5 * row["sd_a"])


def claims_rows(stats: pd.DataFrame) -> pd.DataFrame:
    """Each claim per task of a study's baseline -> proposed comparisons (empty if it has none)."""
    s = stats[(stats["strategy_a"] == "baseline") & (stats["strategy_b"] == "proposed")]
    rows = []
    for task in dict.fromkeys(s["task"]):
        for m, what in CLAIMS:
            r = s[(s["task"] == task) & (s["metric"] == m)]
            if len(r):
                r = r.iloc[0]
                rows.append({"task": task, "metric": METRIC_LABELS[m], "paper": what,
                             "proposed - baseline": f"{r['diff_mean']:+.3f}", "p (t)": f"{r['p']:.2g}",
                             "reproduced": "yes" if claim_holds(r, what) else "no"})
    return pd.DataFrame(rows)
