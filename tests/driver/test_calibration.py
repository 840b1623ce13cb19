"""Calibration: deterministic, never touches `proposed`, reproduces the shipped file."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError

import takeover.driver.calibration as cal
from takeover.driver.calibration_report import acceptance, load_shipped
from takeover.driver.spec import PopulationSpec
from takeover.errors import ConfigError

TINY = cal.CalibrationConfig(n=1, tasks=("A",), post_tor_s=9.0, awareness_grid_s=(1.5,), overcorrection_grid=(2.0,),
                             max_evals=2, workers=1)


@pytest.fixture
def recorded(monkeypatch):
    seen = []
    real = cal.simulate

    def spy(scenario, strategy="automation", *a, **k):
        seen.append(strategy)
        return real(scenario, strategy, *a, **k)

    monkeypatch.setattr(cal, "simulate", spy)
    return seen


def test_calibration_never_runs_proposed(recorded):
    cal.calibrate(TINY)
    assert recorded and set(recorded) == {"baseline"}


def test_proposed_is_refused_everywhere():
    with pytest.raises(ValidationError, match="held out"):
        cal.CalibrationConfig(strategy="proposed")
    cfg = TINY.model_construct(**{**TINY.model_dump(), "strategy": "proposed"})  # bypass validation
    with pytest.raises(ConfigError, match="proposed"):
        cal.run_trials(PopulationSpec(), cfg)
    with pytest.raises(ConfigError, match="proposed"):
        cal._run_trial((PopulationSpec().model_dump_json(), 1, 1, "A", "proposed", 5.0))


def test_calibration_is_reproducible():
    a, b = cal.calibrate(TINY), cal.calibrate(TINY)
    assert a.hyper == b.hyper and a.summary == b.summary and a.history == b.history


def test_objective_is_zero_when_simulation_equals_paper():
    paper = cal.read_baseline_csv()
    trials = paper.to_dict("records")
    s = cal.summarise(trials, paper, ("A", "B"))
    assert cal.objective_value(s) == pytest.approx(0.0, abs=1e-12)
    assert s["A"]["ks_pvalue"] == pytest.approx(1.0)
    assert all(all(v.values()) for v in acceptance(s).values())


def test_shipped_spec_is_the_calibrated_optimum():
    shipped = load_shipped()
    hyper = shipped["calibration"]["hyper"]
    x = [hyper[k] for k in cal.HYPER_PARAMETERS]
    assert PopulationSpec.model_validate(shipped["spec"]) == cal.apply_hyper(PopulationSpec(), x)
    assert cal.CalibrationConfig.model_validate(shipped["calibration"]["config"]).strategy == "baseline"


def test_shipped_trials_reproduce():
    """Re-running shipped trials at the shipped optimum gives the stored metrics exactly."""
    shipped = load_shipped()
    cfg = cal.CalibrationConfig.model_validate(shipped["calibration"]["config"])
    spec = PopulationSpec.model_validate(shipped["spec"])
    stored = {(r["task"], r["participant"]): r for r in shipped["calibration"]["trials"]}
    for task, i in (("A", 1), ("B", 2)):
        got = cal._run_trial((spec.model_dump_json(), cfg.seed, i, task, cfg.strategy, cfg.post_tor_s))
        ref = stored[(task, i)]
        for k in cal.METRICS:
            assert (math.isnan(got[k]) and math.isnan(ref[k] if ref[k] is not None else math.nan)) or got[k] == ref[k]


@pytest.mark.slow
def test_full_objective_at_shipped_optimum_reproduces_summary():
    shipped = load_shipped()
    cfg = cal.CalibrationConfig.model_validate(shipped["calibration"]["config"]).model_copy(update={"workers": 1})
    spec = PopulationSpec.model_validate(shipped["spec"])
    trials = cal.run_trials(spec, cfg)
    s = cal.summarise(trials, cal.read_baseline_csv(), cfg.tasks)
    assert np.isclose(cal.objective_value(s), shipped["calibration"]["objective"], rtol=0, atol=1e-12)
