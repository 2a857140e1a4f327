"""Analytic policies for ``SlipHopper-v0``: observation at apex -> [stiffness N/m, touchdown angle rad].

Every policy follows the paper's strategy: plan the stance from the target speed
(:func:`slip_model.strategy.touchdown_plan`), size the spring with a stance model for a symmetric
stance at the plan angle, and place the foot at Raibert's neutral point of the last measured stance
time plus a PID correction on the speed error. The policies differ only in the stance model:
:class:`ClosedFormPolicy` (TMM, TMM-implicit, HMM), :class:`NumericalPolicy`, :class:`TablePolicy`,
:class:`RaibertPolicy`. Why the spring is sized at the plan angle and not from the measured stance
time: ``docs/design.md``, section "The stiffness plan".

Every policy implements :class:`baselines.protocol.Policy` (the stable-baselines3 ``predict``
interface) and keeps its PID state; call :meth:`AnalyticPolicy.reset` (or pass ``episode_start``) at
the start of an episode. :attr:`AnalyticPolicy.last_decision` holds what it planned.
"""

from __future__ import annotations

import functools
import math
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from baselines.protocol import Decision, Policy
from slip_common.config import ConfigError, load_section, require
from slip_model import observation as obs_index
from slip_model.observation import touchdown_vertical_speed
from slip_model.params import Real, RobotConfig, StrategyConfig, Text, parameters
from slip_model.stance import NoStanceSolutionError, numerical_stiffness
from slip_model.stiffness import hmm_stiffness, tmm_implicit_stiffness, tmm_stiffness
from slip_model.strategy import theta_max, touchdown_plan
from slip_model.touchdown import nominal_stance_time


@parameters
class PolicyConfig:
    """Gains shared by every analytic policy (section ``policy`` of ``configs/evaluation.yaml``).

    The foot-placement gains are in metres of foot displacement per m/s of speed error (``kp``),
    per m/s summed over hops (``ki``) and per m/s change between hops (``kd``); the speed error,
    ``target - forward`` (:meth:`AnalyticPolicy.speed_error`), is saturated at
    ``speed_error_limit_m_per_s`` first, and a runner too fast (a negative error) gets its foot placed
    further ahead, to brake. ``braking_margin_deg`` keeps the plan angle (the
    one the stiffness is sized for) that far below the angle cap.
    """

    kp_m_per_m_per_s: Real = 0.08
    ki_m_per_m_per_s: Real = 0.004
    kd_m_per_m_per_s: Real = 0.0
    braking_margin_deg: Real = 3.0
    integral_limit_m: Real = 0.05
    speed_error_limit_m_per_s: Real = 0.5
    min_touchdown_angle_deg: Real = 0.0
    raibert_stiffness_n_per_m: Real = 7402.0
    numerical_criterion: Text = "time"

    def __post_init__(self) -> None:
        require(self.kp_m_per_m_per_s >= 0, "kp_m_per_m_per_s must be >= 0")
        require(self.ki_m_per_m_per_s >= 0, "ki_m_per_m_per_s must be >= 0")
        require(self.kd_m_per_m_per_s >= 0, "kd_m_per_m_per_s must be >= 0")
        require(0 <= self.braking_margin_deg < 15, "braking_margin_deg must be in [0, 15)")
        require(self.integral_limit_m >= 0, "integral_limit_m must be >= 0")
        require(self.speed_error_limit_m_per_s > 0, "speed_error_limit_m_per_s must be > 0")
        require(0 <= self.min_touchdown_angle_deg < 45, "min_touchdown_angle_deg must be in [0, 45)")
        require(self.raibert_stiffness_n_per_m > 0, "raibert_stiffness_n_per_m must be > 0")
        require(
            self.numerical_criterion in ("time", "symmetric"),
            f"numerical_criterion must be 'time' or 'symmetric', got {self.numerical_criterion!r}",
        )


def load_policy_config(path: str | Path | None = None) -> PolicyConfig:
    """The ``policy`` section of ``path`` (None: the Python defaults); errors name the file and the key."""
    return PolicyConfig() if path is None else load_section(PolicyConfig, path, "policy")


#: A stiffness model: (mass, leg_length, touchdown_angle, forward_speed, vertical_speed, gravity) -> N/m.
StiffnessModel = Callable[[float, float, float, float, float, float], float]


