"""Identical metrics.csv whatever the executor or the number of jobs."""

import pandas as pd

from takeover.study.runner import METRICS_COLUMNS, run_study


def test_metrics_csv_has_the_issue_columns(tiny_run):
    df = pd.read_csv(tiny_run.out / "metrics.csv")
    assert tuple(df.columns[: len(METRICS_COLUMNS)]) == METRICS_COLUMNS
    assert len(df) == 3 * 2
    # sorted by task, strategy (study order), participant
    assert list(df["strategy"]) == ["automation"] * 3 + ["baseline"] * 3
    assert list(df["participant"]) == [1, 2, 3, 1, 2, 3]
    # paired design: the same seed for a participant under both strategies
    assert (df.groupby("participant")["seed"].nunique() == 1).all()


def test_local_two_jobs_matches_one_job(tmp_path, tiny_cfg, tiny_run):
    res = run_study(tiny_cfg, tmp_path, jobs=2, quiet=True, figures=False)
    assert (tmp_path / "metrics.csv").read_bytes() == (tiny_run.out / "metrics.csv").read_bytes()
    assert (tmp_path / "stats.csv").read_bytes() == (tiny_run.out / "stats.csv").read_bytes()
    assert res.ran == 6


def test_dask_local_cluster_matches(tmp_path, tiny_cfg, tiny_run):
    run_study(tiny_cfg, tmp_path, jobs=2, executor="dask", quiet=True, figures=False, dask_processes=False)
    assert (tmp_path / "metrics.csv").read_bytes() == (tiny_run.out / "metrics.csv").read_bytes()
    assert sorted(p.name for p in (tmp_path / "trials").iterdir()) == \
        sorted(p.name for p in (tiny_run.out / "trials").iterdir())
