"""Compact terminal summary of a study (rich), with the paper's baseline side by side."""

from __future__ import annotations

import numpy as np
import pandas as pd

from takeover.study.paper import TABLE_METRICS, paper_aggregate

__all__ = ["SHORT_LABELS", "summary_rows", "print_summary"]

#: Compact metric names for the terminal.
SHORT_LABELS = {
    "takeover_time_s": "takeover s", "torque_mean_Nm": "T_H mean Nm", "torque_sd_Nm": "T_H SD Nm",
    "sw_angle_mean_deg": "angle mean deg", "sw_angle_sd_deg": "angle SD deg",
    "yaw_rate_mean_deg_s": "yaw mean deg/s", "yaw_rate_sd_deg_s": "yaw SD deg/s",
}


def summary_rows(df: pd.DataFrame, st: pd.DataFrame, strategies: list[str]) -> list[list[str]]:
    """Rows: task, metric, paper baseline, each strategy (mean ± SD), p of the first pair."""
    agg = paper_aggregate().set_index(["task", "metric"])
    rows = []
    for task in dict.fromkeys(df["task"]):
        d = df[df["task"] == task]
        for m in TABLE_METRICS:
            paper = (f"{agg.loc[(task, m), 'mean']:.2f} ± {agg.loc[(task, m), 'sd']:.2f}"
                     if (task, m) in agg.index else "")
            cells = []
            for s in strategies:
                x = d.loc[d["strategy"] == s, m].to_numpy(float)
                x = x[np.isfinite(x)]
                cells.append(f"{x.mean():.2f} ± {x.std(ddof=1):.2f}" if len(x) > 1 else "n/a")
            p = ""
            if len(strategies) > 1:
                r = st[(st["task"] == task) & (st["metric"] == m) & (st["strategy_a"] == strategies[0])
                       & (st["strategy_b"] == strategies[1])]
                if len(r) and np.isfinite(r["p"].iloc[0]):
                    p = f"{r['p'].iloc[0]:.2g}" + (" *" if bool(r["significant"].iloc[0]) else "")
            rows.append([str(task), SHORT_LABELS[m], paper, *cells, p])
    return rows


def print_summary(df: pd.DataFrame, st: pd.DataFrame, counts: pd.DataFrame, strategies: list[str],
                  out: str) -> None:
    """Print the aggregate table and the trial counts."""
    from rich.console import Console
    from rich.table import Table

    table = Table(title="mean ± SD across participants; p: paired t-test, * p < 0.01",
                  padding=(0, 1), pad_edge=False)
    for c in ["task", "metric", "paper baseline", *[f"sim {s}" for s in strategies], "p"]:
        table.add_column(c, justify="left" if c in ("task", "metric") else "right", no_wrap=True)
    for row in summary_rows(df, st, strategies):
        table.add_row(*row)
    con = Console(width=max(Console().width, 100))
    con.print(table)
    done = ", ".join(f"{r.task}/{r.strategy} {r.completed}/{r.trials}" for r in counts.itertuples())
    deps = int(counts["lane_departures"].sum())
    con.print(f"completed takeovers: {done}; lane departures: {deps}; outputs in {out}")
