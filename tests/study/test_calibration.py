"""Calibration: deterministic, never touches Task B's held-out proposed arm, reproduces the shipped file."""

from __future__ import annotations


import json
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

import takeover.study.calibration as cal
from takeover.study.calibration_report import acceptance, load_shipped, population_file_dict, result_from_file
from takeover.study.calibration_space import HYPERS
from takeover.driver.spec import PopulationSpec
from takeover.errors import ConfigError, InputFileError
from takeover.reproducibility import CROSS_MACHINE_RTOL, assert_agree
from takeover.study.config import StudyConfig
from takeover.study.paper import HELD_OUT_ARMS, PAPER_FILES
from takeover.study.trials import make_specs, run_trial

TINY = cal.CalibrationConfig(n=3, arms=(("A", "baseline"), ("A", "proposed")), fit_seeds=(1,), holdout_seeds=(7,),
                             samples=2, max_evals=2, starts=1, workers=1)
#: every fitted arm, as small as the calibration allows
SMALL = TINY.model_copy(update={"arms": cal.FITTED_ARMS, "samples": 1, "max_evals": 0, "repeats": 2})


@pytest.fixture
def recorded(monkeypatch):
    import takeover.sim.simulator as simulator

    seen = []
    real = simulator.simulate

    def spy(scenario, strategy="automation", *a, **k):
        seen.append((scenario.name, strategy))
        return real(scenario, strategy, *a, **k)

    monkeypatch.setattr(simulator, "simulate", spy)
    return seen


def test_calibration_runs_every_fitted_arm_and_never_the_held_out_one(recorded):
    cal.calibrate(SMALL)
    assert set(recorded) == {("A", "baseline"), ("B", "baseline"), ("A", "proposed")}
    assert ("B", "proposed") in HELD_OUT_ARMS and not set(recorded) & HELD_OUT_ARMS


def test_no_file_the_calibration_reads_holds_a_held_out_value(monkeypatch, tmp_path):
    """Every per-participant table the calibration opens is the baseline's or Task A's proposed arm's, and a
    proposed-arm table holding Task B is refused before anything is simulated."""
    import pandas as pd

    read, real = [], pd.read_csv

    def spy(src, *a, **k):
        read.append(str(src))
        return real(src, *a, **k)

    monkeypatch.setattr(pd, "read_csv", spy)
    cal.calibrate(SMALL)
    names = {Path(r).name for r in read}
    assert names == set(PAPER_FILES.values())  # nothing else
    for r in read:
        d = real(r)
        if Path(r).name == PAPER_FILES["proposed"]:
            assert set(d.task) == {"A"}, r  # the proposed method's data: Task A only
        assert not any((t, s) in HELD_OUT_ARMS for t in set(d.task)
                       for s in [k for k, v in PAPER_FILES.items() if v == Path(r).name])
    bad = real(resources.files("takeover.data").joinpath(PAPER_FILES["proposed"]))
    leaked = tmp_path / "leak.csv"
    pd.concat([bad, bad.assign(task="B")]).to_csv(leaked, index=False)
    with pytest.raises(InputFileError, match="held-out"):
        cal.calibrate(SMALL, proposed_csv=leaked)


def test_held_out_arm_is_refused_everywhere():
    with pytest.raises(ValidationError, match="held out"):
        cal.CalibrationConfig(arms=(("A", "baseline"), ("B", "proposed")))
    cfg = TINY.model_construct(**{**TINY.model_dump(), "arms": (("B", "proposed"),)})  # bypass validation
    with pytest.raises(ConfigError, match="held out"):
        cal.run_trials(PopulationSpec(), cfg)
    with pytest.raises(ConfigError, match="held out"):
        cal._run_trial((PopulationSpec().model_dump_json(), StudyConfig().model_dump_json(), 1, "B", "proposed", None))
    with pytest.raises(ConfigError, match="held out"):
        cal.study_config(cfg)
    # Task A's proposed arm is fitted, so it runs
    study = StudyConfig(participants=2, population_seed=2019).model_dump_json()
    assert cal._run_trial((PopulationSpec().model_dump_json(), study, 1, "A", "proposed", 2019))["strategy"] == "proposed"


@pytest.fixture
def polish_starts(monkeypatch):
    """The start points of every Nelder-Mead run of the search, in order."""
    starts = []
    real = cal.polish

    def spy(evaluate, x0, lo, hi, max_evals):
        starts.append(np.array(x0))
        return real(evaluate, x0, lo, hi, max_evals)

    monkeypatch.setattr(cal, "polish", spy)
    return starts


