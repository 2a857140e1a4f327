"""Record a few hops per policy and profile, exactly, for the behaviour regression test.

``python benchmarks/golden_hops.py tests/data/golden_hops.json`` (re)writes the reference that
``tests/test_behaviour_golden.py`` compares against bit for bit; ``python benchmarks/golden_hops.py
tests/data/golden_hops_disturbed.json --disturbed`` the second one, of :data:`DISTURBED_CASES` (other
seeds, every disturbance on; ``tests/test_behaviour_golden_disturbed.py``). Regenerate them only for an
intended change of behaviour, and say so in the commit.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

#: (profile, policy, hops): every policy at least once, the profiles that stress braking and speed.
CASES: tuple[tuple[str, str, int], ...] = (
    ("paper", "tmm", 12),
    ("ultra", "hmm", 12),
    ("braking", "tmm", 8),
    ("paper", "tmm-implicit", 8),
    ("paper", "numerical", 6),
    ("ultra", "table", 8),
    ("paper", "raibert", 6),
    ("paper", "ppo-residual", 8),
)


#: Every disturbance on (the seed draws them): ground steps, pushes, sensing noise, spring and aim errors.
ALL_DISTURBANCES: dict[str, float] = {
    "terrain_step_std_m": 0.02,
    "push_impulse_n_s": 10.0,
    "push_probability": 0.5,
    "observation_noise_std": 0.02,
    "stiffness_error_std": 0.1,
    "touchdown_angle_error_std_deg": 1.0,
}
#: (profile, policy, hops, seed): other seeds than :data:`CASES`' 1, with :data:`ALL_DISTURBANCES` on.
DISTURBED_CASES: tuple[tuple[str, str, int, int], ...] = (
    ("paper", "tmm", 10, 2),
    ("ultra", "hmm", 8, 5),
)


def play(profile: str, policy_name: str, hops: int, seed: int = 1,
         overrides: dict[str, float] | None = None) -> Iterator[tuple[Any, Any, Any, float, dict[str, Any]]]:
    """Run ``policy_name`` for up to ``hops`` hops of ``profile``; yield ``(env, action, observation, reward,
    info)`` after each, stopping after the hop that ends the episode. Shared with ``compare_hops.py``, so both
    record the same rollout."""
    from baselines.registry import make_policy
    from baselines.rollout import play as play_hops
    from slip_env.hopper import SlipHopperEnv
    from slip_env.profiles import make_profile

    env = SlipHopperEnv(**(overrides or {}))
    policy = make_policy(policy_name, env)
    for hop in play_hops(env, policy, seed, {"speed_profile": make_profile(profile)}, max_hops=hops):
        yield env, hop.action, hop.next_observation, hop.reward, hop.info
    env.close()


def record(profile: str, policy_name: str, hops: int, seed: int = 1,
           overrides: dict[str, float] | None = None) -> list[list[Any]]:
    """Per hop: the observation, the reward and a few info values, as exact Python floats/ints."""
    return [
        [float(x) for x in action]
        + [float(x) for x in observation]
        + [reward, float(info["stance_time"]), float(info["touchdown_angle"])]
        + [int(info["contact_dropouts"]), int(env.sim.physics_steps)]
        for env, action, observation, reward, info in play(profile, policy_name, hops, seed, overrides)
    ]


def record_all() -> dict[str, list[list[Any]]]:
    return {f"{profile}-{policy}": record(profile, policy, hops) for profile, policy, hops in CASES}


def disturbed_key(profile: str, policy: str, seed: int) -> str:
    return f"{profile}-{policy}-seed{seed}-disturbed"


def record_disturbed() -> dict[str, list[list[Any]]]:
    return {disturbed_key(profile, policy, seed): record(profile, policy, hops, seed, ALL_DISTURBANCES)
            for profile, policy, hops, seed in DISTURBED_CASES}


if __name__ == "__main__":
    recorded = record_disturbed() if "--disturbed" in sys.argv[2:] else record_all()
    Path(sys.argv[1]).write_text(json.dumps(recorded, indent=0) + "\n")
