"""The robot-aware residual: a family of robots in training, TMM told the robot it drives, the robot in
the observation, model selection on validation robots off the sweep's grid, and the ``ppo-generalist`` policy."""

import dataclasses
import hashlib
import json
from pathlib import Path

import mujoco
import numpy as np
import pytest
from residual_checks import assert_plays_as_in_its_training_wrapper

from agents.config import RobotFamilyConfig, load_training_config
from agents.residual import OBSERVATION_SCALES, ROBOT_OBSERVATION_NAMES, residual_observation
from agents.training_envs import make_eval_env, make_training_env
from baselines.policies import ClosedFormPolicy
from slip_common.config import ConfigError
from slip_env.config import load_hopper_config
from slip_env.robot_family import SIMILAR_LEG_LENGTHS, similar_robot_overrides
from slip_model.params import RobotConfig

ROBOT_SCALES = np.array([OBSERVATION_SCALES[n] for n in ROBOT_OBSERVATION_NAMES])


def mujoco_sprung_mass_kg(env) -> float:
    """What MuJoCo simulates above the spring: the torso and the thigh bodies' masses (the shank stops at
    touchdown), read from the compiled model, not from the config."""
    model = env.unwrapped.model
    return sum(float(model.body_mass[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)])
               for name in ("torso", "thigh"))


@pytest.fixture
def generalist_config(configs_dir: Path):
    return load_training_config(configs_dir / "ppo_generalist.yaml")


def test_family_robots_are_drawn_in_range_by_seed_and_built_as_the_sweep_builds_them(generalist_config) -> None:
    env = make_training_env(generalist_config)
    nominal = load_hopper_config()
    robots = []
    for seed in range(12):
        env.reset(seed=seed)
        hopper = env.unwrapped.config.hopper
        leg, mass = hopper.leg_rest_length_m, hopper.mass_kg
        assert 0.45 <= leg <= 0.9 and 15.0 <= mass <= 60.0
        scale = leg / nominal.hopper.leg_rest_length_m
        # Geometrically similar: the thigh and the leg travel scale with the leg (hand calculation).
        assert hopper.thigh_length_m == pytest.approx(nominal.hopper.thigh_length_m * scale, rel=1e-12)
        assert hopper.leg_compression_max_m == pytest.approx(nominal.hopper.leg_compression_max_m * scale, rel=1e-12)
        robots.append((leg, mass))
    assert len(set(robots)) == 12, "every episode a new robot"
    legs, masses = np.array(robots).T
    assert legs.min() < 0.55 and legs.max() > 0.8 and masses.min() < 25 and masses.max() > 50, "not the family"
    env.reset(seed=3)
    again = env.unwrapped.config.hopper
    assert (again.leg_rest_length_m, again.mass_kg) == robots[3], "a robot is not reproducible from its seed"
    env.close()


def test_tmm_plans_for_the_robot_mujoco_simulates_and_the_residual_sees_it(generalist_config) -> None:
    env = make_training_env(generalist_config)
    wrapper = env.env  # ReportEnvErrors(TMMResidualWrapper(...))
    for seed in (0, 1, 2):
        observation, _ = env.reset(seed=seed)
        leg = env.unwrapped.config.hopper.leg_rest_length_m
        sprung = mujoco_sprung_mass_kg(env)
        assert wrapper.tmm.robot.mass_kg == pytest.approx(sprung, rel=1e-12)
        assert wrapper.tmm.robot.leg_rest_length_m == leg
        np.testing.assert_allclose(observation[-2:] * ROBOT_SCALES, [leg, sprung], rtol=1e-6)
        # TMM's planned action (in the observation) is the one for this robot, not the nominal one's.
        base = env.unwrapped.episode.observation  # the apex observation the policies see
        told = ClosedFormPolicy("tmm", robot=RobotConfig(sprung, leg), strategy=env.unwrapped.strategy)
        nominal = ClosedFormPolicy("tmm", strategy=env.unwrapped.strategy)
        expected = residual_observation(base, told.predict(base)[0], True, RobotConfig(sprung, leg))
        np.testing.assert_allclose(observation, expected, rtol=1e-6)
        assert not np.isclose(told.predict(base)[0][0], nominal.predict(base)[0][0], rtol=1e-3)
    env.close()