def test_multi_start_polishes_each_of_the_best_sample_points_and_keeps_the_best(polish_starts):
    """``starts`` Nelder-Mead runs, each from one of the best sample points in order, on a known bowl."""
    starts = polish_starts
    lo, hi = [-2.0, -2.0], [2.0, 2.0]
    f = lambda x: float((x[0] - 0.3) ** 2 + (x[1] + 0.7) ** 2)  # noqa: E731
    cfg = TINY.model_copy(update={"samples": 20, "max_evals": 60, "starts": 3})
    x = cal.search(f, lo, hi, cfg)
    assert len(starts) == 3
    from scipy.stats import qmc

    sample = qmc.scale(qmc.LatinHypercube(d=2, seed=cfg.sample_seed).random(20), lo, hi)
    best3 = sample[np.argsort([f(s) for s in sample], kind="stable")[:3]]
    assert np.allclose(np.array(starts), best3)
    assert f(x) < 1e-4 and f(x) <= min(f(s) for s in sample)


def test_warm_start_is_polished_after_the_sample_starts_and_can_win(polish_starts):
    """The previous fit is one more Nelder-Mead start; on a bowl whose minimum is next to it, it wins."""
    starts = polish_starts
    lo, hi = [-2.0, -2.0], [2.0, 2.0]
    f = lambda x: float(min((x[0] - 1.9) ** 2 + (x[1] - 1.9) ** 2, 0.5 + (x[0] + 1) ** 2))  # noqa: E731
    cfg = TINY.model_copy(update={"samples": 4, "max_evals": 40, "starts": 1})
    x = cal.search(f, lo, hi, cfg, warm=[[1.8, 1.8]])
    assert len(starts) == 2 and np.allclose(starts[1], [1.8, 1.8])
    assert f(x) < 1e-3


def test_previous_fits_are_search_vectors_inside_the_cited_ranges():
    from takeover.study.calibration_space import CYBERNETIC_HYPERS, warm_starts

    for law, hypers in (("two_point", HYPERS), ("cybernetic", CYBERNETIC_HYPERS)):
        (w,) = warm_starts(law)
        assert len(w) == len(hypers)
        assert all(h.low <= v <= h.high for h, v in zip(hypers, w))
    assert warm_starts("unknown") == []


def test_calibration_is_reproducible():
    a, b = cal.calibrate(TINY), cal.calibrate(TINY)
    assert a.hyper == b.hyper and a.summary == b.summary and a.history == b.history


def test_objective_averages_fit_seeds_and_holdout_seeds_are_only_reported():
    res = cal.calibrate(TINY)
    assert list(res.summaries) == [TINY.seed, 1] and list(res.holdout) == [7]
    # 2 sample points, then 2 Nelder-Mead evaluations from the best of them and 2 from the previous fit
    assert res.elapsed_s > 0 and res.evaluations == len(res.history) == 6
    assert cal.calibrate(TINY.model_copy(update={"warm_start": False})).evaluations == 4
    assert res.objective == pytest.approx(np.mean([cal.objective_value(s) for s in res.summaries.values()]))
    cfg7 = TINY.model_copy(update={"seed": 7})
    again = cal.summarise(cal.run_trials(res.spec, cfg7), cal.read_paper(), TINY.arms)
    assert res.holdout[7] == again
    assert res.holdout[7] != res.summary  # other participants, so other takeover times
    assert {t["pop_seed"] for t in res.trials} == {TINY.seed}


def test_fit_objective_is_the_objective_the_search_minimises():
    res = cal.calibrate(TINY)
    f, per_seed = cal.fit_objective(res.spec, TINY)
    assert list(per_seed) == [TINY.seed, 1] and per_seed == res.summaries  # the same trials, the same order
    assert f == pytest.approx(res.objective) and f == pytest.approx(min(h["objective"] for h in res.history))


def test_fit_seeds_start_with_the_shipped_seed_without_repeats():
    cfg = cal.CalibrationConfig(seed=3, fit_seeds=(1, 3, 2))
    assert cfg.seeds == (3, 1, 2)


