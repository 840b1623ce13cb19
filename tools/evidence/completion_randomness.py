"""Deviation H10's bound on the takeover-time spread: how much of it is trial-to-trial chance?

The shipped population's 26 baseline drivers each drive both tasks under ten trial seeds
(their own noise, sensor noise and reaction jitter; the same hidden parameters). A
participant's takeover times over those seeds spread by the *within-participant* SD. Across
participants, the variance of one trial each is the variance of the participants' means plus
the within-participant variance, so the paper's across-participant SD bounds the
within-participant SD its drivers can have had. The second row switches the driver's
unaware-phase noise off (``signal_noise_unaware`` at zero, ``remnant_unaware_Nm`` at 1e-12 N m:
a log-normal needs a positive mean). The last columns: the share of trials completing sooner
than the paper's fastest participant, and of trials completing less than 4 s after the torque
onset. Baseline only; about 10 s.

``python tools/evidence/completion_randomness.py``
"""

import numpy as np

from takeover.driver.population import Population, default_spec
from takeover.metrics.takeover_time import takeover_time
from takeover.metrics.trial import torque_onset
from takeover.road.library import load_scenario
from takeover.sim.simulator import simulate
from takeover.study.paper import baseline_participants
from takeover.study.trials import trial_seed

N, SEEDS = 26, 10


def times(pop: Population, task: str) -> tuple[np.ndarray, np.ndarray]:
    """Takeover times and torque onsets [s], participants x trial seeds."""
    sc = load_scenario(task)
    tt, onset = np.full((N, SEEDS), np.nan), np.full((N, SEEDS), np.nan)
    for i in range(1, N + 1):
        for k in range(SEEDS):
            tr = simulate(sc, "baseline", driver=pop.make_driver(i), seed=trial_seed(k, task, i), duration_s=30.0)
            tt[i - 1, k] = takeover_time(tr["t_s"], tr["alpha"], sc.tor_time_s)
            onset[i - 1, k] = torque_onset(tr["t_s"], tr["torque_driver_Nm"], sc.tor_time_s)
    return tt, onset


def main() -> None:
    paper = baseline_participants()
    spec = default_spec()
    quiet = spec.model_copy(update={
        "remnant_unaware_Nm": spec.remnant_unaware_Nm.model_copy(update={"mean": 1e-12, "sd": 0.0}),
        "signal_noise_unaware": spec.signal_noise_unaware.model_copy(update={"mean": 0.0, "sd": 0.0})})
    print("| task | drivers | within-participant SD [s] | SD of participant means [s] | SD of all trials [s] "
          "| paper's SD [s] | sooner than the paper's fastest | < 4 s after onset | incomplete |")
    print("|---|---|---|---|---|---|---|---|---|")
    for task in ("A", "B"):
        p = paper[paper.task == task]["takeover_time_s"].to_numpy(float)
        for name, s in (("shipped", spec), ("no unaware noise", quiet)):
            tt, onset = times(Population(N, spec=s), task)
            ok = np.isfinite(tt)
            within = np.sqrt(np.nanmean(np.nanvar(tt, axis=1, ddof=1)))
            between = np.nanstd(np.nanmean(tt, axis=1), ddof=1)
            print(f"| {task} | {name} | {within:.2f} | {between:.2f} | {np.nanstd(tt, ddof=1):.2f} | "
                  f"{np.std(p, ddof=1):.2f} | {np.mean(tt[ok] < p.min()):.0%} | {np.mean((tt - onset)[ok] < 4.0):.0%} | "
                  f"{int((~ok).sum())} |")


if __name__ == "__main__":
    main()
