"""Run policies on speed profiles over seeds and keep per-hop logs.

One *run* is one policy on one profile with one seed, from reset to the end of the profile (or a
fall). Runs are independent and go to a process pool (one worker per core by default); each finished
run is saved at once as a CSV in the cache folder, so an interrupted evaluation resumes where it
stopped.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import math
import os
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from tqdm import tqdm

from baselines.atomic_io import atomic_write_text
from baselines.strategy import theta_max
from slip_env.observation import FORWARD_SPEED

#: The per-hop columns of a log, in CSV order. Angles in rad, times in s, speeds in m/s.
LOG_COLUMNS: tuple[str, ...] = (
    "hop",
    "time",
    "target_speed",
    "forward_speed",
    "apex_height",
    "stiffness",
    "commanded_touchdown_angle",
    "touchdown_angle",
    "liftoff_angle",
    "sweep_angle",
    "asymmetry",
    "theta_max",
    "stance_time",
    "desired_stance_time",
    "touchdown_vertical_speed",
    "max_compression",
    "peak_leg_force",
    "contact_dropouts",
    "foot_slip",
    "reward",
    "action_clipped",
)


@dataclasses.dataclass(frozen=True)
class RunSpec:
    """One run: which policy, on which profile, with which seed, with which env overrides."""

    policy: str
    profile: str
    seed: int
    env_kwargs: tuple[tuple[str, Any], ...] = ()
    policy_config_path: str | None = None
    model_path: str | None = None

    @property
    def key(self) -> str:
        return f"{self.profile}__{self.policy}__seed{self.seed}"


@dataclasses.dataclass
class RunLog:
    """A finished run: its spec, its per-hop columns, and how it ended."""

    spec: RunSpec
    columns: dict[str, np.ndarray]
    termination: str | None

    @property
    def fell(self) -> bool:
        return self.termination is not None

    @property
    def hops(self) -> int:
        return int(self.columns["hop"].size)


def desired_stance_time(touchdown_angle_rad: float, forward_speed: float, leg_length_m: float) -> float:
    """Stance time (s) of a symmetric stance at this touchdown angle and speed (the plan's, never floored)."""
    return 2.0 * leg_length_m * math.sin(touchdown_angle_rad) / max(forward_speed, 1e-6)


def run_episode(env: gym.Env, policy: Any, profile: Any, seed: int) -> tuple[dict[str, np.ndarray], str | None]:
    """Run ``policy`` on ``env`` along ``profile`` from ``reset(seed)`` until the profile ends or a fall.

    Returns the per-hop columns of :data:`LOG_COLUMNS` and the termination name (None if none).
    """
    unwrapped = env.unwrapped
    robot, strategy = unwrapped.robot, unwrapped.strategy
    observation, _ = env.reset(seed=seed, options={"speed_profile": profile})
    if hasattr(policy, "reset"):
        policy.reset()
    rows: list[dict[str, float]] = []
    termination = None
    while True:
        apex_speed = float(observation[FORWARD_SPEED])
        action, _ = policy.predict(observation, deterministic=True)
        observation, reward, terminated, truncated, info = env.step(action)
        applied_angle = float(info["commanded_touchdown_angle"])
        row = {name: float(info[name]) for name in LOG_COLUMNS if name in info and name != "action_clipped"}
        row["action_clipped"] = float(bool(info["action_clipped"]))
        row["reward"] = float(reward)
        row["theta_max"] = theta_max(float(info["target_speed"]), strategy)
        decision = getattr(policy, "last_decision", None)
        row["desired_stance_time"] = (
            decision.desired_stance_time_s
            if decision is not None
            else desired_stance_time(applied_angle, apex_speed, robot.leg_rest_length_m)
        )
        rows.append(row)
        if terminated:
            termination = str(info.get("termination") or "terminated")
        if terminated or truncated:
            break
    columns = {name: np.array([row.get(name, np.nan) for row in rows], dtype=float) for name in LOG_COLUMNS}
    return columns, termination


def write_run_csv(log: RunLog, path: Path) -> None:
    """Write a run's log atomically; the termination is the closing comment line (its absence marks a cut file)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(LOG_COLUMNS)
    for index in range(log.hops):
        writer.writerow([repr(float(log.columns[name][index])) for name in LOG_COLUMNS])
    buffer.write(f"# termination={log.termination or ''}\n")
    atomic_write_text(path, buffer.getvalue())


def read_run_csv(spec: RunSpec, path: Path) -> RunLog:
    """Read a log written by :func:`write_run_csv`; a file without its closing line is rejected."""
    lines = path.read_text().splitlines()
    if not lines or not lines[-1].startswith("# termination="):
        raise ValueError(f"run log {path} is incomplete (no closing termination line)")
    termination = lines[-1].split("=", 1)[1] or None
    rows = list(csv.reader(lines[:-1]))
    header, body = rows[0], rows[1:]
    if tuple(header) != LOG_COLUMNS:
        raise ValueError(f"run log {path} has columns {header}, expected {list(LOG_COLUMNS)}")
    data = np.array(body, dtype=float).reshape(len(body), len(header))
    return RunLog(spec, {name: data[:, i] for i, name in enumerate(header)}, termination)


def _execute(spec: RunSpec) -> RunLog:
    # Imported here so that worker processes register the env and build their own policy.
    import slip_env  # noqa: F401
    from baselines.policies import load_policy_config
    from evaluation.registry import make_policy
    from slip_env.profiles import make_profile

    env = gym.make("SlipHopper-v0", **dict(spec.env_kwargs))
    try:
        policy = make_policy(
            spec.policy, env, gains=load_policy_config(spec.policy_config_path), model_path=spec.model_path
        )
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
    execute: Callable[[RunSpec], RunLog] = _execute,
) -> list[RunLog]:
    """Run every spec (reusing complete cached logs in ``cache_dir``), in spec order.

    ``workers`` defaults to the number of cores; 1 runs in this process (easier to debug).
    """
    cache_dir.mkdir(parents=True, exist_ok=True)
    results: dict[str, RunLog] = {}
    pending: list[RunSpec] = []
    for spec in specs:
        path = cache_dir / f"{spec.key}.csv"
        if path.is_file():
            try:
                results[spec.key] = read_run_csv(spec, path)
                continue
            except ValueError:
                path.unlink()
        pending.append(spec)
    workers = workers or os.cpu_count() or 1
    bar = tqdm(total=len(specs), initial=len(specs) - len(pending), desc="runs", unit="run", disable=not progress)

    def finish(log: RunLog) -> None:
        write_run_csv(log, cache_dir / f"{log.spec.key}.csv")
        results[log.spec.key] = log
        bar.set_postfix_str(log.spec.key)
        bar.update()

    try:
        if workers == 1 or len(pending) <= 1:
            for spec in pending:
                finish(execute(spec))
        else:
            with ProcessPoolExecutor(max_workers=min(workers, len(pending))) as pool:
                futures = [pool.submit(execute, spec) for spec in pending]
                for future in as_completed(futures):
                    finish(future.result())
    finally:
        bar.close()
    return [results[spec.key] for spec in specs]


def make_specs(
    policies: Iterable[str],
    profile: str,
    seeds: Iterable[int],
    env_kwargs: dict[str, Any] | None = None,
    policy_config_path: str | None = None,
    model_path: str | None = None,
) -> list[RunSpec]:
    """Every (policy, seed) pair on one profile, policy-major."""
    frozen = tuple(sorted((env_kwargs or {}).items()))
    return [RunSpec(p, profile, s, frozen, policy_config_path, model_path) for p in policies for s in seeds]
