"""The in-hop controller works: a hand-coded Raibert loop hops steadily, and long runs stay finite.

The Raibert loop is the simplest outer controller the env is meant for: touchdown angle from the
neutral point ``asin(u Ts / (2 L0))`` (Ts = last measured stance time) capped at the paper's
theta_max, plus a gain on the speed error; stiffness from the HMM, ``m (pi / 0.2 s)^2``.
"""

import math

import numpy as np
import pytest

from slip_env import observation as obs_layout
from slip_env.hopper import TERMINATIONS, SlipHopperEnv

SPEED_GAIN_RAD_PER_M_PER_S = 0.1
STANCE_TIME_S = 0.2


def raibert_action(obs: np.ndarray, env: SlipHopperEnv) -> np.ndarray:
    leg = env.config.hopper.leg_rest_length_m
    speed = float(obs[obs_layout.FORWARD_SPEED])
    target = float(obs[obs_layout.TARGET_SPEED])
    stance_time = float(obs[obs_layout.LAST_STANCE_TIME])
    neutral = math.asin(min(speed * stance_time / (2 * leg), 1.0))
    angle = min(neutral, env.config.env.theta_max_rad(target)) + SPEED_GAIN_RAD_PER_M_PER_S * (speed - target)
    stiffness = env.config.hopper.mass_kg * (math.pi / STANCE_TIME_S) ** 2
    return np.array([stiffness, angle], dtype=np.float32)


@pytest.mark.parametrize("target", [1.0, 2.0, 3.0])
def test_raibert_loop_hops_steadily(target: float) -> None:
    env = SlipHopperEnv()
    obs, _ = env.reset(seed=0, options={"target_speed": target})
    speeds = []
    for hop in range(120):
        obs, _, terminated, truncated, info = env.step(raibert_action(obs, env))
        assert not terminated, f"fell at hop {info['hop']}: {info['termination']}"
        speeds.append(info["forward_speed"])
        if hop >= 10:  # past the start-up transient, the thrust holds the apex height
            assert abs(info["apex_height"] - env.config.env.apex_height_target_m) < 0.1
    assert np.mean(speeds[-30:]) == pytest.approx(target, abs=0.3)
    assert np.std(speeds[-30:]) < 0.2


@pytest.mark.parametrize("policy", ["random", "constant"])
def test_200_hops_stay_finite(policy: str) -> None:
    env = SlipHopperEnv()
    env.action_space.seed(0)
    obs, _ = env.reset(seed=0)
    constant = np.array([8e3, 0.3], dtype=np.float32)
    for _ in range(200):
        action = env.action_space.sample() if policy == "random" else constant
        obs, reward, terminated, truncated, info = env.step(action)
        assert np.isfinite(obs).all()
        assert math.isfinite(reward)
        assert info["termination"] in (None, *TERMINATIONS)
        if not terminated:
            assert all(math.isfinite(info[k]) for k in ("stance_time", "apex_height", "forward_speed", "sweep_angle"))
        if terminated or truncated:
            obs, _ = env.reset()
