"""Populations: deterministic, paired, saved and loaded."""

from __future__ import annotations

import json

import numpy as np
import pytest

from takeover.driver.human import HumanDriver, felt_centring_stiffness
from takeover.driver.population import Population
from takeover.errors import ConfigError, InputFileError
from takeover.road.library import load_scenario
from takeover.study.config import StudyConfig
from takeover.study.trials import TrialSpec, run_trial
from takeover.vehicle.params import VehicleParams


def test_same_seed_same_population():
    assert Population(10, seed=5).to_records() == Population(10, seed=5).to_records()


def test_different_seed_different_population():
    assert Population(5, seed=5).to_records() != Population(5, seed=6).to_records()


def test_participant_independent_of_population_size():
    small, large = Population(3, seed=11), Population(40, seed=11)
    for i in (1, 2, 3):
        assert small[i] == large[i]


def test_participants_differ_and_ids_are_one_based():
    pop = Population(4, seed=1)
    assert [p.participant for p in pop] == [1, 2, 3, 4]
    assert len({p.hands_on_s for p in pop}) == 4
    with pytest.raises(ConfigError):
        pop[0]
    with pytest.raises(ConfigError):
        pop[5]


def test_make_driver_is_fresh_each_time():
    pop = Population(2)
    a, b = pop.make_driver(2), pop.make_driver(2)
    assert isinstance(a, HumanDriver) and a is not b and a.params == b.params == pop[2]


def test_save_load_round_trip(tmp_path):
    pop = Population(6, seed=9)
    pop.save(tmp_path / "pop.json")
    back = Population.load(tmp_path / "pop.json")
    assert back.to_records() == pop.to_records() and back.seed == 9 and len(back) == 6


def test_load_rejects_bad_files(tmp_path):
    with pytest.raises(InputFileError, match="not found"):
        Population.load(tmp_path / "missing.json")
    (tmp_path / "bad.json").write_text("{not json")
    with pytest.raises(InputFileError):
        Population.load(tmp_path / "bad.json")
    data = Population(2).to_dict()
    data["participants"][0]["stiffness_relaxed_Nm_rad"] = 9.0  # relaxed must be below K1
    (tmp_path / "k.json").write_text(json.dumps(data))
    with pytest.raises(InputFileError, match="stiffness_relaxed_Nm_rad"):
        Population.load(tmp_path / "k.json")


def test_bad_size():
    with pytest.raises(ConfigError, match="n: must be"):
        Population(0)


def test_the_driver_learns_the_car_of_the_study():
    """A study on another car: its drivers' practice drive was in that car, so their felt stiffness is its."""
    soft = VehicleParams(assist_gain=1.5)
    sc = load_scenario("A")
    drv = Population(2).make_driver(1, vehicle=soft)
    drv.reset(sc, np.random.default_rng(0))
    assert drv.feel_Nm_rad == pytest.approx(felt_centring_stiffness(soft, sc.speed_m_s))
    assert drv.feel_Nm_rad > felt_centring_stiffness(VehicleParams(), sc.speed_m_s) * 1.1

    seen = []

    class Recording(Population):
        def make_driver(self, participant, vehicle=None):
            seen.append(vehicle)
            return super().make_driver(participant, vehicle)

    cfg = StudyConfig(participants=2, tasks=("A",), strategies=("baseline",), duration_s=6.0,
                      sim={"vehicle": soft.model_dump()})
    run_trial(TrialSpec(0, 0, 1, "A", "baseline", 1), cfg.model_dump_json(), Recording(2), keep_trace=False)
    assert seen == [soft]
