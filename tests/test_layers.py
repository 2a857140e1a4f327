"""The package layering of issue 11: imports flow one way and the lower layers stay light."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _modules_loaded_by(statement: str) -> set[str]:
    """The top-level module names a fresh interpreter has loaded after running ``statement``."""
    code = f"{statement}\nimport sys\nprint(' '.join(sorted({{m.split('.')[0] for m in sys.modules}})))"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=ROOT, check=True)
    return set(result.stdout.split())


def test_import_slip_env_registers_the_envs_without_mujoco() -> None:
    loaded = _modules_loaded_by(
        "import slip_env\nfrom gymnasium.envs.registration import registry\n"
        "assert slip_env.ENV_ID in registry and slip_env.RESIDUAL_ENV_ID in registry"
    )
    assert "slip_env" in loaded
    assert not loaded & {"mujoco", "torch", "stable_baselines3", "agents", "baselines"}


def test_import_time_report_of_slip_env_names_no_mujoco() -> None:
    """The issue's own check: ``python -X importtime -c "import slip_env"`` loads no mujoco."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    result = subprocess.run([sys.executable, "-X", "importtime", "-c", "import slip_env"], capture_output=True,
                            text=True, env=env, cwd=ROOT, check=True)
    assert "slip_env" in result.stderr
    assert "mujoco" not in result.stderr


def test_the_env_class_is_still_reachable_from_the_package() -> None:
    import slip_env
    from slip_env.hopper import SlipHopperEnv

    assert slip_env.SlipHopperEnv is SlipHopperEnv
    with pytest.raises(AttributeError, match="no attribute 'Nope'"):
        _ = slip_env.Nope


def test_observation_layout_imports_without_gymnasium() -> None:
    loaded = _modules_loaded_by("from slip_model import observation\nassert observation.OBSERVATION_SIZE == 10")
    assert not loaded & {"gymnasium", "mujoco", "torch"}


def test_slip_model_and_policies_import_no_simulator_or_learning_library() -> None:
    loaded = _modules_loaded_by(
        "import slip_model.stance, slip_model.stance_batch, slip_model.stiffness, slip_model.table, "
        "slip_model.strategy, slip_model.params, baselines.registry"
    )
    assert not loaded & {"gymnasium", "mujoco", "torch", "stable_baselines3", "matplotlib", "slip_env", "agents"}


def test_evaluation_imports_set_no_matplotlib_backend() -> None:
    """Importing the plotting modules must not switch matplotlib's global backend (no ``matplotlib.use``)."""
    code = (
        "import matplotlib\nimport evaluation.plots, evaluation.study_plots, evaluation.sweep_report\n"
        "print(matplotlib.rcParams._get_backend_or_none())"
    )
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"} | {"PYTHONPATH": str(ROOT)}
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=ROOT, check=True)
    assert result.stdout.strip() == "None"


def test_import_contracts_hold() -> None:
    lint_imports = Path(sys.executable).parent / "lint-imports"
    if not lint_imports.is_file():
        pytest.skip("import-linter is not installed (the test extra brings it)")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    result = subprocess.run([str(lint_imports)], capture_output=True, text=True, env=env, cwd=ROOT)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "0 broken" in result.stdout
