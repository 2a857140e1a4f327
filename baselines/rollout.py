"""A policy on the env, hop by hop: the one loop that every job, benchmark and test plays an episode with.

Why one loop: the copies had begun to differ in whether they reset the policy and fed it the hop it made, and a
learner that reads the controller's floor estimate (:meth:`agents.residual_policy.ResidualPolicy.observe_hop`)
plays differently without the second.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from typing import Any

import gymnasium as gym
import numpy as np


@dataclasses.dataclass(frozen=True)
class Hop:
    """One step of an episode.

    Attributes:
        observation: the apex observation the policy acted on.
        action: the policy's action for it (SI or normalised, as the env's action mode).
        next_observation: the apex observation after the hop.
        reward: the hop's reward.
        terminated: the hop ended the episode by a termination (``info["termination"]`` names it).
        truncated: the hop ended the episode by its length (the profile, ``max_hops``).
        info: the env's ``info`` of the hop.
    """

    observation: np.ndarray
    action: np.ndarray
    next_observation: np.ndarray
    reward: float
    terminated: bool
    truncated: bool
    info: dict[str, Any]

    @property
    def ends_episode(self) -> bool:
        """True on the episode's last hop."""
        return self.terminated or self.truncated


def play(env: gym.Env, policy: Any, seed: int, options: dict[str, Any] | None = None,
         max_hops: int | None = None) -> Iterator[Hop]:
    """Reset ``env`` (``seed``, ``options``) and ``policy``, then yield each hop of the policy's deterministic
    actions until the episode ends or ``max_hops`` hops are made (no limit when None).

    A policy with ``observe_hop(info)`` is given each hop's ``info`` before it acts again. The env is left open
    at its last state: a caller may read its simulator between hops and after the last.
    """
    observation, _ = env.reset(seed=seed, options=options)
    if hasattr(policy, "reset"):
        policy.reset()
    hops = 0
    while max_hops is None or hops < max_hops:
        action, _ = policy.predict(observation, deterministic=True)
        next_observation, reward, terminated, truncated, info = env.step(action)
        if hasattr(policy, "observe_hop"):
            policy.observe_hop(info)
        hops += 1
        hop = Hop(observation, action, next_observation, float(reward), bool(terminated), bool(truncated), info)
        yield hop
        if hop.ends_episode:
            return
        observation = next_observation
