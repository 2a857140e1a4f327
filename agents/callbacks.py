"""Training callbacks: atomic checkpoints with their run state (for an exact resume), the best model kept
by the evaluation callback, the wall-time cap; and the checkpoint-state helpers a resume reads."""

from __future__ import annotations

import base64
import dataclasses
import json
import math
import time
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback, EvalCallback

from agents.config import (
    CONFIG_IN_ZIP,
    ResidualTrainingConfig,
    dump_training_config,
)
from slip_common.atomic_io import atomic_file, atomic_write_text
from slip_common.config import ConfigError, from_mapping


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


class LogCurriculum(BaseCallback):
    """Logs the training envs' mean curriculum level (``curriculum/scale``, :mod:`agents.randomization`) at the
    end of each rollout, so the TensorBoard logs show when the magnitudes rose."""

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        levels = [level for level in self.training_env.get_attr("curriculum_scale") if level is not None]
        if levels:
            self.logger.record("curriculum/scale", float(np.mean(levels)))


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
    The model at the end of training is evaluated as well (unless the last evaluation was at that step).
    ``history`` (from a checkpoint) pre-fills the evaluations and the best score, so a resumed run only
    replaces the best model with a better one. Each evaluation also records the speed RMSE (m/s) over
    every hop of its episodes (``speed_rmse`` in the history), from the env's ``info``, a fall counted
    as :func:`missed_hops_errors` says (the learning curves of ``slip-bench rl-benchmark`` plot it).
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
        self.speed_rmse: list[float] = [float(r) for r in (history or {}).get("speed_rmse", [])]
        self._speed_errors: list[float] = []
        self._episode_hops: dict[int, int] = {}
        self._eval_profile = None
        if config is not None:
            from slip_env.profiles import make_profile

            self._eval_profile = make_profile(config.training.eval_profile)

    def _on_step(self) -> bool:
        if self.eval_freq > 0 and self.n_calls % self.eval_freq == 0:
            self._speed_errors, self._episode_hops = [], {}
        return super()._on_step()

    def _log_success_callback(self, locals_: dict[str, Any], globals_: dict[str, Any]) -> None:
        super()._log_success_callback(locals_, globals_)
        info, env_index = locals_["info"], int(locals_["i"])
        if "forward_speed" not in info or "target_speed" not in info:
            return
        hop = self._episode_hops.get(env_index, 0)
        self._speed_errors.append(fallen_speed_error(float(info["forward_speed"]), float(info["target_speed"])))
        self._episode_hops[env_index] = hop + 1
        if locals_["done"]:
            if self._eval_profile is not None:
                self._speed_errors += missed_hops_errors(self._eval_profile, hop + 1)
            self._episode_hops[env_index] = 0

    def record_speed_rmse(self) -> None:
        """Close the evaluation just run: its speed RMSE joins the history (once per evaluation)."""
        if len(self.speed_rmse) < len(self.evaluations_timesteps):
            errors = np.asarray(self._speed_errors, dtype=float)
            self.speed_rmse.append(float(np.sqrt(np.mean(errors**2))) if errors.size else float("nan"))

    def _on_training_end(self) -> None:
        # The model that training ends with (at the wall-time cap, usually between two scheduled
        # evaluations) is evaluated too, so it can be chosen as the best like every other.
        if self.evaluations_timesteps and self.evaluations_timesteps[-1] == self.num_timesteps:
            return
        every, self.eval_freq = self.eval_freq, 1
        try:
            self._on_step()
        finally:
            self.eval_freq = every

    def history(self) -> dict[str, Any]:
        """What a checkpoint records of the evaluations so far (JSON-serialisable)."""
        return {
            "timesteps": [int(t) for t in self.evaluations_timesteps],
            "results": [[float(r) for r in rs] for rs in self.evaluations_results],
            "ep_lengths": [[int(n) for n in ns] for ns in self.evaluations_length],
            "best_mean_reward": float(self.best_mean_reward),
            "speed_rmse": [float(r) for r in self.speed_rmse],
        }


def fallen_speed_error(forward_speed: float, target_speed: float) -> float:
    """A hop's speed error (m/s); a hop without a speed (NaN: the hop that fell) counts as standing still."""
    return (0.0 if math.isnan(forward_speed) else forward_speed) - target_speed


def missed_hops_errors(profile: Any, hops_run: int) -> list[float]:
    """The speed errors (m/s) of the profile's hops after a fall at hop ``hops_run``: the robot stands still.

    Why: a speed RMSE over the hops run alone would reward a policy that falls early; this scores every
    episode over the whole profile (``slip-bench rl-benchmark`` reads it so too).
    """
    total = profile.num_hops or hops_run
    return [-float(profile.target_speed(hop)) for hop in range(hops_run, total)]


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
        self.parent.record_speed_rmse()
        atomic_write_text(self.path, json.dumps(self.parent.history()) + "\n")
        return True


class ResumableCheckpointCallback(CheckpointCallback):
    """SB3's CheckpointCallback, written atomically, with the run state beside each zip.

    ``<learner>_<steps>_steps.json`` holds the config, the evaluation history and best score, and
    the random state of the training envs, torch and NumPy; it is written before the zip, so a zip
    always has its state. One more is written when training ends, after the final evaluation.
    """

    def __init__(self, config: ResidualTrainingConfig, evaluation: ResumableEvalCallback, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.config, self.evaluation = config, evaluation

    def _on_step(self) -> bool:
        if self.n_calls % self.save_freq == 0:
            self._save()
        return True

    def _on_training_end(self) -> None:
        # A last checkpoint where training stopped (the wall-time cap), after the evaluation of that
        # model, so that a resume continues from the end with the whole history and best score.
        self.num_timesteps = self.model.num_timesteps
        self._save()

    def _save(self) -> None:
        path = Path(self._checkpoint_path(extension="zip"))
        atomic_write_text(path.with_suffix(".json"), json.dumps(self.run_state()) + "\n")
        if self.save_replay_buffer and getattr(self.model, "replay_buffer", None) is not None:
            # Before the zip, as the run state is: a checkpoint zip always has its buffer beside it.
            with atomic_file(self._checkpoint_path("replay_buffer_", extension="pkl")) as partial:
                self.model.save_replay_buffer(partial)
        _save_model_atomically(self.model, path, self.config)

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
    """The recorded config with the :data:`~agents.callbacks.RESUMABLE_CHANGES` of ``given``; any other change
    is a ConfigError."""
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
