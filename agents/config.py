"""The training configs (``configs/ppo_residual.yaml``, ``ppo_scratch.yaml``, ``sac_residual.yaml``): every
hyperparameter of a learner in one place.

A learner is an algorithm (``learner.algorithm``: PPO or SAC) on an action (``learner.action``: the
residual on top of TMM, or the hopper's normalised action from scratch). The ``ppo`` section holds the
run's length (``total_timesteps``, in hops: one env step is one hop), its seed and its env count for
every algorithm (their names are what the checkpoints and ``--resume`` record), and PPO's own
hyperparameters; the ``sac`` section SAC's.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from agents.hop_history import ObservationConfig
from agents.randomization import CurriculumConfig, RandomizationConfig
from agents.residual import ResidualConfig, without_retired_keys
from slip_common.config import (
    ConfigError,
    apply_overrides,
    from_mapping,
    load_yaml,
    require,
)
from slip_env.robot_family import SIMILAR_LEG_LENGTHS, scalable_lengths
from slip_model.params import Integer, Real, Text, parameters

#: PPOConfig fields that are not ``PPO(...)`` keywords: the run length and env count (``learn`` and
#: ``make_vec_env`` take them) and the policy network's shape (inside ``policy_kwargs``).
NOT_PPO_KEYWORDS = ("total_timesteps", "n_envs", "net_arch", "log_std_init")


def _algorithm_keywords(section: Any, excluded: tuple[str, ...]) -> dict[str, Any]:
    """``section``'s fields as keywords of its stable-baselines3 algorithm, but ``excluded``; the policy network's
    shape (``net_arch``, ``log_std_init``) goes into ``policy_kwargs``."""
    keywords = {f.name: getattr(section, f.name) for f in dataclasses.fields(section) if f.name not in excluded}
    keywords["policy_kwargs"] = {"net_arch": list(section.net_arch), "log_std_init": section.log_std_init}
    return keywords


@parameters
class PPOConfig:
    """stable-baselines3 PPO hyperparameters (names as in ``stable_baselines3.PPO``)."""

    total_timesteps: Integer = 100_000
    """The run's length in hops (one env step is one hop), summed over the envs; every learner's."""
    n_envs: Integer = 2
    """Training envs stepped side by side (one process each when more than one); every learner's."""
    n_steps: Integer = 256
    """Hops each env makes per rollout: a rollout is ``n_envs x n_steps`` hops."""
    batch_size: Integer = 128
    """Hops per minibatch of a gradient step, at most a rollout."""
    n_epochs: Integer = 10
    """Passes over each rollout."""
    learning_rate: Real = 3.0e-4
    """Adam's step size."""
    gamma: Real = 0.9
    """The discount per hop: 0.9 weighs about the next ten hops, the time a speed error takes to settle."""
    gae_lambda: Real = 0.9
    """Generalised advantage estimation's lambda."""
    clip_range: Real = 0.2
    """The clip of PPO's probability ratio."""
    ent_coef: Real = 0.0
    """The entropy bonus's weight in the loss."""
    vf_coef: Real = 0.5
    """The value loss's weight in the loss."""
    max_grad_norm: Real = 0.5
    """The gradient's norm is clipped to this."""
    log_std_init: Real = -1.0
    """The Gaussian policy's initial log standard deviation, in the action's normalised units (-1: 0.37)."""
    net_arch: tuple[Integer, ...] = (64, 64)
    """The hidden widths of the policy's and the value function's MLPs."""
    seed: Integer = 1000
    """The run's seed; ``slip-bench train --seeds N`` trains seeds ``seed`` to ``seed + N - 1``."""

    def ppo_keywords(self) -> dict[str, Any]:
        """Every field as a keyword of ``stable_baselines3.PPO``, except :data:`NOT_PPO_KEYWORDS`.

        Why the whole config and not a hand-copied list: a new field reaches PPO (or fails there by name)
        instead of being silently ignored.
        """
        return _algorithm_keywords(self, NOT_PPO_KEYWORDS)

    def __post_init__(self) -> None:
        require(self.total_timesteps >= 1, "total_timesteps must be >= 1")
        require(self.n_envs >= 1, "n_envs must be >= 1")
        require(self.n_steps >= 2, "n_steps must be >= 2")
        require(1 <= self.batch_size <= self.n_steps * self.n_envs, "batch_size must be in [1, n_steps * n_envs]")
        require(self.n_epochs >= 1, "n_epochs must be >= 1")
        require(self.learning_rate > 0, "learning_rate must be > 0")
        require(0 < self.gamma <= 1, "gamma must be in (0, 1]")
        require(0 < self.gae_lambda <= 1, "gae_lambda must be in (0, 1]")
        require(self.clip_range > 0, "clip_range must be > 0")
        require(all(w >= 1 for w in self.net_arch), "net_arch widths must be >= 1")


