"""``slip-bench train``: PPO (stable-baselines3) learns a residual on top of TMM.

Reads top to bottom: config -> vectorised training envs (one process per core) -> callbacks
(checkpoints with resume, evaluation keeping the best model, progress bar) -> ``learn`` -> save.

Output folder (default ``runs/ppo_residual``):
``checkpoints/ppo_residual_<steps>_steps.zip`` each with its ``.json`` run state, ``best/best_model.zip``
and ``best/best_score.json`` (by the evaluation callback), ``final_model.zip`` and ``final_model.yaml``
(the config it was trained with; the residual section is what
:func:`agents.residual_policy.load_residual_policy` reads), ``tensorboard/``, ``eval/history.json``,
``training_curve.png`` (the rollout and evaluation returns read from the TensorBoard logs).
Every model, checkpoint and state file is written to a temporary file and renamed into place.

``--resume CKPT`` continues the same run: the config recorded with the checkpoint (only
``ppo.total_timesteps`` and ``training.max_wall_time_s`` may change), the optimizer state (in the zip),
the evaluation history, the best score and best model, and the random state of every training env,
of torch and of NumPy. What is not restored: the episode and rollout in progress at the checkpoint
(the envs start fresh episodes from their saved random state, so no episode of the first run is
replayed) and the callbacks' step counters (the next evaluation is ``eval_every_steps`` after resuming).
"""

from __future__ import annotations

import argparse
import base64
import dataclasses
import json
import shutil
import time
import warnings
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback, EvalCallback

