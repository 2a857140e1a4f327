"""The disturbance families the robustness job sweeps and the robust RL track tests: their names, the env
keywords of one family at one magnitude, and the scripted ground of a curb or a staircase.

Why here: the robustness benchmark (:mod:`evaluation.robustness`) and the robust track of the RL benchmark
(:mod:`evaluation.rl_benchmark.robust_track`) must mean the same thing by "stairs at 3 cm" or "pushes of
60 N s", and a job imports no other job.
"""

from __future__ import annotations

from typing import Any

from slip_env.disturbances import DISTURBANCE_BOUNDS
from slip_env.ground_shapes import STAIR_STEPS, curb, staircase

#: The random disturbances a sweep may vary: each is the env keyword of its magnitude (slip_env/disturbances.py).
RANDOM_DISTURBANCES = (
    "terrain_step_std_m",
    "push_impulse_n_s",
    "observation_noise_std",
    "stiffness_error_std",
    "touchdown_angle_error_std_deg",
)
#: Rolling ground: ``terrain_step_std_m`` with ``terrain_model: random_walk``, its std the magnitude (m).
RANDOM_WALK = "random_walk_std_m"
#: Scripted ground (``reset`` option ``ground_heights_m``), the magnitude a height (m): one persistent step
#: down or up under landing ``step_hop + 1``, or five steps up, then five down, of that rise.
CURB_DOWN, CURB_UP, STAIRS = "curb_down_m", "curb_up_m", "stairs_m"
SCRIPTED_GROUND = (CURB_DOWN, CURB_UP, STAIRS)
#: Every disturbance family, in report order.
DISTURBANCES = (*RANDOM_DISTURBANCES, RANDOM_WALK, *SCRIPTED_GROUND)
#: The largest magnitude of each disturbance.
MAGNITUDE_HIGH: dict[str, float] = {
    **{name: DISTURBANCE_BOUNDS[name][1] for name in RANDOM_DISTURBANCES},
    RANDOM_WALK: DISTURBANCE_BOUNDS["terrain_step_std_m"][1],
    CURB_DOWN: 0.3, CURB_UP: 0.3, STAIRS: 0.06,
}

__all__ = [
    "CURB_DOWN", "CURB_UP", "DISTURBANCES", "MAGNITUDE_HIGH", "RANDOM_DISTURBANCES", "RANDOM_WALK",
    "SCRIPTED_GROUND", "STAIRS", "STAIR_STEPS", "family_env_kwargs", "scripted_ground",
]


def family_env_kwargs(family: str, magnitude: float, push_probability: float) -> dict[str, Any]:
    """The ``SlipHopperEnv`` keywords of one family at one magnitude (none for the scripted grounds, which are a
    reset option: :func:`scripted_ground`); pushes come with ``push_probability`` per hop.

    Raises ValueError naming ``family`` unless it is one of :data:`DISTURBANCES`.
    """
    if family not in DISTURBANCES:
        raise ValueError(f"family must be one of {list(DISTURBANCES)}, got {family!r}")
    if family == RANDOM_WALK:
        return {"terrain_step_std_m": magnitude, "terrain_model": "random_walk"}
    if family in SCRIPTED_GROUND:
        return {}
    kwargs: dict[str, Any] = {family: magnitude}
    if family == "push_impulse_n_s":
        kwargs["push_probability"] = push_probability
    return kwargs


def scripted_ground(disturbance: str, magnitude: float, step_hop: int) -> tuple[float, ...] | None:
    """The ``ground_heights_m`` reset option of a scripted-ground family at ``magnitude`` (None for the others):
    the nominal floor under the first ``step_hop`` landings, then the curb, or the staircase and back down."""
    if disturbance == CURB_DOWN:
        return curb(step_hop, -magnitude)
    if disturbance == CURB_UP:
        return curb(step_hop, magnitude)
    if disturbance == STAIRS:
        return staircase(step_hop, magnitude, STAIR_STEPS)
    return None
