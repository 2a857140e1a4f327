"""``slip-bench train``: a learner (stable-baselines3 PPO or SAC) learns a residual on top of TMM, or the
hopper's action from scratch (``learner`` section, :class:`agents.config.LearnerConfig`).

This module is one run; the command line is :mod:`agents.train_cli`, and with ``--seeds N`` it trains N
seeds of the config, one folder each, on a local or Ray backend (:mod:`agents.multi_seed`).

Reads top to bottom: config -> vectorised training envs (SB3's ``make_vec_env``, one process per core,
:mod:`agents.training_envs`) -> callbacks (checkpoints with resume, evaluation keeping the best model,
wall-time cap: :mod:`agents.callbacks`) -> ``learn`` -> save. PPO gets the ``ppo`` section as a whole
(:meth:`agents.config.PPOConfig.ppo_keywords`); every saved zip also holds the training config
(:data:`agents.config.CONFIG_IN_ZIP`).

Output folder (default ``runs/ppo_residual``):
``checkpoints/<learner>_<steps>_steps.zip`` (``<learner>``: ``ppo_residual``, ``ppo_scratch``,
``sac_residual``) each with its ``.json`` run state (every
``checkpoint_every_steps`` and where training stopped), ``best/best_model.zip`` and
``best/best_score.json`` (by the evaluation callback, which also evaluates the model training ends
with), ``final_model.zip`` and ``final_model.yaml`` (the config it was trained with; the residual section is what
:func:`agents.residual_policy.load_residual_policy` reads), ``tensorboard/``, ``eval/history.json``,
``training_curve.png`` (the rollout and evaluation returns read from the TensorBoard logs).
Every model, checkpoint and state file is written to a temporary file and renamed into place. An
off-policy learner (SAC) also keeps its replay buffer beside each checkpoint (``..._replay_buffer.pkl``),
so a resume continues with it. A training env that raises (in a vectorised-env worker too) ends the
training with :class:`agents.env_errors.TrainingEnvError` naming the env's error.

``--resume CKPT`` continues the same run: the config recorded with the checkpoint (only
``ppo.total_timesteps`` and ``training.max_wall_time_s`` may change), the optimizer state (in the zip),
the evaluation history, the best score and best model, and the random state of every training env,
of torch and of NumPy. What is not restored: the episode and rollout in progress at the checkpoint
(the envs start fresh episodes from their saved random state, so no episode of the first run is
replayed) and the callbacks' step counters (the next evaluation is ``eval_every_steps`` after resuming).
"""

from __future__ import annotations

import base64
import functools
import shutil
import time
import warnings
import zipfile
from pathlib import Path

import numpy as np

from agents.callbacks import (
    RESUMABLE_CHANGES,
    LogCurriculum,
    ResumableCheckpointCallback,
    ResumableEvalCallback,
    StopOnWallTime,
    _save_model_atomically,
    checkpoint_config,
    checkpoint_state,
    resumed_config,
)
from agents.config import (
    ResidualTrainingConfig,
    dump_training_config,
)
from agents.env_errors import StopOnEnvError
from agents.learners import algorithm_class, new_model
from agents.training_curve import plot_training_curve
from agents.training_envs import (
    FixedProfile,
    RandomTrainingEpisodes,
    _EnvFactory,
    make_eval_env,
    make_training_env,
    random_multistep_speeds,
)
from slip_common.atomic_io import OutputError, atomic_file, atomic_write_text, claim_output_dir
from slip_common.config import ConfigError, default_config_path

__all__ = [
    "RESUMABLE_CHANGES",
    "FixedProfile",
    "RandomTrainingEpisodes",
    "checkpoint_config",
    "checkpoint_state",
    "make_eval_env",
    "make_training_env",
    "random_multistep_speeds",
    "resumed_config",
    "train",
]

