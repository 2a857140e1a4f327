"""``env.unwrapped.get_state()`` / ``set_state(state)``: a restored snapshot and the same actions give the same
hops bit for bit (disturbed hops, a scripted ground, another env instance, after a different hop, pickled),
and a snapshot of another kind or env is refused by name."""

from __future__ import annotations

import math
import pickle
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import slip_env  # noqa: F401
from baselines.registry import make_policy
from slip_env.hopper import EnvSnapshot
from slip_env.profiles import ConstantProfile

DISTURBED = {
    "terrain_step_std_m": 0.02,
    "push_impulse_n_s": 10.0,
    "push_probability": 0.5,
    "observation_noise_std": 0.02,
    "stiffness_error_std": 0.05,
    "touchdown_angle_error_std_deg": 1.0,
}
WARMUP_HOPS, K_HOPS = 3, 5
#: A curb 0.05 m down under landing 5 (the second hop after the snapshot), then a step back up.
CURB_M = [0.0] * 4 + [-0.05] * 2 + [0.0]


def _same(a: Any, b: Any) -> bool:
    """Equal bit for bit, NaN equal to NaN (floats, arrays, dicts of them, tuples)."""
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, (tuple, list)):
        return type(a) is type(b) and len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, np.ndarray):
        return isinstance(b, np.ndarray) and a.dtype == b.dtype and np.array_equal(a, b, equal_nan=True)
    if isinstance(a, float) and math.isnan(a):
        return isinstance(b, float) and math.isnan(b)
    return type(a) is type(b) and a == b


def _env(**kwargs: Any) -> gym.Env:
    return gym.make("SlipHopper-v0", max_hops=WARMUP_HOPS + K_HOPS, **kwargs)


def _warm_up(env: gym.Env, seed: int, ground: list[float] | None = None) -> np.ndarray:
    """Reset and run :data:`WARMUP_HOPS` TMM hops at 3 m/s; the apex observation after them."""
    options: dict[str, Any] = {"speed_profile": ConstantProfile(3.0)}
    if ground is not None:
        options["ground_heights_m"] = ground
    observation, _ = env.reset(seed=seed, options=options)
    policy = make_policy("tmm", env)
    for _ in range(WARMUP_HOPS):
        action, _ = policy.predict(observation)
        observation, *_ = env.step(action)
    return observation


def _tmm_hops(env: gym.Env, observation: np.ndarray) -> tuple[list[np.ndarray], list[tuple]]:
    """:data:`K_HOPS` hops of a fresh TMM from ``observation``: its actions (the fixed sequence the
    restored envs replay, open loop) and the steps they made."""
    policy = make_policy("tmm", env)
    actions, steps = [], []
    for _ in range(K_HOPS):
        action, _ = policy.predict(observation)
        actions.append(action)
        steps.append(env.step(action))
        observation = steps[-1][0]
    return actions, steps


def _step_all(env: gym.Env, actions: list[np.ndarray]) -> list[tuple]:
    return [env.step(action) for action in actions]


@pytest.mark.parametrize(
    ("kwargs", "ground"), [(DISTURBED, None), ({}, CURB_M), ({}, None)], ids=["disturbed", "scripted-ground", "nominal"]
)
def test_restoring_a_snapshot_repeats_the_hops_bit_for_bit(kwargs: dict, ground: list[float] | None) -> None:
    env = _env(**kwargs)
    observation = _warm_up(env, seed=7, ground=ground)
    snapshot = env.unwrapped.get_state()
    actions, first = _tmm_hops(env, observation)
    assert first[-1][3] is True  # the sequence runs into max_hops: truncation is compared too
    if kwargs:
        assert any(step[4]["push_impulse_n_s"] != 0.0 for step in first)  # the draws mattered
    elif ground is not None:
        assert first[1][4]["ground_height_m"] == -0.05
    env.unwrapped.set_state(snapshot)
    assert _same(env.unwrapped.episode.observation, observation)
    assert _same(_step_all(env, actions), first)
    # The snapshot is not consumed: a second restore repeats them again.
    env.unwrapped.set_state(snapshot)
    assert _same(_step_all(env, actions), first)
    # Another instance built with the same arguments, elsewhere in another episode (on a floor 4 cm down,
    # which only the snapshot's model fields put back where a nominal episode has none), takes the snapshot.
    other = _env(**kwargs)
    _warm_up(other, seed=99, ground=[-0.04])
    other.unwrapped.set_state(snapshot)
    assert _same(_step_all(other, actions), first)
    # Pickled and unpickled (as sent to another process), it restores the same hops.
    env.unwrapped.set_state(pickle.loads(pickle.dumps(snapshot)))
    assert _same(_step_all(env, actions), first)


def test_nothing_leaks_from_a_hop_that_was_rewound() -> None:
    """Snapshot, step another action (it changes the hop), restore, step the original: the original hop."""
    env = _env(**DISTURBED)
    observation = _warm_up(env, seed=3)
    action = make_policy("tmm", env).act(observation)
    snapshot = env.unwrapped.get_state()
    original = env.step(action)
    env.unwrapped.set_state(snapshot)
    detour = env.step(action * np.array([1.3, 0.8], dtype=np.float32))
    assert detour[4]["forward_speed"] != original[4]["forward_speed"]
    env.unwrapped.set_state(snapshot)
    assert _same(env.step(action), original)


def test_the_reset_generator_is_part_of_the_snapshot() -> None:
    """An unseeded reset after a restore draws what it drew after the snapshot was taken."""
    env = _env()
    _warm_up(env, seed=5)
    snapshot = env.unwrapped.get_state()
    first = env.reset()
    env.unwrapped.set_state(snapshot)
    assert _same(env.reset(), first)


def test_set_state_refuses_what_is_not_a_snapshot_of_an_env_like_this_one() -> None:
    env = _env()
    _warm_up(env, seed=0)
    snapshot = env.unwrapped.get_state()
    assert isinstance(snapshot, EnvSnapshot)
    with pytest.raises(ValueError, match="^state must be a snapshot"):
        env.unwrapped.set_state({"qpos": env.unwrapped.data.qpos.copy()})
    for other in (gym.make("SlipHopper-v0", max_hops=9), gym.make("SlipHopper-v0", **DISTURBED),
                  _env(normalize_actions=True)):
        with pytest.raises(ValueError, match="^state comes from an env built with other arguments"):
            other.unwrapped.set_state(snapshot)
