"""Shared helpers for the driver tests."""

from __future__ import annotations

import pytest

from takeover.road.library import load_scenario


class RecordingDriver:
    """Wraps a driver and keeps every observation and action."""

    def __init__(self, inner):
        self.inner, self.obs, self.actions = inner, [], []

    def reset(self, scenario, rng):
        self.inner.reset(scenario, rng)

    def step(self, obs):
        act = self.inner.step(obs)
        self.obs.append(obs)
        self.actions.append(act)
        return act


@pytest.fixture(scope="session")
def task_a():
    return load_scenario("A")
