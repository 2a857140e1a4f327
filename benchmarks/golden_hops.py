"""Record a few hops per policy and profile, exactly, for the behaviour regression test.

``python benchmarks/golden_hops.py tests/data/golden_hops.json`` (re)writes the reference that
``tests/test_behaviour_golden.py`` compares against bit for bit. Regenerate it only for an intended
change of behaviour, and say so in the commit.
"""

from __future__ import annotations

import json
import sys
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


def record(profile: str, policy_name: str, hops: int) -> list[list[Any]]:
    """Per hop: the observation, the reward and a few info values, as exact Python floats/ints."""
    from baselines.registry import make_policy
    from slip_env.hopper import SlipHopperEnv
    from slip_env.profiles import make_profile

    env = SlipHopperEnv()
    policy = make_policy(policy_name, env)
    observation, _ = env.reset(seed=1, options={"speed_profile": make_profile(profile)})
    policy.reset()
    rows = []
    for _ in range(hops):
        action, _ = policy.predict(observation, deterministic=True)
        observation, reward, terminated, truncated, info = env.step(action)
        rows.append(
            [float(x) for x in action]
            + [float(x) for x in observation]
            + [float(reward), float(info["stance_time"]), float(info["touchdown_angle"])]
            + [int(info["contact_dropouts"]), int(env.sim.physics_steps)]
        )
        if terminated or truncated:
            break
    env.close()
    return rows


def record_all() -> dict[str, list[list[Any]]]:
    return {f"{profile}-{policy}": record(profile, policy, hops) for profile, policy, hops in CASES}


if __name__ == "__main__":
    Path(sys.argv[1]).write_text(json.dumps(record_all(), indent=0) + "\n")
