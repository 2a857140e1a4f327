"""Shared test set-up: off-screen MuJoCo rendering and the repository's config folder."""

import os
from pathlib import Path

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")

REPO_ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def configs_dir() -> Path:
    return REPO_ROOT / "configs"
