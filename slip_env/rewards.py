"""The per-hop reward of ``SlipHopper-v0``: one pure function of plain numbers a term, each scaled by its weight,
which :class:`RewardSettings` looks up by the term's name (the env docstring's Rewards section says what each
term means).

Nothing here needs the simulator: a term can be read, changed and tested on its own (``tests/test_rewards.py``
imports no MuJoCo), and :func:`hop_rewards` wires the terms to one hop's measurements. A term gets its
weight as its first argument, since the order of a product decides its last bit (``-w * W / s`` is not
``w * (-W / s)``) and the benchmark's reference hops are what these give.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

#: The reward terms, in the order of ``info`` (each as ``reward_<name>``) and of the sum, with the
#: :class:`~slip_env.config.EnvConfig` key of each one's weight.
WEIGHT_KEYS: dict[str, str] = {
    "speed": "reward_speed_weight",
    "sweep": "reward_sweep_weight",
    "height": "reward_height_weight",
    "alive": "reward_alive_weight",
    "termination": "termination_penalty",
    "energy": "energy_cost_weight",
}
#: The ``info`` key of each term.
REWARD_KEYS: tuple[str, ...] = tuple(f"reward_{name}" for name in WEIGHT_KEYS)


def speed_reward(weight: float, forward_speed_m_per_s: float, target_speed_m_per_s: float,
                 scale_m_per_s: float) -> float:
    """Speed tracking: ``weight * exp(-((u - v) / scale)^2)``."""
    error = (forward_speed_m_per_s - target_speed_m_per_s) / scale_m_per_s
    return weight * math.exp(-(error**2))


def sweep_reward(weight: float, sweep_angle_rad: float, theta_max_rad: float) -> float:
    """Use of the sweep the paper allows at the target speed: ``weight * clip(sweep / (2 theta_max), 0, 1)``."""
    return weight * min(max(sweep_angle_rad / (2.0 * theta_max_rad), 0.0), 1.0)


def height_reward(weight: float, apex_height_m: float, target_height_m: float, scale_m: float) -> float:
    """Apex height: ``weight * exp(-((h - target) / scale)^2)``."""
    error = (apex_height_m - target_height_m) / scale_m
    return weight * math.exp(-(error**2))


def alive_reward(weight: float) -> float:
    """For a hop that did not end the episode: ``weight``."""
    return weight


def termination_reward(weight: float, terminated: bool) -> float:
    """Minus the penalty ``weight`` on a hop that ended the episode, else 0."""
    return -weight if terminated else 0.0


def energy_reward(weight: float, positive_work_j: float, work_scale_j: float) -> float:
    """Minus the hop's positive actuator work in units of ``work_scale_j`` (the robot's weight times its leg
    length), times ``weight``; exactly 0 with the weight 0, whatever the work."""
    if weight == 0.0:
        return 0.0
    return -weight * positive_work_j / work_scale_j


@dataclasses.dataclass(frozen=True)
class RewardSettings:
    """The weights by term name (:data:`WEIGHT_KEYS`) and the scales the terms are measured on."""

    weights: Mapping[str, float]
    speed_scale_m_per_s: float
    height_scale_m: float

    @classmethod
    def of(cls, config: Any) -> RewardSettings:
        """The settings of an :class:`~slip_env.config.EnvConfig`."""
        return cls(
            weights={name: getattr(config, key) for name, key in WEIGHT_KEYS.items()},
            speed_scale_m_per_s=config.reward_speed_scale_m_per_s,
            height_scale_m=config.reward_height_scale_m,
        )


def hop_rewards(
    settings: RewardSettings,
    hop: Any,
    target_speed_m_per_s: float,
    apex_height_target_m: float,
    theta_max_rad: float,
    work_scale_j: float,
) -> dict[str, float]:
    """The terms of one hop (a :class:`~slip_env.hop_record.HopMeasurement`), by ``info`` key
    (:data:`REWARD_KEYS`), for the target speed it was asked for, the apex height target there
    (:func:`slip_env.apex_target.apex_height_target_m`), the sweep limit there and the energy's unit of work.
    A hop that ended the episode earns the termination term alone."""
    w = settings.weights
    if hop.termination is not None:
        return {key: termination_reward(w["termination"], True) if key == "reward_termination" else 0.0
                for key in REWARD_KEYS}
    return {
        "reward_speed": speed_reward(w["speed"], hop.forward_speed, target_speed_m_per_s, settings.speed_scale_m_per_s),
        "reward_sweep": sweep_reward(w["sweep"], hop.touchdown_angle + hop.liftoff_angle, theta_max_rad),
        "reward_height": height_reward(w["height"], hop.apex_height, apex_height_target_m,
                                       settings.height_scale_m),
        "reward_alive": alive_reward(w["alive"]),
        "reward_termination": termination_reward(w["termination"], False),
        "reward_energy": energy_reward(w["energy"], hop.leg_positive_work_j + hop.hip_positive_work_j, work_scale_j),
    }