def test_objective_counts_the_shape_of_the_takeover_time_distribution():
    """Mirrored times have the paper's mean and SD but not its distribution: only the KS term sees it."""
    paper = cal.read_paper()
    trials = paper[paper.strategy == "baseline"].to_dict("records")
    m = paper.loc[(paper.task == "A") & (paper.strategy == "baseline"), "takeover_time_s"].mean()
    for r in trials:
        if r["task"] == "A":
            r["takeover_time_s"] = 2 * m - r["takeover_time_s"]
    s = cal.summarise(trials, paper, (("A", "baseline"),))
    s["A"] = s.pop("A/baseline")
    tt = s["A"]["takeover_time_s"]
    assert tt["sim_mean"] == pytest.approx(tt["paper_mean"]) and tt["sim_sd"] == pytest.approx(tt["paper_sd"])
    assert s["A"]["ks_statistic"] > 0.1
    # mirroring also flips each window statistic's correlation with the takeover time
    corr = sum((s["A"][m]["sim_r_tt"] - s["A"][m]["paper_r_tt"]) ** 2 for m in cal.METRICS[1:])
    assert all(s["A"][m]["sim_r_tt"] == pytest.approx(-s["A"][m]["paper_r_tt"]) for m in cal.METRICS[1:])
    assert cal.objective_value(s) == pytest.approx(cal._W_KS * s["A"]["ks_statistic"] ** 2 + cal._W_CORR * corr)
    # the same for Task A's proposed arm: the arms are summarised apart
    prop = paper[paper.strategy == "proposed"].to_dict("records")
    s2 = cal.summarise(trials + prop, paper, cal.FITTED_ARMS)
    assert s2["A/proposed"]["takeover_time_s"]["sim_mean"] == pytest.approx(s2["A/proposed"]["takeover_time_s"]["paper_mean"])
    assert s2["A/proposed"]["ks_statistic"] == 0.0 and s2["A/baseline"] == s["A"]


def test_objective_is_zero_when_simulation_equals_paper():
    paper = cal.read_paper()
    trials = paper.to_dict("records")
    s = cal.summarise(trials, paper, cal.FITTED_ARMS)
    assert list(s) == ["A/baseline", "B/baseline", "A/proposed"]
    assert cal.objective_value(s) == pytest.approx(0.0, abs=1e-12)
    assert s["A/baseline"]["ks_pvalue"] == pytest.approx(1.0) and s["A/proposed"]["ks_pvalue"] == pytest.approx(1.0)
    acc = acceptance(s)
    assert all(all(v.values()) for t, v in acc.items() if t != "A/baseline")
    assert all(ok for k, ok in acc["A/baseline"].items() if k != "torque_onset")  # the paper has no torque onset
    assert "torque_onset" not in acc["A/proposed"]


def test_shipped_spec_is_the_calibrated_optimum():
    shipped = load_shipped()
    hyper = shipped["calibration"]["hyper"]
    x = [hyper[k] for k in cal.HYPER_PARAMETERS]
    assert PopulationSpec.model_validate(shipped["spec"]) == cal.apply_hyper(PopulationSpec(), x)
    assert cal.CalibrationConfig.model_validate(shipped["calibration"]["config"]).arms == cal.FITTED_ARMS


def test_shipped_trials_reproduce():
    """Re-running shipped trials at the shipped optimum gives the stored metrics (cross-machine tolerance)."""
    shipped = load_shipped()
    cfg = cal.CalibrationConfig.model_validate(shipped["calibration"]["config"])
    spec = PopulationSpec.model_validate(shipped["spec"])
    stored = {(r["task"], r["strategy"], r["participant"]): r for r in shipped["calibration"]["trials"]}
    study_json = cal.study_config(cfg).model_dump_json()
    for task, strategy, i in (("A", "baseline", 1), ("B", "baseline", 2), ("A", "proposed", 3)):
        got = cal._run_trial((spec.model_dump_json(), study_json, i, task, strategy, cfg.seed))
        ref = stored[(task, strategy, i)]
        for k in cal.METRICS:
            assert_agree(got[k], ref[k], f"{task}/{i} {k}")


def test_calibration_trials_are_the_default_reproduce_trials():
    """A default study (what `takeover reproduce` runs) gives the calibration's rows (cross-machine tolerance)."""
    shipped = load_shipped()
    cfg = cal.CalibrationConfig.model_validate(shipped["calibration"]["config"])
    stored = {(r["task"], r["strategy"], r["participant"]): r for r in shipped["calibration"]["trials"]}
    study = StudyConfig()
    assert study.seed == cfg.study_seed and study.population_seed is None and cfg.seed == 2019
    want = {("A", "baseline", 3), ("B", "baseline", 5), ("A", "proposed", 4)}
    specs = [s for s in make_specs(study) if (s.task, s.strategy, s.participant) in want]
    assert len(specs) == 3
    for spec in specs:
        row, _ = run_trial(spec, study.model_dump_json())  # the package's default population
        for k in cal.METRICS:
            assert_agree(row[k], stored[(spec.task, spec.strategy, spec.participant)][k], f"{spec} {k}")