@parameters
class TrainingConfig:
    """What the training episodes look like and how often to checkpoint and evaluate.

    Each training episode follows a random multistep profile: a start speed drawn uniformly from
    ``target_speed_range_m_per_s``, then a step of +-``speed_step_m_per_s`` (staying in range) every
    ``hops_per_step`` hops, for ``hops_per_episode`` hops. The ``randomize_*`` fractions draw the body
    mass, the foot friction and the leg rest length per episode uniformly within +-fraction of
    nominal (0 = off). The mass one scales MuJoCo's masses without telling TMM or the agent: a hidden
    model error, not a family of robots (that is the ``robots`` section, :class:`RobotFamilyConfig`).
    The evaluation callback selects the best model on ``eval_profile`` (not the paper's profile,
    which is the held-out test). Training stops at ``total_timesteps`` or after
    ``max_wall_time_s`` of learning, whichever comes first.

    ``reward_speed_scale_m_per_s``: the width of the speed reward (``SlipHopperEnv``'s key of that name)
    in the training and validation envs; None keeps the env's own (0.5 m/s in ``configs/hopper.yaml``).
    Why a training key: a 0.5 m/s Gaussian barely tells a 0.02 from a 0.08 m/s error, which is where
    slow robots settle; evaluations score the speed RMSE, not the reward, so they are unchanged by it.
    ``energy_cost_weight``: the env's key of that name (its ``reward_energy`` term) in the training and
    validation envs; None keeps the env's own (0: off), so a residual can be trained to trade tracking
    for actuator work.
    ``eval_env``: ``SlipHopperEnv`` keywords of the validation env only (default none: the nominal robot on
    flat ground), e.g. disturbances, so that a learner trained under randomisation is selected on a
    disturbed validation episode (the same seed every evaluation, hence the same disturbances); checked
    against the env's keys when the config is built.
    """

    target_speed_range_m_per_s: tuple[Real, Real] = (1.0, 15.0)
    speed_step_m_per_s: Real = 1.0
    hops_per_step: Integer = 15
    hops_per_episode: Integer = 90
    randomize_mass_fraction: Real = 0.0
    randomize_friction_fraction: Real = 0.0
    randomize_leg_length_fraction: Real = 0.0
    checkpoint_every_steps: Integer = 4_000
    eval_every_steps: Integer = 4_000
    eval_episodes: Integer = 1
    eval_profile: Text = "validation"
    eval_seed: Integer = 10_000
    max_wall_time_s: Real = 540.0
    reward_speed_scale_m_per_s: Real | None = None
    energy_cost_weight: Real | None = None
    eval_env: dict[Text, Any] = dataclasses.field(default_factory=dict)

    def __post_init__(self) -> None:
        low, high = self.target_speed_range_m_per_s
        require(0 < low <= high, "target_speed_range_m_per_s must be [low, high] with 0 < low <= high")
        require(self.speed_step_m_per_s >= 0, "speed_step_m_per_s must be >= 0")
        require(self.hops_per_step >= 1, "hops_per_step must be >= 1")
        require(self.hops_per_episode >= 1, "hops_per_episode must be >= 1")
        require(0 <= self.randomize_mass_fraction < 1, "randomize_mass_fraction must be in [0, 1)")
        require(0 <= self.randomize_friction_fraction < 1, "randomize_friction_fraction must be in [0, 1)")
        require(0 <= self.randomize_leg_length_fraction < 0.5, "randomize_leg_length_fraction must be in [0, 0.5)")
        require(self.checkpoint_every_steps >= 1, "checkpoint_every_steps must be >= 1")
        require(self.eval_every_steps >= 1, "eval_every_steps must be >= 1")
        require(self.eval_episodes >= 1, "eval_episodes must be >= 1")
        require(self.max_wall_time_s > 0, "max_wall_time_s must be > 0")
        require(self.reward_speed_scale_m_per_s is None or self.reward_speed_scale_m_per_s > 0,
                "reward_speed_scale_m_per_s must be > 0 or null (the env's own)")
        require(self.energy_cost_weight is None or self.energy_cost_weight >= 0,
                "energy_cost_weight must be >= 0 or null (the env's own)")
        if self.eval_env:
            from slip_env.config import load_hopper_config

            try:
                load_hopper_config(None, dict(self.eval_env))
            except ValueError as exc:
                raise ConfigError(f"training.eval_env: {exc}") from None


