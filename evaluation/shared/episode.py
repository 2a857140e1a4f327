"""The episode loop every job runs: a policy on the env from reset to the end of a profile, as per-hop columns.

Shared by the policy x profile runs (:mod:`evaluation.runs`) and the sweep cells (:mod:`evaluation.sweep.sweep`):
one loop and one log schema, so a run and a cell of the same policy, profile and seed log the same hops.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from baselines.protocol import env_robot_and_strategy
from baselines.rollout import play
from slip_model.observation import FORWARD_SPEED
from slip_model.strategy import theta_max
from slip_model.touchdown import nominal_stance_time

#: The per-hop columns of a log, in CSV order. Angles in rad, times in s, speeds in m/s.
LOG_COLUMNS: tuple[str, ...] = (
    "hop",
    "time",
    "target_speed",
    "forward_speed",
    "apex_height",
    "stiffness",
    "commanded_touchdown_angle",
    "touchdown_angle",
    "liftoff_angle",
    "sweep_angle",
    "asymmetry",
    "theta_max",
    "stance_time",
    "desired_stance_time",
    "touchdown_vertical_speed",
    "max_compression",
    "peak_leg_force",
    "contact_dropouts",
    "foot_slip",
    "reward",
    "action_clipped",
    # loads and work (slip_env.hop_record: N, N s, J; NaN where a terminating hop did not get them)
    "hop_duration_s",
    "peak_vertical_grf_n",
    "peak_grf_body_weights",
    "mean_vertical_grf_n",
    "touchdown_impact_n",
    "peak_horizontal_grf_n",
    "vertical_impulse_n_s",
    "horizontal_impulse_n_s",
    "leg_positive_work_j",
    "leg_negative_work_j",
    "hip_positive_work_j",
    "hip_negative_work_j",
    "damping_work_j",
    "cost_of_transport",
)


def desired_stance_time(touchdown_angle_rad: float, forward_speed: float, leg_length_m: float) -> float:
    """Stance time (s) of a symmetric stance at this touchdown angle and speed (the plan's, never floored)."""
    return float(nominal_stance_time(leg_length_m, touchdown_angle_rad, max(forward_speed, 1e-6)))


def run_episode(
    env: gym.Env, policy: Any, profile: Any, seed: int, ground_heights_m: tuple[float, ...] | None = None
) -> tuple[dict[str, np.ndarray], str | None]:
    """Run ``policy`` on ``env`` along ``profile`` from ``reset(seed)`` until the profile ends or a fall,
    on the scripted ground ``ground_heights_m`` (the env's reset option) when given.

    Returns the per-hop columns of :data:`LOG_COLUMNS` and the termination name (None if none).
    """
    robot, strategy = env_robot_and_strategy(env)
    options: dict[str, Any] = {"speed_profile": profile}
    if ground_heights_m is not None:
        options["ground_heights_m"] = list(ground_heights_m)
    rows: list[dict[str, float]] = []
    termination = None
    for hop in play(env, policy, seed, options):
        info = hop.info
        applied_angle = float(info["commanded_touchdown_angle"])
        row = {name: float(info[name]) for name in LOG_COLUMNS if name in info and name != "action_clipped"}
        row["action_clipped"] = float(bool(info["action_clipped"]))
        row["reward"] = hop.reward
        row["theta_max"] = theta_max(float(info["target_speed"]), strategy)
        decision = getattr(policy, "last_decision", None)
        row["desired_stance_time"] = (
            decision.desired_stance_time_s
            if decision is not None
            else desired_stance_time(applied_angle, float(hop.observation[FORWARD_SPEED]), robot.leg_rest_length_m)
        )
        rows.append(row)
        if hop.terminated:
            termination = str(info.get("termination") or "terminated")
    columns = {name: np.array([row.get(name, np.nan) for row in rows], dtype=float) for name in LOG_COLUMNS}
    return columns, termination


def one_thread_for(policy_name: str) -> None:
    """Keep torch to one thread in this process when ``policy_name`` is a learned policy.

    One grid cell is one core's work: the policy's small MLP gains nothing from threads, and torch's
    default (a thread per core in every worker) oversubscribes the cores. Results do not depend on it.
    """
    from baselines.registry import LEARNED_POLICIES

    if policy_name in LEARNED_POLICIES:
        import torch

        torch.set_num_threads(1)
