"""Paired statistics between strategies: mean +- SD, paired t-test, Cohen's d_z."""

from __future__ import annotations

import itertools
import math
import warnings

import numpy as np
import pandas as pd
from scipy import stats

__all__ = ["ALPHA", "STAT_METRICS", "STATS_COLUMNS", "paired_stats", "summary_table"]

#: Significance level (the paper's).
ALPHA = 0.01

#: Numeric per-trial metrics that get paired statistics.
STAT_METRICS = (
    "takeover_time_s", "torque_mean_Nm", "torque_sd_Nm", "sw_angle_mean_deg", "sw_angle_sd_deg",
    "yaw_rate_mean_deg_s", "yaw_rate_sd_deg_s", "max_abs_lateral_error_m", "sdlp_m",
    "reversal_rate_per_min", "max_abs_lateral_accel_m_s2",
)


#: ``stats.csv`` columns, in order.
STATS_COLUMNS = ("task", "metric", "strategy_a", "strategy_b", "mean_a", "sd_a", "mean_b", "sd_b",
                 "n_pairs", "mean_diff", "sd_diff", "t", "p", "cohens_dz", "significant")


def _pair(a: np.ndarray, b: np.ndarray) -> dict:
    ok = np.isfinite(a) & np.isfinite(b)
    a, b = a[ok], b[ok]
    n = int(len(a))
    d = b - a
    out = {"n_pairs": n, "mean_diff": float(np.mean(d)) if n else math.nan,
           "sd_diff": float(np.std(d, ddof=1)) if n > 1 else math.nan}
    if n > 1 and out["sd_diff"] > 0:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = stats.ttest_rel(b, a)
        out.update(t=float(res.statistic), p=float(res.pvalue), cohens_dz=out["mean_diff"] / out["sd_diff"])
    else:
        out.update(t=math.nan, p=math.nan, cohens_dz=math.nan)
    out["significant"] = bool(out["p"] < ALPHA) if not math.isnan(out["p"]) else False
    return out


def paired_stats(df: pd.DataFrame, strategies: list[str] | None = None,
                 metrics: tuple[str, ...] = STAT_METRICS) -> pd.DataFrame:
    """One row per task, metric and strategy pair ``(a, b)``, ``a`` listed first.

    Differences are ``b - a`` per participant over the participants with finite values
    under both (a trial that never completed has no takeover time and drops out of that
    pair only). ``t`` and ``p`` are :func:`scipy.stats.ttest_rel` (two-sided) of b
    against a; ``cohens_dz`` is the mean difference over its SD; ``significant`` is
    ``p < 0.01``. Means and SDs per strategy use all finite values (ddof = 1).
    """
    strategies = list(strategies or dict.fromkeys(df["strategy"]))
    rows = []
    for task in dict.fromkeys(df["task"]):
        dt = df[df["task"] == task]
        wide = {s: dt[dt["strategy"] == s].set_index("participant").sort_index() for s in strategies}
        for metric in metrics:
            for a, b in itertools.combinations(strategies, 2):
                pa, pb = wide[a], wide[b]
                common = pa.index.intersection(pb.index)
                va = pa.loc[common, metric].to_numpy(float)
                vb = pb.loc[common, metric].to_numpy(float)
                xa, xb = pa[metric].to_numpy(float), pb[metric].to_numpy(float)
                xa, xb = xa[np.isfinite(xa)], xb[np.isfinite(xb)]
                rows.append({
                    "task": task, "metric": metric, "strategy_a": a, "strategy_b": b,
                    "mean_a": float(np.mean(xa)) if len(xa) else math.nan,
                    "sd_a": float(np.std(xa, ddof=1)) if len(xa) > 1 else math.nan,
                    "mean_b": float(np.mean(xb)) if len(xb) else math.nan,
                    "sd_b": float(np.std(xb, ddof=1)) if len(xb) > 1 else math.nan,
                    **_pair(va, vb),
                })
    return pd.DataFrame(rows, columns=list(STATS_COLUMNS))


def summary_table(df: pd.DataFrame, strategies: list[str] | None = None) -> pd.DataFrame:
    """Per task and strategy: trial counts, completed trials and lane departures."""
    strategies = list(strategies or dict.fromkeys(df["strategy"]))
    rows = []
    for task in dict.fromkeys(df["task"]):
        for s in strategies:
            d = df[(df["task"] == task) & (df["strategy"] == s)]
            rows.append({"task": task, "strategy": s, "trials": int(len(d)),
                         "completed": int(d["completed"].astype(bool).sum()),
                         "not_completed": int((~d["completed"].astype(bool)).sum()),
                         "lane_departures": int(d["lane_departure"].astype(bool).sum())})
    return pd.DataFrame(rows)
