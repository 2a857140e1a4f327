"""PPO residual training end to end, tiny: train, save, reload and predict; resume from a checkpoint."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from agents.config import load_training_config
from agents.residual_policy import load_residual_policy
from agents.train import random_multistep_speeds, train
from baselines.config import ConfigError
from slip_env.observation import OBSERVATION_SIZE


def tiny_config(configs_dir: Path, total_timesteps: int):
    config = load_training_config(configs_dir / "ppo_residual.yaml")
    ppo = dataclasses.replace(config.ppo, total_timesteps=total_timesteps, n_envs=2, n_steps=64, batch_size=64,
                              n_epochs=2)
    training = dataclasses.replace(config.training, checkpoint_every_steps=128, eval_every_steps=256,
                                   hops_per_episode=40, randomize_mass_fraction=0.1,
                                   randomize_friction_fraction=0.1, randomize_leg_length_fraction=0.1)
    return dataclasses.replace(config, ppo=ppo, training=training)


def test_train_save_reload_predict_and_resume(tmp_path: Path, configs_dir: Path) -> None:
    config = tiny_config(configs_dir, total_timesteps=256)
    final = train(config, tmp_path / "run", progress=False)
    assert final.is_file()
    assert load_training_config(final.with_suffix(".yaml")) == config  # the exact config it ran with
    checkpoints = sorted((tmp_path / "run" / "checkpoints").glob("ppo_residual_*_steps.zip"))
    assert checkpoints, "no periodic checkpoint was written"
    assert any((tmp_path / "run" / "tensorboard").rglob("events.out.tfevents.*"))
    assert (tmp_path / "run" / "best" / "best_model.zip").is_file(), "the eval callback kept no best model"

    policy = load_residual_policy(final)
    observation = np.zeros(OBSERVATION_SIZE, dtype=np.float32)
    observation[[0, 1, 2, 3]] = [2.0, 0.65, 2.0, 0.2]
    action, _ = policy.predict(observation, deterministic=True)
    assert action.shape == (2,) and np.all(np.isfinite(action))
    tmm_action, _ = policy.tmm.predict(observation)
    # the residual stays within the configured band around TMM's action
    assert 0.7 * tmm_action[0] - 1 <= action[0] <= 1.3 * tmm_action[0] + 1

    from stable_baselines3 import PPO

    resumed_config = tiny_config(configs_dir, total_timesteps=384)
    resumed = train(resumed_config, tmp_path / "resumed", resume=checkpoints[0], progress=False)
    start = PPO.load(checkpoints[0]).num_timesteps
    assert PPO.load(resumed).num_timesteps >= max(start, 384)


def test_bad_training_config_names_the_key(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("ppo:\n  learning_rat: 0.001\n")
    with pytest.raises(ConfigError, match="'learning_rat'"):
        load_training_config(bad)
    bad.write_text("ppo:\n  n_envs: 0\n")
    with pytest.raises(ConfigError, match="n_envs"):
        load_training_config(bad)
    bad.write_text("optimizer: {}\n")
    with pytest.raises(ConfigError, match="'optimizer'"):
        load_training_config(bad)


def test_resume_from_missing_checkpoint_is_named(tmp_path: Path, configs_dir: Path) -> None:
    with pytest.raises(ConfigError, match="nope.zip"):
        train(tiny_config(configs_dir, 64), tmp_path, resume=tmp_path / "nope.zip", progress=False)


def test_random_training_profiles_stay_in_range(configs_dir: Path) -> None:
    training = load_training_config(configs_dir / "ppo_residual.yaml").training
    rng = np.random.default_rng(0)
    for _ in range(50):
        speeds = random_multistep_speeds(rng, training)
        assert len(speeds) * training.hops_per_step >= training.hops_per_episode
        low, high = training.target_speed_range_m_per_s
        assert all(low <= s <= high for s in speeds)
        assert all(abs(b - a) <= training.speed_step_m_per_s + 1e-9 for a, b in zip(speeds, speeds[1:], strict=False))


def test_shipped_config_equals_defaults(configs_dir: Path) -> None:
    from agents.config import ResidualTrainingConfig

    assert load_training_config(configs_dir / "ppo_residual.yaml") == ResidualTrainingConfig()


def test_randomised_episodes_change_physics_from_nominal() -> None:
    from agents.config import TrainingConfig
    from agents.train import RandomTrainingEpisodes, _make_hopper

    training = TrainingConfig(randomize_mass_fraction=0.2, randomize_friction_fraction=0.2,
                              randomize_leg_length_fraction=0.1)
    env = RandomTrainingEpisodes(_make_hopper, training)
    nominal = _make_hopper().unwrapped
    masses, legs = set(), set()
    for seed in range(4):
        env.reset(seed=seed)
        base = env.unwrapped
        ratio = base.model.body_mass[1:] / nominal.model.body_mass[1:]
        assert np.allclose(ratio, ratio[0]) and 0.8 <= ratio[0] <= 1.2  # one scale, within the band
        masses.add(round(float(ratio[0]), 6))
        legs.add(base.config.hopper.leg_rest_length_m)
        assert 0.54 <= base.config.hopper.leg_rest_length_m <= 0.66
        assert base.profile.num_hops is not None
    assert len(masses) == 4 and len(legs) == 4