@parameters
class RobotFamilyConfig:
    """Section ``robots``: the family of robots a generalist residual trains on, and the ones it is chosen on.

    Each training episode draws a leg rest length (m) and a body mass (kg) uniformly from their ranges
    (an empty range keeps the nominal value) and rebuilds the hopper as that robot, every length in
    ``scale_with_leg`` scaled with the leg (:func:`slip_env.robot_family.similar_robot_overrides`, as the
    sweep builds its robots). TMM plans for the robot simulated, mass included. ``validation_robots``
    (``[leg m, mass kg]`` pairs): the validation profile is run once on each for model selection, so
    choose them off the sweep's grid; empty, the nominal robot. With both ranges empty the family is off
    and the episodes are the nominal robot's, as before.
    """

    leg_rest_length_range_m: tuple[Real, ...] = ()
    mass_range_kg: tuple[Real, ...] = ()
    scale_with_leg: tuple[Text, ...] = SIMILAR_LEG_LENGTHS
    validation_robots: tuple[tuple[Real, Real], ...] = ()

    def __post_init__(self) -> None:
        for name in ("leg_rest_length_range_m", "mass_range_kg"):
            bounds = getattr(self, name)
            require(bounds == () or (len(bounds) == 2 and 0 < bounds[0] <= bounds[1]),
                    f"{name} must be [] (the nominal value) or [low, high] with 0 < low <= high, got {list(bounds)}")
        lengths = scalable_lengths()
        bad = [k for k in self.scale_with_leg if k not in lengths]
        require(not bad, f"scale_with_leg: {bad} are not scalable lengths; allowed: {', '.join(lengths)}")
        bad_robots = [list(r) for r in self.validation_robots if not (r[0] > 0 and r[1] > 0)]
        require(not bad_robots, f"validation_robots must be [leg_rest_length_m, mass_kg] pairs > 0, got {bad_robots}")

    @property
    def enabled(self) -> bool:
        """Whether training episodes draw their robot from the family."""
        return bool(self.leg_rest_length_range_m or self.mass_range_kg)


#: The algorithms a learner may use, and the actions it may learn.
ALGORITHMS = ("ppo", "sac")
ACTIONS = ("residual", "scratch")


