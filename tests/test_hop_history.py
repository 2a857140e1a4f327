"""What a robot knows (agents/hop_history.py): the hop history's layout against a hand-built one, the controller
quantities, the wrapper on the real residual env, and a loaded model that plays on a plain env as it does in its
training wrapper (ppo-robust included, disturbances on and off)."""

from __future__ import annotations

import dataclasses
import hashlib
import math
from pathlib import Path

import numpy as np
import pytest

from agents.hop_history import (
    GROUND_ESTIMATE_SCALE_M,
    TIMING_ERROR_SCALE_S,
    HopFeatures,
    ObservationConfig,
)
from slip_common.config import ConfigError, from_mapping


def test_the_layout_is_the_documented_one() -> None:
    features = HopFeatures(ObservationConfig(history_hops=2, ground_estimate=True, touchdown_timing=True), 3)
    assert features.size == 3 * 3 + 2 * 2 + 2
    o0, o1, o2, o3 = (np.full(3, float(k)) for k in range(4))
    a0, a1, a2 = np.array([0.5, -0.5]), np.array([2.0, -3.0]), np.array([0.1, 0.2])
    # At the start: the first observation pads the history, with zero actions; the controller quantities are 0.
    np.testing.assert_array_equal(features.features(o0), np.concatenate([o0, o0, [0, 0], o0, [0, 0], [0, 0]]))
    features.record(o0, a0)
    features.observe_info({"ground_estimate_m": 0.02, "touchdown_timing_error_s": -0.004})
    np.testing.assert_allclose(features.features(o1), np.concatenate(
        [o1, o0, a0, o0, [0, 0], [0.02 / GROUND_ESTIMATE_SCALE_M, -0.004 / TIMING_ERROR_SCALE_S]]), rtol=1e-6)
    features.record(o1, a1)  # clipped to [-1, 1], as the env applied it
    features.observe_info({"ground_estimate_m": math.nan, "touchdown_timing_error_s": 0.01})  # NaN: not measured
    features.record(o2, a2)
    features.observe_info({"ground_estimate_m": -0.05, "touchdown_timing_error_s": 0.01})
    np.testing.assert_allclose(features.features(o3), np.concatenate(
        [o3, o2, a2, o1, [1.0, -1.0], [-0.5, 0.5]]), rtol=1e-6)
    features.reset()
    np.testing.assert_array_equal(features.features(o2), np.concatenate([o2, o2, [0, 0], o2, [0, 0], [0, 0]]))
    with pytest.raises(KeyError, match="ground_estimate_m"):
        features.observe_info({"touchdown_timing_error_s": 0.0})


def test_bad_observation_keys_are_named() -> None:
    with pytest.raises(ConfigError, match="history_hops"):
        from_mapping(ObservationConfig, {"history_hops": 9}, "observation")
    with pytest.raises(ConfigError, match="ground_estimate"):
        from_mapping(ObservationConfig, {"ground_estimate": 1}, "observation")


def _config(configs_dir: Path, **observation):
    from agents.config import load_training_config

    config = load_training_config(configs_dir / "ppo_robust.yaml")
    ppo = dataclasses.replace(config.ppo, n_envs=1, n_steps=32, batch_size=32, n_epochs=1, total_timesteps=32)
    return dataclasses.replace(config, ppo=ppo, observation=dataclasses.replace(config.observation, **observation))


