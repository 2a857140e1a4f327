"""``slip-bench sweep``: robustness maps, policies x constant target speeds x robot parameters x seeds.

Each *cell* (:class:`Cell`) is one policy holding one constant target speed
(:class:`slip_env.profiles.ConstantProfile`) for ``hops`` hops on one robot (leg rest length, body
mass: ``SlipHopperEnv`` keyword overrides, which the analytic policies read back from the env) from
``reset(seed)``. Its row of ``sweep.csv`` (:data:`SWEEP_COLUMNS`) says whether it fell, after how many
hops, how well it tracked the speed and the stance time, and how long the cell took. Every cell is
deterministic from its seed, so the ``local`` and ``ray`` backends (:mod:`evaluation.sweep_backends`)
give identical rows except ``wall_time_s``.

Finished cells are appended, one whole line each, to a journal in the hidden work folder
``.NAME.sweep`` beside ``--out`` (the tool's, marked like a run cache); a killed or interrupted sweep
keeps every cell it finished, and ``--resume`` runs only the others (a cell is reused only when its
fingerprint, everything that determines it, is unchanged). The report folder (``sweep.csv`` in the
grid's order, ``summary.md``, one heatmap PNG per policy) is written whole at the end, by the same
rules as ``slip-bench evaluate``: ``--out`` must be new or empty, a previous report is replaced only
with ``--force``, a user's file or folder never.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import hashlib
import io
import json
import math
import os
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from baselines.policies import PolicyConfig
from evaluation.sweep_config import (
    SECTIONS,
    SweepFile,
    load_sweep_file,
    robot_overrides,
    robot_points,
    with_overrides,
)
from slip_common.atomic_io import atomic_write_text, check_output_dir, is_report
from slip_common.config import add_override_argument, default_config_path, parse_overrides

DEFAULT_CONFIG = default_config_path("sweep.yaml")

#: The grid coordinates of a cell, in CSV order (SI units).
GRID_COLUMNS: tuple[str, ...] = ("policy", "speed_m_per_s", "leg_rest_length_m", "mass_kg", "seed")
#: What a cell measured. ``fell`` 0/1; ``termination`` the env's name for the fall ("" if none);
#: ``hops_survived`` the hops finished before the falling one (= ``hops`` if it never fell); speed RMSEs
#: (m/s) against the target over every measured hop and over those after ``settle_hops``;
#: ``stance_time_error`` the mean ``|Ts - Ts_desired| / Ts_desired``; ``sweep_angle_mean_rad`` the mean
#: touchdown + liftoff angle; ``sweep_utilisation`` the mean sweep over ``2 theta_max``; ``wall_time_s``
#: the cell's wall time (env, policy and episode).
RESULT_COLUMNS: tuple[str, ...] = (
    "hops",
    "fell",
    "termination",
    "hops_survived",
    "speed_rmse_m_per_s",
    "speed_rmse_settled_m_per_s",
    "stance_time_error",
    "sweep_angle_mean_rad",
    "sweep_utilisation",
    "wall_time_s",
)
SWEEP_COLUMNS: tuple[str, ...] = (*GRID_COLUMNS, *RESULT_COLUMNS, "fingerprint")
#: The columns that two runs of the same cells must agree on exactly (all but the wall time).
DETERMINISTIC_COLUMNS: tuple[str, ...] = tuple(c for c in SWEEP_COLUMNS if c != "wall_time_s")

#: A cell's row: column -> its CSV text (floats as ``repr``, so a row survives a round trip exactly).
Row = dict[str, str]


@dataclasses.dataclass(frozen=True)
class Cell:
    """One cell of the grid, with everything a worker needs to run it (picklable, for any backend)."""

    policy: str
    speed_m_per_s: float
    leg_rest_length_m: float
    mass_kg: float
    seed: int
    hops: int
    settle_hops: int
    env_kwargs: tuple[tuple[str, Any], ...]
    #: The analytic policies' gains, resolved here: a worker (on another node too) reads no config file.
    gains: PolicyConfig = dataclasses.field(default_factory=PolicyConfig)
    #: A ppo-residual model zip (absolute; it must exist at that path on every worker), None = the shipped one.
    model_path: str | None = None
    #: SHA-256 of everything that determines the cell's row (:func:`make_cells` fills it in).
    fingerprint: str = ""


def make_cells(config: SweepFile, model_path: str | None = None) -> list[Cell]:
    """Every cell of the grid, in report order: policy (as listed), leg length, mass, speed, seed."""
    from evaluation.runner import fingerprint_parts
    from slip_env.config import load_hopper_config

    sweep = config.sweep
    gains = config.gains
    model_path = None if model_path is None else os.path.abspath(model_path)
    robots = [(leg, mass, tuple(sorted(robot_overrides(config, leg, mass).items())))
              for leg, mass in robot_points(config)]
    env_configs = {kwargs: dataclasses.asdict(load_hopper_config(None, dict(kwargs))) for _, _, kwargs in robots}
    cells = []
    for policy in sweep.policies:
        parts = fingerprint_parts(policy, gains, model_path)
        for leg, mass, kwargs in robots:
            for speed in sweep.speeds_m_per_s:
                for seed in sweep.seed_values:
                    identity = {
                        **parts, "env_config": env_configs[kwargs], "speed": speed, "hops": sweep.hops,
                        "settle_hops": sweep.settle_hops, "seed": seed, "columns": SWEEP_COLUMNS,
                    }
                    digest = hashlib.sha256(json.dumps(identity, sort_keys=True, default=repr).encode()).hexdigest()
                    cells.append(Cell(policy, float(speed), float(leg), float(mass), int(seed), sweep.hops,
                                      sweep.settle_hops, kwargs, gains, model_path, digest))
    return cells


def cell_metrics(columns: dict[str, np.ndarray], termination: str | None, settle_hops: int) -> dict[str, Any]:
    """The measured columns of :data:`RESULT_COLUMNS` (no ``hops``, no wall time) from one episode's log."""
    from evaluation.metrics import MetricSettings, episode_metrics

    fell = termination is not None
    metrics = episode_metrics(columns, fell, MetricSettings(settle_hops=settle_hops))
    measured = np.isfinite(columns["forward_speed"]) & np.isfinite(columns["stance_time"])
    sweep = columns["sweep_angle"][measured]
    return {
        "fell": int(fell),
        "termination": termination or "",
        "hops_survived": int(columns["hop"].size) - int(fell),
        "speed_rmse_m_per_s": metrics["speed_rmse"],
        "speed_rmse_settled_m_per_s": metrics["speed_rmse_settled"],
        "stance_time_error": metrics["stance_time_error"],
        "sweep_angle_mean_rad": float(np.mean(sweep)) if sweep.size else math.nan,
        "sweep_utilisation": metrics["sweep_utilisation"],
    }


