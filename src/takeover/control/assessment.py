"""Driver-state assessment: cognitive state, physical state, control ability.

Supplementary Fig. 6a: the control ability is LOW when both the cognitive and
the physical state are low, MEDIUM when one is low, HIGH when both are high.

Timing rules (all counted in control periods, never from the time stamps):

* ``attention_high`` must be reported continuously for ``attention_on_s``
  before the cognitive state counts as high; it drops to low once attention
  has been low continuously for ``attention_off_s``.
* ``hands_on`` is debounced the same way (``hands_on_s`` / ``hands_off_s``).
* the physical state is high while the hands are on (debounced) and the
  stiffness estimate has exceeded ``K1`` (the estimator's ``physical_high``)
  for ``physical_on_s``; it drops after ``physical_off_s`` below ``K1``.
"""

from __future__ import annotations

from dataclasses import dataclass

from pydantic import BaseModel, ConfigDict, Field

from takeover.control.types import Ability

__all__ = ["AssessmentParams", "Debounce", "AssessmentState", "DriverAssessment", "control_ability"]


class AssessmentParams(BaseModel):
    """Debounce times of the driver-monitoring signals."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    attention_on_s: float = Field(0.3, ge=0, le=5, description="attention must be high this long to count [s]")
    attention_off_s: float = Field(0.2, ge=0, le=5, description="attention low this long drops the cognitive state [s]")
    hands_on_s: float = Field(0.2, ge=0, le=5, description="hands detected this long count as on [s]")
    hands_off_s: float = Field(0.2, ge=0, le=5, description="hands missing this long count as off [s]")
    physical_on_s: float = Field(0.2, ge=0, le=5, description="K above K1 this long makes the physical state high [s]")
    physical_off_s: float = Field(0.5, ge=0, le=5, description="K below K1 this long makes it low again [s]")


def control_ability(cognitive_high: bool, physical_high: bool) -> Ability:
    """Supplementary Fig. 6a: two lows -> LOW, one low -> MEDIUM, none -> HIGH."""
    n = int(bool(cognitive_high)) + int(bool(physical_high))
    return Ability(n)  # LOW = 0, MEDIUM = 1, HIGH = 2


class Debounce:
    """A boolean that changes only after the raw input held the new value long enough.

    Parameters
    ----------
    on_steps, off_steps : periods the raw value must stay True / False.
    """

    __slots__ = ("on_steps", "off_steps", "state", "_count")

    def __init__(self, on_steps: int, off_steps: int):
        self.on_steps, self.off_steps = int(on_steps), int(off_steps)
        self.reset()

    def reset(self, state: bool = False) -> None:
        self.state = state
        self._count = 0

    def update(self, raw: bool) -> bool:
        """Feed one sample; returns the debounced state."""
        if raw == self.state:
            self._count = 0
            return self.state
        self._count += 1
        # the sample that starts the change counts as the first period
        if self._count >= (self.on_steps if raw else self.off_steps):
            self.state, self._count = raw, 0
        return self.state


@dataclass(slots=True)
class AssessmentState:
    """Output of :meth:`DriverAssessment.update`."""

    cognitive_high: bool = False
    hands_on: bool = False
    physical_high: bool = False
    ability: Ability = Ability.LOW


def _steps(t_s: float, dt_s: float) -> int:
    return max(int(round(t_s / dt_s)), 1) if t_s > 0 else 0


class DriverAssessment:
    """Debounced cognitive and physical states and the resulting ability."""

    def __init__(self, params: AssessmentParams, dt_s: float):
        self.params = params
        self._att = Debounce(_steps(params.attention_on_s, dt_s), _steps(params.attention_off_s, dt_s))
        self._hands = Debounce(_steps(params.hands_on_s, dt_s), _steps(params.hands_off_s, dt_s))
        self._phys = Debounce(_steps(params.physical_on_s, dt_s), _steps(params.physical_off_s, dt_s))
        self.state = AssessmentState()

    def reset(self) -> None:
        self._att.reset()
        self._hands.reset()
        self._phys.reset()
        self.state = AssessmentState()

    def update(self, attention_high: bool, hands_on: bool, stiffness_high: bool) -> AssessmentState:
        """One period: raw DMS / hands signals and the estimator's ``physical_high``."""
        s = self.state
        s.cognitive_high = self._att.update(bool(attention_high))
        s.hands_on = self._hands.update(bool(hands_on))
        s.physical_high = s.hands_on and self._phys.update(bool(stiffness_high))
        s.ability = control_ability(s.cognitive_high, s.physical_high)
        return s