def test_the_wrapper_on_the_residual_env_stacks_what_the_learner_saw(configs_dir: Path) -> None:
    from agents.hop_history import HopHistoryObservation
    from agents.residual import TMMResidualWrapper
    from slip_env.hopper import SlipHopperEnv

    config = _config(configs_dir, history_hops=2, ground_estimate=True, touchdown_timing=True)
    plain = TMMResidualWrapper(SlipHopperEnv(), config.residual)
    wrapped = HopHistoryObservation(TMMResidualWrapper(SlipHopperEnv(), config.residual), config.observation)
    assert wrapped.observation_space.shape == (13 * 3 + 2 * 2 + 2,)
    inner, _ = plain.reset(seed=2, options={"target_speed": 4.0})
    stacked, _ = wrapped.reset(seed=2, options={"target_speed": 4.0})
    np.testing.assert_array_equal(stacked[:13], inner)
    action = np.array([2.0, -0.3], dtype=np.float32)
    previous = inner
    inner, _, _, _, info = plain.step(action)
    stacked, _, _, _, wrapped_info = wrapped.step(action)
    assert info["ground_estimate_m"] == wrapped_info["ground_estimate_m"]
    np.testing.assert_array_equal(stacked[:13], inner)
    np.testing.assert_array_equal(stacked[13:26], previous)
    np.testing.assert_array_equal(stacked[26:28], np.array([1.0, -0.3], dtype=np.float32))  # clipped
    assert stacked[-2] == pytest.approx(info["ground_estimate_m"] / GROUND_ESTIMATE_SCALE_M, rel=1e-6)
    assert stacked[-1] == pytest.approx(info["touchdown_timing_error_s"] / TIMING_ERROR_SCALE_S, rel=1e-6, abs=1e-6)
    assert stacked[-1] != 0.0  # a real timing error reached the observation


def _saved_model(config, path: Path) -> Path:
    """An untrained model of ``config``'s learner on its training env, saved as ``slip-bench train`` saves one."""
    from stable_baselines3.common.vec_env import DummyVecEnv

    from agents.callbacks import _save_model_atomically
    from agents.learners import new_model
    from agents.training_envs import make_training_env

    vec_env = DummyVecEnv([lambda: make_training_env(config)])
    model = new_model(config, vec_env, str(path.parent / "tb"))
    vec_env.close()
    _save_model_atomically(model, path, config)
    return path


class _LastObservation:
    """Wraps the base env, keeping its last apex observation (what a policy on a plain env would be given)."""

    @staticmethod
    def around(env):
        import gymnasium as gym

        class Keep(gym.Wrapper):
            last = None

            def reset(self, **kwargs):
                observation, info = self.env.reset(**kwargs)
                self.last = observation
                return observation, info

            def step(self, action):
                result = self.env.step(action)
                self.last = result[0]
                return result

        return Keep(env)


def _lockstep(policy, config, env_kwargs: dict, hops: int = 8) -> int:
    """One env driven by the model through its training view (the learner's wrapper and the hop history); at each
    apex the loaded ``policy``, given the plain apex observation, must feed its model exactly the view's
    observation and command the SI action the view applied. Returns the hops run."""
    from agents.hop_history import HopHistoryObservation
    from agents.residual import TMMResidualWrapper
    from agents.scratch import ScratchObservation
    from slip_env.hopper import SlipHopperEnv

    scratch = config.learner.action == "scratch"
    keep = _LastObservation.around(SlipHopperEnv(normalize_actions=scratch, **env_kwargs))
    learner = ScratchObservation(keep) if scratch else TMMResidualWrapper(keep, config.residual)
    view = HopHistoryObservation(learner, config.observation)
    features, _ = view.reset(seed=5, options={"target_speed": 5.0})
    policy.reset()
    fed = []
    predict = policy.model.predict
    policy.model.predict = lambda obs, deterministic=True: (fed.append(np.array(obs)), predict(
        obs, deterministic=deterministic))[1]
    try:
        for hop in range(hops):
            si_action, _ = policy.predict(keep.last, deterministic=True)
            np.testing.assert_array_equal(fed[-1], features)  # the features its model was trained on
            learner_action, _ = predict(features, deterministic=True)
            features, _, terminated, _, info = view.step(learner_action)
            policy.observe_hop(info)
            assert info["stiffness"] == pytest.approx(float(si_action[0]), rel=1e-6)
            assert info["commanded_touchdown_angle"] == pytest.approx(float(si_action[1]), rel=1e-6, abs=1e-7)
            if terminated:
                return hop + 1
    finally:
        policy.model.predict = predict
    return hops


