"""Deviation H12: does the straight-road fallback's angle band decide where Task B's hold breaks?

Where ``|T_ref|`` is below 0.25 N m the share ``T_H / T_ref`` is replaced by the angle band of
deviation C2 (hands on, wheel within 2 deg of the steady angle for the path's curvature). In
Task B that is the lane change's zero crossings of ``T_ref``. Three measurements, baseline only:

* **Why holds break.** Every exit of alpha from [0.9, 1] after at least 0.2 s inside it, before
  completion, classed by the stretch out of the band that follows: ``band`` (all of it with
  ``|T_ref|`` below the threshold: a wider angle band could have kept the hold), ``sign`` (part of
  it with ``T_H`` opposite to a larger ``T_ref``, where the share is 0) or ``short`` (otherwise:
  same sign, below 90 %). And how long after ``T_ref`` the driver's torque changes sign at the
  counter-steer. Shipped drivers and H12's regular (quiet, under-supplied) drivers at
  awareness 3.5 s, with the extra delay after hands-on as fitted and at its floor; Task B, the
  shipped population seed, four trial seeds.
* **The automation alone.** How far its own lane change (no driver) leaves the band where
  ``|T_ref|`` is small, and for how long ``|T_ref|`` stays below the threshold around the
  counter-steer's zero crossing.
* **The band widened.** The rows of ``sharp_recovery.py`` with the band at 2 (shipped), 3 and
  4 deg: both tasks' takeover times, the within-participant SD, Task B's mean T_H and
  wheel-angle SD, and the calibration's objective over its four fit seeds. Nothing is refitted.

About a minute on 2 cores. ``python tools/evidence/fallback_band.py``
"""

import io
from collections import Counter
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pandas as pd
from sharp_recovery import prompt, row, under_supplied

import takeover.study.calibration as calibration
from takeover.driver.population import default_spec
from takeover.road.library import load_scenario
from takeover.sim.simulator import simulate
from takeover.study.calibration import CalibrationConfig, read_baseline_csv
from takeover.study.config import StudyConfig
from takeover.study.trials import TrialSpec, population_from_spec, run_trial, trial_seed
from takeover.vehicle.steady_state import steady_state

BANDS_DEG = (2.0, 3.0, 4.0)
TRIAL_SEEDS = 4
MIN_RUN_S = 0.2
SHIPPED_STUDY_CONFIG = calibration.study_config


def automation_alone(band_deg: float = 2.0) -> str:
    """The automation's own Task B lane change against the fallback's band."""
    st = SHIPPED_STUDY_CONFIG(CalibrationConfig())
    scenario = load_scenario("B")
    d = simulate(scenario, "automation", None, 0, st.sim).to_frame()
    t = (d.t_s - d.t_s[d.tor_active].iloc[0]).to_numpy()
    rad_per_curvature = steady_state(st.sim.vehicle, scenario.speed_m_s, 1e-3).sw_angle_rad / 1e-3
    err = np.degrees(d.sw_angle_rad.to_numpy() - rad_per_curvature * d.curvature_1_m.to_numpy())
    small = np.abs(d.torque_ref_Nm.to_numpy()) < st.sim.controller.authority.min_torque_ref_Nm
    out = small & (np.abs(err) > band_deg)
    mid = small & (t > 5.0) & (t < 8.0)
    outside = f"{t[out].min():.2f}-{t[out].max():.2f} s" if out.any() else "never"
    return (f"automation alone: |theta - theta_ss| at most {np.abs(err[small]).max():.2f} deg where |T_ref| is small; "
            f"outside {band_deg:g} deg for {out.sum()} samples ({outside}); |T_ref| small from "
            f"{t[mid].min():.2f} to {t[mid].max():.2f} s around the counter-steer's zero crossing")


def study_with_band(cfg: CalibrationConfig, band_deg: float, seed: int | None = None) -> StudyConfig:
    """The calibration's study with the fallback's angle band at ``band_deg``."""
    st = SHIPPED_STUDY_CONFIG(cfg, seed)
    ctrl = st.sim.controller
    ctrl = ctrl.model_copy(update={"authority": ctrl.authority.model_copy(update={"angle_band_deg": band_deg})})
    return st.model_copy(update={"sim": st.sim.model_copy(update={"controller": ctrl})})


def _counter_steer_lag(t: np.ndarray, t_ref: np.ndarray, t_h: np.ndarray) -> float:
    """Seconds from T_ref's first + to - crossing after 5 s to T_H's (0.2 s moving mean); NaN if none."""
    k = max(int(round(0.2 / (t[1] - t[0]))), 1)
    t_h_mean = np.convolve(t_h, np.ones(k) / k, mode="same")
    late = t > 5.0
    ref_x = np.flatnonzero(late[1:] & (t_ref[:-1] > 0) & (t_ref[1:] <= 0))
    if not len(ref_x):
        return float("nan")
    h_x = np.flatnonzero((t[1:] >= t[ref_x[0]] - 1.0) & (t_h_mean[:-1] > 0) & (t_h_mean[1:] <= 0))
    return float(t[h_x[0]] - t[ref_x[0]]) if len(h_x) else float("nan")


