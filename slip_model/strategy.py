"""The touchdown plan (the paper's Figure 2): desired speed -> touchdown angle, stance time, angle cap.

Below the angle limit the stance time is held at ``Ts_specify`` and the touchdown angle grows with
speed; once that angle reaches ``theta_max`` the angle is held and the stance time shrinks,
``2 L0 sin(theta_max) / u``. The minimum stance time applies only below :func:`floor_speed`. Why the
plan never asks for an angle beyond the cap: ``docs/design.md``, section "The stiffness plan".
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from slip_model.params import RobotConfig, StrategyConfig
from slip_model.touchdown import nominal_stance_time, positive_scalar


@dataclasses.dataclass(frozen=True)
class TouchdownPlan:
    """The planned touchdown for one desired speed.

    Attributes:
        touchdown_angle: leg angle magnitude behind the vertical at touchdown, rad.
        stance_time: planned stance duration, s.
        theta_max: the largest touchdown angle allowed at this speed, rad.
        angle_limited: True when ``theta_max`` binds (the angle is held, the stance time shrinks).
        below_minimum_stance_time: True above :func:`floor_speed`, where the capped angle's stance
            time is shorter than the minimum stance time (which then cannot be met).
    """

    touchdown_angle: float
    stance_time: float
    theta_max: float
    angle_limited: bool
    below_minimum_stance_time: bool


def theta_max(desired_speed_m_per_s: float, strategy: StrategyConfig) -> float:
    """The largest touchdown angle allowed at a desired speed, rad.

    Piecewise linear through the configured (speed, angle) points and held flat outside them.

    Args:
        desired_speed_m_per_s: desired forward speed, m/s, > 0.
        strategy: the schedule (``theta_max_speeds_m_per_s``, ``theta_max_deg``).

    Raises:
        ValueError: the speed is non-finite or <= 0.
    """
    speed = positive_scalar("desired_speed_m_per_s", desired_speed_m_per_s, "m/s")
    return theta_max_schedule(speed, strategy)


def theta_max_schedule(speed_m_per_s: float, strategy: StrategyConfig) -> float:
    """The ``theta_max`` schedule itself, rad: :func:`theta_max` without the speed check.

    Why separate: the env evaluates it at speeds that may be 0 (a standing start), where the
    schedule is simply flat.
    """
    return float(np.interp(speed_m_per_s, strategy.theta_max_speeds_m_per_s, strategy.theta_max_rad))


def start_pose(
    speed_m_per_s: float, mass_kg: float, leg_rest_length_m: float, strategy: StrategyConfig
) -> tuple[float, float]:
    """``(touchdown angle rad, stiffness N/m)`` a Raibert hopper starts with at ``speed_m_per_s``.

    The angle of a symmetric stance of ``Ts_specify`` at that speed, capped at ``theta_max``, and the
    HMM stiffness ``m (pi / Ts_specify)^2`` of that stance. Why here: the env's reset and the video's
    constant policy start from the same pose.
    """
    stance_time = strategy.stance_time_specified_s
    angle = min(
        math.asin(min(speed_m_per_s * stance_time / (2 * leg_rest_length_m), 1.0)),
        theta_max_schedule(speed_m_per_s, strategy),
    )
    return angle, mass_kg * (math.pi / stance_time) ** 2


def touchdown_plan(desired_speed_m_per_s: float, robot: RobotConfig, strategy: StrategyConfig) -> TouchdownPlan:
    """The touchdown angle (rad) and stance time (s) the paper's strategy picks for a desired speed.

    Args:
        desired_speed_m_per_s: desired forward speed u, m/s, > 0.
        robot: gives the leg rest length L0.
        strategy: ``Ts_specify``, the minimum stance time and the ``theta_max`` schedule.

    Returns:
        A :class:`TouchdownPlan`. The angle is ``arcsin(u Ts_specify / (2 L0))`` while that stays below
        ``theta_max``; otherwise ``theta_max``, with the stance time ``2 L0 sin(theta_max) / u`` of a
        symmetric stance at that angle (shorter than ``stance_time_min_s`` above :func:`floor_speed`).

    Raises:
        ValueError: the speed is non-finite or <= 0.
    """
    speed = positive_scalar("desired_speed_m_per_s", desired_speed_m_per_s, "m/s")
    leg_length = robot.leg_rest_length_m
    angle_limit = theta_max(speed, strategy)
    sine = speed * strategy.stance_time_specified_s / (2.0 * leg_length)
    # sine >= 1 means no angle keeps Ts_specify at all: the limit binds.
    if sine < 1.0 and math.asin(sine) < angle_limit:
        return TouchdownPlan(
            touchdown_angle=math.asin(sine),
            stance_time=strategy.stance_time_specified_s,
            theta_max=angle_limit,
            angle_limited=False,
            below_minimum_stance_time=False,
        )
    stance_time = nominal_stance_time(leg_length, angle_limit, speed)
    return TouchdownPlan(
        touchdown_angle=angle_limit,
        stance_time=stance_time,
        theta_max=angle_limit,
        angle_limited=True,
        below_minimum_stance_time=stance_time < strategy.stance_time_min_s,
    )


def floor_speed(robot: RobotConfig, strategy: StrategyConfig) -> float:
    """``u* = 2 L0 sin(theta_max) / Ts_min`` (m/s): above it the minimum stance time cannot be met.

    ``theta_max`` is the schedule's largest angle (its value at high speed).
    """
    return 2.0 * robot.leg_rest_length_m * math.sin(max(strategy.theta_max_rad)) / strategy.stance_time_min_s
