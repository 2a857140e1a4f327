"""A residual action space on top of TMM: the agent corrects the analytic policy, it does not replace it.

``TMMResidualWrapper`` turns ``SlipHopper-v0`` into an env whose action is a normalised residual
``a = [a_k, a_theta]`` in ``[-1, 1]^2`` applied to the action :class:`baselines.policies.ClosedFormPolicy` ``"tmm"``
would take in the same state:

    stiffness       = k_TMM * (1 + stiffness_scale * a_k)                                (multiplicative)
    touchdown angle = theta_TMM + angle_scale_rad * a_theta

so a zero residual gives exactly TMM's action. A residual outside [-1, 1] is clipped first
(``info["residual_clipped"]``); the resulting action is clipped to the base env's SI bounds (the
base env flags that in ``info["action_clipped"]``).

Observation: the base observation (:mod:`slip_model.observation`, SI units) followed by TMM's action
``[k_TMM (N/m), theta_TMM (rad)]`` for this state and the speed error ``target - forward speed`` (m/s),
the quantity the reward scores, given on its own scale so the network need not learn the difference
of two inputs scaled for their range (1 m/s in 10 m/s). With ``ResidualConfig.observe_robot`` the robot
TMM plans for follows (leg rest length, sprung mass): one residual for a family of robots. With
``normalize_observation=True`` (what training
uses) every element is divided by a fixed reference scale (:data:`OBSERVATION_SCALES`), so the
network sees values of order one without running statistics that would have to ship with a model.

``info`` gains ``tmm_stiffness``, ``tmm_touchdown_angle``, ``residual`` (the clipped ``a``),
and ``residual_clipped``.

``SlipHopperResidual-v0`` (registered by :mod:`slip_env` with the entry point
``agents.residual:make_residual_env``) is this wrapper on ``SlipHopper-v0``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from baselines.policies import ClosedFormPolicy, PolicyConfig
from baselines.protocol import env_robot_and_strategy, require_si_actions
from slip_common.config import ConfigError, from_mapping, require
from slip_env.observation import OBSERVATION_BOUND_CHECKER_WARNINGS
from slip_env.validation import action_vector
from slip_model.observation import FORWARD_SPEED, OBSERVATION_NAMES, TARGET_SPEED
from slip_model.params import Flag, Real, RobotConfig, parameters

#: The residual action's elements (named in errors about a malformed action).
RESIDUAL_NAMES = ("stiffness_residual", "touchdown_angle_residual")

#: Reference scale of each element of the residual observation (base observation, then TMM's action).
OBSERVATION_SCALES: dict[str, float] = {
    "forward_speed": 10.0,
    "apex_height": 0.6,
    "target_speed": 10.0,
    "last_stance_time": 0.2,
    "last_touchdown_angle": 0.5,
    "last_liftoff_angle": 0.5,
    "body_pitch": 0.2,
    "body_pitch_rate": 2.0,
    "next_touchdown_vertical_speed": 2.0,
    "last_touchdown_vertical_speed": 2.0,
    "tmm_stiffness": 2.0e4,
    "tmm_touchdown_angle": 0.5,
    "speed_error": 1.0,
    "leg_rest_length": 0.6,
    "sprung_mass": 30.0,
}

#: The residual observation's elements, in order.
RESIDUAL_OBSERVATION_NAMES: tuple[str, ...] = (
    *OBSERVATION_NAMES, "tmm_stiffness", "tmm_touchdown_angle", "speed_error"
)
RESIDUAL_OBSERVATION_SIZE = len(RESIDUAL_OBSERVATION_NAMES)
#: What a robot-aware residual (``observe_robot``) sees after them: the robot TMM plans for, its leg rest
#: length (m) and sprung mass (kg, body plus thigh: :attr:`slip_env.hopper.SlipHopperEnv.robot`).
ROBOT_OBSERVATION_NAMES: tuple[str, ...] = ("leg_rest_length", "sprung_mass")


#: Messages of the Gymnasium and SB3 env checkers that the residual env earns on purpose (see
#: :class:`TMMResidualWrapper`): the base env's observation bounds, and the note that a wrapper is not the env
#: it wraps.
DELIBERATE_CHECKER_WARNINGS = (*OBSERVATION_BOUND_CHECKER_WARNINGS, "is different from the unwrapped version")


@parameters
class ResidualConfig:
    """Section ``residual`` of ``configs/ppo_residual.yaml``: how far the residual may move TMM's action, and
    whether it sees the robot.

    The angle residual's reach is ``angle_scale_deg``.

    ``observe_robot``: the observation ends with the robot's leg rest length and sprung mass
    (:data:`ROBOT_OBSERVATION_NAMES`), so one residual can serve a family of robots
    (``configs/ppo_generalist.yaml``); off, it is the specialist's observation.

    Three keys of earlier versions are retired (:data:`RETIRED_RESIDUAL_KEYS`): a relative angle reach, a
    speed-error scale and a cost on the residual, experiments tried on the generalist and rejected
    (``docs/notebook.md``, which names the commit that still has them). A recorded config that holds one at
    its no-op value still loads (:func:`without_retired_keys`); any other value is an error naming it.
    """

    stiffness_scale: Real = 0.3
    angle_scale_deg: Real = 3.0
    observe_robot: Flag = False

    def __post_init__(self) -> None:
        require(0 <= self.stiffness_scale < 1, "stiffness_scale must be in [0, 1) so the stiffness stays positive")
        require(0 <= self.angle_scale_deg <= 20, "angle_scale_deg must be in [0, 20]")

    @property
    def angle_scale_rad(self) -> float:
        return float(np.radians(self.angle_scale_deg))


#: Keys the ``residual`` section had in earlier versions, each with the value at which it changed nothing.
#: Experiments tried and rejected (``docs/notebook.md``); commit 6ba0cac still has them.
RETIRED_RESIDUAL_KEYS: dict[str, float] = {
    "angle_scale_fraction": 0.0,
    "speed_error_scale_m_per_s": 1.0,
    "residual_cost_weight": 0.0,
}


def without_retired_keys(section: Any, where: str) -> Any:
    """A ``residual`` section mapping without the retired keys that hold their no-op value (as the config
    recorded inside an earlier model zip does), so that it loads as before; a retired key with any other
    value raises :class:`~slip_common.config.ConfigError` naming it. Anything but a mapping is returned as it
    is, for the loader to reject."""
    if not isinstance(section, Mapping):
        return section
    kept = dict(section)
    for key, no_op in RETIRED_RESIDUAL_KEYS.items():
        if key in kept:
            value = kept.pop(key)
            if isinstance(value, bool) or not isinstance(value, int | float) or float(value) != no_op:
                raise ConfigError(
                    f"{where}: residual: {key} was removed (an experiment tried and rejected: docs/notebook.md; "
                    f"commit 6ba0cac has it); only its no-op value {no_op} is accepted, got {value!r}"
                )
    return kept


def residual_to_action(
    residual: np.ndarray, tmm_action: np.ndarray, config: ResidualConfig
) -> np.ndarray:
    """The base-env action ``[stiffness, angle]`` for a residual in [-1, 1]^2 (clipped there first)."""
    residual = np.clip(np.asarray(residual, dtype=np.float64), -1.0, 1.0)
    stiffness = float(tmm_action[0]) * (1.0 + config.stiffness_scale * residual[0])
    tmm_angle = float(tmm_action[1])
    angle = tmm_angle + config.angle_scale_rad * residual[1]
    return np.array([stiffness, angle], dtype=np.float64)


_SCALES = np.array([OBSERVATION_SCALES[n] for n in RESIDUAL_OBSERVATION_NAMES])
_ROBOT_SCALES = np.array([OBSERVATION_SCALES[n] for n in ROBOT_OBSERVATION_NAMES])


def observation_size(config: ResidualConfig) -> int:
    """The length of the residual observation ``config`` asks for."""
    return RESIDUAL_OBSERVATION_SIZE + (len(ROBOT_OBSERVATION_NAMES) if config.observe_robot else 0)


def residual_observation(base_observation: np.ndarray, tmm_action: np.ndarray, normalize: bool,
                         robot: RobotConfig | None = None) -> np.ndarray:
    """The residual agent's observation (:data:`RESIDUAL_OBSERVATION_NAMES`, then with ``robot`` its leg rest
    length and SLIP mass, :data:`ROBOT_OBSERVATION_NAMES`), optionally scaled (:data:`OBSERVATION_SCALES`)."""
    base = np.asarray(base_observation, dtype=np.float64).reshape(-1)
    speed_error = base[TARGET_SPEED] - base[FORWARD_SPEED]
    full = np.concatenate([base, np.asarray(tmm_action, float), [speed_error]])
    observation = full / _SCALES if normalize else full
    if robot is not None:
        body = np.array([robot.leg_rest_length_m, robot.mass_kg], dtype=np.float64)
        observation = np.concatenate([observation, body / _ROBOT_SCALES if normalize else body])
    return observation.astype(np.float32)


def _as_config(value: Any, cls: type, key: str) -> Any:
    """``value`` as a ``cls`` dataclass: None -> defaults, a mapping -> checked by key (ConfigError, a ValueError)."""
    if value is None:
        return cls()
    if isinstance(value, cls):
        return value
    if isinstance(value, Mapping):
        return from_mapping(cls, value, key)
    raise ValueError(f"{key} must be a {cls.__name__}, a mapping of its keys or None, got {value!r}")


class TMMResidualWrapper(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """``SlipHopper-v0`` with a residual action on top of TMM (:class:`~baselines.policies.ClosedFormPolicy`; see
    the module docstring).

    Action space: ``Box(-1, 1, (2,), float32)``. Observation space: ``Box(-inf, inf, (13,), float32)``,
    ``(15,)`` with ``observe_robot``.
    Reward, termination and truncation are the base env's.

    ``env`` must take SI actions (``SlipHopper-v0`` with ``normalize_actions=False``, the default), else
    ``ValueError``. ``config`` (:class:`ResidualConfig`) and ``gains`` (:class:`~baselines.policies.PolicyConfig`,
    TMM's foot placement) may be given as mappings of their keys, checked by name. The constructor arguments are
    recorded (``gymnasium.utils.RecordConstructorArgs``, as plain mappings), so ``gym.make(env.spec)``
    rebuilds the same wrapped env.

    Checker warnings: ``gymnasium.utils.env_checker.check_env`` and
    ``stable_baselines3.common.env_checker.check_env`` pass with these only, all deliberate
    (:data:`DELIBERATE_CHECKER_WARNINGS`): "A Box observation space minimum value is -infinity" and "A
    Box observation space maximum value is infinity" (the base env's elements are
    physical quantities, with no hard bound), and Gymnasium's note that the env "is different from the
    unwrapped version" (this env *is* a wrapper; the spaces and the API the checker checks are its own).
    """

    def __init__(
        self,
        env: gym.Env,
        config: ResidualConfig | Mapping[str, Any] | None = None,
        gains: PolicyConfig | Mapping[str, Any] | None = None,
        normalize_observation: bool = True,
    ) -> None:
        require_si_actions(env, "TMMResidualWrapper (it adds the residual to TMM's SI action)")
        if not isinstance(normalize_observation, (bool, np.bool_)):
            raise ValueError(f"normalize_observation must be True or False, got {normalize_observation!r}")
        config = _as_config(config, ResidualConfig, "residual config")
        gains = None if gains is None else _as_config(gains, PolicyConfig, "gains")
        gym.utils.RecordConstructorArgs.__init__(
            self,
            config=dataclasses.asdict(config),
            gains=None if gains is None else dataclasses.asdict(gains),
            normalize_observation=bool(normalize_observation),
        )
        super().__init__(env)
        self.config = config
        self.normalize_observation = bool(normalize_observation)
        base = env.unwrapped
        robot, strategy = env_robot_and_strategy(base)
        self.tmm = ClosedFormPolicy("tmm", robot=robot, strategy=strategy, gains=gains)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(observation_size(config),), dtype=np.float32)
        self._tmm_action = np.zeros(2)

    def _observe(self, base_observation: np.ndarray) -> np.ndarray:
        self._tmm_action = self.tmm.predict(base_observation)[0].astype(np.float64)
        robot = self.tmm.robot if self.config.observe_robot else None
        return residual_observation(base_observation, self._tmm_action, self.normalize_observation, robot)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        observation, info = self.env.reset(seed=seed, options=options)
        # A wrapper below may rebuild the hopper on reset (a randomised leg in training): TMM plans
        # for the robot it drives now, as it does for each robot of an evaluation or a sweep.
        robot, strategy = env_robot_and_strategy(self.env.unwrapped)
        if robot is not None:
            self.tmm.robot = robot
        if strategy is not None:
            self.tmm.strategy = strategy
        self.tmm.reset()
        return self._observe(observation), info

    def step(self, action: np.ndarray):
        # The base env's check: a named ValueError for any malformed action (type, shape, NaN).
        residual = action_vector(action, RESIDUAL_NAMES)
        clipped = np.clip(residual, -1.0, 1.0)
        tmm_action = self._tmm_action.copy()
        base_action = residual_to_action(clipped, tmm_action, self.config)
        observation, reward, terminated, truncated, info = self.env.step(base_action.astype(np.float32))
        info = dict(info, tmm_stiffness=float(tmm_action[0]), tmm_touchdown_angle=float(tmm_action[1]),
                    residual=clipped, residual_clipped=bool(np.any(clipped != residual)))
        return self._observe(observation), float(reward), terminated, truncated, info


def make_residual_env(
    render_mode: str | None = None,
    *,
    residual: ResidualConfig | Mapping[str, Any] | None = None,
    gains: PolicyConfig | Mapping[str, Any] | None = None,
    normalize_observation: bool = True,
    config_path: str | Path | None = None,
    **overrides: Any,
) -> TMMResidualWrapper:
    """The entry point of ``SlipHopperResidual-v0``: :class:`TMMResidualWrapper` on a ``SlipHopperEnv``.

    ``residual`` (e.g. ``{"stiffness_scale": 0.3, "angle_scale_deg": 3.0}``), ``gains`` and
    ``normalize_observation`` go to the wrapper; ``render_mode``, ``config_path`` and ``overrides`` (the
    keys of :class:`slip_env.hopper.SlipHopperEnv`, e.g. ``max_hops``) to the base env. The base env
    takes SI actions (the residual is the normalised action), so ``normalize_actions=True`` raises
    ``ValueError``.
    """
    from slip_env.hopper import SlipHopperEnv

    if "normalize_actions" in overrides and overrides["normalize_actions"] is not False:
        raise ValueError(
            "normalize_actions must not be set for SlipHopperResidual-v0: its action, the residual, is "
            "already in [-1, 1]^2 and the base env it corrects TMM on takes SI actions"
        )
    overrides.pop("normalize_actions", None)
    base = SlipHopperEnv(render_mode=render_mode, config_path=config_path, **overrides)
    return TMMResidualWrapper(base, residual, gains, normalize_observation)
