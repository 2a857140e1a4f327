"""The predicted apex law (``apex_law: predicted``): its stance prediction against the energy of a vertical
bounce worked by hand, its push against that prediction, and the apex it holds on flat ground at the
paper's speeds against the target worked by hand (``apex_descent_ratio``)."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from baselines.registry import make_policy
from baselines.rollout import play
from slip_env import controller as law
from slip_env.apex_target import apex_height_target_m
from slip_env.hopper import SlipHopperEnv
from slip_env.mujoco_native import views_of
from slip_env.profiles import ConstantProfile

COMPRESSION_M = 0.04
STIFFNESS_N_PER_M = 50_000.0


def _vertical_leg_at_rest_compression(env: SlipHopperEnv):
    """The hopper standing on a vertical leg compressed by COMPRESSION_M, still: ``(p, c, v, hip height m)``."""
    sim = env.sim
    m, d, ids = sim.model, sim.data, sim.ids
    p, c = sim.controller_params[0], sim.controller_state[0]
    mujoco.mj_resetData(m, d)
    c["stiffness_n_per_m"] = STIFFNESS_N_PER_M
    c["compression_at_max_m"] = COMPRESSION_M
    hip_height = float(p["pivot_length_m"]) - COMPRESSION_M + float(p["foot_radius_m"])
    d.qpos[ids.qpos_z] = hip_height
    d.qpos[ids.qpos_leg] = COMPRESSION_M
    mujoco.mj_forward(m, d)
    v = views_of(m, d)
    law.ballistic_energy_j(p, v)  # the centre of mass's velocity, as the law reads it
    return p, c, v, d


@pytest.mark.parametrize("push_n", [0.0, 800.0, -500.0])
def test_the_stance_prediction_of_a_vertical_bounce_is_its_energy_balance(push_n: float) -> None:
    """A still, vertical, compressed leg returns its spring energy and the push's work as height, down to
    the compression ``q_f = max(-F / k, 0)`` where a hold-back cancels the spring (a leg never pulls): at
    liftoff ``M g z + 1/2 M vz^2 = M g z0 + 1/2 k (q^2 - q_f^2) + F (q - q_f)``."""
    env = SlipHopperEnv(apex_law="predicted")
    p, c, v, d = _vertical_leg_at_rest_compression(env)
    weight = float(p["total_weight_n"])
    k, q = STIFFNESS_N_PER_M, COMPRESSION_M
    q_free = max(-push_n / k, 0.0)
    expected = weight * float(d.subtree_com[0, 2]) + 0.5 * k * (q**2 - q_free**2) + push_n * (q - q_free)
    predicted = law.predicted_vertical_energy_j(p, c, v, push_n)
    # RK4 at 0.25 ms, the liftoff interpolated to the rest length within the last step.
    assert predicted == pytest.approx(expected, abs=0.05)


def test_the_push_is_the_one_whose_predicted_liftoff_reaches_the_target() -> None:
    env = SlipHopperEnv(apex_law="predicted")
    p, c, v, d = _vertical_leg_at_rest_compression(env)
    weight = float(p["total_weight_n"])
    spring_j = 0.5 * STIFFNESS_N_PER_M * COMPRESSION_M**2
    # A target 30 J above what the spring alone returns needs a push of 30 J / q = 750 N.
    c["energy_target_base_j"] = weight * float(d.subtree_com[0, 2]) + spring_j + 30.0
    c["rebound_loss_j"] = 0.0
    c["liftoff_shortfall_j"] = 0.0
    assert law.predicted_push_n(p, c, v) == pytest.approx(30.0 / COMPRESSION_M, rel=0.01)
    # 15 J below it: a hold-back F with 1/2 k (q^2 - q_f^2) + F (q - q_f) = 40 J - 15 J, q_f = -F / k:
    # (k q + F)^2 / (2 k) = 25 J, F = sqrt(2 k 25 J) - k q = -418.6 N (within half the spring's 2000 N).
    c["energy_target_base_j"] -= 45.0
    expected_hold_back = math.sqrt(2.0 * STIFFNESS_N_PER_M * 25.0) - STIFFNESS_N_PER_M * COMPRESSION_M
    assert law.predicted_push_n(p, c, v) == pytest.approx(expected_hold_back, rel=0.01)
    # Far below: at most thrust_pull_max_fraction of the spring's force.
    c["energy_target_base_j"] -= 500.0
    assert law.predicted_push_n(p, c, v) == pytest.approx(-0.5 * STIFFNESS_N_PER_M * COMPRESSION_M)


#: The apex targets of the default robot (leg 0.6 m, g 9.81 m/s^2, apex_descent_ratio 0.3, apex_height_target_m
#: 0.7) by hand: max(0.7, 0.6 + (0.3 v)^2 / (2 x 9.81)).
HAND_APEX_TARGETS_M = {1.0: 0.7, 5.0: 0.6 + 1.5**2 / 19.62, 13.0: 0.6 + 3.9**2 / 19.62, 15.0: 0.6 + 4.5**2 / 19.62}


@pytest.mark.parametrize("speed", sorted(HAND_APEX_TARGETS_M))
def test_the_apex_target_rises_with_speed_as_worked_by_hand(speed: float) -> None:
    env = SlipHopperEnv()
    target = apex_height_target_m(env.config.env, env.config.hopper, speed)
    assert target == pytest.approx(HAND_APEX_TARGETS_M[speed], rel=1e-12)


def test_a_zero_descent_ratio_keeps_the_fixed_target() -> None:
    env = SlipHopperEnv(apex_descent_ratio=0.0)
    assert apex_height_target_m(env.config.env, env.config.hopper, 15.0) == 0.7


@pytest.mark.slow
@pytest.mark.parametrize("speed", [5.0, 13.0])
def test_the_predicted_law_holds_the_apex_on_flat_ground(speed: float) -> None:
    """TMM at a constant target, 20 hops: every settled apex (after hop 8) within 2 % of the hand target."""
    env = SlipHopperEnv()
    policy = make_policy("tmm", env)
    hops = list(play(env, policy, 0, {"speed_profile": ConstantProfile(speed, 20)}, max_hops=20))
    assert len(hops) == 20 and not any(hop.terminated for hop in hops)
    apexes = [hop.info["apex_height"] for hop in hops]
    settled = np.array(apexes[8:])
    target = HAND_APEX_TARGETS_M[speed]
    assert np.all(np.abs(settled - target) <= 0.02 * target), settled


def test_an_unknown_apex_law_is_refused_by_name() -> None:
    with pytest.raises(ValueError, match=r"apex_law must be one of \['energy', 'predicted'\], got 'height'"):
        SlipHopperEnv(apex_law="height")


def test_the_predicted_law_is_the_default() -> None:
    env = SlipHopperEnv()
    assert env.config.controller.apex_law == "predicted"
    assert bool(env.sim.controller_params[0]["apex_law_predicted"])
    assert math.isclose(env.config.controller.thrust_pull_max_fraction, 0.5)
