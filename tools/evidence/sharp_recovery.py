"""Deviation H12: a sharp, regular recovery after hands-on, against the paper's takeover times.

The shipped drivers recover in three stages (Erlang-3, awareness CV 0.27) and their noise
delays completion at random. Every variant here has a nearly fixed recovery instead: ten
stages and the awareness time's SD 0.3 s whatever its mean. Five families and a variant of one,
every other prior as shipped:

* *quiet*: the unaware-phase noise lowered (signal-dependent 0.2, remnant 0.1 +- 0.03 N m)
  and an under-scaled steering aim right after hands-on; a scan of the hands-on mean, the
  awareness time and the aim error;
* *quiet, under-supplied*: as quiet, with the internal model's feel error at -0.3 too and a
  sluggish lane-position correction (over-correction 0.3, CV 0.17);
* *quiet, under-supplied, prompt*: as quiet, under-supplied, with the extra delay right after
  hands-on at the floor of its calibration range (0.01 s mean; each driver's is clipped at 0.1 s);
* *noisy*: the shipped noise, with the sharp recovery;
* *oscillating*: as quiet without the aim error, with an over-correction of 1.5, 3 or 6 (SD 0.2):
  the lane-position loop oscillates until awareness has recovered (Russell et al. 2016);
* *slow grip*: the grip and stiffness build-up's time constant at 1.5 or 2.5 s (SD 0.1 s;
  shipped 0.6 s), on the shipped drivers and on the quiet ones (awareness 2.5 s, no aim error).

Per point: each task's takeover time on the shipped population seed (mean +- SD across the
26, the calibration's trials), the within-participant SD over ten trial seeds (the
calibration's `trial_spread`), Task A's mean torque onset, Task B's mean T_H and wheel-angle
SD, and the calibration's objective over its four fit seeds. Baseline only; about 8 minutes
on 2 cores.

``python tools/evidence/sharp_recovery.py``
"""

from concurrent.futures import ProcessPoolExecutor
from itertools import product

from takeover.driver.population import default_spec
from takeover.driver.spec import PopulationSpec
from takeover.study.calibration import CalibrationConfig, fit_objective, read_baseline_csv, trial_spread
from takeover.study.calibration_space import HYPERS, apply_hyper
from takeover.study.sensitivity import REGULAR_RECOVERY, updated_spec

HANDS_ON_MEAN_S = (2.54, 2.8)
AWARENESS_MEAN_S = (2.5, 3.5, 4.5, 5.5)
AIM_ERROR = (-0.1, -0.2, -0.3)
OVERCORRECTION = (1.5, 3.0, 6.0)


def _set(spec: PopulationSpec, field: str, **kw) -> PopulationSpec:
    return spec.model_copy(update={field: getattr(spec, field).model_copy(update=kw)})


def sharp(base: PopulationSpec, tau_s: float) -> PopulationSpec:
    """``base`` with ten recovery stages and the awareness time's SD at 0.3 s."""
    return _set(base.model_copy(update={"awareness_stages": 10}), "awareness_tau_s", mean=tau_s, sd=0.3)


def quiet(base: PopulationSpec, hands_on_s: float, tau_s: float, aim: float) -> PopulationSpec:
    s = _set(sharp(base, tau_s), "signal_noise_unaware", mean=0.2)
    s = _set(s, "remnant_unaware_Nm", mean=0.1, sd=0.03)
    s = _set(s, "steer_scale_error", mean=aim)
    return _set(s, "hands_on_s", mean=hands_on_s)


def oscillating(base: PopulationSpec, tau_s: float, overcorrection: float) -> PopulationSpec:
    return _set(quiet(base, base.hands_on_s.mean, tau_s, 0.0), "overcorrection", mean=overcorrection, sd=0.2)


