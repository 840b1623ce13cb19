"""Study figures: Fig. 4-style time series, Fig. 5/6-style box plots, all participants' paths.

Each function saves ``<stem>.png`` and ``<stem>.pdf`` and returns the PNG path.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path

import numpy as np

__all__ = ["plot_time_series", "plot_boxes", "plot_paths", "pyplot", "BOX_LABELS"]

BOX_LABELS = {
    "takeover_time_s": "takeover time [s]", "torque_sd_Nm": "SD of driver torque [N m]",
    "sw_angle_sd_deg": "SD of steering angle [deg]", "yaw_rate_sd_deg_s": "SD of yaw rate [deg/s]",
}


def pyplot():
    """matplotlib.pyplot on the non-interactive Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, stem: Path) -> Path:
    stem.parent.mkdir(parents=True, exist_ok=True)
    png = stem.with_suffix(".png")
    fig.savefig(png, dpi=100)
    fig.savefig(stem.with_suffix(".pdf"))
    pyplot().close(fig)
    return png


def plot_time_series(traces: Mapping[str, Mapping[str, np.ndarray]], stem: Path, title: str = "",
                     tor_time_s: float | None = None) -> Path:
    """One column per strategy: path, alpha_ref/alpha, haptic torque, driver and
    automation torque, steering-wheel angle, yaw rate (Fig. 4 of the paper)."""
    plt = pyplot()
    names = list(traces)
    fig, ax = plt.subplots(6, len(names), figsize=(5.2 * len(names), 12), sharex="row",
                           squeeze=False, constrained_layout=True)
    for j, name in enumerate(names):
        c = traces[name]
        t = c["t_s"]
        a = ax[0, j]
        a.plot(c["station_m"], c["lane_offset_m"], lw=1.2, label="vehicle")
        a.plot(c["station_m"], c["target_lane_offset_m"], "k--", lw=0.8, label="target lane")
        a.set(title=name, xlabel="station [m]", ylabel="lateral offset [m]")
        a.legend(fontsize=7, loc="best")
        rows = [
            ([("alpha_ref", "alpha_ref"), ("alpha", "alpha")], "authority [-]", 1.0),
            ([("torque_haptic_Nm", "T_hpt")], "haptic torque [N m]", 1.0),
            ([("torque_driver_Nm", "T_H"), ("torque_automation_Nm", "T_A")], "torque [N m]", 1.0),
            ([("sw_angle_rad", "theta_sw")], "steering angle [deg]", 180 / np.pi),
            ([("yaw_rate_rad_s", "yaw rate")], "yaw rate [deg/s]", 180 / np.pi),
        ]
        for i, (series, ylabel, k) in enumerate(rows, start=1):
            a = ax[i, j]
            for col, lab in series:
                a.plot(t, k * np.asarray(c[col]), lw=1, label=lab)
            if tor_time_s is not None:
                a.axvline(tor_time_s, color="grey", lw=0.7, ls=":")
            a.set(ylabel=ylabel, xlabel="t [s]" if i == 5 else None)
            if len(series) > 1:
                a.legend(fontsize=7, loc="best")
    if title:
        fig.suptitle(title)
    return _save(fig, stem)


def plot_boxes(df, task: str, strategies: Iterable[str], stem: Path,
               metrics: Iterable[str] = tuple(BOX_LABELS)) -> Path:
    """Box plots of the paper's four metrics per strategy for one task (Figs. 5-6)."""
    plt = pyplot()
    strategies, metrics = list(strategies), list(metrics)
    d = df[df["task"] == task]
    fig, ax = plt.subplots(1, len(metrics), figsize=(3.2 * len(metrics), 3.6), constrained_layout=True)
    for a, m in zip(np.atleast_1d(ax), metrics):
        data = [d.loc[d["strategy"] == s, m].dropna().to_numpy(float) for s in strategies]
        a.boxplot(data, tick_labels=strategies, showmeans=True)
        a.set(ylabel=BOX_LABELS.get(m, m))
    fig.suptitle(f"Task {task}")
    return _save(fig, stem)


def plot_paths(paths: Mapping[str, Iterable[Path]], stem: Path, lane_lines_m: Iterable[float], title: str = "") -> Path:
    """Lateral offset over station of every participant, one panel per strategy.

    Traces are read one at a time (only the two columns needed).
    """
    import pyarrow.parquet as pq

    plt = pyplot()
    names, lane_lines_m = list(paths), list(lane_lines_m)
    fig, ax = plt.subplots(1, len(names), figsize=(5.2 * len(names), 3.6), sharey=True,
                           squeeze=False, constrained_layout=True)
    for a, name in zip(ax[0], names):
        for p in paths[name]:
            tb = pq.read_table(p, columns=["station_m", "lane_offset_m"])
            a.plot(tb.column(0).to_numpy(), tb.column(1).to_numpy(), lw=0.6, alpha=0.7)
        for y in lane_lines_m:
            a.axhline(y, color="k", lw=0.6, ls="--")
        a.set(title=name, xlabel="station [m]", ylabel="lateral offset [m]")
    if title:
        fig.suptitle(title)
    return _save(fig, stem)
