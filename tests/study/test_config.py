"""Study config, seeds and trial order."""

import pytest

from takeover.errors import ConfigError
from takeover.study.config import StudyConfig, config_hash, load_study_config, validate_study
from takeover.study.trials import make_specs, trial_seed


def test_overrides_on_top_of_the_file(tiny_toml):
    cfg = load_study_config(tiny_toml, participants=4, strategies="baseline, automation")
    assert cfg.participants == 4 and cfg.strategies == ("baseline", "automation")
    assert cfg.tasks == ("B",) and cfg.duration_s == 9.0


@pytest.mark.parametrize("kw, field", [
    ({"participants": 1}, "participants"),
    ({"strategies": "baseline,baseline"}, "strategies"),
    ({"seed": -1}, "seed"),
])
def test_bad_values_name_the_field(kw, field):
    with pytest.raises(ConfigError, match=field):
        load_study_config(None, **kw)


def test_unknown_strategy_and_task():
    with pytest.raises(ConfigError, match="strategies: unknown strategy 'nope'"):
        validate_study(StudyConfig(strategies=("nope",)))
    with pytest.raises(ConfigError, match="task"):
        validate_study(StudyConfig(tasks=("Z",)))


def test_paired_seeds():
    cfg = StudyConfig(participants=5)
    specs = make_specs(cfg)
    assert len(specs) == 5 * 2 * 2
    by = {(s.task, s.strategy, s.participant): s.seed for s in specs}
    for task in cfg.tasks:
        for p in range(1, 6):
            assert by[(task, "baseline", p)] == by[(task, "proposed", p)]
    assert len({by[("A", "baseline", p)] for p in range(1, 6)}) == 5
    assert trial_seed(0, "A", 3) != trial_seed(1, "A", 3) != trial_seed(0, "B", 3)
    # participant i keeps its seed whatever the study size
    assert trial_seed(0, "A", 3) == make_specs(StudyConfig(participants=3))[2].seed


def test_hash_tracks_the_config_not_execution():
    a, b = StudyConfig(), StudyConfig(seed=1)
    assert config_hash(a) == config_hash(StudyConfig()) != config_hash(b)