@parameters
class LearnerConfig:
    """Which algorithm learns which action.

    ``algorithm``: ``ppo`` (stable-baselines3 PPO, the ``ppo`` section) or ``sac`` (SAC, the ``sac``
    section). ``action``: ``residual`` (``SlipHopperResidual-v0``'s observation and residual action on
    top of TMM) or ``scratch`` (``SlipHopper-v0`` with ``normalize_actions=True``, no TMM; its
    observation: :mod:`agents.scratch`). ``env_id``: the base env the training envs are made with
    (a ``gym.make`` id; ``"module:Id"`` imports ``module`` first, also in the vectorised env's workers).
    """

    algorithm: Text = "ppo"
    action: Text = "residual"
    env_id: Text = "SlipHopper-v0"

    def __post_init__(self) -> None:
        require(self.algorithm in ALGORITHMS, f"algorithm must be one of {', '.join(ALGORITHMS)}")
        require(self.action in ACTIONS, f"action must be one of {', '.join(ACTIONS)}")
        require(bool(self.env_id.strip()), "env_id must name a registered env")

    @property
    def name(self) -> str:
        """``ppo-residual``, ``ppo-scratch``, ``sac-residual``, ...: the policy name its models evaluate under."""
        return f"{self.algorithm}-{self.action}"


#: SACConfig fields that are not ``SAC(...)`` keywords (inside ``policy_kwargs``).
NOT_SAC_KEYWORDS = ("net_arch", "log_std_init")


@parameters
class SACConfig:
    """stable-baselines3 SAC hyperparameters (names as in ``stable_baselines3.SAC``); the run's length,
    seed and env count are the ``ppo`` section's."""

    learning_rate: Real = 3.0e-4
    """Adam's step size, of the actor, the critics and the entropy coefficient."""
    buffer_size: Integer = 100_000
    """The replay buffer's capacity in hops."""
    learning_starts: Integer = 500
    """Hops collected before the first gradient step."""
    batch_size: Integer = 256
    """Hops per minibatch drawn from the buffer."""
    tau: Real = 0.005
    """The target critics' Polyak step."""
    gamma: Real = 0.9
    """The discount per hop (as the ``ppo`` section's)."""
    train_freq: Integer = 1
    """Hops between updates."""
    gradient_steps: Integer = 1
    """Gradient steps per update."""
    log_std_init: Real = -1.0
    """The actor's initial log standard deviation, in the action's normalised units."""
    net_arch: tuple[Integer, ...] = (64, 64)
    """The hidden widths of the actor's and the critics' MLPs."""

    def sac_keywords(self) -> dict[str, Any]:
        """Every field as a keyword of ``stable_baselines3.SAC``, except :data:`NOT_SAC_KEYWORDS`."""
        return _algorithm_keywords(self, NOT_SAC_KEYWORDS)

    def __post_init__(self) -> None:
        require(self.learning_rate > 0, "learning_rate must be > 0")
        require(self.buffer_size >= 1, "buffer_size must be >= 1")
        require(self.learning_starts >= 0, "learning_starts must be >= 0")
        require(self.batch_size >= 1, "batch_size must be >= 1")
        require(0 < self.tau <= 1, "tau must be in (0, 1]")
        require(0 < self.gamma <= 1, "gamma must be in (0, 1]")
        require(self.train_freq >= 1, "train_freq must be >= 1")
        require(self.gradient_steps >= 1, "gradient_steps must be >= 1")
        require(all(w >= 1 for w in self.net_arch), "net_arch widths must be >= 1")


