"""Run policies on speed profiles over seeds and keep per-hop logs.

One *run* is one policy on one profile with one seed, from reset to the end of the profile (or a
fall). Runs are independent and go to a process pool (one worker per core by default); each finished
run is saved at once as a CSV in the cache folder, so an interrupted evaluation resumes where it
stopped. A cached run is reused only when its fingerprint (:func:`run_fingerprint`: everything that
determines the run) matches; Ctrl-C stops the workers at once and keeps every run that finished.
"""

from __future__ import annotations

import csv
import dataclasses
import functools
import hashlib
import io
import json
import multiprocessing
import os
import signal
import threading
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any, TypeVar

import gymnasium as gym
import numpy as np
from tqdm import tqdm

from baselines.policies import PolicyConfig
from baselines.protocol import env_robot_and_strategy
from slip_common.atomic_io import REPORT_MARKER, OutputError, atomic_write_text, write_marker
from slip_model.observation import FORWARD_SPEED
from slip_model.strategy import theta_max
from slip_model.touchdown import nominal_stance_time

TaskT = TypeVar("TaskT")
ResultT = TypeVar("ResultT")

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
    #: The analytic gains, resolved before the pool starts: a worker reads no config file.
    gains: PolicyConfig = dataclasses.field(default_factory=PolicyConfig)
    model_path: str | None = None
    #: :func:`run_fingerprint` of this spec ("" = not computed yet; :func:`run_all` fills it in).
    fingerprint: str = ""

    @property
    def key(self) -> str:
        """The run's file name stem; unique within one evaluation (not a cache key: see ``fingerprint``)."""
        return f"{self.profile}__{self.policy}__seed{self.seed}"


class StaleRunError(ValueError):
    """A cached run log was made by another configuration (its fingerprint differs)."""


def _file_digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@functools.lru_cache(maxsize=1)
def _code_digest() -> str:
    """Digest of the project's source and assets: a code change must never reuse an old run."""
    root = Path(__file__).resolve().parent.parent
    digest = hashlib.sha256()
    for package in ("slip_common", "slip_model", "slip_env", "baselines", "agents", "evaluation"):
        for path in sorted((root / package).rglob("*")):
            if path.is_file() and path.suffix in (".py", ".xml", ".yaml") and "__pycache__" not in path.parts:
                digest.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()


def _package_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("slip-hopper")
    except PackageNotFoundError:
        return "unknown"


def fingerprint_parts(policy: str, gains: PolicyConfig | None = None, model_path: str | None = None) -> dict:
    """What a run's outcome depends on besides its env, profile and seed (for cache fingerprints).

    The policy name and its resolved gains, the model file (and the residual config beside it) for a
    learned policy, the package version and a digest of the project's source code.
    """
    from baselines.registry import LEARNED_POLICIES

    model: dict[str, str] | None = None
    if policy in LEARNED_POLICIES:
        from agents.residual_policy import shipped_model_path

        path = Path(model_path) if model_path else shipped_model_path()
        sidecar = path.with_suffix(".yaml")
        model = {
            "zip": _file_digest(path) if path.is_file() else "missing",
            "yaml": _file_digest(sidecar) if sidecar.is_file() else "none",
        }
    return {
        "policy": policy,
        "policy_config": dataclasses.asdict(gains if gains is not None else PolicyConfig()),
        "model": model,
        "version": _package_version(),
        "code": _code_digest(),
    }


def run_fingerprint(spec: RunSpec) -> str:
    """SHA-256 of everything that determines a run, so a changed input never reuses a cached run.

    Covers :func:`fingerprint_parts` (policy, gains, model, version, code), the resolved env config
    (YAML plus overrides), the profile's values, the seed and the log columns.
    """
    from slip_env.config import load_hopper_config
    from slip_env.profiles import make_profile

    parts = {
        **fingerprint_parts(spec.policy, spec.gains, spec.model_path),
        "env_config": dataclasses.asdict(load_hopper_config(None, dict(spec.env_kwargs))),
        "profile": [spec.profile, dataclasses.asdict(make_profile(spec.profile))],
        "seed": spec.seed,
        "columns": LOG_COLUMNS,
    }
    return hashlib.sha256(json.dumps(parts, sort_keys=True, default=repr).encode()).hexdigest()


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
    return float(nominal_stance_time(leg_length_m, touchdown_angle_rad, max(forward_speed, 1e-6)))


