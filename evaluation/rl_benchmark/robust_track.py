"""``slip-bench rl-benchmark --robust`` (or ``--config configs/rl_benchmark_robust.yaml``): learners trained under
randomisation, tested on held-out disturbances beside the analytic policies and the flat-trained models.

Steps: train every learner row's seeds (:func:`agents.multi_seed.train_seeds`, local or Ray, each run
resumable); run TMM on the learners' validation episode (the learning curves' reference) and every row on
the flat profiles (:mod:`evaluation.rl_benchmark.episodes`, cached by fingerprint); run every row on every
test condition (:mod:`evaluation.rl_benchmark.robust_cells`: the mixes at their speed bands, each family's
magnitude sweep) with a journal (:mod:`evaluation.shared.cell_runs`); summarise
(:mod:`evaluation.rl_benchmark.robust_summary`) and write the report.

Folders, as the flat track's: the report at ``--out`` (``report.md``, ``robust_track.json``, ``runs.csv``,
``learning_curves.png``) is written whole or not at all; the training runs, the cached episodes and the
journal of the test runs in progress (``cells/``) go to ``<out>.training/`` beside it (the tool's, marked).
Without ``--resume`` that folder must not exist yet; with ``--resume`` finished runs, episodes and test runs
whose fingerprint is unchanged are reused, killed training runs resume from their last checkpoint, and the
track ends with exactly the rows of an uninterrupted run. Models are loaded only from that folder and the
shipped, hash-checked ones.
"""

from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path
from typing import Any

from agents.multi_seed import seed_runs, train_seeds
from evaluation.rl_benchmark.episodes import EpisodeCache, EpisodeTask
from evaluation.rl_benchmark.robust_cells import (
    ROBUST_COLUMNS,
    conditions,
    execute_cell,
    make_cells,
    row_policies,
)
from evaluation.rl_benchmark.robust_config import TRAINING_KEY, RobustTrackFile
from evaluation.rl_benchmark.robust_report import markdown_report, plot_learning_curves
from evaluation.rl_benchmark.robust_summary import (
    condition_table,
    criteria,
    flat_profiles,
    learning_curves,
    robustness_scores,
)
from evaluation.rl_benchmark.statistics import METHOD
from evaluation.rl_benchmark.training_runs import _claim_training_dir, _evaluate, _trained_runs, training_dir_for
from evaluation.shared.cell_runs import previous_report_rows, run_cells
from evaluation.shared.journal import Row, format_rows
from evaluation.shared.work_dirs import remove_cache
from slip_common.atomic_io import OutputError, atomic_directory, atomic_write_text, check_output_dir, is_report
from slip_common.config import ConfigError
from slip_common.task_backends import make_backend

#: The report's CSV of every test run.
RUNS_CSV = "runs.csv"
#: The journal folder of the test runs in progress, inside the training folder.
CELLS_DIR = "cells"


def _validation(config: RobustTrackFile) -> tuple[str, int, tuple[tuple[str, Any], ...]]:
    """The learners' one validation episode: profile, seed and env keywords (ConfigError if they differ)."""
    keys = {(c.training.eval_profile, c.training.eval_seed, tuple(sorted(c.training.eval_env.items())))
            for c in config.learner_configs.values()}
    if len(keys) != 1:
        raise ConfigError(f"{config.path}: every learner must select its model on one validation episode "
                          "(training.eval_profile, eval_seed and eval_env alike)")
    return keys.pop()


def held_out_split(config: RobustTrackFile) -> dict[str, Any]:
    """What the report states of the split: test and training seeds, the held-out family, the tops."""
    track = config.track
    # Each run's PPO seed, its vectorised envs' seed + rank, and the validation seed.
    training_seeds = sorted({s for c in config.learner_configs.values()
                             for s in (*range(c.ppo.seed, c.ppo.seed + track.seeds + c.ppo.n_envs - 1),
                                       c.training.eval_seed)})
    return {
        "test_seeds": [track.first_test_seed, track.first_test_seed + track.test_seed_count - 1],
        "training_seeds": training_seeds,
        "held_out_family": track.held_out_family,
        "tops": {family: {"test_top": magnitudes[-1],
                          "training_top": {row: c.randomization.top(TRAINING_KEY[family])
                                           for row, c in config.learner_configs.items()}}
                 for family, magnitudes in track.families.items()},
    }


