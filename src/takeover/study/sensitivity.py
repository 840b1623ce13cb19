"""How much the predicted proposed-minus-baseline differences depend on what the data cannot fix.

The paper's experiment (26 participants, tasks A and B, ``baseline`` and ``proposed``, paired)
is re-run for a set of :class:`Case`:

* **population seeds**: other samples of 26 from the calibrated distributions;
* **driver priors the baseline data cannot identify** (how drivers respond to a haptic torque:
  compliance, their own lambda and tau_H), each at the ends of its cited range, the rest as
  calibrated;
* **controller deviations** (``docs/deviations.md``) switched: the stiffness probe, the
  physical-state rule, the fallback threshold of the driver's share, the phase hysteresis;
* **the driver model's form** where no form fits all of the baseline data: drivers whose
  completion is regular instead of noise-driven (:data:`DRIVER_FORMS`, deviation H12).

Each case gives, per task and metric, the paired difference proposed - baseline (mean, SD,
paired t-test). Nothing here is fitted.
"""

from __future__ import annotations

import hashlib
import json
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field
from typing import Literal

import pandas as pd

from takeover.driver.population import DEFAULT_SEED, default_spec
from takeover.driver.spec import PopulationSpec
from takeover.study.config import PAPER_STRATEGIES, PAPER_TASKS, StudyConfig
from takeover.study.stats import STAT_METRICS, paired_stats
from takeover.study.trials import TrialSpec, population_from_spec, run_trial, trial_seed

__all__ = ["Case", "DriverPrior", "DRIVER_PRIORS", "DriverForm", "DRIVER_FORMS", "REGULAR_RECOVERY",
           "HEADLINE_METRICS", "default_cases", "updated_spec", "case_key", "run_case", "run_cases", "differences"]

#: The paper's headline comparisons (Figs. 5-6), in table order.
HEADLINE_METRICS = ("takeover_time_s", "torque_sd_Nm", "sw_angle_sd_deg", "yaw_rate_sd_deg_s")

Kind = Literal["nominal", "population seed", "driver prior", "controller", "driver form"]


@dataclass(frozen=True)
class Case:
    """One re-run of the experiment.

    Attributes
    ----------
    factor, level : what is varied and its value, for tables and figures.
    kind : the group of the factor.
    population_seed : seed of the 26 participants.
    spec_update : ``{distribution: {"mean": value}}`` (or any field of the spec) merged into the
        calibrated spec.
    controller_update : nested settings merged into ``sim.controller`` of a default study.
    """

    factor: str
    level: str
    kind: Kind
    population_seed: int = DEFAULT_SEED
    spec_update: dict = field(default_factory=dict)
    controller_update: dict = field(default_factory=dict)


@dataclass(frozen=True)
class DriverPrior:
    """A driver prior the baseline data cannot identify, with its cited range of the mean."""

    name: str
    field: str
    low: float
    high: float
    source: str


DRIVER_PRIORS: tuple[DriverPrior, ...] = (
    DriverPrior("compliance c", "compliance", 0.1, 0.9,
                "Abbink, Mulder & Boer 2012: drivers asked to relax follow a haptic torque, asked to resist "
                "they cancel it; c spans most of [0, 1]"),
    DriverPrior("haptic gain lambda", "haptic_gain", 3.0, 12.0,
                "the paper's eq. 5 assumes 6; no measured value: a factor 2 either side"),
    DriverPrior("haptic time constant tau_H [s]", "haptic_tau_s", 0.2, 1.0,
                "the paper's eq. 5 assumes 0.5 s; voluntary responses to a force cue 0.2-1 s "
                "(Abbink 2006; Mulder, Abbink & Boer 2012)"),
)


@dataclass(frozen=True)
class DriverForm:
    """Another form of the driver model, as an update of the calibrated spec (never fitted here)."""

    factor: str
    level: str
    spec_update: dict
    what: str
    source: str


#: H12's family 2 ("quiet, under-supplied") at an awareness time of 3.5 s: a nearly fixed
#: recovery (ten stages, SD 0.3 s), quiet unaware-phase noise, the aim and the wheel's feel
#: short right after hands-on, a sluggish correction. Its fit to the baseline:
#: ``tools/evidence/sharp_recovery.py`` and deviation H12.
REGULAR_RECOVERY: dict = {
    "awareness_stages": 10,
    "awareness_tau_s": {"mean": 3.5, "sd": 0.3},
    "signal_noise_unaware": {"mean": 0.2},
    "remnant_unaware_Nm": {"mean": 0.1, "sd": 0.03},
    "steer_scale_error": {"mean": -0.3},
    "feel_error": {"mean": -0.3},
    "overcorrection": {"mean": 0.3, "sd": 0.05},
}

DRIVER_FORMS: tuple[DriverForm, ...] = (
    DriverForm("completion (H12)", "regular recovery", REGULAR_RECOVERY,
               "drivers whose completion is regular, not noise-driven (deviation H12, family 2 at awareness "
               "3.5 s); they fit the baseline worse than the calibrated drivers (Task B late and "
               "unsteady) but meet Task A's regularity, which the calibrated drivers miss",
               "Zeeb et al. 2015: a serial chain of stages, and more, shorter stages are nearly a fixed delay; "
               "Russell et al. 2016: aim and feel short after a handover"),
)


