"""The reward terms (slip_env.rewards) as plain functions, worked by hand: no MuJoCo, no env.

This module imports only ``slip_env.rewards`` and ``slip_env.hop_record`` (neither loads mujoco, checked in a
fresh interpreter below), so the terms can be read and changed apart from the simulator.
"""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

from slip_env import rewards
from slip_env.hop_record import HopMeasurement

ROOT = Path(__file__).resolve().parent.parent


#: The reward keys of an EnvConfig, as RewardSettings.of reads them (the defaults of configs/hopper.yaml).
DEFAULTS = {"reward_speed_weight": 1.0, "reward_speed_scale_m_per_s": 0.5, "reward_sweep_weight": 0.5,
            "reward_height_weight": 0.2, "reward_height_scale_m": 0.05, "reward_alive_weight": 0.1,
            "termination_penalty": 10.0, "energy_cost_weight": 0.0}


def _weights(**changes: float) -> SimpleNamespace:
    return SimpleNamespace(**{**DEFAULTS, **changes})


def test_the_speed_term_is_a_gaussian_of_the_speed_error_in_scales() -> None:
    assert rewards.speed_reward(1.0, 3.0, 3.0, 0.5) == 1.0
    assert rewards.speed_reward(2.0, 3.5, 3.0, 0.5) == pytest.approx(2.0 * math.exp(-1.0))
    assert rewards.speed_reward(1.0, 2.0, 3.0, 0.5) == pytest.approx(math.exp(-4.0))


def test_the_sweep_term_is_the_used_share_of_twice_theta_max_clipped_to_one() -> None:
    theta_max = math.radians(30.0)
    assert rewards.sweep_reward(0.5, theta_max, theta_max) == pytest.approx(0.25)
    assert rewards.sweep_reward(0.5, 3.0 * theta_max, theta_max) == 0.5
    assert rewards.sweep_reward(0.5, -0.1, theta_max) == 0.0


def test_the_height_alive_and_termination_terms() -> None:
    assert rewards.height_reward(0.2, 0.7, 0.7, 0.05) == 0.2
    assert rewards.height_reward(0.2, 0.75, 0.7, 0.05) == pytest.approx(0.2 * math.exp(-1.0))
    assert rewards.alive_reward(0.1) == 0.1
    assert (rewards.termination_reward(10.0, True), rewards.termination_reward(10.0, False)) == (-10.0, 0.0)


def test_the_energy_term_is_minus_the_positive_work_in_weight_legs_and_exactly_zero_unweighted() -> None:
    assert rewards.energy_reward(0.5, 40.0, 200.0) == pytest.approx(-0.1)
    assert rewards.energy_reward(0.0, math.nan, 200.0) == 0.0
    # The weight multiplies first, as the benchmark's reference hops were computed: -w * W / s.
    w, work, scale = 0.3, 47.123456789, 185.4
    assert rewards.energy_reward(w, work, scale) == -w * work / scale


def test_weights_are_looked_up_by_term_name() -> None:
    settings = rewards.RewardSettings.of(_weights(reward_sweep_weight=0.25, energy_cost_weight=2.0))
    assert settings.weights == {"speed": 1.0, "sweep": 0.25, "height": 0.2, "alive": 0.1, "termination": 10.0,
                                "energy": 2.0}
    assert tuple(f"reward_{name}" for name in rewards.WEIGHT_KEYS) == rewards.REWARD_KEYS


def test_a_hop_earns_each_term_and_a_terminating_hop_the_penalty_alone() -> None:
    settings = rewards.RewardSettings.of(_weights(energy_cost_weight=1.0))
    theta_max = math.radians(20.0)
    hop = HopMeasurement(forward_speed=3.25, apex_height=0.68, touchdown_angle=0.2, liftoff_angle=0.25,
                         leg_positive_work_j=30.0, hip_positive_work_j=5.0)
    terms = rewards.hop_rewards(settings, hop, 3.0, 0.7, theta_max, 175.0)
    assert tuple(terms) == rewards.REWARD_KEYS
    assert terms == {
        "reward_speed": rewards.speed_reward(1.0, 3.25, 3.0, 0.5),
        "reward_sweep": rewards.sweep_reward(0.5, 0.45, theta_max),
        "reward_height": rewards.height_reward(0.2, 0.68, 0.7, 0.05),
        "reward_alive": 0.1,
        "reward_termination": 0.0,
        "reward_energy": -1.0 * 35.0 / 175.0,
    }
    fallen = dataclasses.replace(hop, termination="fall_height")
    assert rewards.hop_rewards(settings, fallen, 3.0, 0.7, theta_max, 175.0) == {
        **{key: 0.0 for key in rewards.REWARD_KEYS}, "reward_termination": -10.0,
    }


def test_the_reward_module_loads_no_simulator() -> None:
    code = ("import sys\nimport slip_env.rewards, slip_env.hop_record\n"
            "print(sorted({m.split('.')[0] for m in sys.modules}))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT,
                            env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})
    assert "mujoco" not in result.stdout and "numba" not in result.stdout
