"""PPO residual training end to end, tiny: train, save, reload and predict; resume from a checkpoint."""

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
from config_errors import assert_refused
from residual_checks import assert_plays_as_in_its_training_wrapper

from agents.config import load_training_config
from agents.residual_policy import load_residual_policy
from agents.training_envs import RandomTrainingEpisodes, _make_hopper, make_training_env, random_multistep_speeds
from slip_common.config import ConfigError


def train(*args, **kwargs):
    """``agents.train.train``, imported on first use: the module imports stable-baselines3 (torch), which
    only the slow tier needs."""
    from agents.train import train as train_

    return train_(*args, **kwargs)


def tiny_config(configs_dir: Path, total_timesteps: int):
    config = load_training_config(configs_dir / "ppo_residual.yaml")
    ppo = dataclasses.replace(config.ppo, total_timesteps=total_timesteps, n_envs=2, n_steps=64, batch_size=64,
                              n_epochs=2)
    training = dataclasses.replace(config.training, checkpoint_every_steps=128, eval_every_steps=256,
                                   hops_per_episode=40, randomize_mass_fraction=0.1,
                                   randomize_friction_fraction=0.1, randomize_leg_length_fraction=0.1)
    return dataclasses.replace(config, ppo=ppo, training=training)


def _adam_steps(model) -> int:
    return max(int(state["step"]) for state in model.policy.optimizer.state_dict()["state"].values())


@pytest.mark.slow
def test_train_save_reload_predict_and_resume(tmp_path: Path, configs_dir: Path) -> None:
    from stable_baselines3 import PPO

    from slip_bench.cli import main

    config = tiny_config(configs_dir, total_timesteps=384)
    run = tmp_path / "run"
    final = train(config, run, progress=False)
    assert final.is_file()
    assert load_training_config(final.with_suffix(".yaml")) == config  # the exact config it ran with
    from agents.config import zip_config

    assert zip_config(final) == config  # and inside the model zip, beside SB3's own hyperparameters
    checkpoints = sorted((run / "checkpoints").glob("ppo_residual_*_steps.zip"))
    assert [p.name for p in checkpoints] == [f"ppo_residual_{n}_steps.zip" for n in (128, 256, 384)]
    assert all(p.with_suffix(".json").is_file() for p in checkpoints), "a checkpoint without its run state"
    assert any((run / "tensorboard").rglob("events.out.tfevents.*"))
    assert (run / "best" / "best_model.zip").is_file(), "the eval callback kept no best model"
    assert not [p for p in run.rglob(".*writing*")], "a temporary file was left behind"

    from slip_env.hopper import SlipHopperEnv

    policy = load_residual_policy(final, env=SlipHopperEnv())  # plans for the env's robot, as the wrapper does
    # The loaded policy on the base env drives it exactly as the model drives the wrapper it was trained in.
    assert_plays_as_in_its_training_wrapper(policy, config, {})

    # Resume from the last checkpoint through the CLI, without --config: the recorded config is used.
    last = checkpoints[-1]
    history = json.loads((run / "eval" / "history.json").read_text())
    # Every 256 steps, and the model training ended with (384 steps) as well.
    assert history["timesteps"] == [256, 384]
    best_before = json.loads((run / "best" / "best_score.json").read_text())["best_mean_reward"]
    best_bytes = (run / "best" / "best_model.zip").read_bytes()
    resumed_dir = tmp_path / "resumed"
    assert main(["train", "--resume", str(last), "--out", str(resumed_dir), "--total-timesteps", "512",
                 "--no-progress"]) == 0
    resumed = resumed_dir / "final_model.zip"
    expected_config = dataclasses.replace(config, ppo=dataclasses.replace(config.ppo, total_timesteps=512))
    assert load_training_config(resumed.with_suffix(".yaml")) == expected_config
    assert PPO.load(resumed).num_timesteps >= 512
    # The evaluation history continues (not restarted) and the best score is the best over the whole run.
    after = json.loads((resumed_dir / "eval" / "history.json").read_text())
    assert after["timesteps"][: len(history["timesteps"])] == history["timesteps"]
    assert len(after["timesteps"]) > len(history["timesteps"])
    means = [float(np.mean(r)) for r in after["results"]]
    best_after = json.loads((resumed_dir / "best" / "best_score.json").read_text())["best_mean_reward"]
    assert best_after == pytest.approx(max(means)) and best_after >= best_before
    if best_after == best_before:
        assert (resumed_dir / "best" / "best_model.zip").read_bytes() == best_bytes
    assert after["timesteps"] == [256, 384, 512]  # the resumed run's final model was evaluated too
    # The optimizer continues from the checkpoint's Adam state: 1 more rollout x 2 epochs x 2 batches.
    start_steps = _adam_steps(PPO.load(last))
    assert start_steps > 0
    assert _adam_steps(PPO.load(resumed)) == start_steps + 1 * 2 * 2


