"""The normalised action mode of SlipHopper-v0 (``normalize_actions=True``) and who may drive which mode."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.wrappers import RescaleAction

import slip_env  # noqa: F401  (registers the envs)
from agents.residual import TMMResidualWrapper
from baselines.registry import make_policy
from slip_env.hopper import SlipHopperEnv

SI_ACTION = np.array([7402.0, 0.34], dtype=np.float32)


def test_normalized_action_space_and_the_affine_map_by_hand() -> None:
    env = gym.make("SlipHopper-v0", normalize_actions=True, stiffness_min_n_per_m=2e3, stiffness_max_n_per_m=4e4)
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
    base = env.unwrapped
    low, high = base.si_action_space.low.astype(float), base.si_action_space.high.astype(float)
    np.testing.assert_array_equal(low, np.float32([2e3, 0.0]))
    np.testing.assert_array_equal(base.action_to_si(np.array([-1.0, -1.0])), low)
    np.testing.assert_array_equal(base.action_to_si(np.array([1.0, 1.0])), high)
    # the centre of the box is the middle of each range: 21000 N/m and 0.35 rad
    np.testing.assert_allclose(base.action_to_si(np.zeros(2)), [21_000.0, 0.35], rtol=1e-7)
    np.testing.assert_allclose(base.action_to_si(np.array([0.5, -0.5])), [30_500.0, 0.175], rtol=1e-7)
    si = np.array([9_000.0, 0.21])
    np.testing.assert_allclose(base.action_to_si(base.action_from_si(si)), si, rtol=1e-6)
    env.close()


def test_si_mode_is_the_default_and_its_conversions_are_the_identity() -> None:
    env = SlipHopperEnv()
    assert env.normalize_actions is False
    assert env.action_space == env.si_action_space
    np.testing.assert_array_equal(env.action_to_si(SI_ACTION), SI_ACTION.astype(float))
    np.testing.assert_array_equal(env.action_from_si(SI_ACTION), SI_ACTION)


def test_normalized_env_runs_like_the_si_env_under_gymnasium_rescale_action() -> None:
    # The same map as Gymnasium's RescaleAction onto [-1, 1]: same hops, same observations, SI info.
    normalized = gym.make("SlipHopper-v0", normalize_actions=True)
    unit = np.ones(2, dtype=np.float32)
    rescaled = RescaleAction(gym.make("SlipHopper-v0"), min_action=-unit, max_action=unit)
    obs_n, _ = normalized.reset(seed=4, options={"target_speed": 2.0})
    obs_r, _ = rescaled.reset(seed=4, options={"target_speed": 2.0})
    np.testing.assert_array_equal(obs_n, obs_r)
    action = normalized.unwrapped.action_from_si(SI_ACTION)
    for _ in range(3):
        obs_n, reward_n, term_n, _, info_n = normalized.step(action)
        obs_r, reward_r, term_r, _, info_r = rescaled.step(action)
        assert not term_n and not term_r
        assert info_n["stiffness"] == pytest.approx(info_r["stiffness"], rel=1e-6)
        assert info_n["stiffness"] == pytest.approx(float(SI_ACTION[0]), rel=1e-5)  # SI in info
        assert info_n["commanded_touchdown_angle"] == pytest.approx(float(SI_ACTION[1]), rel=1e-5)
        np.testing.assert_allclose(obs_n, obs_r, rtol=1e-4, atol=1e-5)
        assert reward_n == pytest.approx(reward_r, rel=1e-4)
        assert info_n["action_clipped"] is False
    normalized.close()
    rescaled.close()


def test_normalized_out_of_box_action_is_clipped_to_the_bound_and_flagged() -> None:
    env = SlipHopperEnv(normalize_actions=True)
    env.reset(seed=0, options={"target_speed": 2.0})
    *_, info = env.step(np.array([3.0, -0.3], dtype=np.float32))
    assert info["action_clipped"] is True
    assert info["stiffness"] == pytest.approx(env.config.env.stiffness_max_n_per_m, rel=1e-6)
    assert info["commanded_touchdown_angle"] == pytest.approx((1.0 - 0.3) / 2.0 * 0.7, rel=1e-6)  # 0.245 rad


@pytest.mark.parametrize("bad", [1, "yes", None, 0.0])
def test_normalize_actions_must_be_a_bool(bad) -> None:
    with pytest.raises(ValueError, match="normalize_actions must be True or False"):
        SlipHopperEnv(normalize_actions=bad)


def test_analytic_policies_refuse_a_normalized_env_by_name() -> None:
    # Documented choice (baselines.policies.require_si_actions): refuse rather than silently clip SI
    # actions to [-1, 1].
    with pytest.raises(ValueError, match=r"env must take SI actions .* the analytic policy 'tmm'.*normalize_actions"):
        make_policy("tmm", gym.make("SlipHopper-v0", normalize_actions=True))
    with pytest.raises(ValueError, match="env must take SI actions"):
        make_policy("hmm", gym.make("SlipHopperResidual-v0"))
    policy = make_policy("tmm", gym.make("SlipHopper-v0"))  # the SI env (the default) is fine
    assert policy.name == "tmm"


def test_an_analytic_policy_drives_a_normalized_env_through_action_from_si() -> None:
    si_env, normalized = gym.make("SlipHopper-v0"), gym.make("SlipHopper-v0", normalize_actions=True)
    policy = make_policy("tmm", si_env)
    obs_s, _ = si_env.reset(seed=1, options={"target_speed": 3.0})
    obs_n, _ = normalized.reset(seed=1, options={"target_speed": 3.0})
    policy.reset()
    action, _ = policy.predict(obs_n)
    *_, info_s = si_env.step(action)
    *_, info_n = normalized.step(normalized.unwrapped.action_from_si(action))
    assert info_n["stiffness"] == pytest.approx(info_s["stiffness"], rel=1e-5)
    assert info_n["commanded_touchdown_angle"] == pytest.approx(info_s["commanded_touchdown_angle"], rel=1e-5)


def test_residual_wrapper_and_env_refuse_a_normalized_base() -> None:
    with pytest.raises(ValueError, match="env must take SI actions .* TMMResidualWrapper"):
        TMMResidualWrapper(gym.make("SlipHopper-v0", normalize_actions=True))
    with pytest.raises(ValueError, match="normalize_actions must not be set for SlipHopperResidual-v0"):
        gym.make("SlipHopperResidual-v0", normalize_actions=True)