class AnalyticPolicy(Policy):
    """Neutral-point foot placement with PID, and a stiffness model for a symmetric stance.

    Subclasses set :attr:`name` and implement :meth:`stiffness`.
    """

    name = "analytic"

    def __init__(
        self,
        robot: RobotConfig | None = None,
        strategy: StrategyConfig | None = None,
        gains: PolicyConfig | None = None,
    ) -> None:
        self.robot = robot or RobotConfig()
        self.strategy = strategy or StrategyConfig()
        self.gains = gains or PolicyConfig()
        self.last_decision: Decision | None = None
        self.reset()

    def reset(self) -> None:
        """Forget the PID state (call at the start of every episode)."""
        self._integral_m = 0.0
        self._previous_error: float | None = None
        self.last_decision = None

    def stiffness(self, touchdown_angle_rad: float, forward_speed: float, vertical_speed: float) -> float:
        raise NotImplementedError

    def speed_error(self, observation: np.ndarray) -> float:
        """The speed error the foot placement corrects, ``target - forward`` (m/s; + = too slow, the sign of the
        residual's ``speed_error``), saturated at ``speed_error_limit_m_per_s``. A query: no state changes.

        Why saturated: a target step of several m/s would otherwise ask for one violent hop (the foot under the
        hip, the apex lost); the correction acts on a few tenths of m/s at most.
        """
        limit = self.gains.speed_error_limit_m_per_s
        forward_speed = float(observation[obs_index.FORWARD_SPEED])
        return float(np.clip(float(observation[obs_index.TARGET_SPEED]) - forward_speed, -limit, limit))

    def plan_touchdown_angle(self, observation: np.ndarray) -> tuple[float, float]:
        """This hop's touchdown angle (rad) and :meth:`speed_error` (m/s), advancing the PID state by the hop
        (its integral and last error): call it once per hop, as :meth:`decide` does."""
        forward_speed = float(observation[obs_index.FORWARD_SPEED])
        target_speed = float(observation[obs_index.TARGET_SPEED])
        last_stance_time = float(observation[obs_index.LAST_STANCE_TIME])
        gains = self.gains
        error = self.speed_error(observation)
        # The integral of the error, held within +-integral_limit_m.
        self._integral_m = float(
            np.clip(self._integral_m + gains.ki_m_per_m_per_s * error, -gains.integral_limit_m, gains.integral_limit_m)
        )
        derivative = 0.0 if self._previous_error is None else error - self._previous_error
        self._previous_error = error
        # The neutral point, moved ahead for a runner too fast (a negative error) and back for one too slow.
        foot_offset_m = (
            forward_speed * last_stance_time / 2.0
            - gains.kp_m_per_m_per_s * error
            - self._integral_m
            - gains.kd_m_per_m_per_s * derivative
        )
        leg = self.robot.leg_rest_length_m
        angle = math.asin(float(np.clip(foot_offset_m / leg, -1.0, 1.0)))
        # The limit follows the faster of the actual and the target speed: capping at the target's
        # limit alone would forbid the forward foot placement a runner that is too fast brakes with.
        upper = theta_max(max(target_speed, forward_speed, 1e-6), self.strategy)
        lower = math.radians(gains.min_touchdown_angle_deg)
        return float(np.clip(angle, lower, upper)), error

    def touchdown_angle(self, observation: np.ndarray) -> tuple[float, float]:
        """Deprecated (goes in 0.7.0): :meth:`plan_touchdown_angle`, which this calls, advances the PID state; the
        error returned here keeps its old sign, ``forward - target``."""
        warnings.warn("AnalyticPolicy.touchdown_angle is deprecated: it advances the PID state; use "
                      "plan_touchdown_angle (its speed error is target - forward) or speed_error (a query); the old "
                      "name goes in 0.7.0", DeprecationWarning, stacklevel=2)
        angle, error = self.plan_touchdown_angle(observation)
        return angle, -error

    def decide(self, observation: np.ndarray) -> Decision:
        """The full decision for one hop from one (1-D) observation."""
        observation = np.asarray(observation, dtype=np.float64)
        if observation.shape != (obs_index.OBSERVATION_SIZE,):
            raise ValueError(
                f"observation must have shape ({obs_index.OBSERVATION_SIZE},), got {observation.shape}"
            )
        if not np.all(np.isfinite(observation)):
            raise ValueError(f"observation has non-finite values: {observation}")
        angle, error = self.plan_touchdown_angle(observation)
        forward_speed = max(float(observation[obs_index.FORWARD_SPEED]), 1e-3)
        target_speed = max(float(observation[obs_index.TARGET_SPEED]), 1e-3)
        robot = self.robot
        plan = touchdown_plan(target_speed, robot, self.strategy)
        vertical_speed = touchdown_vertical_speed(
            float(observation[obs_index.APEX_HEIGHT]), angle, robot.leg_rest_length_m, robot.gravity_m_per_s2
        )
        leg = robot.leg_rest_length_m
        # The plan angle: where a stance of the planned duration is symmetric at this speed, kept a
        # braking margin below the cap (docs/design.md, "The stiffness plan", step 2).
        angle_limit = theta_max(max(target_speed, forward_speed), self.strategy)
        plan_angle = math.asin(min(forward_speed * plan.stance_time / (2.0 * leg), 1.0))
        stiffness_angle = max(min(plan_angle, angle_limit - math.radians(self.gains.braking_margin_deg)), 1e-3)
        desired_stance_time = nominal_stance_time(leg, stiffness_angle, forward_speed)
        stiffness = self.stiffness(stiffness_angle, forward_speed, vertical_speed)
        decision = Decision(
            stiffness_n_per_m=float(stiffness),
            touchdown_angle_rad=angle,
            desired_stance_time_s=desired_stance_time,
            touchdown_vertical_speed_m_per_s=vertical_speed,
            speed_error_m_per_s=error,
        )
        self.last_decision = decision
        return decision

    def act(self, observation: np.ndarray, deterministic: bool = True) -> np.ndarray:
        """``[stiffness (N/m), touchdown angle (rad)]`` as float32 for one observation (:meth:`decide`)."""
        decision = self.decide(observation)
        return np.array([decision.stiffness_n_per_m, decision.touchdown_angle_rad], dtype=np.float32)

    def _model_args(self, touchdown_angle_rad: float, forward_speed: float, vertical_speed: float) -> tuple:
        robot = self.robot
        return (robot.mass_kg, robot.leg_rest_length_m, touchdown_angle_rad, forward_speed, min(vertical_speed, 0.0))


