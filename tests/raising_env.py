"""A hopper that raises on its k-th step, for the tests of failing training runs (imported by id:
``gym.make("tests.raising_env:RaisingHopper-v0")``, which imports this module in every env worker too)."""

from __future__ import annotations

from typing import Any

import gymnasium as gym

from slip_env.hopper import SlipHopperEnv

#: The step (counted from the env's construction) on which a raising env raises.
RAISE_ON_STEP = 5


class RaisingHopper(SlipHopperEnv):
    """``SlipHopper-v0`` that raises ``RuntimeError`` on step :data:`RAISE_ON_STEP` if its first reset had
    seed ``raise_for_seed`` (so one vectorised env of one run fails, the others do not)."""

    def __init__(self, raise_for_seed: int, **overrides: Any) -> None:
        super().__init__(**overrides)
        self.raise_for_seed = raise_for_seed
        self.first_seed: int | None = None
        self.steps = 0

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        if self.first_seed is None:
            self.first_seed = seed
        return super().reset(seed=seed, options=options)

    def step(self, action):
        self.steps += 1
        if self.first_seed == self.raise_for_seed and self.steps == RAISE_ON_STEP:
            raise RuntimeError(f"injected failure at step {self.steps} of the env seeded {self.first_seed}")
        return super().step(action)


if "RaisingHopper-v0" not in gym.registry:
    # Seed 1002 is env rank 1 of the run of seed 1001 (SB3 seeds rank i with seed + i).
    gym.register("RaisingHopper-v0", entry_point=RaisingHopper, kwargs={"raise_for_seed": 1002})
