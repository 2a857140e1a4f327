"""A residual action space on top of TMM: the agent corrects the analytic policy, it does not replace it.

``TMMResidualWrapper`` turns ``SlipHopper-v0`` into an env whose action is a normalised residual
``a = [a_k, a_theta]`` in ``[-1, 1]^2`` applied to the action :class:`baselines.policies.TMMPolicy`
would take in the same state:

    stiffness       = k_TMM * (1 + stiffness_scale * a_k)        (multiplicative)
    touchdown angle = theta_TMM + angle_scale_rad * a_theta       (additive)

so a zero residual gives exactly TMM's action. The result is clipped to the base env's action
bounds (the base env flags it in ``info["action_clipped"]``).

Observation: the base observation (:mod:`slip_env.observation`, SI units) followed by TMM's action
``[k_TMM (N/m), theta_TMM (rad)]`` for this state. With ``normalize_observation=True`` (what training
uses) every element is divided by a fixed reference scale (:data:`OBSERVATION_SCALES`), so the
network sees values of order one without running statistics that would have to ship with a model.

``info`` gains ``tmm_stiffness``, ``tmm_touchdown_angle`` and ``residual`` (the clipped ``a``).
"""

from __future__ import annotations

import dataclasses
from typing import Any

import gymnasium as gym
import numpy as np

from baselines.config import require
from baselines.policies import PolicyConfig, TMMPolicy
from slip_env.observation import OBSERVATION_NAMES, OBSERVATION_SIZE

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
}


@dataclasses.dataclass(frozen=True)
class ResidualConfig:
    """Section ``residual`` of ``configs/ppo_residual.yaml``: how far the residual may move TMM's action."""

    stiffness_scale: float = 0.3
    angle_scale_deg: float = 3.0

    def __post_init__(self) -> None:
        require(0 <= self.stiffness_scale < 1, "stiffness_scale must be in [0, 1) so the stiffness stays positive")
        require(0 <= self.angle_scale_deg <= 20, "angle_scale_deg must be in [0, 20]")

    @property
    def angle_scale_rad(self) -> float:
        return float(np.radians(self.angle_scale_deg))


def residual_to_action(
    residual: np.ndarray, tmm_action: np.ndarray, config: ResidualConfig
) -> np.ndarray:
    """The base-env action ``[stiffness, angle]`` for a residual in [-1, 1]^2 (clipped there first)."""
    residual = np.clip(np.asarray(residual, dtype=np.float64), -1.0, 1.0)
    stiffness = float(tmm_action[0]) * (1.0 + config.stiffness_scale * residual[0])
    angle = float(tmm_action[1]) + config.angle_scale_rad * residual[1]
    return np.array([stiffness, angle], dtype=np.float64)


_SCALES = np.array([OBSERVATION_SCALES[n] for n in (*OBSERVATION_NAMES, "tmm_stiffness", "tmm_touchdown_angle")])


def residual_observation(base_observation: np.ndarray, tmm_action: np.ndarray, normalize: bool) -> np.ndarray:
    """The residual agent's observation: base observation then TMM's action, optionally scaled."""
    full = np.concatenate([np.asarray(base_observation, dtype=np.float64).reshape(-1), np.asarray(tmm_action, float)])
    return (full / _SCALES if normalize else full).astype(np.float32)


class TMMResidualWrapper(gym.Wrapper):
    """``SlipHopper-v0`` with a residual action on top of :class:`TMMPolicy` (see the module docstring).

    Action space: ``Box(-1, 1, (2,), float32)``. Observation space: ``Box(-inf, inf, (12,), float32)``.
    Reward, termination and truncation are the base env's.
    """

    def __init__(
        self,
        env: gym.Env,
        config: ResidualConfig | None = None,
        gains: PolicyConfig | None = None,
        normalize_observation: bool = True,
    ) -> None:
        super().__init__(env)
        self.config = config or ResidualConfig()
        self.normalize_observation = normalize_observation
        base = env.unwrapped
        self.tmm = TMMPolicy(robot=getattr(base, "robot", None), strategy=getattr(base, "strategy", None), gains=gains)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(OBSERVATION_SIZE + 2,), dtype=np.float32)
        self._tmm_action = np.zeros(2)

    def _observe(self, base_observation: np.ndarray) -> np.ndarray:
        self._tmm_action = self.tmm.predict(base_observation)[0].astype(np.float64)
        return residual_observation(base_observation, self._tmm_action, self.normalize_observation)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        observation, info = self.env.reset(seed=seed, options=options)
        self.tmm.reset()
        return self._observe(observation), info

    def step(self, action: np.ndarray):
        residual = np.asarray(action, dtype=np.float64).reshape(2)
        if not np.all(np.isfinite(residual)):
            raise ValueError(f"residual action must be finite, got {residual}")
        residual = np.clip(residual, -1.0, 1.0)
        tmm_action = self._tmm_action.copy()
        base_action = residual_to_action(residual, tmm_action, self.config)
        observation, reward, terminated, truncated, info = self.env.step(base_action.astype(np.float32))
        info = dict(info, tmm_stiffness=float(tmm_action[0]), tmm_touchdown_angle=float(tmm_action[1]),
                    residual=residual.copy())
        return self._observe(observation), reward, terminated, truncated, info