@pytest.mark.slow
@pytest.mark.parametrize("action", ["residual", "scratch"])
def test_a_loaded_history_model_plays_as_in_its_training_wrapper(tmp_path: Path, configs_dir: Path,
                                                                action: str) -> None:
    from baselines.registry import make_policy
    from slip_env.hopper import SlipHopperEnv

    config = _config(configs_dir, history_hops=3, ground_estimate=True, touchdown_timing=True)
    config = dataclasses.replace(config, learner=dataclasses.replace(config.learner, action=action))
    model = _saved_model(config, tmp_path / "model.zip")
    name = "ppo-robust" if action == "residual" else "ppo-scratch"
    policy = make_policy(name, SlipHopperEnv(), model_path=str(model))
    assert policy.features is not None and policy.features.size == policy.model.observation_space.shape[0]
    assert _lockstep(policy, config, {}) >= 3
    assert _lockstep(policy, config, {"field_preset": "field-mild"}) >= 3
    # Without each hop's info the features would be stale: the policy says what is missing.
    env = SlipHopperEnv()
    observation, _ = env.reset(seed=0, options={"target_speed": 3.0})
    policy.reset()
    action_, _ = policy.predict(observation)
    observation, *_ = env.step(action_)
    with pytest.raises(RuntimeError, match=r"observe_hop\(info\)"):
        policy.predict(observation)


@pytest.mark.slow
def test_ppo_robust_runs_on_a_plain_env_through_the_episode_loop(tmp_path: Path, configs_dir: Path,
                                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    """The shipped path: a zip in agents/pretrained whose SHA-256 is the committed one loads with make_policy on a
    plain SlipHopper-v0, disturbances off and on, and drives the shared episode loop to the end."""
    import gymnasium as gym

    import agents.residual_policy as residual_policy
    import slip_env  # noqa: F401
    from baselines.registry import make_policy
    from evaluation.shared.episode import run_episode
    from slip_env.profiles import ConstantProfile

    config = _config(configs_dir)  # the shipped config's observation: 3 hops of history
    model = _saved_model(config, tmp_path / "ppo_robust.zip")
    monkeypatch.setattr(residual_policy, "PRETRAINED_DIR", tmp_path)
    digest = hashlib.sha256(model.read_bytes()).hexdigest()
    monkeypatch.setitem(residual_policy.SHIPPED_MODELS, "ppo-robust", ("ppo_robust.zip", digest))
    for kwargs in ({}, {"field_preset": "field-mild"}):
        env = gym.make("SlipHopper-v0", **kwargs)
        policy = make_policy("ppo-robust", env)
        assert policy.name == "ppo-robust" and policy.features.size == 13 * 4 + 2 * 3
        columns, termination = run_episode(env, policy, ConstantProfile(4.0, 6), seed=1)
        assert columns["hop"].size == 6 or termination is not None
        assert np.all(np.isfinite(columns["stiffness"]))
    # Any other bytes under that name are refused before unpickling.
    model.write_bytes(model.read_bytes() + b"\0")
    with pytest.raises(ValueError, match="not the committed file"):
        make_policy("ppo-robust", gym.make("SlipHopper-v0"))


def test_ppo_robust_without_its_model_names_the_file_and_the_command(tmp_path: Path,
                                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    import agents.residual_policy as residual_policy
    from baselines.registry import make_policy

    monkeypatch.setattr(residual_policy, "PRETRAINED_DIR", tmp_path)
    with pytest.raises(residual_policy.ModelNotShippedError) as raised:
        make_policy("ppo-robust")
    message = str(raised.value)
    assert str(tmp_path / "ppo_robust.zip") in message and "configs/ppo_robust.yaml" in message
    assert isinstance(raised.value, ValueError) and isinstance(raised.value, FileNotFoundError)
    # A zip there without a committed hash is not loaded either (an SB3 zip can run code).
    (tmp_path / "ppo_robust.zip").write_bytes(b"PK not a model")
    monkeypatch.setitem(residual_policy.SHIPPED_MODELS, "ppo-robust", ("ppo_robust.zip", None))
    with pytest.raises(ValueError, match="no SHA-256 of a shipped ppo-robust model is committed"):
        make_policy("ppo-robust")
