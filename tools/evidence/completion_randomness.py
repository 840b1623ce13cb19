"""Deviation H10's bound on the takeover-time spread: how much of it is trial-to-trial chance?

The calibration's check (`takeover.study.calibration.trial_spread`, also in docs/calibration.md)
on the shipped population, and on the same drivers with the unaware-phase noise switched off
(``signal_noise_unaware`` at zero, ``remnant_unaware_Nm`` at 1e-12 N m: a log-normal needs a
positive mean). Each of the 26 baseline drivers drives both tasks under ten trial seeds. With
one trial per participant, the variance across participants is the variance of the
participants' means plus the within-participant variance, so the paper's across-participant SD
bounds the within-participant SD its drivers can have had. Baseline only; about 10 s.

``python tools/evidence/completion_randomness.py``
"""

from concurrent.futures import ProcessPoolExecutor

from takeover.driver.population import default_spec
from takeover.study.calibration import CalibrationConfig, trial_spread


def main() -> None:
    cfg = CalibrationConfig()
    spec = default_spec()
    quiet = spec.model_copy(update={
        "remnant_unaware_Nm": spec.remnant_unaware_Nm.model_copy(update={"mean": 1e-12, "sd": 0.0}),
        "signal_noise_unaware": spec.signal_noise_unaware.model_copy(update={"mean": 0.0, "sd": 0.0})})
    print("| task | drivers | within-participant SD [s] | SD of participant means [s] | paper's SD [s] "
          "| trials faster than the paper's fastest | trials slower than the paper's slowest | trials incomplete |")
    print("|---|---|---|---|---|---|---|---|")
    with ProcessPoolExecutor(cfg.workers) as pool:
        rows = {name: trial_spread(s, cfg, pool) for name, s in (("shipped", spec), ("no unaware noise", quiet))}
    for task in cfg.tasks:
        for name, spread in rows.items():
            r = spread[task]
            print(f"| {task} | {name} | {r['within_sd']:.2f} | {r['means_sd']:.2f} | {r['paper_sd']:.2f} | "
                  f"{r['faster_than_paper']:.0%} | {r['slower_than_paper']:.0%} | {r['incomplete']} |")


if __name__ == "__main__":
    main()
