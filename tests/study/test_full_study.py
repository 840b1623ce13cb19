"""The paper's protocol at full size (slow: run with -m slow)."""

import numpy as np
import pandas as pd
import pytest

from takeover.cli import main


@pytest.mark.slow
def test_reproduce_full(tmp_path, capsys):
    out = tmp_path / "results"
    assert main(["reproduce", "--out", str(out), "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "paper baseline" in text and "sim proposed" in text
    df = pd.read_csv(out / "metrics.csv")
    assert len(df) == 26 * 2 * 2
    assert set(df["strategy"]) == {"baseline", "proposed"}
    st = pd.read_csv(out / "stats.csv")
    tt = st[(st["metric"] == "takeover_time_s")]
    assert len(tt) == 2 and np.isfinite(tt["mean_a"]).all()
    assert (out / "report.html").stat().st_size > 10_000