def run_episode(env: gym.Env, policy: Any, profile: Any, seed: int) -> tuple[dict[str, np.ndarray], str | None]:
    """Run ``policy`` on ``env`` along ``profile`` from ``reset(seed)`` until the profile ends or a fall.

    Returns the per-hop columns of :data:`LOG_COLUMNS` and the termination name (None if none).
    """
    robot, strategy = env_robot_and_strategy(env)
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
    """Write a run's log atomically; the termination is the closing comment line (its absence marks a cut file).

    The first line is ``# fingerprint=...`` (the spec's :func:`run_fingerprint`, empty if unknown).
    """
    buffer = io.StringIO()
    buffer.write(f"# fingerprint={log.spec.fingerprint}\n")
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(LOG_COLUMNS)
    for index in range(log.hops):
        writer.writerow([repr(float(log.columns[name][index])) for name in LOG_COLUMNS])
    buffer.write(f"# termination={log.termination or ''}\n")
    atomic_write_text(path, buffer.getvalue())


def read_run_csv(spec: RunSpec, path: Path) -> RunLog:
    """Read a log written by :func:`write_run_csv`; a file without its closing line is rejected.

    Raises :class:`StaleRunError` if ``spec`` has a fingerprint and the file's differs.
    """
    lines = path.read_text().splitlines()
    if not lines or not lines[-1].startswith("# termination="):
        raise ValueError(f"run log {path} is incomplete (no closing termination line)")
    stored = lines.pop(0).split("=", 1)[1] if lines[0].startswith("# fingerprint=") else ""
    if spec.fingerprint and stored != spec.fingerprint:
        raise StaleRunError(f"run log {path} was made by another configuration")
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
    from baselines.registry import make_policy
    from slip_env.profiles import make_profile

    env = gym.make("SlipHopper-v0", **dict(spec.env_kwargs))
    try:
        policy = make_policy(spec.policy, env, gains=spec.gains, model_path=spec.model_path)
        columns, termination = run_episode(env, policy, make_profile(spec.profile), spec.seed)
    finally:
        env.close()
    return RunLog(spec, columns, termination)


def _ignore_sigint() -> None:
    # Workers leave Ctrl-C to the parent, which saves what finished and then terminates them.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def prepare_cache_dir(cache_dir: Path) -> None:
    """Create the run cache (marked as the tool's); an existing folder must be one the tool made."""
    foreign = cache_dir.exists() and not (cache_dir / REPORT_MARKER).is_file()
    if foreign and (not cache_dir.is_dir() or any(cache_dir.iterdir())):
        raise OutputError(f"run cache {cache_dir} exists and is not a slip-bench run cache; refusing to use it")
    try:
        cache_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create the run cache {cache_dir} ({exc.strerror})") from exc
    write_marker(cache_dir, "runs")


def run_all(
    specs: Sequence[RunSpec],
    cache_dir: Path,
    *,
    workers: int | None = None,
    progress: bool = True,
    execute: Callable[[RunSpec], RunLog] = _execute,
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


def run_in_pool(
    pending: Sequence[TaskT], execute: Callable[[TaskT], ResultT], finish: Callable[[ResultT], None], workers: int
) -> None:
    """Run ``execute`` on every item of ``pending`` on ``workers`` processes (any picklable tasks).

    ``finish`` runs in this process as each result arrives (a run log, a sweep cell); an exception in
    ``execute`` or ``finish``, or Ctrl-C, terminates every worker at once and propagates.
    """
    done = threading.Event()
    errors: list[BaseException] = []
    remaining = [len(pending)]

    def on_result(result: ResultT) -> None:  # runs in the pool's result thread, as each result arrives
        try:
            finish(result)
        except BaseException as exc:  # a failed save must stop the evaluation, not vanish in a thread
            errors.append(exc)
        remaining[0] -= 1
        if remaining[0] == 0 or errors:
            done.set()

    def on_error(exc: BaseException) -> None:
        errors.append(exc)
        done.set()

    pool = multiprocessing.get_context().Pool(workers, initializer=_ignore_sigint)
    try:
        for task in pending:
            pool.apply_async(execute, (task,), callback=on_result, error_callback=on_error)
        while not done.wait(0.2):  # a timed wait so that Ctrl-C reaches this thread at once
            pass
        if errors:
            raise errors[0]
        pool.close()
    except BaseException:
        pool.terminate()  # SIGTERM to every worker now: no waiting for runs in progress
        raise
    finally:
        pool.join()


def make_specs(
    policies: Iterable[str],
    profile: str,
    seeds: Iterable[int],
    env_kwargs: dict[str, Any] | None = None,
    gains: PolicyConfig | None = None,
    model_path: str | None = None,
) -> list[RunSpec]:
    """Every (policy, seed) pair on one profile, policy-major, each with its :func:`run_fingerprint`."""
    frozen = tuple(sorted((env_kwargs or {}).items()))
    gains = gains if gains is not None else PolicyConfig()
    specs = [RunSpec(p, profile, s, frozen, gains, model_path) for p in policies for s in seeds]
    return [dataclasses.replace(spec, fingerprint=run_fingerprint(spec)) for spec in specs]
