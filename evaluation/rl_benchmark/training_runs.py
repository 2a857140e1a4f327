"""What both tracks of ``slip-bench rl-benchmark`` share: the training folder beside ``--out``, the finished runs
in it, and the evaluation episodes run on a backend with their cache.

Why a module of its own: the flat track (:mod:`evaluation.rl_benchmark.rl_benchmark`, which also holds the
command) and the robust track (:mod:`evaluation.rl_benchmark.robust_track`) both use them, and the command
imports the robust track.
"""

from __future__ import annotations

import json
import threading
from pathlib import Path
from typing import Any

from agents.multi_seed import SeedOutcome
from evaluation.rl_benchmark.episodes import EpisodeCache, EpisodeResult, EpisodeTask, run_episode_task
from evaluation.rl_benchmark.summary import TrainedRun
from slip_common.atomic_io import REPORT_MARKER, OutputError, claim_output_dir, is_report

__all__ = ["TRAINING_KIND", "_claim_training_dir", "_evaluate", "_trained_runs", "training_dir_for"]

#: The marker kind of the training folder beside ``--out``.
TRAINING_KIND = "rl-benchmark-training"


def training_dir_for(out_dir: Path) -> Path:
    """The folder beside ``out_dir`` that holds the benchmark's training runs and cached episodes."""
    return out_dir.with_name(f"{out_dir.name}.training")


def _claim_training_dir(path: Path, resume: bool) -> Path:
    """The training folder: new (created and marked), or with ``resume`` one this tool made before."""
    if path.exists() or path.is_symlink():
        if not is_report(path) or json.loads((path / REPORT_MARKER).read_text()).get("kind") != TRAINING_KIND:
            raise OutputError(f"{path} exists and is not an rl-benchmark training folder; refusing to use it")
        if not resume:
            raise OutputError(f"{path} holds the training runs of a previous rl-benchmark; pass --resume to reuse "
                              "them (finished runs are reused, killed ones resumed) or choose another --out")
        return path.resolve()
    return claim_output_dir(path, kind=TRAINING_KIND)


def _evaluate(tasks: list[EpisodeTask], cache: EpisodeCache, backend: Any) -> dict[str, EpisodeResult]:
    """Every task's result by fingerprint: cached ones reused, the others run on ``backend`` and cached."""
    results: dict[str, EpisodeResult] = {}
    pending: dict[str, EpisodeTask] = {}
    for task in tasks:
        fingerprint = task.fingerprint()
        cached = cache.get(task, fingerprint)
        if cached is not None:
            results[fingerprint] = cached
        else:
            pending.setdefault(fingerprint, task)
    lock = threading.Lock()

    def finish(result: EpisodeResult) -> None:
        with lock:
            cache.add(result)
            results[result.fingerprint] = result

    backend.run(list(pending.values()), run_episode_task, finish)
    return results


def _trained_runs(learner: str, outcomes: list[SeedOutcome], training_dir: Path) -> list[TrainedRun]:
    """The finished runs of ``outcomes``, each checked to be a marked run folder inside ``training_dir``."""
    runs = []
    for outcome in outcomes:
        if outcome.status != "finished":
            continue
        run_dir = Path(outcome.run_dir).resolve()
        if training_dir not in run_dir.parents or not is_report(run_dir):
            raise OutputError(f"{run_dir} is not a run this benchmark trained; refusing to load its model")
        best = run_dir / "best" / "best_model.zip"
        model = best if best.is_file() else run_dir / "final_model.zip"
        history = json.loads((run_dir / "eval" / "history.json").read_text())
        runs.append(TrainedRun(learner, outcome.seed, str(run_dir), str(model), history))
    return runs