def run_robust_track(config: RobustTrackFile, out_dir: Path, *, resume: bool = False, quick: bool = False,
                     progress: bool = True, on_cell: Any = None) -> dict[str, Any]:
    """Train, test and write the report (see the module doc); returns the report's JSON content.

    ``on_cell(row)`` is called after each new test run is journalled (an exception from it stops the track as
    Ctrl-C does, every finished run kept for ``--resume``).
    """
    track = config.track
    if is_report(out_dir) and not resume:
        raise OutputError(f"--out {out_dir} holds a previous slip-bench report; pass --resume to reuse its runs "
                          "and replace it, or choose another --out")
    out_dir = check_output_dir(out_dir, force=resume)
    validation_profile, validation_seed, validation_env = _validation(config)
    training_dir = _claim_training_dir(training_dir_for(out_dir), resume)
    n_envs = max(c.ppo.n_envs for c in config.learner_configs.values())
    train_workers = track.workers * (n_envs if track.backend == "ray" else 1)
    train_backend = make_backend(track.backend, workers=train_workers, ray_address=track.ray_address,
                                 isolated=True, cpus_per_task=n_envs)
    runs = [run for row, c in config.learner_configs.items() for run in seed_runs(c, training_dir / row, track.seeds)]
    started = time.perf_counter()
    all_outcomes = train_seeds(runs, train_backend)
    training_s = time.perf_counter() - started
    outcomes = {row: all_outcomes[i * track.seeds:(i + 1) * track.seeds] for i, row in enumerate(track.learners)}
    trained = {row: _trained_runs(row, outcomes[row], training_dir) for row in track.learners}
    rows = row_policies(config, {row: [(r.seed, r.model_path) for r in runs] for row, runs in trained.items()})

    eval_backend = make_backend(track.backend, workers=track.workers * n_envs, ray_address=track.ray_address)
    started = time.perf_counter()
    profile_seeds = list(track.test_seeds(track.profile_seeds))
    validation_task = EpisodeTask("tmm", None, validation_profile, validation_seed, env_kwargs=validation_env)
    tasks = [validation_task]
    for row in rows:
        for _, model in row.models or ((None, None),):
            tasks += [EpisodeTask(row.policy, model, p, s) for p in track.profiles for s in profile_seeds]
    results = _evaluate(tasks, EpisodeCache(training_dir / "test_episodes.json"), eval_backend)
    episodes = {(t.policy, t.model_path, t.profile, t.seed): results[t.fingerprint()] for t in tasks[1:]}
    validation = results[validation_task.fingerprint()]

    cells = make_cells(config, rows)
    work_dir = training_dir / CELLS_DIR
    previous = previous_report_rows(out_dir / RUNS_CSV, ROBUST_COLUMNS) if resume else []
    cell_runs = run_cells(cells, execute_cell, eval_backend, work_dir, ROBUST_COLUMNS, resume=resume,
                          previous_rows=previous, progress=progress, on_row=on_cell,
                          describe=lambda r: f"{r['row']} {r['condition']}")
    evaluation_s = time.perf_counter() - started

    summary = summarise(config, rows, cell_runs.rows, episodes, trained, profile_seeds,
                        validation.speed_rmse_m_per_s)
    summary.update({
        "config": {**dataclasses.asdict(track), "file": config.path, "quick": quick},
        "budget_hops": track.total_timesteps,
        "training_folder": str(training_dir),
        "runs": {row: [dataclasses.asdict(o) for o in outcomes[row]] for row in track.learners},
        "backend": {"training": train_backend.describe(), "evaluation": eval_backend.describe()},
        "wall_time_s": {"training": round(training_s, 1), "evaluation": round(evaluation_s, 1)},
        "evaluation": {"runs": len(cells), "computed": cell_runs.computed, "reused": cell_runs.reused,
                       "hops_upper_bound": sum(c.hops for c in cells)},
    })
    with atomic_directory(out_dir, force=resume) as staging:
        atomic_write_text(staging / "robust_track.json", json.dumps(summary, indent=1, default=float) + "\n")
        atomic_write_text(staging / RUNS_CSV, format_rows(cell_runs.rows, ROBUST_COLUMNS))
        plot_learning_curves(summary, staging / "learning_curves.png")
        atomic_write_text(staging / "report.md", markdown_report(summary))
    remove_cache(work_dir)
    return summary


def summarise(config: RobustTrackFile, rows: list, cell_rows: list[Row], episodes: dict, trained: dict,
              profile_seeds: list[int], tmm_validation_rmse: float) -> dict[str, Any]:
    """The report's numbers (:mod:`evaluation.rl_benchmark.robust_summary`) from the runs."""
    track = config.track
    reps, seed = track.bootstrap_samples, track.bootstrap_seed
    conds = conditions(track)
    table, grouped = condition_table(cell_rows, rows, conds, reps, seed)
    flat = flat_profiles(rows, episodes, track.profiles, profile_seeds, reps, seed)
    learner_rows = [row.name for row in rows if row.models]
    return {
        "method": {"statistics": METHOD, "bootstrap_samples": reps, "bootstrap_seed": seed, "confidence": 0.95},
        "held_out": held_out_split(config),
        "rows": [{"name": r.name, "policy": r.policy, "models": [list(m) for m in r.models]} for r in rows],
        "conditions": table,
        "robustness_score": robustness_scores(grouped, rows, conds, reps, seed),
        "flat_profiles": flat,
        "learning_curves": learning_curves(trained, reps, seed),
        "tmm_validation_speed_rmse_m_per_s": tmm_validation_rmse,
        "criteria": criteria(table, flat, learner_rows, track.mixes),
    }

