"""What every policy of the benchmark is: the :class:`Policy` protocol and the helpers its implementers share.

Analytic policies (:mod:`baselines.policies`) and the learned residual (:mod:`agents.residual_policy`)
implement the same stable-baselines3-style interface, so one evaluation harness runs them all.
"""

from __future__ import annotations

import dataclasses
from typing import Any, Protocol, runtime_checkable

import numpy as np


@dataclasses.dataclass(frozen=True)
class Decision:
    """What a policy decided for one hop, for logs and plots (SI units; ``speed_error_m_per_s`` is
    ``target - forward``, + = too slow)."""

    stiffness_n_per_m: float
    touchdown_angle_rad: float
    desired_stance_time_s: float
    touchdown_vertical_speed_m_per_s: float
    speed_error_m_per_s: float


@runtime_checkable
class Policy(Protocol):
    """An apex observation -> ``[stiffness N/m, touchdown angle rad]`` controller with per-episode state.

    Any object with these members is a Policy. The benchmark's policies subclass it for its
    :meth:`predict`, SB3's batch-of-one handling written once, and implement :meth:`act` on one
    observation (why: three copies of the same adapter had started to differ in their docstrings).

    Attributes:
        name: the registry name (:func:`baselines.registry.known_policies`).
        last_decision: what the policy planned for the last hop (None before the first one).
    """

    name: str
    last_decision: Decision | None

    def reset(self) -> None:
        """Forget the per-episode state; call at the start of every episode."""

    def act(self, observation: np.ndarray, deterministic: bool) -> np.ndarray:
        """One 1-D apex observation -> the SI action ``[stiffness N/m, touchdown angle rad]``, float32 of shape (2,)."""
        ...

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, None]:
        """SB3-style: observation of shape (obs_dim,) or (1, obs_dim) -> (SI action shaped alike, None).

        ``episode_start`` (if given and true) calls :meth:`reset` first; ``state`` is unused (the policy
        keeps its own); ``deterministic`` goes to :meth:`act` (the analytic policies always are).
        """
        single, batched = unbatch_observation(observation, episode_start, self)
        action = self.act(single, deterministic)
        return (action[None, :] if batched else action), None


def unbatch_observation(observation: np.ndarray, episode_start: Any, policy: Any) -> tuple[np.ndarray, bool]:
    """SB3-style input -> (one 1-D observation, whether it came as a batch of one).

    Stateful policies (PID, the residual's TMM) run one env at a time, so a larger batch is refused.
    ``episode_start`` (if given and true) calls ``policy.reset()`` first.
    """
    observation = np.asarray(observation)
    batched = observation.ndim == 2
    if batched and observation.shape[0] != 1:
        raise ValueError(
            f"{type(policy).__name__} keeps per-episode state and runs one env at a time; "
            f"got a batch of {observation.shape[0]} observations"
        )
    if episode_start is not None and bool(np.asarray(episode_start).reshape(-1)[0]):
        policy.reset()
    return (observation[0] if batched else observation), batched


def require_si_actions(env: Any, who: str) -> None:
    """Raise ``ValueError`` unless ``env`` takes the SI action ``[stiffness N/m, touchdown angle rad]``.

    An env takes SI actions when its action space is its base env's ``si_action_space`` (the
    default of ``SlipHopper-v0``); ``normalize_actions=True``, the residual wrapper or a rescaling
    wrapper change it. Why refuse instead of converting: an analytic action fed to a normalised space
    would be clipped to [-1, 1] and run the hopper on nonsense without any error. ``who`` names the caller.
    """
    base = getattr(env, "unwrapped", env)
    si_space = getattr(base, "si_action_space", None)
    if si_space is None or getattr(env, "action_space", None) == si_space:
        return
    raise ValueError(
        f"env must take SI actions [stiffness N/m, touchdown angle rad] for {who}, but its action space is "
        f"{env.action_space}; make it with normalize_actions=False (the default), or convert each SI action "
        "with env.unwrapped.action_from_si(action)"
    )


def env_robot_and_strategy(env: Any) -> tuple[Any, Any]:
    """The ``(robot, strategy)`` an env exposes on its base env (None each where absent or no env).

    Why: a policy plans for the body it drives; this is the one place that looks them up.
    """
    base = getattr(env, "unwrapped", env) if env is not None else None
    return getattr(base, "robot", None), getattr(base, "strategy", None)
