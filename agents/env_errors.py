"""An error raised by a training env inside a vectorised-env worker ends the training with its name, never a hang.

Why: when an env raises inside a ``SubprocVecEnv`` worker, the worker dies and the trainer sees only a
closed pipe (``EOFError``, or a hang in ``close``). :class:`ReportEnvErrors` (the outermost wrapper of each
training env) catches the error in the worker, ends the episode and puts the error's name and message
into the step's ``info``; :class:`StopOnEnvError` (a training callback, in the trainer's process) raises
:class:`TrainingEnvError` with it at that step, so the workers stay alive and close normally.
"""

from __future__ import annotations

import traceback
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

#: The ``info`` key that carries a caught env error (``"TypeName: message"``).
ENV_ERROR_KEY = "env_error"


class TrainingEnvError(RuntimeError):
    """A training env raised; the message names the env's error and where it was raised."""


class ReportEnvErrors(gym.Wrapper):
    """Catches an exception of ``reset`` or ``step`` and reports it in the next step's ``info``.

    A failed ``reset`` returns a zero observation and remembers the error; the next ``step`` then
    returns at once with ``terminated=True`` and the error in ``info[ENV_ERROR_KEY]``. A failed ``step``
    does the same at that step. The env is not used again after an error (the trainer stops).
    """

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self._error: str | None = None

    def _describe(self, exc: BaseException, where: str) -> str:
        frame = traceback.extract_tb(exc.__traceback__)[-1] if exc.__traceback__ else None
        at = f" at {frame.filename}:{frame.lineno}" if frame else ""
        return f"{type(exc).__name__}: {exc} (in the training env's {where}{at})"

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        try:
            return self.env.reset(seed=seed, options=options)
        except Exception as exc:
            self._error = self._describe(exc, "reset")
            return np.zeros(self.observation_space.shape, dtype=self.observation_space.dtype), {}

    def step(self, action: Any):
        if self._error is None:
            try:
                return self.env.step(action)
            except Exception as exc:
                self._error = self._describe(exc, "step")
        observation = np.zeros(self.observation_space.shape, dtype=self.observation_space.dtype)
        return observation, 0.0, True, False, {ENV_ERROR_KEY: self._error}


class StopOnEnvError(BaseCallback):
    """Raises :class:`TrainingEnvError` at the first step whose ``info`` reports an env error."""

    def _on_step(self) -> bool:
        for rank, info in enumerate(self.locals.get("infos", ())):
            if ENV_ERROR_KEY in info:
                raise TrainingEnvError(f"training env {rank} raised {info[ENV_ERROR_KEY]}")
        return True
