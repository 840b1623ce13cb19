"""Report, tables and figures of the tiny study."""

import pandas as pd

from takeover.study.stats import STATS_COLUMNS


def test_stats_csv(tiny_run):
    st = pd.read_csv(tiny_run.out / "stats.csv")
    assert tuple(st.columns) == STATS_COLUMNS
    assert set(st["strategy_a"]) == {"automation"} and set(st["strategy_b"]) == {"baseline"}
    assert "takeover_time_s" in set(st["metric"]) and "sdlp_m" in set(st["metric"])


def test_report_files_and_tables(tiny_run):
    out = tiny_run.out
    md = (out / "report.md").read_text()
    html = (out / "report.html").read_text()
    for heading in ("Aggregate against the paper's baseline", "Supplementary Table layout", "Statistics"):
        assert heading in md and heading in html
    # the paper's Task B baseline, from its per-participant table and from its text
    assert "7.88 ± 0.80" in md and "7.9 ± 0.8" in md
    # one row per participant plus the mean ± SD row in the per-participant table
    table = md.split("Supplementary Table layout")[1].split("###")[0]
    assert sum(line.startswith(("| 1 |", "| 2 |", "| 3 |", "| mean ± SD |")) for line in table.splitlines()) == 4
    assert html.count("data:image/png;base64,") == 3
    assert "src=\"figures/" not in html
    for stem in ("timeseries_B", "boxplots_B", "paths_B"):
        for ext in (".png", ".pdf"):
            assert (out / "figures" / f"{stem}{ext}").stat().st_size > 1000


def test_trials_are_parquet_traces(tiny_run):
    from takeover.sim.trace import TRACE_COLUMNS, Trace

    tr = Trace.from_parquet(tiny_run.out / "trials" / "B_baseline_0002.parquet")
    assert set(TRACE_COLUMNS) <= set(tr.columns)
    assert tr.meta["participant"] == 2
    assert abs(tr["t_s"][-1] - 9.0) < 1e-9
