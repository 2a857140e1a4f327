"""``slip-bench train``: PPO (stable-baselines3) learns a residual on top of TMM.

Reads top to bottom: config -> vectorised training envs (one process per core) -> callbacks
(checkpoints with resume, evaluation keeping the best model, progress bar) -> ``learn`` -> save.

Output folder (default ``runs/ppo_residual``):
``checkpoints/ppo_residual_<steps>_steps.zip``, ``best/best_model.zip`` (by the evaluation callback),
``final_model.zip`` and ``final_model.yaml`` (the config it was trained with; the residual section is
what :func:`agents.residual_policy.load_residual_policy` reads), ``tensorboard/``, ``eval/``.
"""

from __future__ import annotations

import argparse
import time
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from agents.config import ResidualTrainingConfig, TrainingConfig, dump_training_config, load_training_config
from agents.residual import TMMResidualWrapper
from baselines.atomic_io import atomic_write_text
from baselines.config import ConfigError, default_config_path
from slip_env.profiles import MultistepProfile, make_profile

DEFAULT_CONFIG = default_config_path("ppo_residual.yaml")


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
    """On each reset: a random multistep target profile and, if configured, random physics.

    Mass and friction are written into the compiled MuJoCo model (``body_mass``, ``body_inertia``,
    ``geom_friction``) from their nominal values, so no randomisation accumulates across episodes.
    A random leg length changes the geometry, so the base env is rebuilt with it (``make_env``
    takes the env's keyword overrides). The policies keep planning for the nominal robot: the
    agent has to cope with the mismatch, as on a real machine.
    """

    def __init__(self, make_env: Callable[..., gym.Env], training: TrainingConfig) -> None:
        self._make_env = make_env
        super().__init__(make_env())
        self._nominal_leg_length_m = float(self.env.unwrapped.config.hopper.leg_rest_length_m)
        self.training = training
        self._rng = np.random.default_rng()
        self._capture_nominal()

    def _capture_nominal(self) -> None:
        model = self.env.unwrapped.model
        self._nominal_mass = model.body_mass.copy()
        self._nominal_inertia = model.body_inertia.copy()
        self._nominal_friction = model.geom_friction.copy()

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        training, rng = self.training, self._rng
        if training.randomize_leg_length_fraction > 0:
            scale = 1.0 + training.randomize_leg_length_fraction * float(rng.uniform(-1, 1))
            self.env.close()
            self.env = self._make_env(leg_rest_length_m=self._nominal_leg_length_m * scale)
            self._capture_nominal()
        model = self.env.unwrapped.model
        mass_scale = 1.0 + training.randomize_mass_fraction * float(rng.uniform(-1, 1))
        friction_scale = 1.0 + training.randomize_friction_fraction * float(rng.uniform(-1, 1))
        model.body_mass[:] = self._nominal_mass * mass_scale
        model.body_inertia[:] = self._nominal_inertia * mass_scale
        model.geom_friction[:] = self._nominal_friction * friction_scale
        profile = MultistepProfile(tuple(random_multistep_speeds(rng, training)), training.hops_per_step)
        merged = {"speed_profile": profile, **(options or {})}
        return self.env.reset(seed=seed, options=merged)


def _make_hopper(**overrides: Any) -> gym.Env:
    import slip_env  # noqa: F401  (registers SlipHopper-v0 in worker processes)

    return gym.make("SlipHopper-v0", **overrides)


class FixedProfile(gym.Wrapper):
    """Resets always follow one named profile (the evaluation callback's held-out profile)."""

    def __init__(self, env: gym.Env, profile_name: str) -> None:
        super().__init__(env)
        self.profile = make_profile(profile_name)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        return self.env.reset(seed=seed, options={"speed_profile": self.profile, **(options or {})})


def make_training_env(config: ResidualTrainingConfig, rank: int) -> gym.Env:
    from stable_baselines3.common.monitor import Monitor

    import slip_env  # noqa: F401  (registers SlipHopper-v0 in worker processes)

    env = RandomTrainingEpisodes(_make_hopper, config.training)
    env = TMMResidualWrapper(env, config.residual)
    env = Monitor(env)
    env.reset(seed=config.ppo.seed + rank)
    return env


def make_eval_env(config: ResidualTrainingConfig) -> gym.Env:
    from stable_baselines3.common.monitor import Monitor

    import slip_env  # noqa: F401

    env = FixedProfile(gym.make("SlipHopper-v0"), config.training.eval_profile)
    return Monitor(TMMResidualWrapper(env, config.residual))


class StopOnWallTime(BaseCallback):
    """Ends ``learn`` once ``seconds`` of wall time have passed since training started."""

    def __init__(self, seconds: float) -> None:
        super().__init__()
        self.seconds = seconds
        self.started = 0.0

    def _on_training_start(self) -> None:
        self.started = time.perf_counter()

    def _on_step(self) -> bool:
        return time.perf_counter() - self.started < self.seconds


