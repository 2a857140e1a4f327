"""A hop that ends the episode, made on purpose: the softest spring, the leg vertical."""

from __future__ import annotations

from typing import Any

import numpy as np

#: 1 kN/m and a vertical leg: the robot sinks and falls within a few hops at 2 m/s.
FALLING_ACTION = np.array([1e3, 0.0], dtype=np.float32)


def step_until_it_falls(env: Any, seed: int = 0, target_speed: float = 2.0, max_hops: int = 50) -> tuple[float, dict]:
    """Reset ``env`` at ``target_speed`` from ``seed`` and step :data:`FALLING_ACTION` until a hop terminates;
    returns that hop's reward and info. Raises AssertionError if none does within ``max_hops``."""
    env.reset(seed=seed, options={"target_speed": target_speed})
    for _ in range(max_hops):
        _, reward, terminated, _, info = env.step(FALLING_ACTION)
        if terminated:
            return float(reward), info
    raise AssertionError(f"no hop terminated within {max_hops} hops of the falling action")
