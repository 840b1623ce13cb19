"""Closed loop: every strategy with the scripted stand-in driver."""

import numpy as np
import pytest

from takeover.control.types import Phase
from takeover.driver.scripted import ScriptedDriver
from takeover.road.library import load_scenario
from takeover.sim.simulator import simulate

DT = 0.02


@pytest.fixture(scope="module")
def runs():
    out = {}
    for task in ("A", "B"):
        sc = load_scenario(task)
        for s in ("proposed", "baseline"):
            out[task, s] = (sc, simulate(sc, s, driver=ScriptedDriver(), seed=0, duration_s=20.0).columns)
    return out


@pytest.mark.parametrize("task", ["A", "B"])
def test_proposed_completes_with_phases_and_alpha_ref_steps(runs, task):
    sc, c = runs[task, "proposed"]
    done = np.flatnonzero(c["takeover_complete"])
    assert done.size and 3.0 < c["t_s"][done[0]] - sc.tor_time_s < 15.0
    pre = slice(0, done[0])
    phases = c["phase"][pre]
    first1 = np.argmax(phases == Phase.GUIDANCE)
    first2 = np.argmax(phases == Phase.ASSISTANCE)
    assert phases[first1] == Phase.GUIDANCE and phases[first2] == Phase.ASSISTANCE and first1 < first2
    # alpha_ref climbs through 0.3, 0.6, 0.9 to 1.0, in that order
    aref = np.round(c["alpha_ref"][pre], 6)
    firsts = [np.argmax(aref == v) for v in (0.3, 0.6, 0.9, 1.0)]
    assert all(aref[i] == v for i, v in zip(firsts, (0.3, 0.6, 0.9, 1.0)))
    assert firsts == sorted(firsts)
    assert np.all(c["alpha"] <= c["alpha_ref"] + 1e-12)
    # before the TOR the automation drives alone
    tor = np.argmax(c["tor_active"])
    assert np.all(c["torque_haptic_Nm"][:tor] == 0) and np.all(c["alpha_ref"][:tor] == 0)
    # released afterwards; lane kept
    assert c["torque_automation_Nm"][-1] == 0.0 and abs(c["torque_haptic_Nm"][-1]) < 1e-12
    assert np.max(np.abs(c["lateral_error_m"])) < 0.15


def test_proposed_torque_split_in_trace(runs):
    sc, c = runs["A", "proposed"]
    done = np.flatnonzero(c["takeover_complete"])[0]
    hands = np.flatnonzero(c["phase"] != 0)[0]
    k = slice(hands + 5, done)
    # the column gets T_H + T_A + T_hpt ~ T_ref (up to the probe and the one-period lag of T_H)
    total = c["torque_driver_Nm"][k] + c["torque_automation_Nm"][k] + c["torque_haptic_Nm"][k]
    assert np.sqrt(np.mean((total - c["torque_ref_Nm"][k]) ** 2)) < 0.3
    # the driver's share grows: T_H over the first and the last second before completion
    th = c["torque_driver_Nm"]
    assert th[done - 50:done].mean() > 2 * th[hands:hands + 50].mean()


@pytest.mark.parametrize("task", ["A", "B"])
def test_baseline_completes_and_fades_at_2p5(runs, task):
    sc, c = runs[task, "baseline"]
    done = np.flatnonzero(c["takeover_complete"])
    assert done.size
    t1 = np.argmax(c["alpha_ref"] == 1.0)
    ta = c["torque_automation_Nm"][t1:]
    stop = np.argmax(np.abs(ta) <= 1e-12)
    slopes = np.abs(np.diff(ta[:stop])) / DT
    np.testing.assert_allclose(slopes, 2.5, atol=1e-9)
    assert np.all(c["torque_haptic_Nm"] == 0) and np.all(c["phase"] == 0)


@pytest.mark.parametrize("strategy", ["immediate", "ramp", "automation"])
def test_other_strategies_run_on_task_a(strategy):
    sc = load_scenario("A")
    c = simulate(sc, strategy, driver=ScriptedDriver(), seed=0, duration_s=20.0).columns
    done = bool(c["takeover_complete"].any())
    assert done == (strategy != "automation")
    assert np.all(np.abs(c["torque_automation_Nm"]) <= 10) and np.all(np.abs(c["torque_haptic_Nm"]) <= 10)
