"""The package layering of issue 11: imports flow one way and the lower layers stay light."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _python(*args: str) -> subprocess.CompletedProcess[str]:
    """A fresh interpreter on this checkout (no MPLBACKEND: the backend test needs matplotlib's default)."""
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"} | {"PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, env=env, cwd=ROOT, check=True)


def _top_level_modules() -> str:
    return "sorted({m.split('.')[0] for m in sys.modules})"


def test_import_slip_env_registers_the_envs_without_mujoco() -> None:
    """The issue's own check, ``python -X importtime -c "import slip_env"``: no mujoco, no torch, no agents."""
    code = (
        "import sys\nimport slip_env\nfrom gymnasium.envs.registration import registry\n"
        "assert slip_env.ENV_ID in registry and slip_env.RESIDUAL_ENV_ID in registry\n"
        f"print(' '.join({_top_level_modules()}))"
    )
    result = _python("-X", "importtime", "-c", code)
    assert "slip_env" in result.stderr
    assert "mujoco" not in result.stderr
    assert not set(result.stdout.split()) & {"mujoco", "torch", "stable_baselines3", "agents", "baselines"}


def test_the_env_class_is_still_reachable_from_the_package() -> None:
    import slip_env
    from slip_env.hopper import SlipHopperEnv

    assert slip_env.SlipHopperEnv is SlipHopperEnv
    with pytest.raises(AttributeError, match="no attribute 'Nope'"):
        _ = slip_env.Nope


def test_lower_layers_import_light_and_plots_set_no_matplotlib_backend() -> None:
    """``slip_model`` (incl. the observation layout) needs no gymnasium; the analytic policies no mujoco or
    torch; importing the plotting modules does not switch matplotlib's global backend (no ``matplotlib.use``)."""
    code = (
        "import json, sys\nfrom slip_model import observation\nassert observation.OBSERVATION_SIZE == 10\n"
        f"layout = {_top_level_modules()}\n"
        "import slip_model.stance, slip_model.stance_batch, slip_model.stiffness, slip_model.table\n"
        "import slip_model.strategy, slip_model.params\n"
        f"model = {_top_level_modules()}\n"
        "import baselines.registry\n"
        f"policies = {_top_level_modules()}\n"
        "import matplotlib\nimport evaluation.plots, evaluation.study_plots, evaluation.sweep_report\n"
        "print(json.dumps([layout, model, policies, matplotlib.rcParams._get_backend_or_none()]))"
    )
    layout, model, policies, backend = json.loads(_python("-c", code).stdout)
    assert not set(layout) & {"gymnasium", "mujoco", "torch"}
    assert not set(model) & {"gymnasium", "mujoco", "torch", "stable_baselines3", "matplotlib", "slip_env",
                             "slip_common"}
    assert not set(policies) & {"mujoco", "torch", "stable_baselines3", "matplotlib", "slip_env", "agents"}
    assert backend is None


def test_import_contracts_hold() -> None:
    lint_imports = Path(sys.executable).parent / "lint-imports"
    if not lint_imports.is_file():
        pytest.skip("import-linter is not installed (the test extra brings it)")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    result = subprocess.run([str(lint_imports)], capture_output=True, text=True, env=env, cwd=ROOT)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "0 broken" in result.stdout
