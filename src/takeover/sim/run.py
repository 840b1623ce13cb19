"""One-trial runs behind ``takeover simulate``: validate, simulate, write."""

from __future__ import annotations

import json
from pathlib import Path

from takeover.errors import ConfigError
from takeover.io.config import load_toml_model
from takeover.io.files import atomic_write_json, prepare_out_dir
from takeover.metrics.tracking import lane_change_summary, tracking_summary
from takeover.road.library import load_scenario
from takeover.sim.config import SimConfig
from takeover.sim.simulator import simulate

__all__ = ["run_simulate", "resolve_strategy", "default_driver"]


def resolve_strategy(name: str) -> str:
    """Check a strategy name against the controller's registry."""
    from takeover.control.controller import STRATEGIES

    if name not in STRATEGIES:
        raise ConfigError(f"strategy: must be one of {', '.join(STRATEGIES)}; got {name!r}")
    return name


def default_driver(strategy: str):
    """The driver used when none is given: nobody for ``automation``, else the
    scripted stand-in (:class:`takeover.driver.scripted.ScriptedDriver`)."""
    if strategy == "automation":
        return None
    from takeover.driver.scripted import ScriptedDriver

    return ScriptedDriver()


def run_simulate(task: str, strategy: str, out: Path, seed: int = 0, duration: float | None = None,
                 config: Path | None = None, plot: bool = False, driver=None,
                 participant: int | None = None) -> str:
    """Validate everything first, then simulate and write the outputs atomically.

    ``participant`` (1..) drives with that participant of the default population.
    """
    strategy = resolve_strategy(strategy)
    if participant is not None:
        if participant < 1:
            raise ConfigError(f"participant: must be an integer >= 1; got {participant}")
        from takeover.driver.commands import driver_for_participant

        driver = driver_for_participant(participant)
    if duration is not None and not 0 < duration <= 600:
        raise ConfigError(f"duration: must be in (0, 600] s; got {duration}")
    cfg = load_toml_model(SimConfig, config)
    scenario = load_scenario(task, cfg.scenario.model_dump())
    out_dir = prepare_out_dir(out)
    if driver is None:
        driver = default_driver(strategy)
    trace = simulate(scenario, strategy, driver=driver, seed=seed, config=cfg, duration_s=duration)
    dt = cfg.controller.control_period_s
    metrics = {"task": scenario.name, "strategy": strategy, "seed": seed, **tracking_summary(trace.columns, dt)}
    if participant is not None:
        metrics["participant"] = participant
    if "signal_time_s" in scenario.events:
        metrics.update(lane_change_summary(trace.columns, scenario.events["signal_time_s"],
                                           scenario.lane_change_amplitude_m))
    try:
        from takeover.metrics.trial import trial_metrics
    except ImportError:
        trial_metrics = None
    if trial_metrics is not None:
        metrics.update(trial_metrics(trace, scenario))
    trace.to_parquet(out_dir / "trace.parquet")
    if plot:
        from takeover.plots.trace_plot import plot_trace

        plot_trace(trace.columns, out_dir / "trace.png", f"task {scenario.name}, {strategy}, seed {seed}")
    atomic_write_json(out_dir / "metrics.json", metrics)
    return json.dumps({k: (round(v, 4) if isinstance(v, float) else v) for k, v in metrics.items()})