def _breaks(job: tuple) -> tuple[list[tuple[float, str]], float]:
    spec_json, study_json, i = job
    st = StudyConfig.model_validate_json(study_json)
    pop = population_from_spec(spec_json, st.participants, st.population_seed)
    _, pq = run_trial(TrialSpec(0, 0, i, "B", "baseline", trial_seed(st.seed, "B", i)), study_json, pop)
    d = pd.read_parquet(io.BytesIO(pq))
    t = (d.t_s - d.t_s[d.tor_active].iloc[0]).to_numpy()
    a, t_ref = d.alpha.to_numpy(), d.torque_ref_Nm.to_numpy()
    t_h, done = d.torque_driver_meas_Nm.to_numpy(), d.takeover_complete.to_numpy()
    threshold = st.sim.controller.authority.min_torque_ref_Nm
    inside = (a >= 0.9) & (a <= 1.0)
    small = np.abs(t_ref) < threshold
    opposite = (t_h * t_ref < 0) & ~small
    out, run, j, n = [], 0, 0, int(np.argmax(done)) if done.any() else len(a)
    while j < n:
        if inside[j]:
            run, j = run + 1, j + 1
            continue
        end = j
        while end < n and not inside[end]:
            end += 1
        if run * st.sim.controller.control_period_s >= MIN_RUN_S - 1e-9:
            cause = "band" if small[j:end].all() else ("sign" if opposite[j:end].any() else "short")
            out.append((float(t[j]), cause))
        run, j = 0, end
    return out, _counter_steer_lag(t, t_ref, t_h)


def break_table(name: str, spec, cfg: CalibrationConfig, pool) -> tuple[list[str], str]:
    studies = [study_with_band(cfg.model_copy(update={"study_seed": k}), 2.0).model_dump_json()
               for k in range(TRIAL_SEEDS)]
    jobs = [(spec.model_dump_json(), st, i) for st in studies for i in range(1, cfg.n + 1)]
    results = list(pool.map(_breaks, jobs))
    found = [b for trial, _ in results for b in trial]
    lag = np.array([x for _, x in results])
    lines = []
    for lo in range(3, 11):
        c = Counter(cause for t, cause in found if lo <= t < lo + 1)
        lines.append(f"| {name} | {lo}-{lo + 1} | {c['band']} | {c['sign']} | {c['short']} |")
    lag_text = (f"{name}: T_H crosses zero {np.nanmean(lag):.2f} +- {np.nanstd(lag, ddof=1):.2f} s after T_ref "
                f"at the counter-steer ({np.isfinite(lag).sum()} of {len(lag)} trials)")
    return lines, lag_text


def main() -> None:
    cfg = CalibrationConfig()
    paper = read_baseline_csv()
    base = default_spec()
    regular = under_supplied(base, 3.5)
    print(automation_alone())
    with ProcessPoolExecutor(cfg.workers) as pool:
        print(f"Task B hold breaks after >= {MIN_RUN_S} s in band, {TRIAL_SEEDS} trial seeds x {cfg.n} drivers, "
              "band 2 deg")
        print("| drivers | s after the TOR | band | sign | short |")
        print("|---|---|---|---|---|")
        lags = []
        for name, spec in (("shipped", base), ("regular (under-supplied, awareness 3.5 s)", regular),
                           ("regular, prompt (unaware delay at its floor)", prompt(base, 3.5))):
            lines, lag_text = break_table(name, spec, cfg, pool)
            print("\n".join(lines), flush=True)
            lags.append(lag_text)
        print("\n".join(lags))
        print()
        print("| angle band [deg] | drivers | Task A tt [s] | A within-participant SD [s] | Task B tt [s] "
              "| B within-participant SD [s] | A torque onset [s] | B mean T_H [N m] | B wheel-angle SD [deg] "
              "| objective |")
        print("|---|---|---|---|---|---|---|---|---|---|")
        for band in BANDS_DEG:
            calibration.study_config = lambda c, s=None, b=band: study_with_band(c, b, s)
            try:
                for name, spec in (("shipped", base), ("regular", regular)):
                    print(f"| {band:g} " + row(name, spec, cfg, paper, pool), flush=True)
            finally:
                calibration.study_config = SHIPPED_STUDY_CONFIG


if __name__ == "__main__":
    main()
