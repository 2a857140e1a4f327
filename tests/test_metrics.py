"""Every metric against hand-made logs with answers worked out by hand."""

import math

import numpy as np
import pytest

from evaluation.shared.metrics import (
    METRIC_NAMES,
    aggregate,
    body_weight_n,
    episode_metrics,
    load_metrics,
    mean_abs_asymmetry,
    overshoot,
    segments,
    speed_alternation,
    speed_rmse,
    speed_rmse_settled,
    stance_time_error,
    steady_state_error,
    sweep_utilisation,
    top_speed,
)

# Two segments: target 1 m/s for 4 hops, then 2 m/s for 4 hops.
TARGET = np.array([1.0, 1.0, 1.0, 1.0, 2.0, 2.0, 2.0, 2.0])
SPEED = np.array([1.2, 0.9, 1.0, 1.1, 1.5, 2.3, 2.1, 1.9])


def test_segments() -> None:
    assert segments(TARGET) == [(0, 4), (4, 8)]
    assert segments(np.array([])) == []
    assert segments(np.array([3.0, 3.0])) == [(0, 2)]


def test_speed_rmse_by_hand() -> None:
    errors = [0.2, -0.1, 0.0, 0.1, -0.5, 0.3, 0.1, -0.1]
    expected = math.sqrt(sum(e * e for e in errors) / 8)
    assert speed_rmse(SPEED, TARGET) == pytest.approx(expected)
    assert math.isnan(speed_rmse(np.array([]), np.array([])))


def test_settled_rmse_skips_hops_after_each_change() -> None:
    # settle 2 hops: keeps hops 2,3 (errors 0, 0.1) and 6,7 (0.1, -0.1)
    expected = math.sqrt((0.0 + 0.01 + 0.01 + 0.01) / 4)
    assert speed_rmse_settled(SPEED, TARGET, 2) == pytest.approx(expected)
    assert speed_rmse_settled(SPEED, TARGET, 0) == pytest.approx(speed_rmse(SPEED, TARGET))


def test_speed_alternation_by_hand() -> None:
    # settle 1 hop: segment 1 keeps 0.9, 1.0, 1.1 -> one second difference (1.1 - 2.0 + 0.9) / 4 = 0;
    # segment 2 keeps 2.3, 2.1, 1.9 -> (1.9 - 4.2 + 2.3) / 4 = 0: a steady deceleration is no alternation.
    assert speed_alternation(SPEED, TARGET, 1) == pytest.approx(0.0, abs=1e-12)
    # settle 0: segment 1 -> (1.0 - 1.8 + 1.2)/4 = 0.1 and 0; segment 2 -> (2.1 - 4.6 + 1.5)/4 = -0.25 and 0.
    expected = math.sqrt((0.1**2 + 0.0 + 0.25**2 + 0.0) / 4)
    assert speed_alternation(SPEED, TARGET, 0) == pytest.approx(expected)


def test_speed_alternation_is_the_amplitude_of_a_period_two_oscillation() -> None:
    hops = np.arange(40)
    target = np.full(40, 10.0)
    alternating = 10.0 + 0.3 * (-1.0) ** hops
    assert speed_alternation(alternating, target, 8) == pytest.approx(0.3)
    ramp = 9.0 + 0.05 * hops
    assert speed_alternation(ramp, target, 8) == pytest.approx(0.0, abs=1e-12)
    assert math.isnan(speed_alternation(alternating[:9], target[:9], 8))


def test_steady_state_error_uses_last_window() -> None:
    # last 2 hops: segment 1 mean 1.05 -> 0.05; segment 2 mean 2.0 -> 0.0
    assert steady_state_error(SPEED, TARGET, 2) == pytest.approx(0.025)
    assert math.isnan(steady_state_error(SPEED, TARGET, 5))


def test_overshoot_only_after_step_up() -> None:
    # first segment has no step up; in the second the worst excess is 2.3 - 2 = 0.3
    assert overshoot(SPEED, TARGET) == pytest.approx(0.3)
    assert overshoot(np.array([0.5, 0.5]), np.array([1.0, 1.0])) == 0.0
    # a step down does not count
    assert overshoot(np.array([2.0, 1.5]), np.array([2.0, 1.0])) == 0.0


def test_top_speed_needs_a_complete_held_segment() -> None:
    assert top_speed(SPEED, TARGET, fell=False, window_hops=2, tolerance=0.1) == 2.0
    # a fall during the last segment leaves only the first one
    assert top_speed(SPEED, TARGET, fell=True, window_hops=2, tolerance=0.1) == 1.0
    # a segment whose steady state misses by more than the tolerance is not held
    slow = SPEED.copy()
    slow[6:] = 1.5
    assert top_speed(slow, TARGET, fell=False, window_hops=2, tolerance=0.1) == 1.0


