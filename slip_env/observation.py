"""The observation layout of ``SlipHopper-v0`` (re-exported from :mod:`slip_model.observation`).

The layout lives in :mod:`slip_model.observation`, below the env, so that the policies read it without
importing the simulator; this module keeps ``from slip_env import observation`` working.
"""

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
    "OBSERVATION_NAMES",
    "OBSERVATION_SIZE",
    "TARGET_SPEED",
    "touchdown_vertical_speed",
]