@parameters
class ResidualTrainingConfig:
    """The whole of a training config (``configs/ppo_residual.yaml`` and the other learners').

    ``randomization``, ``curriculum`` (:mod:`agents.randomization`) and ``observation``
    (:mod:`agents.hop_history`) are the robust track's sections, all off by default.
    """

    residual: ResidualConfig = dataclasses.field(default_factory=ResidualConfig)
    ppo: PPOConfig = dataclasses.field(default_factory=PPOConfig)
    training: TrainingConfig = dataclasses.field(default_factory=TrainingConfig)
    learner: LearnerConfig = dataclasses.field(default_factory=LearnerConfig)
    sac: SACConfig = dataclasses.field(default_factory=SACConfig)
    robots: RobotFamilyConfig = dataclasses.field(default_factory=RobotFamilyConfig)
    randomization: RandomizationConfig = dataclasses.field(default_factory=RandomizationConfig)
    curriculum: CurriculumConfig = dataclasses.field(default_factory=CurriculumConfig)
    observation: ObservationConfig = dataclasses.field(default_factory=ObservationConfig)

    def __post_init__(self) -> None:
        randomization, training = self.randomization, self.training
        for key, fraction in (("mass_scale", "randomize_mass_fraction"),
                              ("friction_scale", "randomize_friction_fraction"),
                              ("leg_length_scale", "randomize_leg_length_fraction")):
            require(not (getattr(randomization, key) and getattr(training, fraction) > 0),
                    f"randomization.{key} and training.{fraction} both draw the same factor: set one of them")
        require(not (randomization.leg_length_scale and self.robots.leg_rest_length_range_m),
                "randomization.leg_length_scale and robots.leg_rest_length_range_m both draw the leg: set one of them")
        require(not (self.curriculum.enabled and not randomization.enabled),
                "curriculum.enabled needs a randomization key on (it scales the randomisation's magnitudes)")
        require(not (self.robots.leg_rest_length_range_m and self.training.randomize_leg_length_fraction > 0),
                "robots.leg_rest_length_range_m and training.randomize_leg_length_fraction both draw the leg: "
                "set one of them")
        require(not (self.robots.enabled and self.learner.action == "scratch"),
                "robots: a robot family is for the residual learner (its observation carries the robot)")


def load_training_config(
    path: str | Path | None = None, overrides: Mapping[str, Any] | None = None
) -> ResidualTrainingConfig:
    """The Python defaults, then ``path``'s sections, then ``section.key`` ``overrides`` (``ppo.learning_rate``).

    Raises:
        ConfigError: an empty file, an unknown section or key, or a bad value, naming the file and key.
    """
    config = ResidualTrainingConfig()
    if path is not None:
        data = load_yaml(path)
        if not data:
            raise ConfigError(f"{path}: empty training config")
        config = from_mapping(ResidualTrainingConfig, _retired_keys_dropped(data, str(path)), str(path))
    return apply_overrides(config, overrides)


def _retired_keys_dropped(data: Any, where: str) -> Any:
    """``data`` with its ``residual`` section's retired keys dropped (:func:`agents.residual.without_retired_keys`)."""
    if isinstance(data, Mapping) and "residual" in data:
        return {**data, "residual": without_retired_keys(data["residual"], where)}
    return data


#: The name of the project config inside a model zip saved by ``slip-bench train`` (beside SB3's own files).
CONFIG_IN_ZIP = "slip_hopper_config.yaml"


def zip_config(model_path: str | Path) -> ResidualTrainingConfig | None:
    """The training config saved inside a model zip (None for a zip without one, e.g. an older model)."""
    import zipfile

    import yaml

    with zipfile.ZipFile(model_path) as archive:
        if CONFIG_IN_ZIP not in archive.namelist():
            return None
        text = archive.read(CONFIG_IN_ZIP).decode()
    where = f"{model_path}: {CONFIG_IN_ZIP}"
    return from_mapping(ResidualTrainingConfig, _retired_keys_dropped(yaml.safe_load(text), where), where)


def dump_training_config(config: ResidualTrainingConfig) -> str:
    """The config as YAML that :func:`load_training_config` reads back to an equal config."""
    import yaml

    def plain(value):
        if isinstance(value, dict):
            return {k: plain(v) for k, v in value.items()}
        if isinstance(value, tuple | list):
            return [plain(v) for v in value]
        return value

    return yaml.safe_dump(plain(dataclasses.asdict(config)), sort_keys=False)
