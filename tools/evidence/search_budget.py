"""Is the shipped fit limited by the calibration's search budget? (docs/calibration.md)

The calibration's own objective, seeds, trials and bounds (`takeover.study.calibration`), three
more searches than the one `takeover calibrate` runs:

* *restart*: the Nelder-Mead stage again from the shipped point, with a fresh simplex (15 % of the
  box along each axis) and ``RESTART_EVALS`` evaluations: is the shipped point a local minimum?
* *other samples*: the whole search (160 Latin-hypercube points, then at most 80 Nelder-Mead
  evaluations) with the sample seeds in ``SAMPLE_SEEDS`` instead of 0: does another start land
  somewhere better?

Per search: its best objective, the shipped population seed's takeover times (mean +- SD) and
how many of the issue's checks hold there, counted as the report counts them
(`takeover.study.calibration_report.acceptance` and `seed_checks`).
Baseline only, as the calibration. About 30 minutes on 2 cores.

``python tools/evidence/search_budget.py``
"""

from concurrent.futures import ProcessPoolExecutor

import numpy as np

from takeover.driver.spec import PopulationSpec
from takeover.study.calibration import CalibrationConfig, fit_objective, polish, read_baseline_csv, search
from takeover.study.calibration_report import acceptance, load_shipped, seed_checks
from takeover.study.calibration_space import HYPER_PARAMETERS, apply_hyper, bounds

RESTART_EVALS = 200
SAMPLE_SEEDS = (1, 2)


def describe(name: str, f: float, x, per_seed: dict, evals: int, cfg) -> str:
    summary = per_seed[cfg.seed]
    checks = {t: {**a, **seed_checks(summary)[t]} for t, a in acceptance(summary).items()}
    cells = [name, f"{f:.3f}", str(evals)]
    for task in cfg.tasks:
        tt = summary[task]["takeover_time_s"]
        cells += [f"{tt['sim_mean']:.2f} +- {tt['sim_sd']:.2f}", f"{sum(checks[task].values())}/{len(checks[task])}"]
    return "| " + " | ".join(cells) + " | " + ", ".join(f"{v:.3f}" for v in x) + " |"


def main() -> None:
    cfg = CalibrationConfig()
    paper = read_baseline_csv()
    base = PopulationSpec()
    lo, hi = bounds()
    shipped = load_shipped()["calibration"]
    x0 = np.array([shipped["hyper"][k] for k in HYPER_PARAMETERS])
    print("| search | objective | evaluations | Task A tt [s] | A checks | Task B tt [s] | B checks | "
          + ", ".join(HYPER_PARAMETERS) + " |")
    print("|---|---|---|---|---|---|---|---|")
    with ProcessPoolExecutor(cfg.workers) as pool:
        history: list[tuple[float, np.ndarray, dict]] = []  # objective, point, per-seed summaries

        def evaluate(x) -> float:
            x = np.clip(np.asarray(x, float), lo, hi)
            f, per_seed = fit_objective(apply_hyper(base, x), cfg, pool, paper)
            history.append((f, x, per_seed))
            return f

        evaluate(x0)
        print(describe("shipped (sample seed 0)", *history[0], shipped["evaluations"], cfg), flush=True)
        history.clear()
        polish(evaluate, x0, lo, hi, RESTART_EVALS)
        n = len(history)
        print(describe("restart from the shipped point", *min(history, key=lambda h: h[0]), n, cfg), flush=True)
        for seed in SAMPLE_SEEDS:
            history.clear()
            x = search(evaluate, lo, hi, cfg.model_copy(update={"sample_seed": seed}))
            n = len(history)
            evaluate(x)  # the point search returns, inside the box
            print(describe(f"whole search, sample seed {seed}", *history[-1], n, cfg), flush=True)


if __name__ == "__main__":
    main()