def test_the_hidden_mass_error_is_not_told_and_the_specialist_does_not_see_the_robot(configs_dir: Path) -> None:
    config = load_training_config(configs_dir / "ppo_residual.yaml")
    config = dataclasses.replace(config, training=dataclasses.replace(config.training, randomize_mass_fraction=0.3))
    env = make_training_env(config)
    observation, _ = env.reset(seed=5)
    assert observation.shape == (13,)
    told = env.env.tmm.robot.mass_kg
    assert told == env.unwrapped.config.hopper.sprung_mass_kg == pytest.approx(30.75)
    assert abs(mujoco_sprung_mass_kg(env) / told - 1) > 0.01, "the mass error was not applied"
    env.close()


def test_validation_runs_once_on_each_validation_robot_none_of_them_on_the_sweeps_grid(
        generalist_config, configs_dir: Path) -> None:
    from evaluation.sweep.sweep_config import load_sweep_file, robot_points

    grid = {(round(leg, 9), round(mass, 9)) for leg, mass in robot_points(load_sweep_file(configs_dir / "sweep.yaml"))}
    validation = generalist_config.robots.validation_robots
    assert len(validation) == 4
    assert not {(round(leg, 9), round(mass, 9)) for leg, mass in validation} & grid
    for leg, mass in validation:
        env = make_eval_env(generalist_config, (leg, mass))
        observation, _ = env.reset()
        hopper = env.unwrapped.config.hopper
        assert (hopper.leg_rest_length_m, hopper.mass_kg) == (leg, mass)
        expected = similar_robot_overrides(load_hopper_config(), leg, mass, SIMILAR_LEG_LENGTHS)
        assert hopper.thigh_length_m == expected["thigh_length_m"]
        np.testing.assert_allclose(observation[-2:] * ROBOT_SCALES, [leg, hopper.sprung_mass_kg], rtol=1e-6)
        env.close()


@pytest.mark.parametrize(("config_name", "width_m_per_s"), [("ppo_generalist.yaml", 0.25), ("ppo_residual.yaml", 0.5)])
def test_the_training_and_validation_envs_score_speed_with_the_configured_width(
        configs_dir: Path, config_name: str, width_m_per_s: float) -> None:
    config = load_training_config(configs_dir / config_name)
    robot = (0.55, 55.0) if config.robots.enabled else None
    for env in (make_training_env(config), make_eval_env(config, robot)):
        env.reset(seed=4)
        for _ in range(3):
            _, _, _, _, info = env.step(np.array([0.4, -0.3], dtype=np.float32))
            # The env's Gaussian speed reward, by hand, with the width the config names (null: hopper.yaml's 0.5).
            error = (info["forward_speed"] - info["target_speed"]) / width_m_per_s
            assert info["reward_speed"] == pytest.approx(np.exp(-error**2), rel=1e-12)
        env.close()


@pytest.mark.parametrize(("section", "message"), [
    ({"leg_rest_length_range_m": [0.9, 0.45]}, "leg_rest_length_range_m must be [] (the nominal value) or [low, high]"),
    ({"mass_range_kg": [0.0, 60.0]}, "mass_range_kg must be"),
    ({"scale_with_leg": ["mass_kg"]}, "scale_with_leg: ['mass_kg'] are not scalable lengths"),
    ({"validation_robots": [[0.5, -1.0]]}, "validation_robots must be [leg_rest_length_m, mass_kg] pairs > 0"),
])
def test_a_bad_robot_family_is_a_config_error_naming_the_key(tmp_path: Path, section, message) -> None:
    path = tmp_path / "bad.yaml"
    import yaml

    path.write_text(yaml.safe_dump({"robots": section}))
    with pytest.raises(ConfigError) as caught:
        load_training_config(path)
    assert message in str(caught.value) and "robots" in str(caught.value)