def under_supplied(base: PopulationSpec, tau_s: float) -> PopulationSpec:
    """As quiet (aim error -0.3), the feel error at -0.3 and a sluggish correction: the sensitivity's
    regular driver form, ``takeover.study.sensitivity.REGULAR_RECOVERY``, at awareness ``tau_s``."""
    return updated_spec(base, {**REGULAR_RECOVERY, "awareness_tau_s": {"mean": tau_s, "sd": 0.3}})


def prompt(base: PopulationSpec, tau_s: float) -> PopulationSpec:
    """``under_supplied`` with the unaware extra delay at its calibration floor (moved as the calibration
    moves it: the CV kept)."""
    h = next(h for h in HYPERS if h.field == "delay_unaware_s")
    return apply_hyper(under_supplied(base, tau_s), [h.low], (h,))


def row(name: str, spec: PopulationSpec, cfg: CalibrationConfig, paper, pool) -> str:
    f, per_seed = fit_objective(spec, cfg, pool, paper)
    shipped = per_seed[cfg.seed]
    spread = trial_spread(spec, cfg, pool, paper)
    cells = [name]
    for task in cfg.tasks:
        tt = shipped[task]["takeover_time_s"]
        cells.append(f"{tt['sim_mean']:.2f} +- {tt['sim_sd']:.2f}")
        cells.append(f"{spread[task]['within_sd']:.2f}")
    b = shipped["B"]
    cells += [f"{shipped['A']['torque_onset_mean_s']:.2f}", f"{b['torque_mean_Nm']['sim_mean']:.2f}",
              f"{b['sw_angle_sd_deg']['sim_mean']:.1f}", f"{f:.1f}"]
    return "| " + " | ".join(cells) + " |"


def main() -> None:
    cfg = CalibrationConfig()
    paper = read_baseline_csv()
    base = default_spec()
    print("| drivers | Task A tt [s] | A within-participant SD [s] | Task B tt [s] | B within-participant SD [s] "
          "| A torque onset [s] | B mean T_H [N m] | B wheel-angle SD [deg] | objective |")
    print("|---|---|---|---|---|---|---|---|---|")
    with ProcessPoolExecutor(cfg.workers) as pool:
        print(row("shipped", base, cfg, paper, pool), flush=True)
        for th, tau, aim in product(HANDS_ON_MEAN_S, AWARENESS_MEAN_S, AIM_ERROR):
            print(row(f"quiet: hands-on {th} s, awareness {tau} s, aim error {aim}", quiet(base, th, tau, aim),
                      cfg, paper, pool), flush=True)
        for tau in (3.5, 4.5):
            print(row(f"quiet, under-supplied: awareness {tau} s", under_supplied(base, tau), cfg, paper, pool),
                  flush=True)
        for tau in AWARENESS_MEAN_S[:3]:
            print(row(f"quiet, under-supplied, prompt: awareness {tau} s", prompt(base, tau), cfg, paper, pool),
                  flush=True)
        for tau in (3.5, 5.0):
            print(row(f"noisy: awareness {tau} s", sharp(base, tau), cfg, paper, pool), flush=True)
        for oc, tau in product(OVERCORRECTION, AWARENESS_MEAN_S[:3]):
            print(row(f"oscillating: over-correction {oc}, awareness {tau} s", oscillating(base, tau, oc), cfg, paper,
                      pool), flush=True)
        for grip in (1.5, 2.5):
            print(row(f"slow grip {grip} s", _set(base, "stiffness_tau_s", mean=grip, sd=0.1), cfg, paper, pool),
                  flush=True)
            q = _set(quiet(base, base.hands_on_s.mean, 2.5, 0.0), "stiffness_tau_s", mean=grip, sd=0.1)
            print(row(f"slow grip {grip} s, quiet: awareness 2.5 s", q, cfg, paper, pool), flush=True)
    print("paper: Task A 8.03 +- 0.59 s, Task B 7.88 +- 0.80 s (within-participant SD at most these), "
          "Task B mean T_H 0.33 N m, wheel-angle SD 5.02 deg")


if __name__ == "__main__":
    main()