@settings(max_examples=60, deadline=None)
@given(x=st.lists(st.floats(-100.0, 100.0), min_size=len(HYPERS), max_size=len(HYPERS)))
def test_no_prior_can_leave_its_cited_range(x):
    spec = cal.apply_hyper(PopulationSpec(), x)
    for h in HYPERS:
        d = getattr(spec, h.field)
        if h.what == "value":
            got = d
        else:
            got = {"mean": d.mean, "mean_keep_sd": d.mean, "sd": d.sd, "cv": d.sd / abs(d.mean) if d.mean else 0.0}[h.what]
        assert h.low - 1e-12 <= got <= h.high + 1e-12, h.name


def test_a_value_prior_sets_the_population_constant_and_nothing_else():
    base = PopulationSpec()
    x = [0.5 * (h.low + h.high) for h in HYPERS]
    x[cal.HYPER_PARAMETERS.index("far_time_s")] = 1.2
    x[cal.HYPER_PARAMETERS.index("gain_far")] = 99.0  # clipped to its range
    spec = cal.apply_hyper(base, x)
    assert spec.far_time_s == 1.2 and spec.gain_far == 10.0
    assert spec.near_time_s == base.near_time_s and spec.gain_near == base.gain_near


def test_apply_hyper_keeps_the_coefficient_of_variation_of_a_mean_only_prior():
    base = PopulationSpec()
    x = [0.5 * (h.low + h.high) for h in HYPERS]
    i = cal.HYPER_PARAMETERS.index("delay_unaware_mean_s")
    x[i] = 0.45
    spec = cal.apply_hyper(base, x)
    cv = base.delay_unaware_s.sd / base.delay_unaware_s.mean
    assert spec.delay_unaware_s.mean == 0.45
    assert spec.delay_unaware_s.sd == pytest.approx(0.45 * cv, rel=1e-12)
    assert (spec.delay_unaware_s.low, spec.delay_unaware_s.high) == (base.delay_unaware_s.low, base.delay_unaware_s.high)


def test_acceptance_flags_each_failed_check():
    paper = cal.read_paper()
    trials = paper.to_dict("records")
    for r in trials:
        r["torque_onset_s"] = 2.0
        if r["task"] == "A" and r["strategy"] == "baseline":
            r["sw_angle_mean_deg"] += 3.0  # 1.75 paper SDs off
    acc = acceptance(cal.summarise(trials, paper, cal.FITTED_ARMS))
    a = acc["A/baseline"]
    assert a["sw_angle_mean_deg:mean"] is False and a["sw_angle_mean_deg:sd"] is True and a["torque_onset"] is True
    assert sum(not v for v in a.values()) == 1 and all(acc["B/baseline"].values()) and all(acc["A/proposed"].values())


@pytest.mark.slow
def test_full_objective_at_shipped_optimum_reproduces_summary():
    shipped = load_shipped()
    cfg = cal.CalibrationConfig.model_validate(shipped["calibration"]["config"]).model_copy(update={"workers": 1})
    spec = PopulationSpec.model_validate(shipped["spec"])
    trials = cal.run_trials(spec, cfg)
    s = cal.summarise(trials, cal.read_paper(), cfg.arms)
    want = shipped["calibration"]["summaries"][str(cfg.seed)]
    assert np.isclose(cal.objective_value(s), cal.objective_value(want), rtol=CROSS_MACHINE_RTOL, atol=0)


@pytest.mark.slow
def test_shipped_trial_to_trial_spread_reproduces():
    shipped = load_shipped()
    cfg = cal.CalibrationConfig.model_validate(shipped["calibration"]["config"]).model_copy(update={"workers": 1})
    got = cal.trial_spread(PopulationSpec.model_validate(shipped["spec"]), cfg)
    one_trial = 1.0 / (cfg.n * cfg.repeats)  # a trial at a boundary may round the other way on another CPU
    for task, want in shipped["calibration"]["spread"].items():
        for k in ("within_sd", "means_sd", "paper_sd"):
            assert np.isclose(got[task][k], want[k], rtol=CROSS_MACHINE_RTOL, atol=0), (task, k)
        for k in ("faster_than_paper", "slower_than_paper"):
            assert abs(got[task][k] - want[k]) <= one_trial + 1e-12, (task, k)
        assert abs(got[task]["incomplete"] - want["incomplete"]) <= 1


