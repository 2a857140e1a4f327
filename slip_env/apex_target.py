"""The apex height the env holds at a target forward speed (``EnvConfig.apex_descent_ratio``)."""

from __future__ import annotations

from slip_env.config import EnvConfig, HopperConfig


def apex_height_target_m(env: EnvConfig, robot: HopperConfig, target_speed_m_per_s: float) -> float:
    """The apex height (m) to hold at ``target_speed_m_per_s``: ``apex_height_target_m``, or higher where a
    landing from it would come down flatter than ``apex_descent_ratio`` (vertical over forward speed at
    touchdown, the drop counted from the hip at the leg's rest length, so the landing is at least that steep).

    Why: a floor ``dh`` off the controller's estimate moves a blind touchdown by ``dh / vz``; the leg, sweeping
    at about ``v / L0``, then lands about ``dh / (apex_descent_ratio * L0)`` rad off its command, the same at
    every speed, where a fixed apex lets that error grow with the speed (docs/design.md).
    """
    vertical_speed_m_per_s = env.apex_descent_ratio * max(target_speed_m_per_s, 0.0)
    drop_m = vertical_speed_m_per_s * vertical_speed_m_per_s / (2.0 * robot.gravity_m_per_s2)
    return max(env.apex_height_target_m, robot.leg_rest_length_m + drop_m)
