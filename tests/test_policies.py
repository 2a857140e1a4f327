"""Analytic policies: the same action as a direct call of their closed form, and sane foot placement."""

import math

import numpy as np
import pytest

from baselines.policies import POLICIES, ClosedFormPolicy, PolicyConfig, RaibertPolicy
from baselines.registry import make_policy
from slip_model import observation as obs
from slip_model.params import RobotConfig
from slip_model.stiffness import hmm_stiffness, tmm_stiffness

ROBOT = RobotConfig()


def apex_observation(forward_speed: float, target_speed: float, apex_height: float = 0.65,
                     last_stance_time: float = 0.2) -> np.ndarray:
    o = np.zeros(obs.OBSERVATION_SIZE, dtype=np.float32)
    o[obs.FORWARD_SPEED] = forward_speed
    o[obs.TARGET_SPEED] = target_speed
    o[obs.APEX_HEIGHT] = apex_height
    o[obs.LAST_STANCE_TIME] = last_stance_time
    return o


@pytest.mark.parametrize("speed", [1.0, 2.5, 5.0, 8.0])
@pytest.mark.parametrize(("policy_name", "model"), [("tmm", tmm_stiffness), ("hmm", hmm_stiffness)])
def test_stiffness_equals_direct_closed_form(policy_name: str, model, speed: float) -> None:
    policy = ClosedFormPolicy(policy_name)
    observation = apex_observation(speed, speed, last_stance_time=0.1)
    action, state = policy.predict(observation, deterministic=True)
    assert state is None and action.dtype == np.float32 and action.shape == (2,)
    angle = float(action[1])
    # by hand: the vertical speed of a fall from the apex to the touchdown height at this angle
    vertical_speed = -math.sqrt(2 * 9.81 * (0.65 - 0.6 * math.cos(angle)))
    # the plan: 0.2 s up to 3 m/s, then the 30 deg stance 2 L0 sin(30 deg) / u; the spring is sized
    # for the angle of a symmetric stance of that duration, kept 3 deg (braking margin) below the cap
    # theta_max (15 deg at 1 m/s rising to 30 deg at 3 m/s)
    planned_stance_time = 0.2 if speed <= 3.0 else 0.6 / speed
    cap_deg = float(np.interp(speed, [1.0, 3.0], [15.0, 30.0]))
    planned_angle = min(math.asin(speed * planned_stance_time / 1.2), math.radians(cap_deg - 3.0))
    expected = model(30.0, 0.6, planned_angle, speed, vertical_speed)
    assert float(action[0]) == pytest.approx(expected, rel=1e-5)
    desired = 1.2 * math.sin(planned_angle) / speed
    assert policy.last_decision.desired_stance_time_s == pytest.approx(desired, rel=1e-6)


def test_foot_placement_is_the_neutral_point_at_target_speed() -> None:
    # at the target speed with no history, the foot goes to u Ts / 2 (Raibert's neutral point)
    policy = ClosedFormPolicy("tmm", gains=PolicyConfig(ki_m_per_m_per_s=0.0))
    action, _ = policy.predict(apex_observation(2.0, 2.0, last_stance_time=0.2))
    assert float(action[1]) == pytest.approx(math.asin(2.0 * 0.2 / 2 / 0.6), rel=1e-6)


def test_too_fast_places_the_foot_further_forward_and_angle_is_capped() -> None:
    policy = ClosedFormPolicy("tmm")
    at_target = float(policy.predict(apex_observation(2.0, 2.0))[0][1])
    policy.reset()
    too_fast = float(policy.predict(apex_observation(2.5, 2.0))[0][1])
    assert too_fast > at_target
    policy.reset()
    capped = float(policy.predict(apex_observation(12.0, 8.0, last_stance_time=0.2))[0][1])
    assert capped == pytest.approx(math.radians(30.0), rel=1e-6)


def test_integral_state_resets() -> None:
    policy = ClosedFormPolicy("tmm")
    first = policy.predict(apex_observation(2.1, 2.0))[0]
    second = policy.predict(apex_observation(2.1, 2.0))[0]
    assert second[1] > first[1]  # integral of a persistent error grows
    again = policy.predict(apex_observation(2.1, 2.0), episode_start=np.array([True]))[0]
    np.testing.assert_array_equal(again, first)


def test_raibert_stiffness_is_constant() -> None:
    policy = RaibertPolicy()
    stiffnesses = {float(policy.predict(apex_observation(u, u))[0][0]) for u in (1.0, 4.0, 8.0)}
    assert stiffnesses == {PolicyConfig().raibert_stiffness_n_per_m}


def test_batched_observation_and_bad_input() -> None:
    policy = ClosedFormPolicy("tmm")
    action, _ = policy.predict(apex_observation(2.0, 2.0)[None, :])
    assert action.shape == (1, 2)
    with pytest.raises(ValueError, match="batch of 2"):
        policy.predict(np.stack([apex_observation(2.0, 2.0)] * 2))
    bad = apex_observation(2.0, 2.0)
    bad[obs.APEX_HEIGHT] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        policy.predict(bad)
    with pytest.raises(ValueError, match="shape"):
        policy.predict(np.zeros(3))


def test_registry_names() -> None:
    assert set(POLICIES) == {"tmm", "tmm-implicit", "hmm", "numerical", "table", "raibert"}
    with pytest.raises(ValueError, match="unknown policy 'pid'"):
        make_policy("pid")


def test_closed_form_policies_are_one_class_named_by_their_model() -> None:
    from baselines.policies import CLOSED_FORMS
    from baselines.protocol import Policy
    from baselines.registry import known_policies

    for name in CLOSED_FORMS:
        policy = make_policy(name)
        assert isinstance(policy, ClosedFormPolicy) and policy.name == name and isinstance(policy, Policy)
    assert known_policies() == (*POLICIES, "ppo-residual", "ppo-scratch", "sac-residual", "ppo-generalist",
                                "ppo-robust", "predictive-sampling")
    with pytest.raises(ValueError, match="unknown closed-form model 'tmx'"):
        ClosedFormPolicy("tmx")


@pytest.mark.parametrize("speed", [2.0, 6.0, 12.0])
def test_table_policy_matches_the_numerical_policy_within_one_percent(speed: float) -> None:
    from baselines.policies import NumericalPolicy, TablePolicy

    observation = apex_observation(speed, speed, apex_height=0.7, last_stance_time=0.1)
    exact = float(NumericalPolicy().predict(observation)[0][0])
    table_policy = TablePolicy()
    tabulated = float(table_policy.predict(observation)[0][0])
    assert table_policy.fallbacks == 0
    assert tabulated == pytest.approx(exact, rel=0.01)
