"""The package layering: imports flow one way and the lower layers stay light."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import grimp
import pytest

ROOT = Path(__file__).resolve().parent.parent
#: The project's packages (``[tool.importlinter] root_packages``).
PACKAGES = ("slip_bench", "evaluation", "agents", "baselines", "slip_env", "slip_model", "slip_common")


def _python(*args: str) -> subprocess.CompletedProcess[str]:
    """A fresh interpreter on this checkout (no MPLBACKEND: the backend test needs matplotlib's default)."""
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"} | {"PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, env=env, cwd=ROOT, check=True)


def _top_level_modules() -> str:
    return "sorted({m.split('.')[0] for m in sys.modules})"


def test_import_slip_env_registers_the_envs_without_mujoco() -> None:
    """The import-time check, ``python -X importtime -c "import slip_env"``: no mujoco, no torch, no agents."""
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
        "import matplotlib\nimport evaluation.runs.plots, evaluation.study.study_plots, evaluation.sweep.sweep_report\n"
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
    assert lint_imports.is_file(), "import-linter is not installed: pip install -e '.[test]' brings it"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    result = subprocess.run([str(lint_imports)], capture_output=True, text=True, env=env, cwd=ROOT)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "0 broken" in result.stdout


def import_cycles(graph: grimp.ImportGraph) -> list[list[str]]:
    """Every circle of files in ``graph``: its strongly connected components of more than one module, sorted.

    Every import counts, a function-level or ``TYPE_CHECKING`` one too: a circle that only lazy imports
    close is still a pair of files that cannot be read, or moved, one without the other.
    """
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    cycles: list[list[str]] = []
    for root in sorted(graph.modules):
        if root in index:
            continue
        # Tarjan's algorithm without recursion: (module, its imports not visited yet).
        work = [(root, iter(sorted(graph.find_modules_directly_imported_by(root))))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            module, imported = work[-1]
            step = next(imported, None)
            if step is not None:
                if step not in index:
                    index[step] = low[step] = len(index)
                    stack.append(step)
                    on_stack.add(step)
                    work.append((step, iter(sorted(graph.find_modules_directly_imported_by(step)))))
                elif step in on_stack:
                    low[module] = min(low[module], index[step])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[module])
            if low[module] == index[module]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == module:
                        break
                if len(component) > 1:
                    cycles.append(sorted(component))
    return sorted(cycles)


def test_the_cycle_finder_finds_a_direct_circle_and_one_around_a_loop() -> None:
    graph = grimp.ImportGraph()
    for importer, imported in (("a", "b"), ("b", "a"), ("c", "d"), ("d", "e"), ("e", "c"), ("e", "f"), ("g", "a")):
        graph.add_import(importer=importer, imported=imported)
    assert import_cycles(graph) == [["a", "b"], ["c", "d", "e"]]


def test_no_circle_of_files_anywhere_in_the_house() -> None:
    """No module imports another that imports it back, directly or around a loop."""
    graph = grimp.build_graph(*PACKAGES, cache_dir=None)
    assert "evaluation.sweep.sweep_report" in graph.modules  # the graph holds the whole tree
    assert import_cycles(graph) == []
