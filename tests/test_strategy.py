"""The paper's Figure 2 touchdown plan."""

import math

import pytest

from slip_model.params import RobotConfig, StrategyConfig
from slip_model.strategy import floor_speed, theta_max, touchdown_plan

ROBOT, STRATEGY = RobotConfig(), StrategyConfig()  # L0 = 0.6 m, Ts = 0.2 s, 15 -> 30 deg over 1 -> 3 m/s


def test_theta_max_schedule_is_piecewise_linear_and_flat_outside() -> None:
    assert theta_max(0.5, STRATEGY) == pytest.approx(math.radians(15))
    assert theta_max(1.0, STRATEGY) == pytest.approx(math.radians(15))
    assert theta_max(2.0, STRATEGY) == pytest.approx(math.radians(22.5))
    assert theta_max(3.0, STRATEGY) == pytest.approx(math.radians(30))
    assert theta_max(12.0, STRATEGY) == pytest.approx(math.radians(30))


def test_below_the_limit_the_stance_time_is_held() -> None:
    plan = touchdown_plan(2.0, ROBOT, STRATEGY)
    assert plan.touchdown_angle == pytest.approx(math.asin(2.0 * 0.2 / 1.2))
    assert plan.stance_time == 0.2
    assert not plan.angle_limited and not plan.below_minimum_stance_time
    assert plan.theta_max == pytest.approx(math.radians(22.5))


def test_the_paper_switch_is_at_three_metres_per_second() -> None:
    # With L0 = 0.6 m and 0.2 s, arcsin(u Ts / 2 L0) reaches 30 deg exactly at 3 m/s.
    plan = touchdown_plan(3.0, ROBOT, STRATEGY)
    assert plan.touchdown_angle == pytest.approx(math.radians(30))
    assert plan.stance_time == pytest.approx(0.2)


def test_above_the_limit_the_angle_is_held_and_the_stance_time_falls() -> None:
    plan = touchdown_plan(6.0, ROBOT, STRATEGY)
    assert plan.angle_limited and not plan.below_minimum_stance_time
    assert plan.touchdown_angle == pytest.approx(math.radians(30))
    assert plan.stance_time == pytest.approx(2 * 0.6 * 0.5 / 6.0)


def test_above_the_floor_speed_the_stance_time_follows_the_capped_angle() -> None:
    # u* = 2 * 0.6 * sin(30 deg) / 0.07 = 8.571 m/s by hand
    assert floor_speed(ROBOT, STRATEGY) == pytest.approx(0.6 / 0.07)
    plan = touchdown_plan(12.0, ROBOT, STRATEGY)  # 2 L0 sin 30 / 12 = 0.05 s < 0.07 s
    assert plan.angle_limited and plan.below_minimum_stance_time
    assert plan.stance_time == pytest.approx(0.05)
    assert plan.touchdown_angle == pytest.approx(math.radians(30))
    below = touchdown_plan(8.5, ROBOT, STRATEGY)
    assert not below.below_minimum_stance_time and below.stance_time == pytest.approx(0.6 / 8.5)


def test_speed_too_high_for_any_angle_is_angle_limited() -> None:
    short_leg = RobotConfig(leg_rest_length_m=0.05)  # u Ts / 2 L0 > 1
    assert touchdown_plan(1.0, short_leg, STRATEGY).angle_limited


@pytest.mark.parametrize("speed", [0.0, -1.0, math.nan, math.inf, "fast"])
def test_bad_speed_is_named(speed) -> None:
    with pytest.raises(ValueError, match="desired_speed_m_per_s"):
        touchdown_plan(speed, ROBOT, STRATEGY)
    with pytest.raises(ValueError, match="desired_speed_m_per_s"):
        theta_max(speed, STRATEGY)