@pytest.mark.slow
def test_resume_refuses_a_changed_config(tmp_path: Path, configs_dir: Path) -> None:
    import zipfile

    from agents.config import dump_training_config

    config = tiny_config(configs_dir, total_timesteps=128)
    checkpoint = tmp_path / "run" / "checkpoints" / "ppo_residual_128_steps.zip"
    checkpoint.parent.mkdir(parents=True)
    with zipfile.ZipFile(checkpoint, "w") as archive:  # the config check comes before the zip is read
        archive.writestr("data", "{}")
    checkpoint.with_suffix(".json").write_text(json.dumps({"config": dump_training_config(config)}))
    doubled = 2 * config.ppo.learning_rate
    changed = dataclasses.replace(config, ppo=dataclasses.replace(config.ppo, learning_rate=doubled))
    with pytest.raises(ConfigError, match=r"ppo\.learning_rate"):
        train(changed, tmp_path / "again", resume=checkpoint, progress=False)
    assert not (tmp_path / "again").exists()


@pytest.mark.slow
def test_resumed_training_envs_continue_their_random_stream() -> None:
    """A restored env ignores the re-seed SB3 applies on load, so no episode of the first run is replayed."""
    from agents.config import TrainingConfig
    from agents.training_envs import RandomTrainingEpisodes, _make_hopper

    training = TrainingConfig(randomize_mass_fraction=0.2, randomize_leg_length_fraction=0.1)
    first = RandomTrainingEpisodes(_make_hopper, training)
    first.reset(seed=7)
    state = first.rng_state()
    targets = []
    for _ in range(2):
        obs, _ = first.reset()
        targets.append((first.unwrapped.profile.speeds, float(obs[0]), first.unwrapped.config.hopper.leg_rest_length_m))
    resumed = RandomTrainingEpisodes(_make_hopper, training)
    resumed.reset(seed=7)  # as the vectorised env's first reset does
    resumed.set_rng_state(state)
    replayed = []
    for seed in (7, None):  # SB3 re-seeds the first reset after PPO.load
        obs, _ = resumed.reset(seed=seed)
        replayed.append((resumed.unwrapped.profile.speeds, float(obs[0]),
                         resumed.unwrapped.config.hopper.leg_rest_length_m))
    assert replayed == targets


