"""The envs a learner trains and evaluates on: random multistep episodes (optionally random physics), the held-out
evaluation profile, and the picklable factory ``make_vec_env`` builds its worker envs with.

The learner's action (``learner.action``) chooses the wrapper: the residual on top of TMM
(:class:`agents.residual.TMMResidualWrapper`) or the normalised action from scratch
(:class:`agents.scratch.ScratchObservation`); ``learner.env_id`` the base env."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np

from agents.config import (
    ResidualTrainingConfig,
    RobotFamilyConfig,
    TrainingConfig,
)
from agents.env_errors import ReportEnvErrors
from agents.hop_history import HopHistoryObservation
from agents.randomization import (
    LEG_SCALED_LENGTHS,
    CurriculumConfig,
    EpisodeWorld,
    RandomizationConfig,
    WorldRandomizer,
)
from agents.residual import TMMResidualWrapper
from agents.scratch import ScratchObservation
from slip_env.profiles import MultistepProfile, make_profile
from slip_env.robot_family import similar_robot_overrides


def random_multistep_speeds(rng: np.random.Generator, training: TrainingConfig) -> list[float]:
    """Target speeds of one training episode: a random start, then random +-steps within the range."""
    low, high = training.target_speed_range_m_per_s
    steps = -(-training.hops_per_episode // training.hops_per_step)
    speeds = [float(rng.uniform(low, high))]
    for _ in range(steps - 1):
        step = training.speed_step_m_per_s * float(rng.choice([-1.0, 1.0]))
        speeds.append(float(np.clip(speeds[-1] + step, low, high)))
    return speeds


class RandomTrainingEpisodes(gym.Wrapper):
    """On each reset: a random multistep target profile and, if configured, a robot of the family, random physics
    and a random world (``randomization``).

    A robot of the family (``robots``, :class:`agents.config.RobotFamilyConfig`) is drawn first (leg,
    then mass) and the base env is rebuilt as that robot; the policies plan for it (TMM is told).

    Mass and friction are written into the compiled MuJoCo model (``body_mass``, ``body_inertia``,
    ``geom_friction``) from their nominal values, so no randomisation accumulates across episodes.
    A random leg length changes the geometry (thigh and leg travel scale with it), so the base env
    is rebuilt with it (``make_env`` takes the env's keyword overrides); TMM plans for the rebuilt leg. The
    hidden mass and friction stay unknown to the policies, which keep planning for the robot they were
    built for: the agent has to cope with the mismatch, as on a real machine.

    ``randomization`` and ``curriculum`` (:mod:`agents.randomization`): each episode also draws a world from a
    generator of its own (seeded from ``reset(seed)`` with another stream), its disturbances as env keywords
    (the base env is rebuilt when they change), its scripted ground as the reset option ``ground_heights_m``
    and its robot factors as above; :attr:`world` is the last one drawn. With every key off nothing of this
    runs, and the episodes are drawn exactly as before the keys existed.
    """

    def __init__(self, make_env: Callable[..., gym.Env], training: TrainingConfig,
                 robots: RobotFamilyConfig | None = None, randomization: RandomizationConfig | None = None,
                 curriculum: CurriculumConfig | None = None) -> None:
        self._make_env = make_env
        super().__init__(make_env())
        self._nominal_config = self.env.unwrapped.config
        self.robots = robots if robots is not None else RobotFamilyConfig()
        self.training = training
        self._rng = np.random.default_rng()
        self._skip_next_seed = False
        randomization = randomization if randomization is not None else RandomizationConfig()
        #: The world of each episode (None: no ``randomization`` key is on).
        self.randomizer = (WorldRandomizer(randomization, curriculum or CurriculumConfig(), training.hops_per_episode)
                           if randomization.enabled else None)
        #: The world of the present episode (None without ``randomization``).
        self.world: EpisodeWorld | None = None
        self._overrides: dict[str, Any] = {}
        self._episode_hops = 0
        self._capture_nominal()

    def rng_state(self) -> dict[str, Any]:
        """The random state of the episode draws and of the base env (JSON-serialisable), for checkpoints; with
        ``randomization``, the world's generator and curriculum level too."""
        state = {"episodes": self._rng.bit_generator.state, "env": self.env.unwrapped.np_random.bit_generator.state}
        if self.randomizer is not None:
            state["world"] = self.randomizer.state()
        return state

    def set_rng_state(self, state: dict[str, Any]) -> None:
        """Restore :meth:`rng_state`; the next ``reset``'s seed is then ignored.

        Why: SB3 re-seeds the envs when it loads a model, which would replay the first run's episodes.
        """
        self._rng = np.random.default_rng()
        self._rng.bit_generator.state = state["episodes"]
        np_random = np.random.default_rng()
        np_random.bit_generator.state = state["env"]
        self.env.unwrapped.np_random = np_random
        if self.randomizer is not None and "world" in state:
            self.randomizer.set_state(state["world"])
        self._skip_next_seed = True

    def _draw_robot(self, rng: np.random.Generator) -> dict[str, float]:
        """The keyword overrides of a robot drawn from the family: leg rest length, then body mass."""
        nominal = self._nominal_config.hopper
        leg_range, mass_range = self.robots.leg_rest_length_range_m, self.robots.mass_range_kg
        leg = float(rng.uniform(*leg_range)) if leg_range else nominal.leg_rest_length_m
        mass = float(rng.uniform(*mass_range)) if mass_range else nominal.mass_kg
        return similar_robot_overrides(self._nominal_config, leg, mass, self.robots.scale_with_leg)

    def _rebuild(self, overrides: dict[str, Any]) -> None:
        """The base env rebuilt with ``overrides``, continuing the old one's random stream."""
        np_random = self.env.unwrapped.np_random  # the rebuilt env continues this stream, not a fresh one
        self.env.close()
        self.env = self._make_env(**overrides)
        self.env.unwrapped.np_random = np_random
        self._overrides = dict(overrides)
        self._capture_nominal()

    def _capture_nominal(self) -> None:
        model = self.env.unwrapped.model
        self._nominal_mass = model.body_mass.copy()
        self._nominal_inertia = model.body_inertia.copy()
        self._nominal_friction = model.geom_friction.copy()

    def _leg_overrides(self, scale: float) -> dict[str, float]:
        # A geometrically similar leg: the thigh and the leg travel scale with it (a shorter leg with the
        # nominal 0.25 m travel has no valid shank, and the rebuild would fail).
        hopper = self._nominal_config.hopper
        return {key: getattr(hopper, key) * scale for key in LEG_SCALED_LENGTHS}

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        if self._skip_next_seed:
            seed, self._skip_next_seed = None, False
        if seed is not None:
            self._rng = np.random.default_rng(seed)
            if self.randomizer is not None:
                self.randomizer.seed(seed)
        training, rng = self.training, self._rng
        overrides: dict[str, Any] = {}
        rebuild = False
        if self.robots.enabled:
            overrides.update(self._draw_robot(rng))
            rebuild = True
        if training.randomize_leg_length_fraction > 0:
            scale = 1.0 + training.randomize_leg_length_fraction * float(rng.uniform(-1, 1))
            overrides.update(self._leg_overrides(scale))
            rebuild = True
        world = self.world = self.randomizer.draw() if self.randomizer is not None else None
        if world is not None:
            overrides.update(world.env_overrides)
            if world.leg_length_scale != 1.0:
                overrides.update(self._leg_overrides(world.leg_length_scale))
            rebuild = rebuild or overrides != self._overrides
        if rebuild:
            self._rebuild(overrides)
        model = self.env.unwrapped.model
        mass_scale = 1.0 + training.randomize_mass_fraction * float(rng.uniform(-1, 1))
        friction_scale = 1.0 + training.randomize_friction_fraction * float(rng.uniform(-1, 1))
        if world is not None:
            mass_scale *= world.mass_scale
            friction_scale *= world.friction_scale
        model.body_mass[:] = self._nominal_mass * mass_scale
        model.body_inertia[:] = self._nominal_inertia * mass_scale
        # MuJoCo derives subtree masses and inverse weights from the masses once, at compile time: without this
        # the simulation mixes the new masses with the old derived constants, and the robot falls where the
        # physical one would not.
        mujoco.mj_setConst(model, self.env.unwrapped.data)
        model.geom_friction[:] = self._nominal_friction * friction_scale
        profile = MultistepProfile(tuple(random_multistep_speeds(rng, training)), training.hops_per_step)
        merged: dict[str, Any] = {"speed_profile": profile}
        if world is not None and world.ground_heights_m is not None:
            merged["ground_heights_m"] = list(world.ground_heights_m)
        merged.update(options or {})
        self._episode_hops = 0
        return self.env.reset(seed=seed, options=merged)

    def step(self, action: Any):
        observation, reward, terminated, truncated, info = self.env.step(action)
        self._episode_hops += 1
        if (terminated or truncated) and self.randomizer is not None:
            self.randomizer.episode_finished(self._episode_hops)
        return observation, reward, terminated, truncated, info

    @property
    def curriculum_scale(self) -> float | None:
        """The curriculum's present magnitude level (1.0 without a curriculum; None without randomisation)."""
        return None if self.randomizer is None else self.randomizer.scale


def _make_hopper(**overrides: Any) -> gym.Env:
    import slip_env  # noqa: F401  (registers SlipHopper-v0 in worker processes)

    return gym.make("SlipHopper-v0", **overrides)


class _BaseEnvMaker:
    """A picklable ``make_env(**overrides)`` for :class:`RandomTrainingEpisodes`: ``env_id`` with the
    learner's action mode (``normalize_actions`` for the from-scratch learner) and the training's reward."""

    def __init__(self, env_id: str, config: ResidualTrainingConfig) -> None:
        self.env_id = env_id
        self.normalize_actions = config.learner.action == "scratch"
        self.reward_speed_scale_m_per_s = config.training.reward_speed_scale_m_per_s
        self.energy_cost_weight = config.training.energy_cost_weight

    def __call__(self, **overrides: Any) -> gym.Env:
        import slip_env  # noqa: F401  (registers SlipHopper-v0 in worker processes)

        if self.normalize_actions:
            overrides["normalize_actions"] = True
        if self.reward_speed_scale_m_per_s is not None:
            overrides["reward_speed_scale_m_per_s"] = self.reward_speed_scale_m_per_s
        if self.energy_cost_weight is not None:
            overrides["energy_cost_weight"] = self.energy_cost_weight
        return gym.make(self.env_id, **overrides)


class FixedProfile(gym.Wrapper):
    """Resets always follow one named profile (the evaluation callback's held-out profile).

    With ``seed``, every reset uses that seed, so every evaluation of a run scores the same episode
    (why: evaluations along a run, and TMM's reference on the same profile, compare like with like).
    """

    def __init__(self, env: gym.Env, profile_name: str, seed: int | None = None) -> None:
        super().__init__(env)
        self.profile = make_profile(profile_name)
        self.seed = seed

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        seed = self.seed if self.seed is not None else seed
        return self.env.reset(seed=seed, options={"speed_profile": self.profile, **(options or {})})


def _learner_view(env: gym.Env, config: ResidualTrainingConfig) -> gym.Env:
    """``env`` (a base env) with the learner's observation and action, and the history and controller
    quantities of ``observation`` when on (:class:`agents.hop_history.HopHistoryObservation`)."""
    view = ScratchObservation(env) if config.learner.action == "scratch" else TMMResidualWrapper(env, config.residual)
    return HopHistoryObservation(view, config.observation) if config.observation.enabled else view


def make_training_env(config: ResidualTrainingConfig) -> gym.Env:
    """One training env: random episodes, the learner's action, errors reported by name
    (:mod:`agents.env_errors`); ``make_vec_env`` adds the Monitor and the seeds."""
    import slip_env  # noqa: F401  (registers SlipHopper-v0 in worker processes)

    maker = _BaseEnvMaker(config.learner.env_id, config)
    env = RandomTrainingEpisodes(maker, config.training, config.robots, config.randomization, config.curriculum)
    return ReportEnvErrors(_learner_view(env, config))


def make_eval_env(config: ResidualTrainingConfig, robot: tuple[float, float] | None = None) -> gym.Env:
    """The evaluation callback's env: the held-out ``training.eval_profile``, every episode from ``eval_seed``,
    on ``robot`` (``(leg_rest_length_m, mass_kg)``, built as the family builds its robots; None: the nominal one),
    with ``training.eval_env``'s keywords."""
    from stable_baselines3.common.monitor import Monitor

    import slip_env  # noqa: F401

    maker = _BaseEnvMaker("SlipHopper-v0", config)
    overrides = dict(config.training.eval_env)
    if robot is not None:
        from slip_env.config import load_hopper_config

        overrides.update(similar_robot_overrides(load_hopper_config(), robot[0], robot[1],
                                                 config.robots.scale_with_leg))
    env = FixedProfile(maker(**overrides), config.training.eval_profile, seed=config.training.eval_seed)
    return Monitor(_learner_view(env, config))


class _EnvFactory:
    """A picklable env constructor for SubprocVecEnv (``make_vec_env`` calls it once per worker)."""

    def __init__(self, config: ResidualTrainingConfig) -> None:
        self.config = config

    def __call__(self) -> gym.Env:
        return make_training_env(self.config)