def test_sweep_asymmetry_stance_time() -> None:
    theta_max = np.radians([30.0, 30.0])
    assert sweep_utilisation(np.radians([60.0, 30.0]), theta_max) == pytest.approx(0.75)
    assert mean_abs_asymmetry(np.array([0.1, -0.3])) == pytest.approx(0.2)
    assert stance_time_error(np.array([0.11, 0.18]), np.array([0.1, 0.2])) == pytest.approx(0.1)


def test_episode_metrics_and_aggregate() -> None:
    log = {
        "forward_speed": SPEED,
        "target_speed": TARGET,
        "sweep_angle": np.full(8, math.radians(30.0)),
        "theta_max": np.full(8, math.radians(30.0)),
        "asymmetry": np.zeros(8),
        "stance_time": np.full(8, 0.2),
        "desired_stance_time": np.full(8, 0.2),
    }
    one = episode_metrics(log, fell=False)
    assert set(one) == set(METRIC_NAMES)
    assert one["sweep_utilisation"] == pytest.approx(0.5)
    assert one["falls"] == 0.0
    two = dict(one, falls=1.0, speed_rmse=one["speed_rmse"] + 0.2)
    summary = aggregate([one, two])
    assert summary["falls"] == {"mean": 0.5, "std": 0.5, "total": 1.0}
    assert summary["speed_rmse"]["mean"] == pytest.approx(one["speed_rmse"] + 0.1)
    assert summary["speed_rmse"]["std"] == pytest.approx(0.1)


def test_unmeasured_falling_hop_is_left_out() -> None:
    log = {
        "forward_speed": np.array([1.0, 1.2, np.nan]),
        "target_speed": np.array([1.0, 1.0, 1.0]),
        "sweep_angle": np.array([0.2, 0.2, np.nan]),
        "theta_max": np.array([0.2, 0.2, 0.2]),
        "asymmetry": np.array([0.0, 0.02, np.nan]),
        "stance_time": np.array([0.2, 0.2, np.nan]),
        "desired_stance_time": np.array([0.2, 0.25, 0.2]),
    }
    result = episode_metrics(log, fell=True)
    assert result["speed_rmse"] == pytest.approx(math.sqrt(0.04 / 2))
    assert result["sweep_utilisation"] == pytest.approx(0.5)
    assert result["stance_time_error"] == pytest.approx(0.1)
    assert result["asymmetry"] == pytest.approx(0.01)
    assert result["falls"] == 1.0


def test_action_clipped_hops_counts_every_clipped_hop_including_a_falling_one() -> None:
    log = {
        "forward_speed": np.array([1.0, 1.2, 1.1, np.nan]),
        "target_speed": np.ones(4),
        "sweep_angle": np.array([0.2, 0.2, 0.2, np.nan]),
        "theta_max": np.full(4, 0.2),
        "asymmetry": np.zeros(4),
        "stance_time": np.array([0.2, 0.2, 0.2, np.nan]),
        "desired_stance_time": np.full(4, 0.2),
        "action_clipped": np.array([0.0, 1.0, 0.0, 1.0]),  # the falling hop's action was clipped too
    }
    assert episode_metrics(log, fell=True)["action_clipped_hops"] == 2.0
    assert math.isnan(episode_metrics({k: v for k, v in log.items() if k != "action_clipped"}, True)[
        "action_clipped_hops"])
    runs = [episode_metrics(log, fell=True), episode_metrics(dict(log, action_clipped=np.zeros(4)), fell=True)]
    assert aggregate(runs)["action_clipped_hops"] == {"mean": 1.0, "std": 1.0, "total": 2.0}


def test_load_metrics_by_hand() -> None:
    """Three hops of a 300 N robot (the third unmeasured): body weights from the N columns, medians, means."""
    log = {
        "peak_vertical_grf_n": np.array([900.0, 1500.0, np.nan]),
        "peak_grf_body_weights": np.array([3.0, 5.0, np.nan]),
        "mean_vertical_grf_n": np.array([600.0, 1200.0, np.nan]),
        "touchdown_impact_n": np.array([3000.0, 1500.0, np.nan]),
        "cost_of_transport": np.array([0.4, 0.6, np.nan]),
        "leg_positive_work_j": np.array([100.0, 200.0, np.nan]),
        "hip_positive_work_j": np.array([10.0, 30.0, np.nan]),
    }
    assert load_metrics(log) == {
        "peak_grf_median": pytest.approx(4.0), "peak_grf_max": 5.0, "mean_grf_median": pytest.approx(3.0),
        "touchdown_impact_median": pytest.approx(7.5), "cost_of_transport": pytest.approx(0.5),
        "positive_work": pytest.approx(170.0),
    }
    assert all(math.isnan(v) for v in load_metrics({"forward_speed": np.ones(2)}).values())
    # A bounce shorter than the landing transient has no peak after it (0 N): the weight comes from the others.
    bounce = {key: np.append(values, 0.0 if key.startswith("peak_") else 500.0) for key, values in log.items()}
    assert body_weight_n(bounce) == pytest.approx(300.0)
    assert load_metrics(bounce)["mean_grf_median"] == pytest.approx(2.0)  # the median of 2, 4 and 500 / 300 BW
