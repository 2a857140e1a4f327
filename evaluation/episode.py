"""The episode loop: one run of a policy on the env, from reset to the end of its profile, as per-hop columns."""

from __future__ import annotations

import dataclasses
from typing import Any

import gymnasium as gym
import numpy as np

from baselines.protocol import env_robot_and_strategy
from evaluation.run_spec import LOG_COLUMNS, RunSpec
from slip_model.observation import FORWARD_SPEED
from slip_model.strategy import theta_max
from slip_model.touchdown import nominal_stance_time


@dataclasses.dataclass
class RunLog:
    """A finished run: its spec, its per-hop columns, and how it ended."""

    spec: RunSpec
    columns: dict[str, np.ndarray]
    termination: str | None

    @property
    def fell(self) -> bool:
        return self.termination is not None

    @property
    def hops(self) -> int:
        return int(self.columns["hop"].size)


def desired_stance_time(touchdown_angle_rad: float, forward_speed: float, leg_length_m: float) -> float:
    """Stance time (s) of a symmetric stance at this touchdown angle and speed (the plan's, never floored)."""
    return float(nominal_stance_time(leg_length_m, touchdown_angle_rad, max(forward_speed, 1e-6)))


def run_episode(env: gym.Env, policy: Any, profile: Any, seed: int) -> tuple[dict[str, np.ndarray], str | None]:
    """Run ``policy`` on ``env`` along ``profile`` from ``reset(seed)`` until the profile ends or a fall.

    Returns the per-hop columns of :data:`LOG_COLUMNS` and the termination name (None if none).
    """
    robot, strategy = env_robot_and_strategy(env)
    observation, _ = env.reset(seed=seed, options={"speed_profile": profile})
    if hasattr(policy, "reset"):
        policy.reset()
    rows: list[dict[str, float]] = []
    termination = None
    while True:
        apex_speed = float(observation[FORWARD_SPEED])
        action, _ = policy.predict(observation, deterministic=True)
        observation, reward, terminated, truncated, info = env.step(action)
        applied_angle = float(info["commanded_touchdown_angle"])
        row = {name: float(info[name]) for name in LOG_COLUMNS if name in info and name != "action_clipped"}
        row["action_clipped"] = float(bool(info["action_clipped"]))
        row["reward"] = float(reward)
        row["theta_max"] = theta_max(float(info["target_speed"]), strategy)
        decision = getattr(policy, "last_decision", None)
        row["desired_stance_time"] = (
            decision.desired_stance_time_s
            if decision is not None
            else desired_stance_time(applied_angle, apex_speed, robot.leg_rest_length_m)
        )
        rows.append(row)
        if terminated:
            termination = str(info.get("termination") or "terminated")
        if terminated or truncated:
            break
    columns = {name: np.array([row.get(name, np.nan) for row in rows], dtype=float) for name in LOG_COLUMNS}
    return columns, termination


def execute_run(spec: RunSpec) -> RunLog:
    """Make the env and the policy of ``spec`` in this process and run it (what a pool worker runs)."""
    # Imported here so that worker processes register the env and build their own policy.
    import slip_env  # noqa: F401
    from baselines.registry import make_policy
    from slip_env.profiles import make_profile

    env = gym.make("SlipHopper-v0", **dict(spec.env_kwargs))
    try:
        policy = make_policy(spec.policy, env, gains=spec.gains, model_path=spec.model_path)
        columns, termination = run_episode(env, policy, make_profile(spec.profile), spec.seed)
    finally:
        env.close()
    return RunLog(spec, columns, termination)
