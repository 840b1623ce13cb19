"""The synthetic human driver: NDA, reaction, awareness, arms, preview steering, haptics."""

from __future__ import annotations

import math

import numpy as np

from takeover.driver.attention import ReactionTimes, sample_diffusion_reaction_times, sample_reaction_times
from takeover.driver.core import EYES_ON, ON_PHONE, DriverCore
from takeover.driver.params import DriverParams
from takeover.driver.reengagement import decision_time
from takeover.driver.steering import PreviewPoints
from takeover.sim.interfaces import DriverAction, DriverObservation
from takeover.vehicle.plant import HandImpedance
from takeover.vehicle.params import VehicleParams
from takeover.vehicle.steady_state import steady_state

__all__ = ["HumanDriver", "felt_centring_stiffness"]


def felt_centring_stiffness(vehicle: VehicleParams, speed_m_s: float) -> float:
    """The wheel's centring stiffness as felt in steady cornering [N m/rad]: the torque that
    holds a curve per wheel angle, which the driver learns in the practice drive (the paper's
    five minutes of natural driving). With the EPS assist it is about ``K_sw / (1 + G)``."""
    ss = steady_state(vehicle, speed_m_s, 1.0 / 190.0)
    return ss.torque_Nm / ss.sw_angle_rad

#: Reaction times of a settled driver: on the road and on the wheel since forever.
_SETTLED = ReactionTimes(-math.inf, -math.inf)


class HumanDriver:
    """A driver reading a phone until the TOR, then taking over.

    Parameters
    ----------
    params : the participant's hidden parameters.
    feel_Nm_rad : the wheel's centring stiffness in the driver's internal model; default
        :func:`felt_centring_stiffness` of ``vehicle`` at the scenario's speed.
    vehicle : the car the driver practised in (default: the paper's).
    settled : start fully aware with active arms on the wheel (no takeover).

    The period's law is :class:`~takeover.driver.core.DriverCore`, shared with the compiled loop:
    the active torque ``T_act = e (K_feel_hat theta_aim) (1 + motor noise) + remnant + F + e T_reflex``
    (``F``: the voluntary correction of the help felt on the wheel, H23; ``T_reflex``: the stretch reflex);
    the arms hold the wheel about ``theta_aim`` with stiffness ``K(t)``, so the
    torque sensor reads ``T_act + K (theta_aim - theta) - B theta_dot - J theta_ddot``.
    """

    def __init__(self, params: DriverParams | None = None, feel_Nm_rad: float | None = None,
                 settled: bool = False, vehicle: VehicleParams | None = None):
        self.params = params or DriverParams()
        self._run_params = self.params  # this run's: reset() may draw its awareness recovery time
        self._feel_given = feel_Nm_rad
        self.feel_Nm_rad = feel_Nm_rad if feel_Nm_rad is not None else math.nan
        self.vehicle = vehicle or VehicleParams()
        self.settled = settled
        self.reaction: ReactionTimes | None = None
        self._core: DriverCore | None = None
        self._rng: np.random.Generator | None = None

    # -- protocol -------------------------------------------------------
    def reset(self, scenario, rng: np.random.Generator) -> None:
        p = self._run_params = self.params
        self._rng = rng
        if self.settled:
            self.reaction = _SETTLED
        elif p.reengagement == "diffusion":
            self.reaction = sample_diffusion_reaction_times(p.eyes_on_road_s, p.hands_on_s, p.nondecision_s,
                                                            p.decision_noise_1_sqrt_s, rng)
            self._run_params = p.model_copy(update={
                "awareness_tau_s": decision_time(p.awareness_tau_s, p.awareness_noise_1_sqrt_s, rng)})
        else:
            self.reaction = sample_reaction_times(p.eyes_on_road_s, p.hands_on_s, p.reaction_jitter_s, rng)
        v = self._speed_m_s = scenario.speed_m_s
        if self._feel_given is None:
            self.feel_Nm_rad = felt_centring_stiffness(self.vehicle, v)
        # aim along the planned path: in a lane change, the manoeuvre the car is already making
        self._preview = PreviewPoints(scenario.path, v * p.near_time_s, v * p.far_time_s)
        self._core = None  # built at the first step, which knows the period

    @property
    def awareness(self) -> float:
        """Situation awareness since the eyes came back (0 before the first step)."""
        return self._core.aware if self._core is not None else 0.0

    def _make_core(self, dt_s: float) -> DriverCore:
        rt = self.reaction
        return DriverCore(self._run_params, rt.eyes_on_road_s, rt.hands_on_s, self.feel_Nm_rad, dt_s, self._speed_m_s)

    def fast_kernel(self, periods: int, dt_s: float):
        """The compiled loop of :meth:`step` (``_human.pyx``) for the run :meth:`reset` prepared.

        Draws this run's ``periods`` normals at once; None for a subclass that changes
        :meth:`reset` or :meth:`step` (the simulator then calls :meth:`step`).
        """
        if type(self).step is not HumanDriver.step or type(self).reset is not HumanDriver.reset:
            return None
        from takeover.driver._human import HumanKernel

        return HumanKernel(self._make_core(dt_s), self.settled, self._preview, self._preview.road,
                           self._rng.standard_normal(periods))

    def step(self, obs: DriverObservation) -> DriverAction:
        assert self.reaction is not None and self._rng is not None, "reset() first"
        # draw every period so the noise at time t is common to all strategies
        xi = float(self._rng.standard_normal())
        core = self._core = self._core or self._make_core(obs.dt_s)
        t_tor = -math.inf if self.settled else obs.tor_time_s
        near = far = 0.0
        if core.looking(obs.t_s, t_tor):
            near, far = self._preview.angles(obs.x_global_m, obs.y_global_m, obs.psi_rad, 0.0, obs.path_station_m)
        what = core.step(obs.t_s, t_tor, obs.dt_s, near, far, obs.sw_angle_rad, obs.torque_haptic_Nm,
                         obs.torque_driver_Nm, xi)
        if what == ON_PHONE:
            return DriverAction()  # hands off, gaze down
        if what == EYES_ON:
            return DriverAction(hands_on=False, attention_high=True)
        hands = HandImpedance(stiffness_Nm_rad=core.hand_stiffness, damping_Nms_rad=core.hand_damping,
                              inertia_kgm2=core.hand_inertia, angle_eq_rad=core.angle_eq,
                              torque_active_Nm=core.torque_active)
        return DriverAction(hands=hands, hands_on=True, attention_high=True)
