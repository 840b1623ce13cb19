"""Paired statistics against scipy directly."""

import math

import numpy as np
import pandas as pd
from hypothesis import given, settings, strategies as st
from scipy import stats

from takeover.study.stats import ALPHA, STATS_COLUMNS, paired_stats, summary_table


def _df(a, b, metric="takeover_time_s"):
    rows = []
    for s, vals in (("base", a), ("prop", b)):
        for i, v in enumerate(vals, start=1):
            rows.append({"task": "A", "strategy": s, "participant": i, metric: v,
                         "completed": not math.isnan(v), "lane_departure": False})
    return pd.DataFrame(rows)


def test_matches_scipy_ttest_rel_and_dz():
    rng = np.random.default_rng(1)
    a = rng.normal(8, 0.6, 26)
    b = a - 1.0 + rng.normal(0, 0.4, 26)
    r = paired_stats(_df(a, b), ["base", "prop"], metrics=("takeover_time_s",)).iloc[0]
    ref = stats.ttest_rel(b, a)
    assert math.isclose(r["t"], ref.statistic, rel_tol=1e-12)
    assert math.isclose(r["p"], ref.pvalue, rel_tol=1e-12)
    d = b - a
    assert math.isclose(r["cohens_dz"], d.mean() / d.std(ddof=1), rel_tol=1e-12)
    assert math.isclose(r["mean_a"], a.mean()) and math.isclose(r["sd_b"], b.std(ddof=1))
    assert r["significant"] == (ref.pvalue < ALPHA)
    assert r["n_pairs"] == 26


def test_pairs_with_a_missing_value_drop_out_of_that_pair_only():
    a = np.array([8.0, 7.5, 8.2, 9.0, 7.7])
    b = np.array([6.0, math.nan, 6.5, 7.1, 6.2])
    r = paired_stats(_df(a, b), ["base", "prop"], metrics=("takeover_time_s",)).iloc[0]
    keep = np.isfinite(b)
    ref = stats.ttest_rel(b[keep], a[keep])
    assert r["n_pairs"] == 4
    assert math.isclose(r["p"], ref.pvalue, rel_tol=1e-12)
    assert math.isclose(r["mean_a"], a.mean())          # all of a's values
    counts = summary_table(_df(a, b), ["base", "prop"])
    assert counts.set_index("strategy").loc["prop", "not_completed"] == 1


def test_no_variation_gives_nan_not_an_error():
    a = np.array([1.0, 2.0, 3.0])
    r = paired_stats(_df(a, a + 1.0), ["base", "prop"], metrics=("takeover_time_s",)).iloc[0]
    assert math.isnan(r["t"]) and math.isnan(r["p"]) and not r["significant"]
    assert list(paired_stats(_df(a, a), ["base", "prop"], metrics=("takeover_time_s",)).columns) == list(STATS_COLUMNS)


@settings(max_examples=30, deadline=None)
@given(st.lists(st.tuples(st.floats(-50, 50), st.floats(-50, 50)), min_size=3, max_size=30))
def test_t_sign_follows_the_mean_difference(pairs):
    a = np.array([p[0] for p in pairs])
    b = np.array([p[1] for p in pairs])
    r = paired_stats(_df(a, b), ["base", "prop"], metrics=("takeover_time_s",)).iloc[0]
    if np.isfinite(r["t"]) and abs(r["mean_diff"]) > 1e-9:
        assert np.sign(r["t"]) == np.sign(r["mean_diff"]) == np.sign(r["cohens_dz"])
        assert 0.0 <= r["p"] <= 1.0
