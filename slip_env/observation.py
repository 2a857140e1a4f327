"""The apex observation of ``SlipHopper-v0``: its layout, its space and how the env takes it.

The layout lives in :mod:`slip_model.observation`, below the env, so that the policies read it without
importing the simulator; it is re-exported here (``from slip_env import observation``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from slip_model.observation import (
    APEX_HEIGHT,
    BODY_PITCH,
    BODY_PITCH_RATE,
    FORWARD_SPEED,
    LAST_LIFTOFF_ANGLE,
    LAST_STANCE_TIME,
    LAST_TOUCHDOWN_ANGLE,
    LAST_TOUCHDOWN_VERTICAL_SPEED,
    NEXT_TOUCHDOWN_VERTICAL_SPEED,
    OBSERVATION_NAMES,
    OBSERVATION_SIZE,
    TARGET_SPEED,
    touchdown_vertical_speed,
)

__all__ = [
    "APEX_HEIGHT",
    "BODY_PITCH",
    "BODY_PITCH_RATE",
    "FORWARD_SPEED",
    "LAST_LIFTOFF_ANGLE",
    "LAST_STANCE_TIME",
    "LAST_TOUCHDOWN_ANGLE",
    "LAST_TOUCHDOWN_VERTICAL_SPEED",
    "NEXT_TOUCHDOWN_VERTICAL_SPEED",
    "OBSERVATION_BOUND_CHECKER_WARNINGS",
    "OBSERVATION_NAMES",
    "OBSERVATION_SIZE",
    "TARGET_SPEED",
    "apex_observations",
    "observation_space",
    "touchdown_vertical_speed",
]

#: The messages of the Gymnasium and SB3 env checkers that the observation space earns: its bounds are
#: infinite, because the observations are physical quantities with no hard bound.
OBSERVATION_BOUND_CHECKER_WARNINGS = (
    "A Box observation space minimum value is -infinity",
    "A Box observation space maximum value is infinity",
)


def observation_space() -> spaces.Box:
    """``Box(-inf, inf, (10,), float32)``: the apex observation (one per env: a space carries its own generator)."""
    return spaces.Box(-np.inf, np.inf, shape=(OBSERVATION_SIZE,), dtype=np.float32)


def exact_observation(sim: Any, hopper: Any, target_speed: float, last: Any) -> np.ndarray:
    """The apex observation now (float64) of the hop simulator ``sim``: heights from the ground the hopper
    stands on, ``target_speed`` the coming hop's, ``last`` the last hop's
    :class:`~slip_env.hop_record.HopMeasurement`, ``hopper`` a :class:`~slip_env.config.HopperConfig`."""
    d, ids = sim.data, sim.ids
    height = float(d.qpos[ids.qpos_z]) - sim.ground_height_m
    values = np.zeros(OBSERVATION_SIZE, dtype=np.float64)
    values[FORWARD_SPEED] = d.qvel[ids.dof_x]
    values[APEX_HEIGHT] = height
    values[TARGET_SPEED] = target_speed
    values[LAST_STANCE_TIME] = last.stance_time
    values[LAST_TOUCHDOWN_ANGLE] = last.touchdown_angle
    values[LAST_LIFTOFF_ANGLE] = last.liftoff_angle
    values[BODY_PITCH] = d.qpos[ids.qpos_pitch]
    values[BODY_PITCH_RATE] = d.qvel[ids.dof_pitch]
    values[NEXT_TOUCHDOWN_VERTICAL_SPEED] = touchdown_vertical_speed(
        height, last.touchdown_angle, hopper.leg_rest_length_m, hopper.gravity_m_per_s2
    )
    values[LAST_TOUCHDOWN_VERTICAL_SPEED] = last.touchdown_vertical_speed
    return values


def apex_observations(
    sim: Any, hopper: Any, target_speed: float, last: Any, draws: Any
) -> tuple[np.ndarray, np.ndarray]:
    """``(observation, exact)`` at this apex, float32: what the policy sees (with the sensing noise of
    ``draws``, a :class:`~slip_env.disturbances.DisturbanceDraws`, when there is one) and the exact values
    (what the in-hop controller's thrust law uses)."""
    values = exact_observation(sim, hopper, target_speed, last)
    exact = values.astype(np.float32)
    if draws is not None:
        values = draws.noisy_observation(values, hopper.leg_rest_length_m, hopper.gravity_m_per_s2)
    return values.astype(np.float32), exact