def test_late_torque_onset_in_task_a_is_penalised_by_its_excess():
    paper = cal.read_paper()
    trials = paper.to_dict("records")
    for r in trials:
        r["torque_onset_s"] = cal.ONSET_LIMIT_S - 0.5
    s = cal.summarise(trials, paper, cal.FITTED_ARMS)
    assert cal.objective_value(s) == pytest.approx(0.0, abs=1e-12)
    for r in trials:
        r["torque_onset_s"] = cal.ONSET_LIMIT_S + 0.5  # 2 scales late in every arm; only Task A's baseline counts
    s = cal.summarise(trials, paper, cal.FITTED_ARMS)
    assert cal.objective_value(s) == pytest.approx((0.5 / cal.ONSET_SCALE_S) ** 2)


def test_population_file_holds_only_what_a_rerun_gives_again_and_keeps_the_shipped_seed_first():
    res = cal.calibrate(TINY)
    data = population_file_dict(res, TINY)
    assert "elapsed_s" not in json.dumps(data)  # a wall time would differ on every re-run
    again, cfg = result_from_file(json.loads(json.dumps(data, sort_keys=True)))
    assert list(again.summaries) == [TINY.seed, 1] and again.summary == res.summary and cfg == TINY
    assert again.spread == res.spread and set(res.spread) == {cal.arm_label(a) for a in TINY.arms}


def test_trial_spread_splits_the_takeover_time_spread_into_within_and_between_participants():
    cfg = TINY.model_copy(update={"repeats": 3})
    spec = PopulationSpec()
    got = cal.trial_spread(spec, cfg)["A/baseline"]
    runs = [cal.run_trials(spec, cfg.model_copy(update={"study_seed": k})) for k in range(3)]
    assert runs[0] == cal.run_trials(spec, TINY)  # the calibration's own trials
    runs = [[t for t in run if t["strategy"] == "baseline"] for run in runs]
    tt = np.array([[next(t["takeover_time_s"] for t in run if t["participant"] == i) for run in runs]
                   for i in range(1, cfg.n + 1)])  # participant x trial seed
    assert np.isfinite(tt).all()
    assert got["within_sd"] == pytest.approx(np.sqrt(np.mean(np.var(tt, axis=1, ddof=1))), rel=1e-12)
    assert got["means_sd"] == pytest.approx(np.std(tt.mean(axis=1), ddof=1), rel=1e-12)
    paper = cal.read_paper()
    p = paper[(paper.task == "A") & (paper.strategy == "baseline")]["takeover_time_s"].to_numpy(float)
    assert got["paper_sd"] == pytest.approx(np.std(p, ddof=1), rel=1e-12)
    assert got["faster_than_paper"] == pytest.approx(np.mean(tt < p.min())) and got["incomplete"] == 0
    assert got["slower_than_paper"] == pytest.approx(np.mean(tt > p.max()))


def test_a_trial_to_trial_spread_beyond_the_papers_is_reported_as_a_check_not_met():
    from takeover.study.calibration_report import calibration_markdown

    res = cal.calibrate(TINY)
    row = {"within_sd": 0.3, "means_sd": 0.5, "paper_sd": 0.59, "faster_than_paper": 0.0, "slower_than_paper": 0.25,
           "incomplete": 0}
    res.spread = {"A/baseline": row}
    doc = calibration_markdown(res, TINY)
    assert "| A/baseline | 0.30 | 0.50 | 0.59 | yes | 0% | 25% | 0 |" in doc and "trial_to_trial_sd" not in doc
    res.spread = {"A/baseline": {**row, "within_sd": 0.6}}
    doc = calibration_markdown(res, TINY)
    assert "| A/baseline | 0.60 | 0.50 | 0.59 | **no** |" in doc and "A/baseline: trial_to_trial_sd" in doc


