"""Deviation H12: why the two driver forms predict opposite takeover-time differences.

The sensitivity's driver-form case (``takeover.study.sensitivity.REGULAR_RECOVERY``) predicts the
proposed method slower than the baseline; the calibrated drivers predict it about even in
Task A. Per form, task and strategy, over the 26 drivers of the shipped population seed (a
default study's trials): the takeover time; the first time alpha_ref reaches 1 (the
assessment's gate); the largest lateral error 3.5-6.5 s after the TOR; the mean share
``T_H / T_ref`` then, where ``|T_ref|`` is above the fallback's threshold; and the part of the
completing 1.5 s hold in which the driver supplies more than T_ref (alpha clipped at 1: an
over-push counts as in band). Then the form's predicted differences (proposed - baseline) of
the takeover time and the T_H SD on population seeds 1-7, as the sensitivity computes them.

About 15 s. ``python tools/evidence/form_prediction.py``
"""

import io
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pandas as pd

from takeover.driver.population import DEFAULT_SEED, default_spec
from takeover.study.config import StudyConfig
from takeover.study.sensitivity import REGULAR_RECOVERY, Case, differences, run_case, updated_spec
from takeover.study.trials import TrialSpec, population_from_spec, run_trial, trial_seed

WINDOW_S = (3.5, 6.5)


def trial(study: StudyConfig, pop, task: str, strategy: str, i: int) -> dict:
    row, pq = run_trial(TrialSpec(0, 0, i, task, strategy, trial_seed(study.seed, task, i)),
                        study.model_dump_json(), pop)
    d = pd.read_parquet(io.BytesIO(pq))
    t = (d.t_s - d.t_s[d.tor_active].iloc[0]).to_numpy()
    t_h, t_ref = d.torque_driver_meas_Nm.to_numpy(), d.torque_ref_Nm.to_numpy()
    w = (t > WINDOW_S[0]) & (t < WINDOW_S[1])
    sized = w & (np.abs(t_ref) >= study.sim.controller.authority.min_torque_ref_Nm)  # where the share is defined
    full = d.alpha_ref.to_numpy() >= 1.0 - 1e-9
    out = {"tt": row["takeover_time_s"], "alpha_ref_1": t[full].min() if full.any() else np.nan,
           "max_ey": np.abs(d.lateral_error_m.to_numpy()[w]).max(), "share": np.mean(t_h[sized] / t_ref[sized]),
           "over": np.nan}
    if row["completed"]:
        end = np.flatnonzero(d.takeover_complete.to_numpy())[0]
        ctrl = study.sim.controller
        hold = slice(end - int(round(ctrl.authority.completion_hold_s / ctrl.control_period_s)), end + 1)
        out["over"] = np.mean(t_h[hold] * np.sign(t_ref[hold]) >= np.abs(t_ref[hold]))
    return out


def main() -> None:
    study = StudyConfig()
    forms = (("calibrated", default_spec()), ("regular recovery", updated_spec(default_spec(), REGULAR_RECOVERY)))
    print("| drivers | task | strategy | takeover time [s] | alpha_ref = 1 at [s] "
          f"| max lateral error {WINDOW_S[0]}-{WINDOW_S[1]} s [m] | mean T_H / T_ref then | hold over-pushed |")
    print("|---|---|---|---|---|---|---|---|")
    for name, spec in forms:
        pop = population_from_spec(spec.model_dump_json(), study.participants, DEFAULT_SEED)
        for task in ("A", "B"):
            for strategy in ("baseline", "proposed"):
                r = pd.DataFrame([trial(study, pop, task, strategy, i) for i in range(1, study.participants + 1)])
                print(f"| {name} | {task} | {strategy} | {r.tt.mean():.2f} +- {r.tt.std():.2f} "
                      f"| {r.alpha_ref_1.mean():.2f} | {r.max_ey.mean():.3f} | {r.share.mean():.2f} "
                      f"| {100 * r.over.mean():.0f} % |", flush=True)
    print()
    print("| population seed | A: tt [s] | A: SD T_H [N m] | B: tt [s] | B: SD T_H [N m] |")
    print("|---|---|---|---|---|")
    with ProcessPoolExecutor(2) as pool:
        for seed in range(1, 8):
            case = Case("completion (H12)", "regular recovery", "driver form", population_seed=seed,
                        spec_update=REGULAR_RECOVERY)
            d = differences(case, run_case(case, study.participants, None, pool)).set_index(["task", "metric"])
            cells = [f"{d.at[(t, m), 'diff_mean']:+.2f}" for t in ("A", "B")
                     for m in ("takeover_time_s", "torque_sd_Nm")]
            print(f"| {seed} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
