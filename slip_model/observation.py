"""The observation vector of ``SlipHopper-v0``: its layout, shared by the env and every policy.

One observation is taken at the apex of a hop (the top of the flight phase), when the next hop's
action is chosen. All values are SI (m, s, rad, m/s); angles are measured from the vertical.

| index | name                         | unit  | meaning                                                       |
|-------|------------------------------|-------|---------------------------------------------------------------|
| 0     | forward_speed                | m/s   | horizontal body speed at this apex (constant through flight)  |
| 1     | apex_height                  | m     | body (hip) height above the ground at this apex               |
| 2     | target_speed                 | m/s   | target forward speed for the coming hop                       |
| 3     | last_stance_time             | s     | measured duration of the last stance (initial: Ts_specify)   |
| 4     | last_touchdown_angle         | rad   | magnitude of the leg angle behind the vertical at touchdown   |
| 5     | last_liftoff_angle           | rad   | leg angle ahead of the vertical at the last liftoff           |
| 6     | body_pitch                   | rad   | body pitch at this apex (positive nose-down, about +y)        |
| 7     | body_pitch_rate              | rad/s | body pitch rate at this apex                                  |
| 8     | next_touchdown_vertical_speed| m/s   | vertical speed at the coming touchdown (<= 0), predicted      |
|       |                              |       | ballistically from this apex for the last touchdown angle     |
| 9     | last_touchdown_vertical_speed| m/s   | vertical speed measured at the last touchdown (<= 0)          |

A policy that chooses a different touchdown angle ``theta`` than the last one can recompute the
touchdown vertical speed it will meet with :func:`touchdown_vertical_speed`.
"""

from __future__ import annotations

import math

FORWARD_SPEED = 0
APEX_HEIGHT = 1
TARGET_SPEED = 2
LAST_STANCE_TIME = 3
LAST_TOUCHDOWN_ANGLE = 4
LAST_LIFTOFF_ANGLE = 5
BODY_PITCH = 6
BODY_PITCH_RATE = 7
NEXT_TOUCHDOWN_VERTICAL_SPEED = 8
LAST_TOUCHDOWN_VERTICAL_SPEED = 9

OBSERVATION_NAMES: tuple[str, ...] = (
    "forward_speed",
    "apex_height",
    "target_speed",
    "last_stance_time",
    "last_touchdown_angle",
    "last_liftoff_angle",
    "body_pitch",
    "body_pitch_rate",
    "next_touchdown_vertical_speed",
    "last_touchdown_vertical_speed",
)
OBSERVATION_SIZE = len(OBSERVATION_NAMES)


def touchdown_vertical_speed(
    apex_height_m: float,
    touchdown_angle_rad: float,
    leg_rest_length_m: float,
    gravity_m_per_s2: float = 9.81,
) -> float:
    """Vertical speed (m/s, <= 0) of a ballistic fall from ``apex_height_m`` to the touchdown height.

    The foot touches the ground when the hip is at ``leg_rest_length_m * cos(touchdown_angle_rad)``;
    an apex below that height touches down at once, with zero vertical speed.
    """
    drop_m = apex_height_m - leg_rest_length_m * math.cos(touchdown_angle_rad)
    return -math.sqrt(2.0 * gravity_m_per_s2 * max(drop_m, 0.0))