@pytest.mark.slow
def test_a_training_folder_of_the_user_is_refused(tmp_path: Path, configs_dir: Path) -> None:
    from slip_common.atomic_io import OutputError

    (tmp_path / "mine.txt").write_text("keep")
    with pytest.raises(OutputError, match="did not write"):
        train(tiny_config(configs_dir, 64), tmp_path, progress=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine.txt"]


def test_bad_training_config_names_the_key(tmp_path: Path) -> None:
    assert_refused(load_training_config, tmp_path / "bad.yaml", [
        ("ppo:\n  learning_rat: 0.001\n", "'learning_rat'"),
        ("ppo:\n  n_envs: 0\n", "n_envs"),
        ("optimizer: {}\n", "'optimizer'"),
    ])


@pytest.mark.slow
def test_resume_from_missing_or_bad_checkpoint_is_named(tmp_path: Path, configs_dir: Path) -> None:
    with pytest.raises(ConfigError, match="nope.zip"):
        train(tiny_config(configs_dir, 64), tmp_path, resume=tmp_path / "nope.zip", progress=False)
    (tmp_path / "text.zip").write_text("not a zip")
    with pytest.raises(ConfigError, match="text.zip is not a checkpoint zip"):
        train(tiny_config(configs_dir, 64), tmp_path, resume=tmp_path / "text.zip", progress=False)


def test_random_training_profiles_stay_in_range(configs_dir: Path) -> None:
    training = load_training_config(configs_dir / "ppo_residual.yaml").training
    rng = np.random.default_rng(0)
    for _ in range(50):
        speeds = random_multistep_speeds(rng, training)
        assert len(speeds) * training.hops_per_step >= training.hops_per_episode
        low, high = training.target_speed_range_m_per_s
        assert all(low <= s <= high for s in speeds)
        assert all(abs(b - a) <= training.speed_step_m_per_s + 1e-9 for a, b in zip(speeds, speeds[1:], strict=False))


@pytest.mark.slow  # imports stable-baselines3 (torch): the training tier
def test_every_ppo_field_reaches_ppo_or_is_used_elsewhere() -> None:
    """PPO gets the config as a whole: a new PPOConfig field is a PPO keyword or named in NOT_PPO_KEYWORDS."""
    import dataclasses
    import inspect

    from stable_baselines3 import PPO

    from agents.config import NOT_PPO_KEYWORDS, PPOConfig

    ppo = PPOConfig()
    keywords = ppo.ppo_keywords()
    accepted = set(inspect.signature(PPO.__init__).parameters)
    assert set(keywords) <= accepted, set(keywords) - accepted
    assert {f.name for f in dataclasses.fields(ppo)} == set(keywords) - {"policy_kwargs"} | set(NOT_PPO_KEYWORDS)
    assert keywords["policy_kwargs"] == {"net_arch": [64, 64], "log_std_init": -1.0}


def test_training_overrides_use_the_section_key_syntax(configs_dir: Path) -> None:
    overrides = {"ppo.learning_rate": 1e-4, "training.eval_seed": 3}
    config = load_training_config(configs_dir / "ppo_residual.yaml", overrides)
    assert config.ppo.learning_rate == 1e-4 and config.training.eval_seed == 3
    with pytest.raises(ConfigError, match=r"command line: ppo: unknown key\(s\) 'learning_rat'"):
        load_training_config(None, {"ppo.learning_rat": 1e-4})


@pytest.mark.slow
def test_randomised_episodes_change_physics_from_nominal() -> None:
    from agents.config import TrainingConfig
    from agents.training_envs import RandomTrainingEpisodes, _make_hopper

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


@pytest.mark.slow
def test_randomised_leg_lengths_always_give_a_valid_robot(configs_dir: Path) -> None:
    # A -10 % leg with the nominal thigh and 0.25 m travel had no valid shank: the env rebuild raised
    # ConfigError inside a SubprocVecEnv worker, and the training hung in SubprocVecEnv.close.
    config = dataclasses.replace(tiny_config(configs_dir, 64).training, randomize_leg_length_fraction=0.1)
    env = RandomTrainingEpisodes(_make_hopper, config)
    lengths = []
    for seed in range(40):
        env.reset(seed=seed)
        hopper = env.unwrapped.config.hopper
        lengths.append(hopper.leg_rest_length_m)
        assert hopper.leg_compression_max_m < hopper.leg_rest_length_m - hopper.thigh_length_m
    assert min(lengths) < 0.55  # a leg the nominal 0.3 m thigh and 0.25 m travel do not fit
    env.close()


def test_the_residual_base_plans_for_the_randomised_leg(configs_dir: Path) -> None:
    # TMM under the residual sized the spring for the nominal 0.6 m leg after the training wrapper
    # had rebuilt the hopper with another: the residual then learned to correct a wrong base.
    config = tiny_config(configs_dir, 64)
    config = dataclasses.replace(config, training=dataclasses.replace(config.training,
                                                                      randomize_leg_length_fraction=0.3))
    env = make_training_env(config)
    lengths = set()
    for seed in range(4):
        env.reset(seed=seed)
        driven = env.unwrapped.robot.leg_rest_length_m
        assert env.get_wrapper_attr("tmm").robot.leg_rest_length_m == driven
        lengths.add(round(driven, 6))
    assert len(lengths) == 4 and 0.6 not in lengths
    env.close()