def default_cases(seeds: tuple[int, ...] = (1, 2, 3, 4, 5, 6, 7)) -> list[Case]:
    """The nominal case, other population seeds, each driver prior at both ends, each controller deviation
    switched, each other driver form."""
    cases = [Case("nominal", "calibrated", "nominal")]
    cases += [Case("population seed", str(s), "population seed", population_seed=s) for s in seeds]
    for p in DRIVER_PRIORS:
        cases += [Case(p.name, f"{v:g}", "driver prior", spec_update={p.field: {"mean": v}}) for v in (p.low, p.high)]
    cases += [
        Case("stiffness probe (C6, C13)", "on", "controller", controller_update={"haptics": {"probe_enabled": True}}),
        Case("physical-state rule (C11)", "K > K1 alone", "controller",
             controller_update={"assessment": {"physical_mode": "threshold"}}),
        Case("fallback threshold on T_ref (C2)", "0.1 N m", "controller",
             controller_update={"authority": {"min_torque_ref_Nm": 0.1}}),
        Case("fallback threshold on T_ref (C2)", "0.5 N m", "controller",
             controller_update={"authority": {"min_torque_ref_Nm": 0.5}}),
        Case("phase hysteresis (C5)", "none", "controller", controller_update={"haptics": {"hysteresis": 0.0}}),
    ]
    cases += [Case(f.factor, f.level, "driver form", spec_update=f.spec_update) for f in DRIVER_FORMS]
    return cases


def _merge(base: dict, update: dict) -> dict:
    out = dict(base)
    for k, v in update.items():
        out[k] = _merge(out.get(k, {}), v) if isinstance(v, dict) else v
    return out


def updated_spec(base: PopulationSpec, update: dict) -> PopulationSpec:
    """``base`` with ``update`` merged into it (nested dicts merge, other values replace), validated."""
    return PopulationSpec.model_validate(_merge(base.model_dump(), update)) if update else base


def _spec(case: Case, base: PopulationSpec) -> PopulationSpec:
    return updated_spec(base, case.spec_update)


def _study(case: Case, n: int) -> StudyConfig:
    data = {"participants": n, "population_seed": case.population_seed}
    if case.controller_update:
        data["sim"] = {"controller": case.controller_update}
    return StudyConfig.model_validate(data)


def case_key(case: Case, n: int, base: PopulationSpec) -> str:
    """Fingerprint of what a case simulates (for resuming)."""
    payload = {"case": asdict(case), "n": n, "spec": _spec(case, base).model_dump(mode="json"),
               "study": _study(case, n).model_dump(mode="json")}
    return hashlib.sha256(json.dumps(payload, sort_keys=True, default=str).encode()).hexdigest()[:16]


def _job(job: tuple) -> dict:
    spec_json, study_json, task, strategy, i = job
    study = StudyConfig.model_validate_json(study_json)
    pop = population_from_spec(spec_json, study.participants, study.population_seed)
    row, _ = run_trial(TrialSpec(0, 0, i, task, strategy, trial_seed(study.seed, task, i)), study_json, pop,
                       keep_trace=False)
    return row


def run_case(case: Case, n: int = 26, base: PopulationSpec | None = None,
             pool: ProcessPoolExecutor | None = None) -> pd.DataFrame:
    """Every trial of one case: one metrics row per task, strategy and participant."""
    spec_json = _spec(case, base or default_spec()).model_dump_json()
    study_json = _study(case, n).model_dump_json()
    jobs = [(spec_json, study_json, t, s, i) for t in PAPER_TASKS for s in PAPER_STRATEGIES for i in range(1, n + 1)]
    rows = list(pool.map(_job, jobs, chunksize=max(len(jobs) // 16, 1))) if pool else [_job(j) for j in jobs]
    return pd.DataFrame(rows)


def differences(case: Case, metrics: pd.DataFrame) -> pd.DataFrame:
    """Paired proposed - baseline statistics of one case, with the case's labels."""
    st = paired_stats(metrics, list(PAPER_STRATEGIES), STAT_METRICS)
    st.insert(0, "level", case.level)
    st.insert(0, "factor", case.factor)
    st.insert(0, "kind", case.kind)
    incomplete = metrics.groupby(["task", "strategy"])["completed"].apply(lambda c: int((~c.astype(bool)).sum()))
    st["incomplete_a"] = [int(incomplete.get((t, PAPER_STRATEGIES[0]), 0)) for t in st["task"]]
    st["incomplete_b"] = [int(incomplete.get((t, PAPER_STRATEGIES[1]), 0)) for t in st["task"]]
    return st


def run_cases(cases: list[Case], n: int = 26, workers: int = 2, done: dict[str, pd.DataFrame] | None = None,
              on_case=None, base: PopulationSpec | None = None) -> pd.DataFrame:
    """All cases' differences (``done``: case key -> differences already computed, reused).

    ``on_case(case, key, diffs, reused)`` is called after each case (to save it or report progress).
    """
    base = base or default_spec()
    done = done or {}
    out = []
    pool = ProcessPoolExecutor(workers) if workers > 1 else None
    try:
        for case in cases:
            key = case_key(case, n, base)
            reused = key in done
            d = done[key] if reused else differences(case, run_case(case, n, base, pool))
            if on_case:
                on_case(case, key, d, reused)
            out.append(d)
    finally:
        if pool is not None:
            pool.shutdown()
    return pd.concat(out, ignore_index=True) if out else pd.DataFrame()

