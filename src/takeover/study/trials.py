"""One study trial: its identity, its seed, and running it anywhere (pool or dask worker)."""

from __future__ import annotations

import zlib
from dataclasses import asdict, dataclass
from functools import lru_cache

import numpy as np

from takeover.driver.population import DEFAULT_SEED, Population, calibrated_spec
from takeover.study.config import StudyConfig, task_label

__all__ = ["TrialSpec", "trial_seed", "make_specs", "run_trial", "run_spec_trial", "default_population",
           "population_from_spec"]


@dataclass(frozen=True, slots=True, order=True)
class TrialSpec:
    """Which trial: sorted by task, strategy and participant order of the study."""

    task_index: int
    strategy_index: int
    participant: int
    task: str
    strategy: str
    seed: int

    @property
    def key(self) -> str:
        """File-name stem ``<task>_<strategy>_<participant>``."""
        return f"{task_label(self.task)}_{self.strategy}_{self.participant:04d}"

    def to_dict(self) -> dict:
        return asdict(self)


def trial_seed(study_seed: int, task: str, participant: int) -> int:
    """Seed of participant ``participant`` in ``task``, shared by every strategy.

    Common random numbers: under each strategy the same participant meets the same
    sensor noise and the same own variability, so paired differences come from the
    strategy alone.
    """
    ss = np.random.SeedSequence([study_seed, zlib.crc32(task_label(task).encode()), participant])
    return int(ss.generate_state(1, dtype=np.uint32)[0])


def make_specs(cfg: StudyConfig) -> list[TrialSpec]:
    """All participant x task x strategy trials, in their deterministic order."""
    return sorted(
        TrialSpec(ti, si, p, task, strategy, trial_seed(cfg.seed, task, p))
        for ti, task in enumerate(cfg.tasks)
        for si, strategy in enumerate(cfg.strategies)
        for p in range(1, cfg.participants + 1)
    )


@lru_cache(maxsize=4)
def default_population(n: int, seed: int | None, drivers: str = "two_point", changes_json: str = "{}") -> Population:
    """The synthetic population of the driver package (``seed`` None: its default one; ``drivers``: which of its
    calibrated populations, :data:`~takeover.driver.population.POPULATION_FILES`; ``changes_json``: a study's
    ``population`` table, as JSON)."""
    import json

    return Population(n, DEFAULT_SEED if seed is None else seed, calibrated_spec(drivers, json.loads(changes_json)))


@lru_cache(maxsize=4)
def population_from_spec(spec_json: str, n: int, seed: int) -> Population:
    """A population of ``n`` drawn with ``seed`` from a spec given as JSON (cached per worker)."""
    from takeover.driver.spec import PopulationSpec

    return Population(n, seed, PopulationSpec.model_validate_json(spec_json))


@lru_cache(maxsize=8)
def _scenario(task: str, overrides_json: str):
    import json

    from takeover.road.library import load_scenario

    return load_scenario(task, json.loads(overrides_json))


def run_trial(spec: TrialSpec, cfg_json: str | StudyConfig, population=None,
              keep_trace: bool = True) -> tuple[dict, bytes]:
    """Simulate one trial; return its metrics row and its trace as Parquet bytes.

    Parameters
    ----------
    spec : the trial.
    cfg_json : ``StudyConfig.model_dump_json()`` (a string pickles cheaply everywhere), or the config
        itself when the caller has already parsed it.
    population : object with ``make_driver(i, vehicle)``; default: the package population
        ``Population(participants, seed)``.
    keep_trace : False returns empty bytes instead of the trace (metrics only: faster).

    Returns
    -------
    ``(row, parquet_bytes)``: nothing is written here, so any worker can run it.
    """
    import json

    from takeover.metrics.mrm import mrm_study_row
    from takeover.metrics.trial import trial_metrics
    from takeover.sim.simulator import simulate

    cfg = cfg_json if isinstance(cfg_json, StudyConfig) else StudyConfig.model_validate_json(cfg_json)
    scenario = _scenario(spec.task, json.dumps(cfg.sim.scenario.model_dump(), sort_keys=True))
    pop = population if population is not None else default_population(
        cfg.participants, cfg.population_seed, cfg.drivers, json.dumps(cfg.population, sort_keys=True))
    driver = pop.make_driver(spec.participant, vehicle=cfg.sim.vehicle)  # its practice drive was in this car
    trace = simulate(scenario, spec.strategy, driver=driver, seed=spec.seed, config=cfg.sim,
                     duration_s=cfg.duration_s)
    row = {"task": task_label(spec.task), "strategy": spec.strategy, "participant": spec.participant,
           "seed": spec.seed, **trial_metrics(trace, scenario, cfg.metrics, authority=cfg.sim.controller.authority),
           **mrm_study_row(trace.columns, cfg.sim.controller.control_period_s)}
    row = {k: (bool(v) if isinstance(v, (bool, np.bool_)) else float(v) if isinstance(v, np.floating) else v)
           for k, v in row.items()}
    if not keep_trace:
        return row, b""
    trace.meta["participant"] = spec.participant
    return row, trace.to_parquet_bytes()


def run_spec_trial(spec_json: str, study_json: str, task: str, strategy: str, participant: int) -> dict:
    """One participant's trial of a study, its driver drawn from a population spec: the metrics row.

    The trial seed is the study's (:func:`trial_seed`), as ``takeover reproduce`` runs it; spec and
    study travel as JSON so that a job pickles cheaply to a worker.
    """
    study = StudyConfig.model_validate_json(study_json)
    pop = population_from_spec(spec_json, study.participants, study.population_seed)
    row, _ = run_trial(TrialSpec(0, 0, participant, task, strategy, trial_seed(study.seed, task, participant)),
                       study, pop, keep_trace=False)
    return row