from agents.config import (
    CONFIG_IN_ZIP,
    ResidualTrainingConfig,
    TrainingConfig,
    dump_training_config,
    load_training_config,
)
from agents.residual import TMMResidualWrapper
from agents.training_curve import plot_training_curve
from slip_common.atomic_io import OutputError, atomic_file, atomic_write_text, claim_output_dir
from slip_common.config import ConfigError, add_override_argument, default_config_path, from_mapping, parse_overrides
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
    A random leg length changes the geometry (thigh and leg travel scale with it), so the base env
    is rebuilt with it (``make_env`` takes the env's keyword overrides). The policies keep planning
    for the nominal robot: the agent has to cope with the mismatch, as on a real machine.
    """

    def __init__(self, make_env: Callable[..., gym.Env], training: TrainingConfig) -> None:
        self._make_env = make_env
        super().__init__(make_env())
        hopper = self.env.unwrapped.config.hopper
        self._nominal_leg_length_m = float(hopper.leg_rest_length_m)
        self._nominal_thigh_length_m = float(hopper.thigh_length_m)
        self._nominal_leg_compression_max_m = float(hopper.leg_compression_max_m)
        self.training = training
        self._rng = np.random.default_rng()
        self._skip_next_seed = False
        self._capture_nominal()

    def rng_state(self) -> dict[str, Any]:
        """The random state of the episode draws and of the base env (JSON-serialisable), for checkpoints."""
        return {"episodes": self._rng.bit_generator.state, "env": self.env.unwrapped.np_random.bit_generator.state}

    def set_rng_state(self, state: dict[str, Any]) -> None:
        """Restore :meth:`rng_state`; the next ``reset``'s seed is then ignored.

        Why: SB3 re-seeds the envs when it loads a model, which would replay the first run's episodes.
        """
        self._rng = np.random.default_rng()
        self._rng.bit_generator.state = state["episodes"]
        np_random = np.random.default_rng()
        np_random.bit_generator.state = state["env"]
        self.env.unwrapped.np_random = np_random
        self._skip_next_seed = True

    def _capture_nominal(self) -> None:
        model = self.env.unwrapped.model
        self._nominal_mass = model.body_mass.copy()
        self._nominal_inertia = model.body_inertia.copy()
        self._nominal_friction = model.geom_friction.copy()

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        if self._skip_next_seed:
            seed, self._skip_next_seed = None, False
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        training, rng = self.training, self._rng
        if training.randomize_leg_length_fraction > 0:
            scale = 1.0 + training.randomize_leg_length_fraction * float(rng.uniform(-1, 1))
            np_random = self.env.unwrapped.np_random  # the rebuilt env continues this stream, not a fresh one
            self.env.close()
            # A geometrically similar leg: the thigh and the leg travel scale with it (a shorter leg
            # with the nominal 0.25 m travel has no valid shank, and the rebuild would fail).
            self.env = self._make_env(
                leg_rest_length_m=self._nominal_leg_length_m * scale,
                thigh_length_m=self._nominal_thigh_length_m * scale,
                leg_compression_max_m=self._nominal_leg_compression_max_m * scale,
            )
            self.env.unwrapped.np_random = np_random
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


def make_training_env(config: ResidualTrainingConfig) -> gym.Env:
    """One training env: random episodes, the residual action; ``make_vec_env`` adds the Monitor and the seeds."""
    import slip_env  # noqa: F401  (registers SlipHopper-v0 in worker processes)

    env = RandomTrainingEpisodes(_make_hopper, config.training)
    return TMMResidualWrapper(env, config.residual)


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
    """A picklable env constructor for SubprocVecEnv (``make_vec_env`` calls it once per worker)."""

    def __init__(self, config: ResidualTrainingConfig) -> None:
        self.config = config

    def __call__(self) -> gym.Env:
        return make_training_env(self.config)


def _save_model_atomically(model: Any, path: Path, config: ResidualTrainingConfig | None = None) -> None:
    """Save ``model`` to ``path`` atomically, with ``config`` inside the zip (:data:`CONFIG_IN_ZIP`)."""
    with atomic_file(path) as partial:
        model.save(partial)
        if config is not None:
            with zipfile.ZipFile(partial, "a") as archive:
                archive.writestr(CONFIG_IN_ZIP, dump_training_config(config))


def _numpy_state() -> list[Any]:
    name, keys, position, has_gauss, gauss = np.random.get_state()
    return [name, keys.tolist(), int(position), int(has_gauss), float(gauss)]


def _rng_blob(state: Any) -> str:
    return base64.b64encode(np.asarray(state).tobytes()).decode()


class ResumableEvalCallback(EvalCallback):
    """SB3's EvalCallback that keeps the best model atomically and carries its history across resumes.

    The best model goes to ``best/best_model.zip`` (temp file + rename) with its score in
    ``best/best_score.json``; after every evaluation the whole history goes to ``eval/history.json``.
    ``history`` (from a checkpoint) pre-fills the evaluations and the best score, so a resumed run only
    replaces the best model with a better one.
    """

    def __init__(self, eval_env: Any, run_dir: Path, history: dict[str, Any] | None = None,
                 config: ResidualTrainingConfig | None = None, **kwargs: Any) -> None:
        super().__init__(eval_env, best_model_save_path=None, log_path=str(run_dir / "eval"),
                         callback_on_new_best=_SaveBest(run_dir / "best", config),
                         callback_after_eval=_SaveHistory(run_dir / "eval" / "history.json"), **kwargs)
        if history:
            self.evaluations_timesteps = list(history["timesteps"])
            self.evaluations_results = [list(r) for r in history["results"]]
            self.evaluations_length = [list(r) for r in history["ep_lengths"]]
            self.best_mean_reward = float(history["best_mean_reward"])

    def history(self) -> dict[str, Any]:
        """What a checkpoint records of the evaluations so far (JSON-serialisable)."""
        return {
            "timesteps": [int(t) for t in self.evaluations_timesteps],
            "results": [[float(r) for r in rs] for rs in self.evaluations_results],
            "ep_lengths": [[int(n) for n in ns] for ns in self.evaluations_length],
            "best_mean_reward": float(self.best_mean_reward),
        }


class _SaveBest(BaseCallback):
    def __init__(self, folder: Path, config: ResidualTrainingConfig | None = None) -> None:
        super().__init__()
        self.folder, self.config = folder, config

    def _on_step(self) -> bool:
        _save_model_atomically(self.model, self.folder / "best_model.zip", self.config)
        score = {"best_mean_reward": float(self.parent.best_mean_reward), "num_timesteps": self.num_timesteps}
        atomic_write_text(self.folder / "best_score.json", json.dumps(score) + "\n")
        return True


class _SaveHistory(BaseCallback):
    def __init__(self, path: Path) -> None:
        super().__init__()
        self.path = path

    def _on_step(self) -> bool:
        atomic_write_text(self.path, json.dumps(self.parent.history()) + "\n")
        return True


class ResumableCheckpointCallback(CheckpointCallback):
    """SB3's CheckpointCallback, written atomically, with the run state beside each zip.

    ``ppo_residual_<steps>_steps.json`` holds the config, the evaluation history and best score, and
    the random state of the training envs, torch and NumPy; it is written before the zip, so a zip
    always has its state.
    """

    def __init__(self, config: ResidualTrainingConfig, evaluation: ResumableEvalCallback, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.config, self.evaluation = config, evaluation

    def _on_step(self) -> bool:
        if self.n_calls % self.save_freq == 0:
            path = Path(self._checkpoint_path(extension="zip"))
            atomic_write_text(path.with_suffix(".json"), json.dumps(self.run_state()) + "\n")
            _save_model_atomically(self.model, path, self.config)
        return True

    def run_state(self) -> dict[str, Any]:
        import torch

        return {
            "config": dump_training_config(self.config),
            "num_timesteps": int(self.num_timesteps),
            "evaluation": self.evaluation.history(),
            "env_rng": self.training_env.env_method("rng_state"),
            "torch_rng": _rng_blob(torch.get_rng_state().numpy()),
            "numpy_rng": _numpy_state(),
        }


#: What may differ between the config a checkpoint recorded and the one a resume passes.
RESUMABLE_CHANGES = ("ppo.total_timesteps", "training.max_wall_time_s")


def checkpoint_state(checkpoint: Path) -> dict[str, Any] | None:
    """The run state saved beside ``checkpoint`` (None for a checkpoint without one)."""
    path = Path(checkpoint).with_suffix(".json")
    if not path.is_file():
        return None
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise ConfigError(f"checkpoint state {path} is not valid JSON: {exc}") from exc


def checkpoint_config(checkpoint: Path) -> ResidualTrainingConfig | None:
    """The config a checkpoint was trained with (None if it recorded none)."""
    import yaml

    state = checkpoint_state(checkpoint)
    if state is None:
        return None
    return from_mapping(ResidualTrainingConfig, yaml.safe_load(state["config"]), f"{checkpoint} (recorded config)")


def _flat(config: Any, prefix: str = "") -> dict[str, Any]:
    values = {}
    for field in dataclasses.fields(config):
        value = getattr(config, field.name)
        if dataclasses.is_dataclass(value):
            values.update(_flat(value, f"{prefix}{field.name}."))
        else:
            values[f"{prefix}{field.name}"] = value
    return values


def resumed_config(given: ResidualTrainingConfig, recorded: ResidualTrainingConfig) -> ResidualTrainingConfig:
    """The recorded config with the :data:`RESUMABLE_CHANGES` of ``given``; any other change is a ConfigError."""
    old, new = _flat(recorded), _flat(given)
    changed = sorted(k for k in old if old[k] != new[k] and k not in RESUMABLE_CHANGES)
    if changed:
        raise ConfigError(
            f"--resume continues the checkpoint's run, but the config changes {', '.join(changed)}; "
            f"only {', '.join(RESUMABLE_CHANGES)} may change (start a new run for the rest)"
        )
    return dataclasses.replace(
        recorded,
        ppo=dataclasses.replace(recorded.ppo, total_timesteps=given.ppo.total_timesteps),
        training=dataclasses.replace(recorded.training, max_wall_time_s=given.training.max_wall_time_s),
    )


def _prepare_out_dir(out_dir: Path, resume: Path | None, force: bool) -> Path:
    """A training folder is the tool's: new, empty, the resumed run's own, or (``force``) another run's."""
    if resume is not None and Path(resume).resolve().parent.parent == Path(out_dir).resolve():
        force = True  # resuming in place continues that run's own folder
    try:
        return claim_output_dir(out_dir, force=force, kind="training")
    except OutputError as exc:
        raise OutputError(f"{exc} (training output folder)") from exc


def _copy_best(source_run: Path, out_dir: Path) -> None:
    """Resuming into another folder: carry the run's best model over, so a worse one cannot replace it."""
    for name in ("best_model.zip", "best_score.json"):
        source, target = source_run / "best" / name, out_dir / "best" / name
        if source.is_file() and source.resolve() != target.resolve():
            with atomic_file(target) as partial:
                shutil.copyfile(source, partial)


def train(
    config: ResidualTrainingConfig,
    out_dir: Path,
    *,
    resume: Path | None = None,
    progress: bool = True,
    verbose: int = 0,
    force: bool = False,
) -> Path:
    """Train (or resume) and return the path of the final model zip.

    Args:
        config: the training config; on ``resume``, it must equal the checkpoint's recorded one except
            for :data:`RESUMABLE_CHANGES` (else ConfigError), and the recorded one is what runs.
        out_dir: the run folder: new, empty, the resumed checkpoint's own run folder, or with ``force``
            a previous training run's folder (anything else: OutputError, nothing touched).
        resume: a checkpoint zip of a previous run to continue (see the module doc).
        progress: show SB3's progress bar. verbose: SB3 verbosity.
        force: allow writing into another previous training run's folder.
    """
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import CallbackList
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    # One thread for a 64x64 MLP: the env workers own the cores, and a second torch thread only
    # competes with them (the update of a few hundred samples gains nothing from it).
    torch.set_num_threads(1)
    state = None
    if resume is not None:
        resume = Path(resume)
        if not resume.is_file():
            raise ConfigError(f"checkpoint to resume from not found: {resume}")
        if not zipfile.is_zipfile(resume):
            raise ConfigError(f"--resume {resume} is not a checkpoint zip")
        state = checkpoint_state(resume)
        recorded = checkpoint_config(resume)
        if recorded is None:
            warnings.warn(f"{resume} has no recorded run state; resuming with the given config and fresh envs",
                          stacklevel=2)
        else:
            config = resumed_config(config, recorded)
    out_dir = _prepare_out_dir(out_dir, resume, force)
    if resume is not None:
        _copy_best(resume.resolve().parent.parent, out_dir)
    ppo = config.ppo
    vec_env = make_vec_env(
        _EnvFactory(config), n_envs=ppo.n_envs, seed=ppo.seed,
        vec_env_cls=SubprocVecEnv if ppo.n_envs > 1 else DummyVecEnv,
    )
    eval_env = DummyVecEnv([lambda: make_eval_env(config)])
    eval_env.seed(config.training.eval_seed)
    evaluation = ResumableEvalCallback(
        eval_env,
        out_dir,
        history=state["evaluation"] if state else None,
        config=config,
        eval_freq=max(config.training.eval_every_steps // ppo.n_envs, 1),
        n_eval_episodes=config.training.eval_episodes,
        deterministic=True,
        verbose=verbose,
    )
    # Evaluation first, so that a checkpoint taken at the same step records that evaluation.
    callbacks = CallbackList([
        evaluation,
        ResumableCheckpointCallback(
            config,
            evaluation,
            save_freq=max(config.training.checkpoint_every_steps // ppo.n_envs, 1),
            save_path=str(out_dir / "checkpoints"),
            name_prefix="ppo_residual",
        ),
        StopOnWallTime(config.training.max_wall_time_s),
    ])
    try:
        if resume is not None:
            model = PPO.load(resume, env=vec_env, device="cpu", tensorboard_log=str(out_dir / "tensorboard"))
            remaining = max(ppo.total_timesteps - model.num_timesteps, 0)
            if state is not None:
                # After PPO.load, which re-seeds torch, NumPy and the envs from ppo.seed.
                for rank, env_state in enumerate(state["env_rng"]):
                    vec_env.env_method("set_rng_state", env_state, indices=[rank])
                torch.set_rng_state(torch.from_numpy(
                    np.frombuffer(base64.b64decode(state["torch_rng"]), dtype=np.uint8).copy()))
                name, keys, position, has_gauss, gauss = state["numpy_rng"]
                np.random.set_state((name, np.array(keys, dtype=np.uint32), position, has_gauss, gauss))
        else:
            model = PPO(
                "MlpPolicy", vec_env, **ppo.ppo_keywords(),
                tensorboard_log=str(out_dir / "tensorboard"), device="cpu", verbose=verbose,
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
    atomic_write_text(final.with_suffix(".yaml"), dump_training_config(config))
    _save_model_atomically(model, final, config)
    atomic_write_text(out_dir / "training_time.txt",
                      f"{elapsed:.1f} s of learning, {model.num_timesteps} timesteps in total\n")
    with atomic_file(out_dir / "training_curve.png") as partial:
        plot_training_curve(out_dir / "tensorboard", partial)
    return final


def configure_parser(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--config", type=Path, default=None,
        help="training YAML (default: configs/ppo_residual.yaml; with --resume, the checkpoint's recorded config)",
    )
    parser.add_argument("--out", type=Path, default=Path("runs/ppo_residual"), help="output folder")
    parser.add_argument("--resume", type=Path, default=None, metavar="CKPT", help="checkpoint zip to resume from")
    parser.add_argument("--total-timesteps", type=int, default=None, help="override ppo.total_timesteps")
    parser.add_argument("--no-progress", action="store_true")
    parser.add_argument("--verbose", type=int, default=0)
    parser.add_argument("--force", action="store_true", help="write into a previous training run's --out folder")
    add_override_argument(parser, ("residual", "ppo", "training"))


def run(args: argparse.Namespace) -> int:
    if args.verbose < 0:
        raise ConfigError(f"--verbose must be >= 0, got {args.verbose}")
    recorded = None
    if args.resume is not None and args.config is None and args.resume.is_file() and zipfile.is_zipfile(args.resume):
        recorded = checkpoint_config(args.resume)
    overrides = parse_overrides(args.overrides)
    if recorded is not None and overrides:
        recorded = load_training_config(None, {**_flat(recorded), **overrides})
    config = recorded or load_training_config(args.config if args.config is not None else DEFAULT_CONFIG, overrides)
    if args.total_timesteps is not None:
        config = dataclasses.replace(config, ppo=dataclasses.replace(config.ppo, total_timesteps=args.total_timesteps))
    started = time.perf_counter()
    final = train(config, args.out, resume=args.resume,
                  progress=not args.no_progress, verbose=args.verbose, force=args.force)
    print(f"saved {final} after {time.perf_counter() - started:.0f} s wall time")
    return 0
