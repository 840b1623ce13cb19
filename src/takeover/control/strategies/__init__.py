"""Takeover strategies, selectable by name through :data:`REGISTRY`."""

from __future__ import annotations

from takeover.control.strategies.base import Decision, StepContext, Strategy
from takeover.control.strategies.baseline import BaselineParams, BaselineStrategy
from takeover.control.strategies.proposed import ProposedStrategy
from takeover.control.strategies.simple import AutomationStrategy, ImmediateStrategy, RampParams, RampStrategy

__all__ = ["REGISTRY", "make_strategy", "Strategy", "StepContext", "Decision", "BaselineParams", "RampParams"]

#: name -> strategy class, in the order the CLI lists them.
REGISTRY: dict[str, type[Strategy]] = {
    cls.name: cls
    for cls in (AutomationStrategy, ImmediateStrategy, BaselineStrategy, RampStrategy, ProposedStrategy)
}


def make_strategy(name: str, config) -> Strategy:
    """Build the strategy ``name`` for a :class:`~takeover.control.config.ControllerConfig`."""
    try:
        cls = REGISTRY[name]
    except KeyError:
        raise ValueError(f"strategy must be one of {', '.join(REGISTRY)}; got {name!r}") from None
    return cls(config)
