"""Run policies on speed profiles over seeds and keep per-hop logs (the orchestration of the modules below).

One *run* is one policy on one profile with one seed, from reset to the end of the profile (or a
fall). Runs are independent and go to a process pool (one worker per core by default); each finished
run is saved at once as a CSV in the cache folder, so an interrupted evaluation resumes where it
stopped. A cached run is reused only when its fingerprint (:func:`run_fingerprint`: everything that
determines the run) matches; Ctrl-C stops the workers at once and keeps every run that finished.
"""

from __future__ import annotations

import dataclasses
import os
import threading
from collections.abc import Callable, Sequence
from pathlib import Path

import gymnasium as gym
from tqdm import tqdm

from evaluation.runs.run_cache import read_run_csv, write_run_csv
from evaluation.runs.run_spec import RunLog, RunSpec, run_fingerprint
from evaluation.shared.episode import run_episode
from evaluation.shared.pool import run_in_pool
from evaluation.shared.work_dirs import prepare_cache_dir


def execute_run(spec: RunSpec) -> RunLog:
    """Make the env and the policy of ``spec`` in this process and run it (what a pool worker runs)."""
    # Imported here so that worker processes register the env and build their own policy.
    import slip_env  # noqa: F401
    from baselines.registry import make_policy
    from slip_env.profiles import make_profile

    env = gym.make("SlipHopper-v0", **dict(spec.env_kwargs))
    try:
        policy = make_policy(spec.policy, env, gains=spec.gains, model_path=spec.model_path)
        columns, termination = run_episode(env, policy, make_profile(spec.profile), spec.seed)
    finally:
        env.close()
    return RunLog(spec, columns, termination)


def run_all(
    specs: Sequence[RunSpec],
    cache_dir: Path,
    *,
    workers: int | None = None,
    progress: bool = True,
    execute: Callable[[RunSpec], RunLog] = execute_run,
) -> list[RunLog]:
    """Run every spec (reusing cached logs in ``cache_dir`` whose fingerprint matches), in spec order.

    ``workers`` defaults to the number of cores; 1 runs in this process (easier to debug). On Ctrl-C
    the worker processes are terminated at once, every run that finished is in the cache, and
    KeyboardInterrupt propagates (resume with the same specs to continue).
    """
    prepare_cache_dir(cache_dir)
    specs = [spec if spec.fingerprint else dataclasses.replace(spec, fingerprint=run_fingerprint(spec))
             for spec in specs]
    results: dict[str, RunLog] = {}
    pending: list[RunSpec] = []
    for spec in specs:
        path = cache_dir / f"{spec.key}.csv"
        if path.is_file():
            try:
                results[spec.key] = read_run_csv(spec, path)
                continue
            except ValueError:  # cut, or made by another configuration: recompute
                path.unlink()
        pending.append(spec)
    workers = workers or os.cpu_count() or 1
    bar = tqdm(total=len(specs), initial=len(specs) - len(pending), desc="runs", unit="run", disable=not progress)
    lock = threading.Lock()

    def finish(log: RunLog) -> None:
        with lock:
            write_run_csv(log, cache_dir / f"{log.spec.key}.csv")
            results[log.spec.key] = log
            bar.set_postfix_str(log.spec.key)
            bar.update()

    try:
        if workers == 1 or len(pending) <= 1:
            for spec in pending:
                finish(execute(spec))
        else:
            run_in_pool(pending, execute, finish, min(workers, len(pending)))
    finally:
        bar.close()
    return [results[spec.key] for spec in specs]