def _text(value: Any) -> str:
    if isinstance(value, str):
        return value
    if isinstance(value, (bool, int, np.integer)):
        return str(int(value))
    return repr(float(value))


def execute_cell(cell: Cell) -> Row:
    """Run one cell in this process (a backend's worker) and return its row of :data:`SWEEP_COLUMNS`."""
    import gymnasium as gym

    import slip_env  # noqa: F401  (registers the env in a fresh worker)
    from baselines.registry import LEARNED_POLICIES, make_policy
    from evaluation.runner import run_episode
    from slip_env.profiles import ConstantProfile

    if cell.policy in LEARNED_POLICIES:
        import torch

        # One cell is one core's work: the policy's small MLP gains nothing from threads, and torch's default
        # (a thread per core in every worker) oversubscribes the cores. Results do not depend on it.
        torch.set_num_threads(1)
    started = time.perf_counter()
    env = gym.make("SlipHopper-v0", **dict(cell.env_kwargs))
    try:
        policy = make_policy(cell.policy, env, gains=cell.gains, model_path=cell.model_path)
        columns, termination = run_episode(env, policy, ConstantProfile(cell.speed_m_per_s, cell.hops), cell.seed)
    finally:
        env.close()
    values = {
        "policy": cell.policy, "speed_m_per_s": cell.speed_m_per_s, "leg_rest_length_m": cell.leg_rest_length_m,
        "mass_kg": cell.mass_kg, "seed": cell.seed, "hops": cell.hops,
        **cell_metrics(columns, termination, cell.settle_hops),
        "wall_time_s": time.perf_counter() - started, "fingerprint": cell.fingerprint,
    }
    return {name: _text(values[name]) for name in SWEEP_COLUMNS}