DEFAULT_CONFIG = default_config_path("ppo_residual.yaml")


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
    extra_callbacks: tuple = (),
) -> Path:
    """Train (or resume) and return the path of the final model zip.

    Args:
        config: the training config; on ``resume``, it must equal the checkpoint's recorded one except
            for :data:`~agents.callbacks.RESUMABLE_CHANGES` (else ConfigError), and the recorded one is what runs.
        out_dir: the run folder: new, empty, the resumed checkpoint's own run folder, or with ``force``
            a previous training run's folder (anything else: OutputError, nothing touched).
        resume: a checkpoint zip of a previous run to continue (see the module doc).
        progress: show SB3's progress bar.
        verbose: SB3 verbosity.
        force: allow writing into another previous training run's folder.
        extra_callbacks: SB3 callbacks run after the run's own (e.g. a profiler: benchmarks/bench_training.py);
            they must not change what is trained.
    """
    import torch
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
    prefix = config.learner.name.replace("-", "_")
    vec_env = make_vec_env(
        _EnvFactory(config), n_envs=ppo.n_envs, seed=ppo.seed,
        vec_env_cls=SubprocVecEnv if ppo.n_envs > 1 else DummyVecEnv,
    )
    # One eval env per validation robot, each running eval_episodes episodes (SB3 splits n_eval_episodes evenly).
    robots = config.robots.validation_robots or (None,)
    eval_env = DummyVecEnv([functools.partial(make_eval_env, config, robot) for robot in robots])
    eval_env.seed(config.training.eval_seed)
    evaluation = ResumableEvalCallback(
        eval_env,
        out_dir,
        history=state["evaluation"] if state else None,
        config=config,
        eval_freq=max(config.training.eval_every_steps // ppo.n_envs, 1),
        n_eval_episodes=config.training.eval_episodes * len(robots),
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
            name_prefix=prefix,
            save_replay_buffer=config.learner.algorithm == "sac",
        ),
        StopOnWallTime(config.training.max_wall_time_s),
        StopOnEnvError(),
        *((LogCurriculum(),) if config.curriculum.enabled else ()),
        *extra_callbacks,
    ])
    try:
        if resume is not None:
            model = algorithm_class(config.learner.algorithm).load(
                resume, env=vec_env, device="cpu", tensorboard_log=str(out_dir / "tensorboard"))
            buffer = replay_buffer_path(resume)
            if hasattr(model, "replay_buffer") and buffer.is_file():
                # Beside a checkpoint this run (or the run resumed here) wrote: see the module doc.
                model.load_replay_buffer(buffer)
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
            model = new_model(config, vec_env, str(out_dir / "tensorboard"), verbose)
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
                tb_log_name=prefix,
            )
        elapsed = time.perf_counter() - started
    finally:
        _close(vec_env)
        eval_env.close()
    final = out_dir / "final_model.zip"
    atomic_write_text(final.with_suffix(".yaml"), dump_training_config(config))
    _save_model_atomically(model, final, config)
    atomic_write_text(out_dir / "training_time.txt",
                      f"{elapsed:.1f} s of learning, {model.num_timesteps} timesteps in total\n")
    with atomic_file(out_dir / "training_curve.png") as partial:
        plot_training_curve(out_dir / "tensorboard", partial)
    return final


def replay_buffer_path(checkpoint: Path) -> Path:
    """Where an off-policy checkpoint's replay buffer sits (SB3's CheckpointCallback naming)."""
    checkpoint = Path(checkpoint)
    prefix, steps, _ = checkpoint.stem.rsplit("_", 2)
    return checkpoint.with_name(f"{prefix}_replay_buffer_{steps}_steps.pkl")


def _close(vec_env) -> None:
    """Close the training envs; a worker that died is terminated instead (a close must never hang or mask
    the error that ended the training)."""
    try:
        vec_env.close()
    except (EOFError, BrokenPipeError, ConnectionError, OSError):
        for process in getattr(vec_env, "processes", ()):
            process.terminate()
