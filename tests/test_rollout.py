"""The one episode loop (:func:`baselines.rollout.play`) against a hand-written Gymnasium loop from the same seed."""

from __future__ import annotations

from typing import Any

import numpy as np

from baselines.registry import make_policy
from baselines.rollout import play
from slip_env.hopper import SlipHopperEnv
from slip_env.profiles import ConstantProfile

OPTIONS = {"speed_profile": ConstantProfile(4.0, 5)}


class Recording:
    """TMM that keeps every ``info`` it is shown through ``observe_hop``."""

    def __init__(self, env: SlipHopperEnv) -> None:
        self.inner = make_policy("tmm", env)
        self.seen: list[dict[str, Any]] = []

    def reset(self) -> None:
        self.inner.reset()
        self.seen.clear()

    def predict(self, observation: np.ndarray, deterministic: bool = True) -> tuple[np.ndarray, None]:
        return self.inner.predict(observation, deterministic=deterministic)

    def observe_hop(self, info: dict[str, Any]) -> None:
        self.seen.append(info)


def hand_loop(seed: int) -> list[tuple[np.ndarray, float, dict[str, Any]]]:
    env = SlipHopperEnv()
    policy = make_policy("tmm", env)
    observation, _ = env.reset(seed=seed, options=OPTIONS)
    policy.reset()
    hops = []
    while True:
        action, _ = policy.predict(observation, deterministic=True)
        observation, reward, terminated, truncated, info = env.step(action)
        hops.append((observation, float(reward), info))
        if terminated or truncated:
            return hops


def test_play_yields_the_hops_of_a_hand_written_loop_and_ends_with_the_episode() -> None:
    env = SlipHopperEnv()
    policy = Recording(env)
    hops = list(play(env, policy, seed=3, options=OPTIONS))
    reference = hand_loop(seed=3)
    assert len(hops) == len(reference) == 5  # the profile's 5 hops, then truncation
    for hop, (observation, reward, info) in zip(hops, reference, strict=True):
        assert np.array_equal(hop.next_observation, observation) and hop.reward == reward
        assert hop.info["stance_time"] == info["stance_time"] and hop.info["apex_height"] == info["apex_height"]
    assert [hop.truncated for hop in hops] == [False] * 4 + [True] and not any(hop.terminated for hop in hops)
    # each hop acted on the apex the one before it ended at, and the policy was shown every info in order
    assert all(np.array_equal(b.observation, a.next_observation) for a, b in zip(hops, hops[1:], strict=False))
    assert policy.seen == [hop.info for hop in hops]


def test_play_stops_at_max_hops_and_resets_the_policy() -> None:
    env = SlipHopperEnv()
    policy = Recording(env)
    assert len(list(play(env, policy, seed=3, options=OPTIONS, max_hops=2))) == 2
    assert len(list(play(env, policy, seed=3, options=OPTIONS, max_hops=2))) == 2
    assert len(policy.seen) == 2  # the second episode's reset forgot the first's hops
