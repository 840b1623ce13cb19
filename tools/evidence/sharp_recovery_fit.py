"""Deviation H12: the calibration's search when the recovery after hands-on may be sharp and regular.

The calibration exactly (`takeover.study.calibration.search`, its objective, seeds and budget)
with two changes to the model it fits: the awareness recovery has ten stages instead of three
(nearly a fixed delay), and the awareness time's coefficient of variation joins the thirteen
hyper-parameters (inside [0.05, 0.6]; 0.27 is fixed in the shipped model). Prints every
evaluation, the best point, each fit seed's takeover times and the trial-to-trial spread.
Baseline only, as the calibration.

``python tools/evidence/sharp_recovery_fit.py`` (about 12 minutes on 2 cores): the whole search.
``python tools/evidence/sharp_recovery_fit.py --regular`` (about 9 minutes): the Nelder-Mead stage
alone (150 evaluations, `takeover.study.calibration.polish`), started from the regular,
under-supplied drivers of ``sharp_recovery.py`` (awareness 3.5 s, SD 0.3 s; feel and aim errors
-0.3; over-correction 0.3; quieter noise) instead of the Latin-hypercube sample's best.
``--bound`` (with either): the objective also counts the bound the paper's across-participant SD
puts on the trial-to-trial spread, ``4 max(0, ln(within / paper SD))^2`` per task (the weight of the
takeover time's SD term), the within-participant SD over ``BOUND_REPEATS`` trial seeds of the
shipped population seed (about twice as long).
"""

import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from takeover.driver.spec import PopulationSpec
from takeover.study.calibration import (CalibrationConfig, fit_objective, polish, read_baseline_csv, search,
                                        trial_spread)
from takeover.study.calibration_report import load_shipped
from takeover.study.calibration_space import HYPERS, Hyper, apply_hyper, bounds

BOUND_REPEATS = 4
BOUND_WEIGHT = 4.0
HYPERS_SHARP = HYPERS + (Hyper("adaptation_tau_cv", "awareness_tau_s", "cv", 0.05, 0.6,
                               "individual differences (Körber et al. 2015)"),)
#: the regular, under-supplied drivers of ``sharp_recovery.py``; the shipped fit for the rest
REGULAR = {**load_shipped()["calibration"]["hyper"], "adaptation_tau_mean_s": 3.5, "adaptation_tau_cv": 0.3 / 3.5,
           "overcorrection_mean": 0.3, "overcorrection_cv": 0.05 / 0.3, "feel_error_mean": -0.3,
           "steer_scale_error_mean": -0.3, "signal_noise_unaware_mean": 0.2, "remnant_unaware_mean_Nm": 0.1}


def bound_penalty(spec: PopulationSpec, cfg: CalibrationConfig, pool, paper) -> float:
    """``BOUND_WEIGHT max(0, ln(within / paper SD))^2`` summed over the tasks."""
    spread = trial_spread(spec, cfg.model_copy(update={"repeats": BOUND_REPEATS}), pool, paper)
    return BOUND_WEIGHT * sum(max(0.0, float(np.log(r["within_sd"] / r["paper_sd"]))) ** 2 for r in spread.values())


def main() -> None:
    bound = "--bound" in sys.argv[1:]
    cfg = CalibrationConfig()
    paper = read_baseline_csv()
    base = PopulationSpec(awareness_stages=10)
    lo, hi = bounds(HYPERS_SHARP)
    n = 0
    with ProcessPoolExecutor(cfg.workers) as pool:
        def evaluate(x) -> float:
            nonlocal n
            x = np.clip(np.asarray(x, float), lo, hi)
            spec = apply_hyper(base, x, HYPERS_SHARP)
            f, _ = fit_objective(spec, cfg, pool, paper)
            if bound:
                f += bound_penalty(spec, cfg, pool, paper)
            n += 1
            print(n, round(f, 3), np.round(x, 3).tolist(), flush=True)
            return f

        if "--regular" in sys.argv[1:]:
            x = polish(evaluate, [REGULAR[h.name] for h in HYPERS_SHARP], lo, hi, 150).x
        else:
            x = search(evaluate, lo, hi, cfg)
        spec = apply_hyper(base, x, HYPERS_SHARP)
        f, per_seed = fit_objective(spec, cfg, pool, paper)
        print("best:", round(f, 2),
              {h.name: round(float(v), 3) for h, v in zip(HYPERS_SHARP, x)})
        for seed, s in per_seed.items():
            print(seed, {t: (round(s[t]["takeover_time_s"]["sim_mean"], 2), round(s[t]["takeover_time_s"]["sim_sd"], 2),
                             round(s[t]["ks_pvalue"], 3)) for t in cfg.tasks})
        spread = trial_spread(spec, cfg, pool, paper)
        print("within-participant SD:", {t: round(r["within_sd"], 2) for t, r in spread.items()})


if __name__ == "__main__":
    main()