def format_csv(rows: Sequence[Row]) -> str:
    """``rows`` as CSV text with the :data:`SWEEP_COLUMNS` header."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, SWEEP_COLUMNS, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buffer.getvalue()


def parse_csv(text: str) -> list[Row]:
    """Rows of a sweep CSV; a line that is not a whole row (a write cut by a kill) is left out.

    Raises ValueError if the header is not :data:`SWEEP_COLUMNS` (a file of another version or tool).
    """
    lines = text.split("\n")
    complete = lines[:-1]  # the text after the last newline is a cut line (or "")
    if not complete:
        return []
    header = next(csv.reader([complete[0]]))
    if tuple(header) != SWEEP_COLUMNS:
        raise ValueError(f"columns {header}, expected {list(SWEEP_COLUMNS)}")
    rows = []
    for fields in csv.reader(complete[1:]):
        if len(fields) == len(SWEEP_COLUMNS):
            rows.append(dict(zip(SWEEP_COLUMNS, fields, strict=True)))
    return rows


class CellJournal:
    """The finished cells of a sweep in progress: a CSV that only grows, one whole line per cell.

    Each row is appended by one ``write`` of the complete line and synced to disk before the cell
    counts as done, so a killed sweep leaves every finished row readable; a line cut by the kill itself
    is dropped by :func:`parse_csv` and cut off the file before the next append.
    """

    def __init__(self, path: Path) -> None:
        self.path = path
        self._lock = threading.Lock()

    def read(self) -> list[Row]:
        """The rows on disk; a journal of another version is discarded (its cells will be recomputed)."""
        if not self.path.is_file():
            return []
        text = self.path.read_text()
        try:
            rows = parse_csv(text)
        except ValueError:
            self.path.unlink()
            return []
        if not text.endswith("\n"):  # a cut last line: drop it so that the next append starts a line
            with open(self.path, "r+b") as handle:
                handle.truncate(len(text[: text.rfind("\n") + 1].encode()))
        return rows

    def append(self, row: Row) -> None:
        """Add one row durably (creating the file with its header first)."""
        with self._lock:
            if not self.path.is_file():
                atomic_write_text(self.path, format_csv([]))
            line = format_csv([row]).split("\n", 1)[1].encode()
            fd = os.open(self.path, os.O_WRONLY | os.O_APPEND)
            try:
                written = os.write(fd, line)
                while written < len(line):  # a short write (rare, e.g. a signal): finish the line
                    written += os.write(fd, line[written:])
                os.fsync(fd)
            finally:
                os.close(fd)


@dataclasses.dataclass(frozen=True)
class SweepOutcome:
    """A finished sweep: its rows in grid order, what this invocation ran, and how long it took."""

    rows: list[Row]
    computed: int
    reused: int
    elapsed_s: float
    backend: str
    out_dir: Path


def work_dir_for(out_dir: Path) -> Path:
    """The hidden folder beside ``out_dir`` that holds the journal of a sweep in progress."""
    return out_dir.with_name(f".{out_dir.name}.sweep")


def _previous_rows(out_dir: Path) -> list[Row]:
    """The rows of a previous sweep report at ``out_dir`` (for ``--resume --force``), else none."""
    path = out_dir / "sweep.csv"
    if not (is_report(out_dir) and path.is_file()):
        return []
    try:
        return parse_csv(path.read_text())
    except ValueError:
        return []


def run_sweep(
    config: SweepFile,
    out_dir: Path,
    *,
    resume: bool = False,
    force: bool = False,
    progress: bool = True,
    model_path: str | Path | None = None,
    on_cell: Callable[[Row], None] | None = None,
    command: str = "slip-bench sweep",
) -> SweepOutcome:
    """Run the sweep of ``config`` on its backend and write its report into ``out_dir``.

    Raises :class:`slip_common.atomic_io.OutputError` before any cell if ``out_dir`` may not be written.
    With ``resume`` the cells of the journal (and of a previous report at ``out_dir``, which ``force``
    then replaces) whose fingerprint matches are reused; without it the sweep starts afresh.
    ``on_cell(row)`` is called after each new row is saved (for progress hooks; an exception from it,
    KeyboardInterrupt included, stops the sweep like Ctrl-C). On Ctrl-C or an error the journal keeps
    every finished cell and the exception propagates.
    """
    from evaluation.commands import check_model_file, remove_cache
    from evaluation.runner import prepare_cache_dir
    from evaluation.sweep_backends import make_backend
    from evaluation.sweep_report import write_sweep_report

    started = time.perf_counter()
    sweep = config.sweep
    if model_path is not None:
        check_model_file(Path(model_path))
    backend = make_backend(sweep.backend, workers=sweep.workers, ray_address=sweep.ray_address)
    out_dir = check_output_dir(out_dir, force=force)
    cells = make_cells(config, None if model_path is None else str(model_path))
    work_dir = work_dir_for(out_dir)
    if not resume:
        remove_cache(work_dir)
    prepare_cache_dir(work_dir)
    journal = CellJournal(work_dir / "cells.csv")
    wanted = {cell.fingerprint for cell in cells}
    done: dict[str, Row] = {}
    if resume:
        for row in journal.read():
            if row["fingerprint"] in wanted:
                done[row["fingerprint"]] = row
        for row in _previous_rows(out_dir):
            if row["fingerprint"] in wanted and row["fingerprint"] not in done:
                done[row["fingerprint"]] = row
                journal.append(row)  # so that it survives an interruption of this run too
    reused = len(done)
    pending = [cell for cell in cells if cell.fingerprint not in done]
    bar = tqdm(total=len(cells), initial=reused, desc="cells", unit="cell", disable=not progress)

    def finish(row: Row) -> None:
        journal.append(row)
        done[row["fingerprint"]] = row
        bar.set_postfix_str(f"{row['policy']} {float(row['speed_m_per_s']):g} m/s")
        bar.update()
        if on_cell is not None:
            on_cell(row)

    try:
        backend.run(pending, execute_cell, finish)
    except BaseException:
        if not journal.path.is_file():
            remove_cache(work_dir)  # nothing to resume: leave no empty folder behind
        raise
    finally:
        bar.close()
    rows = [done[cell.fingerprint] for cell in cells]
    outcome = SweepOutcome(rows, len(pending), reused, time.perf_counter() - started, backend.describe(), out_dir)
    write_sweep_report(outcome, config, force=force, command=command)
    remove_cache(work_dir)
    return outcome


def configure_parser(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", type=Path, default=None, help=f"sweep YAML (default: {DEFAULT_CONFIG})")
    parser.add_argument("--backend", choices=("local", "ray"), default=None, help="where cells run (default: config)")
    parser.add_argument("--ray-address", default=None,
                        help="a running Ray cluster (auto, HOST:6379, ray://HOST:10001); implies --backend ray")
    parser.add_argument("--workers", type=int, default=None,
                        help="local processes, or CPUs of the Ray instance started here (default: config)")
    parser.add_argument("--out", type=Path, default=Path("reports") / "sweep",
                        help="report folder (default: reports/sweep)")
    parser.add_argument("--resume", action="store_true", help="reuse the finished cells of an interrupted sweep")
    parser.add_argument("--force", action="store_true", help="replace a previous slip-bench report at --out")
    parser.add_argument("--model", type=Path, default=None, help="ppo-residual model zip (default: the shipped one)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_override_argument(parser, SECTIONS)


def run(args: argparse.Namespace) -> int:
    from evaluation.sweep_report import summary_table

    path = args.config if args.config is not None else DEFAULT_CONFIG
    config = load_sweep_file(path, parse_overrides(args.overrides))
    backend = args.backend or ("ray" if args.ray_address else None)
    config = with_overrides(config, backend=backend, ray_address=args.ray_address, workers=args.workers)
    outcome = run_sweep(config, args.out, resume=args.resume, force=args.force, progress=not args.no_progress,
                        model_path=args.model)
    print(f"wrote {outcome.out_dir / 'summary.md'} ({len(outcome.rows)} cells, {outcome.computed} run here, "
          f"{outcome.elapsed_s:.0f} s on {outcome.backend})\n")
    print(summary_table(outcome.rows, config))
    return 0