class _EnvFactory:
    """A picklable env constructor for SubprocVecEnv."""

    def __init__(self, config: ResidualTrainingConfig, rank: int) -> None:
        self.config, self.rank = config, rank

    def __call__(self) -> gym.Env:
        return make_training_env(self.config, self.rank)


def train(
    config: ResidualTrainingConfig,
    out_dir: Path,
    *,
    resume: Path | None = None,
    progress: bool = True,
    verbose: int = 0,
) -> Path:
    """Train (or resume) and return the path of the final model zip."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback, EvalCallback
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    ppo = config.ppo
    out_dir.mkdir(parents=True, exist_ok=True)
    factories = [_EnvFactory(config, rank) for rank in range(ppo.n_envs)]
    vec_env = SubprocVecEnv(factories) if ppo.n_envs > 1 else DummyVecEnv(factories)
    eval_env = DummyVecEnv([lambda: make_eval_env(config)])
    eval_env.seed(config.training.eval_seed)
    callbacks = CallbackList([
        CheckpointCallback(
            save_freq=max(config.training.checkpoint_every_steps // ppo.n_envs, 1),
            save_path=str(out_dir / "checkpoints"),
            name_prefix="ppo_residual",
        ),
        EvalCallback(
            eval_env,
            best_model_save_path=str(out_dir / "best"),
            log_path=str(out_dir / "eval"),
            eval_freq=max(config.training.eval_every_steps // ppo.n_envs, 1),
            n_eval_episodes=config.training.eval_episodes,
            deterministic=True,
            verbose=verbose,
        ),
        StopOnWallTime(config.training.max_wall_time_s),
    ])
    try:
        if resume is not None:
            if not Path(resume).is_file():
                raise ConfigError(f"checkpoint to resume from not found: {resume}")
            model = PPO.load(resume, env=vec_env, device="cpu", tensorboard_log=str(out_dir / "tensorboard"))
            remaining = max(ppo.total_timesteps - model.num_timesteps, 0)
        else:
            model = PPO(
                "MlpPolicy",
                vec_env,
                n_steps=ppo.n_steps,
                batch_size=ppo.batch_size,
                n_epochs=ppo.n_epochs,
                learning_rate=ppo.learning_rate,
                gamma=ppo.gamma,
                gae_lambda=ppo.gae_lambda,
                clip_range=ppo.clip_range,
                ent_coef=ppo.ent_coef,
                vf_coef=ppo.vf_coef,
                max_grad_norm=ppo.max_grad_norm,
                policy_kwargs={"net_arch": list(ppo.net_arch), "log_std_init": ppo.log_std_init},
                tensorboard_log=str(out_dir / "tensorboard"),
                seed=ppo.seed,
                device="cpu",
                verbose=verbose,
            )
            remaining = ppo.total_timesteps
        started = time.perf_counter()
        with warnings.catch_warnings():
            # One in-process env is enough for a deterministic evaluation episode beside the
            # SubprocVecEnv training envs; SB3 warns about the differing VecEnv types only.
            warnings.filterwarnings("ignore", message="Training and eval env are not of the same type")
            model.learn(
                total_timesteps=remaining,
                callback=callbacks,
                progress_bar=progress,
                reset_num_timesteps=resume is None,
                tb_log_name="ppo_residual",
            )
        elapsed = time.perf_counter() - started
    finally:
        vec_env.close()
        eval_env.close()
    final = out_dir / "final_model.zip"
    model.save(final)
    atomic_write_text(final.with_suffix(".yaml"), dump_training_config(config))
    (out_dir / "training_time.txt").write_text(
        f"{elapsed:.1f} s of learning, {model.num_timesteps} timesteps in total\n"
    )
    return final


def configure_parser(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--config", type=Path, default=DEFAULT_CONFIG, help="training YAML (default: configs/ppo_residual.yaml)"
    )
    parser.add_argument("--out", type=Path, default=Path("runs/ppo_residual"), help="output folder")
    parser.add_argument("--resume", type=Path, default=None, metavar="CKPT", help="checkpoint zip to resume from")
    parser.add_argument("--total-timesteps", type=int, default=None, help="override ppo.total_timesteps")
    parser.add_argument("--no-progress", action="store_true")
    parser.add_argument("--verbose", type=int, default=0)


def run(args: argparse.Namespace) -> int:
    import dataclasses

    config = load_training_config(args.config)
    if args.total_timesteps is not None:
        config = dataclasses.replace(config, ppo=dataclasses.replace(config.ppo, total_timesteps=args.total_timesteps))
    started = time.perf_counter()
    final = train(config, args.out, resume=args.resume,
                  progress=not args.no_progress, verbose=args.verbose)
    print(f"saved {final} after {time.perf_counter() - started:.0f} s wall time")
    return 0
