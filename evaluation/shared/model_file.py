"""The ``--model`` argument every job that runs the learned policy takes: a stable-baselines3 model zip."""

from __future__ import annotations

import zipfile
from pathlib import Path

from slip_common.config import ConfigError


def check_model_file(path: Path) -> None:
    """A ``--model`` must be an existing zip file (what SB3 saves); the error names the file."""
    if not Path(path).is_file():
        raise ConfigError(f"--model: no such model file: {path}")
    if not zipfile.is_zipfile(path):
        raise ConfigError(f"--model: {path} is not a model zip (stable-baselines3 saves models as .zip)")
