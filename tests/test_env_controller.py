"""The in-hop controller works: a hand-coded Raibert loop hops steadily, and long runs stay finite.

The Raibert loop is the simplest outer controller the env is meant for: touchdown angle from the
neutral point ``asin(u Ts / (2 L0))`` (Ts = last measured stance time) capped at the paper's
theta_max, plus a PI correction on the speed error; stiffness from the HMM, ``m (pi / 0.2 s)^2``.

The integral is needed, not decoration: Raibert's neutral point assumes the body crosses the
stance at its apex speed, but a compliant leg slows it in the first half, so ``u Ts / 2``
overestimates the symmetric foot placement. On this leg (7402 N/m, 31.5 kg, apex 0.7 m) the exact
SLIP stance (:func:`slip_model.stance.simulate_stance`) is symmetric at 0.47 rad at 3 m/s where the
formula says 0.52, at 0.41 rad at 2.5 m/s where it says 0.45; a P-only loop turns that 0.05 rad
bias into a steady speed error of bias / gain = 0.5 m/s (it settles at 2.5 m/s for a 3 m/s target,
as the exact SLIP predicts).
"""

import math

import numpy as np
import pytest

from slip_env.hopper import SlipHopperEnv
from slip_env.info import TERMINATIONS
from slip_model import observation as obs_layout
from slip_model.strategy import theta_max_schedule

pytestmark = pytest.mark.slow  # physics runs: the full tier (.ci/run), not the edit loop

SPEED_GAIN_RAD_PER_M_PER_S = 0.1
INTEGRAL_GAIN_RAD_PER_M_PER_S = 0.02  # per hop
INTEGRAL_LIMIT_RAD = 0.15
STANCE_TIME_S = 0.2


class RaibertLoop:
    """The hand-coded loop, with its speed-error integral (one instance per episode)."""

    def __init__(self, env: SlipHopperEnv) -> None:
        self.env = env
        self.integral_rad = 0.0

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        config = self.env.config
        leg = config.hopper.leg_rest_length_m
        speed = float(obs[obs_layout.FORWARD_SPEED])
        target = float(obs[obs_layout.TARGET_SPEED])
        stance_time = float(obs[obs_layout.LAST_STANCE_TIME])
        error = speed - target
        self.integral_rad = float(
            np.clip(self.integral_rad + INTEGRAL_GAIN_RAD_PER_M_PER_S * error, -INTEGRAL_LIMIT_RAD, INTEGRAL_LIMIT_RAD)
        )
        neutral = math.asin(min(speed * stance_time / (2 * leg), 1.0))
        angle = min(neutral, theta_max_schedule(target, config.strategy))
        angle += SPEED_GAIN_RAD_PER_M_PER_S * error + self.integral_rad
        stiffness = config.hopper.mass_kg * (math.pi / STANCE_TIME_S) ** 2
        return np.array([stiffness, angle], dtype=np.float32)


@pytest.mark.parametrize("target", [1.0, 2.0, 3.0])
def test_raibert_loop_hops_steadily(target: float) -> None:
    env = SlipHopperEnv()
    obs, _ = env.reset(seed=0, options={"target_speed": target})
    loop = RaibertLoop(env)
    speeds = []
    for hop in range(120):
        obs, _, terminated, truncated, info = env.step(loop(obs))
        assert not terminated, f"fell at hop {info['hop']}: {info['termination']}"
        speeds.append(info["forward_speed"])
        if hop >= 10:  # past the start-up transient, the thrust holds the apex height
            assert abs(info["apex_height"] - env.config.env.apex_height_target_m) < 0.1
    # The loop's integral term leaves no steady speed error (measured: < 1e-4 m/s); the hop-to-hop
    # alternation stays below the README's settled RMSE of the analytic policies (0.13-0.18 m/s).
    assert np.mean(speeds[-30:]) == pytest.approx(target, abs=0.01)
    assert np.std(speeds[-30:]) < 0.1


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