def test_the_report_sets_the_window_means_against_the_vehicle():
    """Deviation S5 in the report: the paper's and the shipped population's pairs of window means."""
    from takeover.study.calibration_report import calibration_markdown, load_shipped, result_from_file

    res, cfg = result_from_file(load_shipped())
    doc = calibration_markdown(res, cfg)
    sec = doc[doc.index("## Window means against the vehicle"):doc.index("## Checks not met")]
    row = next(line for line in sec.splitlines() if line.startswith("| A | mean yaw rate"))
    paper_r, paper_sd = (float(v.split()[0]) for v in row.split("|")[3].split(","))
    sim_r, sim_sd = (float(v.split()[0]) for v in row.split("|")[4].split(","))
    assert paper_r == pytest.approx(-0.30, abs=0.005) and paper_sd == pytest.approx(0.493, abs=0.001)
    # the model's participants lie near the vehicle's line: the end-state terms scatter them a little (more since
    # the window starts in the clothoid, where the yaw rate still rises, D7), the paper's far more
    assert sim_r > 0 and sim_sd < paper_sd / 5
    assert "| B | mean T_H [N m] on mean yaw rate [deg/s] |" in sec and "16 of 26 |" in sec
    # another table of baseline data: the paper's side follows it
    other = cal.read_paper().assign(yaw_rate_mean_deg_s=lambda d: 0.2 * d.sw_angle_mean_deg)
    assert "+1.00, 0.000 deg/s" in calibration_markdown(res, cfg, other)


def test_the_pinned_window_means_are_reported_but_not_fitted():
    """Moving Task A's window means of the wheel angle and the yaw rate (pinned by the vehicle in the full
    curve, S5) changes the acceptance checks, not the objective; any other column moves both."""
    paper = cal.read_paper()
    trials = paper.to_dict("records")
    base = cal.summarise(trials, paper, cal.FITTED_ARMS)
    assert cal.objective_value(base) == pytest.approx(0.0, abs=1e-12)
    for r in trials:
        if r["task"] == "A":
            r["sw_angle_mean_deg"] += 1.5 + 0.2 * r["participant"] % 3  # level and spread both off
            r["yaw_rate_mean_deg_s"] *= 1.3
    moved = cal.summarise(trials, paper, cal.FITTED_ARMS)
    assert cal.objective_value(moved) == pytest.approx(0.0, abs=1e-12)
    acc = acceptance(moved)
    assert not acc["A/baseline"]["sw_angle_mean_deg:mean"] and not acc["A/proposed"]["yaw_rate_mean_deg_s:mean"]
    assert {(a, m) for a, m in cal.PINNED_TERMS} == {(a, m) for a in ("A/baseline", "A/proposed")
                                                       for m in ("sw_angle_mean_deg", "yaw_rate_mean_deg_s")}
    for r in trials:
        if r["task"] == "B":
            r["yaw_rate_mean_deg_s"] *= 1.3  # Task B's are not pinned
    assert cal.objective_value(cal.summarise(trials, paper, cal.FITTED_ARMS)) > 0.1


def test_cybernetic_drivers_are_fitted_over_the_same_priors_with_their_own_far_gain():
    from takeover.study.calibration_space import CYBERNETIC_HYPERS, hypers_for

    assert hypers_for("two_point") is HYPERS and hypers_for("cybernetic") is CYBERNETIC_HYPERS
    shared = [h for h in HYPERS if h.name != "gain_far"]
    assert list(CYBERNETIC_HYPERS[:-1]) == shared and CYBERNETIC_HYPERS[-1].field == "cyber_far_gain_rad_rad"
    base = PopulationSpec(visual_law="cybernetic")
    x = [0.5 * (h.low + h.high) for h in CYBERNETIC_HYPERS]
    x[-1] = 99.0  # clipped to the cited range
    spec = cal.apply_hyper(base, x, CYBERNETIC_HYPERS)
    assert spec.visual_law == "cybernetic" and spec.cyber_far_gain_rad_rad == CYBERNETIC_HYPERS[-1].high
    assert spec.gain_far == base.gain_far  # the two-point gain is not the cybernetic law's


def test_a_cybernetic_calibration_keeps_its_law_and_names_its_hyper_parameters():
    from takeover.study.calibration_report import calibration_markdown, population_file_dict, result_from_file
    from takeover.study.calibration_space import CYBERNETIC_HYPERS

    res = cal.calibrate(TINY, base=PopulationSpec(visual_law="cybernetic"))
    assert res.spec.visual_law == "cybernetic" and list(res.hyper) == [h.name for h in CYBERNETIC_HYPERS]
    doc = calibration_markdown(res, TINY)
    assert "cybernetic visual law" in doc and "| `cyber_far_gain` |" in doc and "| `gain_far` |" not in doc
    again, _ = result_from_file(json.loads(json.dumps(population_file_dict(res, TINY), sort_keys=True)))
    assert again.spec == res.spec and again.hyper == res.hyper
