"""Training under randomisation (agents/randomization.py): the config keys, the per-episode draws (seeded,
common random numbers, inside their ranges), the ground families, the curriculum's rule, and what reaches the
hopper through RandomTrainingEpisodes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from agents.config import CurriculumConfig, RandomizationConfig, ResidualTrainingConfig, TrainingConfig
from agents.randomization import FIRST_STEP_LANDING, WorldRandomizer
from slip_common.config import ConfigError, from_mapping
from slip_env.ground_shapes import STAIR_STEPS


def _worlds(config: RandomizationConfig, seed: int, n: int, curriculum: CurriculumConfig | None = None,
            hops: int = 90) -> list:
    randomizer = WorldRandomizer(config, curriculum or CurriculumConfig(), hops)
    randomizer.seed(seed)
    return [randomizer.draw() for _ in range(n)]


@pytest.mark.parametrize(("mapping", "match"), [
    ({"observation_noise_std": [0.0, float("nan")]}, "observation_noise_std"),
    ({"stiffness_error_std": [0.1]}, r"stiffness_error_std must be \[\] \(off\) or \[low, high\]"),
    ({"terrain_step_std_m": [0.05, 0.01]}, "terrain_step_std_m"),
    ({"stairs_m": [0.0, 0.07]}, r"stairs_m .* <= 0.06"),
    ({"mass_scale": ["heavy", 1.1]}, "mass_scale"),
    ({"push_impulse_n_s": [0.0, 40.0]}, "push_impulse_n_s and push_probability go together"),
    ({"flat_ground_probability": 1.5}, "flat_ground_probability"),
    ({"friction_scale": [True, 1.2]}, "friction_scale"),
])
def test_a_bad_randomization_key_is_named(mapping: dict, match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        from_mapping(RandomizationConfig, mapping, "randomization")


def test_conflicting_sections_are_refused_by_name() -> None:
    with pytest.raises(ConfigError, match="randomization.mass_scale and training.randomize_mass_fraction"):
        ResidualTrainingConfig(randomization=RandomizationConfig(mass_scale=(0.9, 1.1)),
                               training=TrainingConfig(randomize_mass_fraction=0.1))
    with pytest.raises(ConfigError, match="curriculum.enabled needs a randomization key"):
        ResidualTrainingConfig(curriculum=CurriculumConfig(enabled=True))
    with pytest.raises(ConfigError, match="training.eval_env: .*no_such_key"):
        TrainingConfig(eval_env={"no_such_key": 1.0})


def test_the_same_seed_draws_the_same_worlds_inside_their_ranges() -> None:
    config = RandomizationConfig(observation_noise_std=(0.01, 0.05), stiffness_error_std=(0.0, 0.2),
                                 push_impulse_n_s=(10.0, 40.0), push_probability=(0.1, 0.3), mass_scale=(0.9, 1.1),
                                 leg_length_scale=(0.95, 1.05))
    first, again, other = _worlds(config, 7, 50), _worlds(config, 7, 50), _worlds(config, 8, 50)
    assert first == again
    assert first != other
    for world in first:
        assert 0.01 <= world.env_overrides["observation_noise_std"] <= 0.05
        assert 0.0 <= world.env_overrides["stiffness_error_std"] <= 0.2
        assert 10.0 <= world.env_overrides["push_impulse_n_s"] <= 40.0
        assert 0.9 <= world.mass_scale <= 1.1 and 0.95 <= world.leg_length_scale <= 1.05
        assert world.friction_scale == 1.0 and world.ground_family == "flat"
    noise = np.array([w.env_overrides["observation_noise_std"] for w in first])
    assert noise.std() > 0.005  # uniform over the range, not one value


def test_switching_a_key_on_does_not_reshuffle_the_others() -> None:
    """Common random numbers: every episode draws every variate, whichever keys are on."""
    alone = _worlds(RandomizationConfig(observation_noise_std=(0.0, 0.1)), 3, 20)
    both = _worlds(RandomizationConfig(observation_noise_std=(0.0, 0.1), stiffness_error_std=(0.0, 0.3),
                                       mass_scale=(0.8, 1.2)), 3, 20)
    assert [w.env_overrides["observation_noise_std"] for w in alone] == \
        [w.env_overrides["observation_noise_std"] for w in both]


def test_one_ground_family_an_episode_and_its_shapes() -> None:
    config = RandomizationConfig(terrain_step_std_m=(0.01, 0.04), random_walk_std_m=(0.01, 0.02),
                                 curb_m=(0.02, 0.09), stairs_m=(0.01, 0.03), flat_ground_probability=0.2)
    worlds = _worlds(config, 11, 2000, hops=40)
    counts = {family: sum(w.ground_family == family for w in worlds)
              for family in ("flat", "terrain_step_std_m", "random_walk_std_m", "curb_m", "stairs_m")}
    assert abs(counts["flat"] / 2000 - 0.2) < 0.03
    for family in ("terrain_step_std_m", "random_walk_std_m", "curb_m", "stairs_m"):
        assert abs(counts[family] / 2000 - 0.2) < 0.03, counts
    sides = set()
    for world in worlds:
        ground, overrides = world.ground_heights_m, world.env_overrides
        if world.ground_family == "terrain_step_std_m":
            assert overrides["terrain_model"] == "independent" and 0.01 <= overrides["terrain_step_std_m"] <= 0.04
            assert ground is None
        elif world.ground_family == "random_walk_std_m":
            assert overrides["terrain_model"] == "random_walk" and 0.01 <= overrides["terrain_step_std_m"] <= 0.02
        elif world.ground_family == "curb_m":
            step = len(ground) - 1
            assert FIRST_STEP_LANDING <= step <= 39 and ground[:step] == (0.0,) * step
            assert 0.02 <= abs(ground[-1]) <= 0.09
            sides.add(ground[-1] > 0)
            assert "terrain_step_std_m" not in overrides
        elif world.ground_family == "stairs_m":
            step = ground.index(next(h for h in ground if h != 0.0))
            rise = ground[step]
            expected = [rise * k for k in range(1, STAIR_STEPS + 1)]
            expected = [0.0] * step + expected + expected[-2::-1] + [0.0]
            assert list(ground) == pytest.approx(expected) and 0.01 <= rise <= 0.03
            assert FIRST_STEP_LANDING <= step <= 40 - 2 * STAIR_STEPS
        else:
            assert ground is None and "terrain_step_std_m" not in overrides
    assert sides == {True, False}  # curbs up and down


def test_the_curriculum_promotes_by_its_rule_and_scales_every_magnitude() -> None:
    config = RandomizationConfig(observation_noise_std=(0.02, 0.06), mass_scale=(0.8, 1.2), curb_m=(0.05, 0.1))
    curriculum = CurriculumConfig(enabled=True, initial_scale=0.25, step=0.25, window_episodes=3,
                                  promote_fraction=0.9)
    randomizer = WorldRandomizer(config, curriculum, hops_per_episode=10)
    full = WorldRandomizer(config, CurriculumConfig(), hops_per_episode=10)
    randomizer.seed(5)
    full.seed(5)
    scaled, plain = randomizer.draw(), full.draw()
    assert scaled.scale == 0.25 and plain.scale == 1.0
    assert scaled.env_overrides["observation_noise_std"] == pytest.approx(0.25 * plain.env_overrides[
        "observation_noise_std"])
    assert scaled.mass_scale - 1.0 == pytest.approx(0.25 * (plain.mass_scale - 1.0))
    assert abs(scaled.ground_heights_m[-1]) == pytest.approx(0.25 * abs(plain.ground_heights_m[-1]))
    # Rule: promote when the last 3 episodes average >= 0.9 x 10 hops; the window starts empty again.
    levels = []
    for hops in (10, 10, 8, 10, 5, 10, 9, 9, 9, 10, 10, 10, 10, 10, 10):
        randomizer.episode_finished(hops)
        levels.append(randomizer.scale)
    # Reference: the rule applied by hand to the same sequence.
    expected, window, level = [], [], 0.25
    for hops in (10, 10, 8, 10, 5, 10, 9, 9, 9, 10, 10, 10, 10, 10, 10):
        window = (window + [hops])[-3:]
        if len(window) == 3 and sum(window) / 3 >= 9 and level < 1.0:
            level, window = min(1.0, level + 0.25), []
        expected.append(level)
    assert levels == expected and levels[-1] == 1.0 and levels[2] == 0.5
    state = randomizer.state()
    resumed = WorldRandomizer(config, curriculum, hops_per_episode=10)
    resumed.set_state(state)
    assert resumed.draw() == randomizer.draw()


@pytest.mark.slow
def test_the_world_reaches_the_hopper_and_resumes_exactly() -> None:
    from agents.training_envs import RandomTrainingEpisodes, _make_hopper

    training = TrainingConfig(hops_per_episode=12, hops_per_step=12)
    # Mild enough for TMM at 3 m/s: the test is of the plumbing, not of TMM under a harsh world.
    randomization = RandomizationConfig(curb_m=(0.05, 0.08), observation_noise_std=(0.005, 0.01),
                                        stiffness_error_std=(0.02, 0.04), mass_scale=(1.02, 1.04),
                                        friction_scale=(0.9, 0.95))
    env = RandomTrainingEpisodes(_make_hopper, training, randomization=randomization)
    from baselines.registry import make_policy
    from slip_env.profiles import ConstantProfile

    observation, _ = env.reset(seed=4, options={"speed_profile": ConstantProfile(3.0)})
    world = env.world
    base = env.unwrapped
    disturbances = base.config.disturbances
    assert disturbances.observation_noise_std == world.env_overrides["observation_noise_std"]
    assert disturbances.stiffness_error_std == world.env_overrides["stiffness_error_std"]
    nominal = _make_hopper().unwrapped.model
    assert np.allclose(base.model.body_mass, nominal.body_mass * world.mass_scale)
    assert np.allclose(base.model.geom_friction, nominal.geom_friction * world.friction_scale)
    # The scripted curb is the floor the hopper lands on: flat under the first landings, the curb from its landing.
    step = len(world.ground_heights_m) - 1
    tmm = make_policy("tmm", base)
    heights = []
    for _ in range(step + 1):
        action, _ = tmm.predict(observation)
        observation, _, terminated, _, info = env.step(action)
        assert not terminated
        heights.append(info["ground_height_m"])
    assert heights == [0.0] * step + [pytest.approx(world.ground_heights_m[-1])]
    assert abs(heights[-1]) >= 0.05

    # A checkpoint's state restores the world stream exactly (the next reset's seed is ignored, as after PPO.load).
    state = env.rng_state()
    later = []
    for _ in range(3):
        env.reset()
        later.append(env.world)
    again = RandomTrainingEpisodes(_make_hopper, training, randomization=randomization)
    again.reset(seed=4)
    again.set_rng_state(state)
    worlds = []
    for i in range(3):
        again.reset(seed=4 if i == 0 else None)
        worlds.append(again.world)
    assert worlds == later and len(set(map(repr, worlds))) == 3


@pytest.mark.slow
def test_randomization_off_leaves_the_episode_draws_as_they_were() -> None:
    """The world's generator is its own: a config whose only key is a robot factor trains on the same target
    profiles, start noise and hidden physics draws as one without randomisation."""
    from agents.training_envs import RandomTrainingEpisodes, _make_hopper

    training = TrainingConfig(randomize_friction_fraction=0.2)
    plain = RandomTrainingEpisodes(_make_hopper, training)
    randomised = RandomTrainingEpisodes(_make_hopper, training,
                                        randomization=RandomizationConfig(mass_scale=(1.05, 1.05)))
    for seed in (1, None, None):
        a, _ = plain.reset(seed=seed)
        b, _ = randomised.reset(seed=seed)
        assert plain.unwrapped.profile.speeds == randomised.unwrapped.profile.speeds
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(plain.unwrapped.model.geom_friction, randomised.unwrapped.model.geom_friction)
        assert np.allclose(randomised.unwrapped.model.body_mass, plain.unwrapped.model.body_mass * 1.05)
    assert math.isclose(randomised.world.mass_scale, 1.05)


@pytest.mark.slow
def test_a_hidden_payload_is_simulated_as_a_heavier_robot() -> None:
    """A 10 % heavier world: MuJoCo's derived constants follow the masses (the torso's subtree mass is the sum of
    the scaled bodies, by hand), and TMM, not told, runs 30 hops at 11 m/s on it (with the compile-time constants
    left stale it fell by pitch after 15)."""
    from agents.training_envs import RandomTrainingEpisodes, _make_hopper
    from baselines.registry import make_policy
    from baselines.rollout import play
    from slip_env.profiles import ConstantProfile

    training = TrainingConfig(hops_per_episode=30, hops_per_step=30)
    env = RandomTrainingEpisodes(_make_hopper, training, randomization=RandomizationConfig(mass_scale=(1.1, 1.1)))
    env.reset(seed=0)
    model = env.unwrapped.model
    torso = 1  # world, torso, thigh, shank: the torso's subtree is the whole robot
    assert model.body_subtreemass[torso] == pytest.approx(1.1 * (30.0 + 0.75 + 0.75), rel=1e-12)
    tmm = make_policy("tmm", env.unwrapped)
    hops = list(play(env, tmm, seed=0, options={"speed_profile": ConstantProfile(11.0, 30)}))
    assert len(hops) == 30 and not hops[-1].terminated