#: The closed-form stiffness models a :class:`ClosedFormPolicy` can use, by policy name.
CLOSED_FORMS: dict[str, Callable[..., Any]] = {
    "tmm": tmm_stiffness,  # the paper's triangle-motion-model closed form
    "tmm-implicit": tmm_implicit_stiffness,  # TMM's symmetry equation without the triple-angle truncation
    "hmm": hmm_stiffness,  # the harmonic motion model: half a vertical oscillation, m (pi / Ts)^2
}


class ClosedFormPolicy(AnalyticPolicy):
    """Stiffness from one closed-form stance model of :data:`CLOSED_FORMS`, named by ``model``.

    Why one class: the closed-form policies differ only in the function they call.
    """

    def __init__(
        self,
        model: str = "tmm",
        robot: RobotConfig | None = None,
        strategy: StrategyConfig | None = None,
        gains: PolicyConfig | None = None,
    ) -> None:
        if model not in CLOSED_FORMS:
            raise ConfigError(f"unknown closed-form model {model!r}; known: {', '.join(CLOSED_FORMS)}")
        self.name = model
        self._stiffness_model = CLOSED_FORMS[model]
        super().__init__(robot=robot, strategy=strategy, gains=gains)

    def stiffness(self, touchdown_angle_rad: float, forward_speed: float, vertical_speed: float) -> float:
        args = self._model_args(touchdown_angle_rad, forward_speed, vertical_speed)
        return float(self._stiffness_model(*args, gravity=self.robot.gravity_m_per_s2))


class ExactPolicy(AnalyticPolicy):
    """Base of the policies that use the exact stiffness (criterion ``numerical_criterion``).

    Where the exact stance has no solution the policy falls back to TMM and counts the fallback in
    ``fallbacks``; subclasses implement :meth:`exact_stiffness` (NaN = no solution).
    """

    def reset(self) -> None:
        super().reset()
        self.fallbacks = 0

    def exact_stiffness(self, args: tuple, gravity: float) -> float:
        raise NotImplementedError

    def stiffness(self, touchdown_angle_rad: float, forward_speed: float, vertical_speed: float) -> float:
        args = self._model_args(touchdown_angle_rad, forward_speed, vertical_speed)
        gravity = self.robot.gravity_m_per_s2
        value = self.exact_stiffness(args, gravity)
        if math.isfinite(value):
            return value
        self.fallbacks += 1
        return float(tmm_stiffness(*args, gravity=gravity))


class NumericalPolicy(ExactPolicy):
    """Stiffness from a full solve around the exact stance integrator, every hop.

    The accurate reference (:func:`slip_model.stance.numerical_stiffness`, compiled). The search
    starts from TMM. No solution: for example a touchdown so slow that the mass bounces back.
    """

    name = "numerical"

    def exact_stiffness(self, args: tuple, gravity: float) -> float:
        try:
            return float(
                numerical_stiffness(*args, gravity=gravity, criterion=self.gains.numerical_criterion).stiffness
            )
        except NoStanceSolutionError:
            return math.nan


class TablePolicy(ExactPolicy):
    """Stiffness from the tabulated exact solution (:func:`slip_model.table.table_stiffness`), every hop.

    The numerical policy's answer at a closed form's cost; no value where the table has none (no
    stance solution, or outside its grid).
    """

    name = "table"

    def exact_stiffness(self, args: tuple, gravity: float) -> float:
        from slip_model.table import table_stiffness  # local: loads the table file only when used

        try:
            return float(table_stiffness(*args, gravity=gravity, criterion=self.gains.numerical_criterion))
        except ValueError:
            return math.nan


class RaibertPolicy(AnalyticPolicy):
    """Raibert's classic controller: the same foot placement, a constant leg stiffness."""

    name = "raibert"

    def stiffness(self, touchdown_angle_rad: float, forward_speed: float, vertical_speed: float) -> float:
        return self.gains.raibert_stiffness_n_per_m


#: The analytic policies by name: each a factory taking ``robot=``, ``strategy=``, ``gains=`` keywords.
POLICIES: dict[str, Callable[..., AnalyticPolicy]] = {
    **{name: functools.partial(ClosedFormPolicy, name) for name in CLOSED_FORMS},
    "numerical": NumericalPolicy,
    "table": TablePolicy,
    "raibert": RaibertPolicy,
}