def test_two_leg_draws_at_once_are_refused(configs_dir: Path) -> None:
    with pytest.raises(ConfigError, match="set one of them"):
        load_training_config(configs_dir / "ppo_generalist.yaml",
                             {"training.randomize_leg_length_fraction": 0.1})


def test_the_family_off_is_the_nominal_robot() -> None:
    assert not RobotFamilyConfig().enabled
    assert RobotFamilyConfig(mass_range_kg=(20.0, 40.0)).enabled


def test_ppo_generalist_refuses_a_model_that_does_not_see_the_robot() -> None:
    from agents.residual_policy import load_generalist_policy, shipped_model_path

    with pytest.raises(ValueError, match="not a robot-aware residual"):
        load_generalist_policy(shipped_model_path())


@pytest.mark.slow
def test_a_tiny_generalist_trains_is_chosen_on_every_validation_robot_and_plays_as_it_trained(
        tmp_path: Path, generalist_config) -> None:
    import gymnasium as gym

    from agents.config import zip_config
    from agents.residual_policy import ResidualPolicy
    from agents.train import train
    from baselines.registry import make_policy

    config = dataclasses.replace(
        generalist_config,
        ppo=dataclasses.replace(generalist_config.ppo, total_timesteps=128, n_steps=64, batch_size=64, n_epochs=2),
        training=dataclasses.replace(generalist_config.training, checkpoint_every_steps=128, eval_every_steps=128,
                                     hops_per_episode=30),
    )
    final = train(config, tmp_path / "run", progress=False)
    assert zip_config(final).residual.observe_robot
    history = json.loads((tmp_path / "run" / "eval" / "history.json").read_text())
    # One validation episode on each of the four robots, each the validation profile's 130 hops or a fall.
    robots = len(config.robots.validation_robots)
    assert robots == 4
    assert [len(lengths) for lengths in history["ep_lengths"]] == [robots] * len(history["timesteps"])
    assert len(set(history["results"][0])) == robots, "validation episodes on different robots were the same"

    env = gym.make("SlipHopper-v0", **similar_robot_overrides(load_hopper_config(), 0.8, 50.0, SIMILAR_LEG_LENGTHS))
    policy = make_policy("ppo-generalist", env, model_path=str(final))
    assert policy.name == "ppo-generalist" and isinstance(policy, ResidualPolicy)
    assert policy.tmm.robot == env.unwrapped.robot
    # On that robot it drives the hopper exactly as its model drives the (robot-aware) training wrapper.
    assert_plays_as_in_its_training_wrapper(
        policy, zip_config(final), similar_robot_overrides(load_hopper_config(), 0.8, 50.0, SIMILAR_LEG_LENGTHS))
    env.close()


def test_the_shipped_generalist_is_the_committed_file_and_plans_for_the_robot_it_drives() -> None:
    import gymnasium as gym

    from agents.residual_policy import SHIPPED_GENERALIST_SHA256, shipped_model_path
    from baselines.registry import make_policy

    path = shipped_model_path("ppo-generalist")
    assert hashlib.sha256(path.read_bytes()).hexdigest() == SHIPPED_GENERALIST_SHA256
    env = gym.make("SlipHopper-v0", **similar_robot_overrides(load_hopper_config(), 0.8, 50.0, SIMILAR_LEG_LENGTHS))
    policy = make_policy("ppo-generalist", env)
    assert policy.name == "ppo-generalist" and policy.config.observe_robot
    assert policy.tmm.robot == env.unwrapped.robot and policy.tmm.robot.mass_kg == pytest.approx(51.25)
    env.close()
