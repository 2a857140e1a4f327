"""``slip-bench robustness``: every policy under uneven ground, pushes, sensing noise and an inexact spring.

Each cell (:class:`evaluation.robustness.robustness_cells.Cell`) is one policy at one constant target
speed under one disturbance at one magnitude with one seed. It runs on the sweep's machinery, shared in
:mod:`evaluation.shared`: the ``local`` or ``ray`` backend (identical rows but the wall time), a journal
in the hidden work folder ``.NAME.robustness`` beside ``--out`` that keeps every finished cell through a
kill, ``--resume`` that runs only the others (a cell is reused only when its fingerprint is unchanged),
and a report folder written whole at the end (``--out`` must be new or empty; a previous report is
replaced only with ``--force``, a user's file or folder never).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from pathlib import Path

from evaluation.robustness.robustness_cells import ROBUSTNESS_COLUMNS, execute_cell, make_cells
from evaluation.robustness.robustness_config import SECTIONS, RobustnessFile, load_robustness_file, with_overrides
from evaluation.robustness.robustness_report import RobustnessOutcome
from evaluation.shared.grid_cli import add_grid_job_arguments, chosen_backend
from evaluation.shared.journal import Row
from slip_common.atomic_io import check_output_dir
from slip_common.config import default_config_path, parse_overrides

DEFAULT_CONFIG = default_config_path("robustness.yaml")


def work_dir_for(out_dir: Path) -> Path:
    """The hidden folder beside ``out_dir`` that holds the journal of a benchmark in progress."""
    return out_dir.with_name(f".{out_dir.name}.robustness")


def run_robustness(
    config: RobustnessFile,
    out_dir: Path,
    *,
    resume: bool = False,
    force: bool = False,
    progress: bool = True,
    model_path: str | Path | None = None,
    on_cell: Callable[[Row], None] | None = None,
    command: str = "slip-bench robustness",
) -> RobustnessOutcome:
    """Run the benchmark of ``config`` on its backend and write its report into ``out_dir``.

    Raises :class:`slip_common.atomic_io.OutputError` before any cell if ``out_dir`` may not be written.
    With ``resume`` the cells of the journal (and of a previous report at ``out_dir``, which ``force``
    then replaces) whose fingerprint matches are reused. ``on_cell(row)`` is called after each new row
    is saved. On Ctrl-C or an error the journal keeps every finished cell and the exception propagates.
    """
    from evaluation.robustness.robustness_report import write_robustness_report
    from evaluation.shared.backends import make_backend
    from evaluation.shared.cell_runs import previous_report_rows, run_cells
    from evaluation.shared.model_file import check_model_file
    from evaluation.shared.work_dirs import remove_cache

    started = time.perf_counter()
    grid = config.robustness
    if model_path is not None:
        check_model_file(Path(model_path))
    backend = make_backend(grid.backend, workers=grid.workers, ray_address=grid.ray_address)
    out_dir = check_output_dir(out_dir, force=force)
    cells = make_cells(config, None if model_path is None else str(model_path))
    work_dir = work_dir_for(out_dir)
    previous = previous_report_rows(out_dir / "robustness.csv", ROBUSTNESS_COLUMNS) if resume else []
    runs = run_cells(
        cells, execute_cell, backend, work_dir, ROBUSTNESS_COLUMNS, resume=resume, previous_rows=previous,
        progress=progress, on_row=on_cell,
        describe=lambda row: f"{row['policy']} {row['disturbance']} {float(row['magnitude']):g}",
    )
    outcome = RobustnessOutcome(runs.rows, runs.computed, runs.reused, time.perf_counter() - started,
                                backend.describe(), out_dir)
    write_robustness_report(outcome, config, force=force, command=command)
    remove_cache(work_dir)
    return outcome


def configure_parser(parser: argparse.ArgumentParser) -> None:
    add_grid_job_arguments(
        parser, job="robustness run", default_config=DEFAULT_CONFIG, default_out=Path("reports") / "robustness",
        sections=SECTIONS,
    )


def run(args: argparse.Namespace) -> int:
    from evaluation.robustness.robustness_report import verdict_table
    from evaluation.robustness.robustness_stats import summary

    path = args.config if args.config is not None else DEFAULT_CONFIG
    config = load_robustness_file(path, parse_overrides(args.overrides))
    backend = chosen_backend(args)
    config = with_overrides(config, backend=backend, ray_address=args.ray_address, workers=args.workers)
    outcome = run_robustness(config, args.out, resume=args.resume, force=args.force, progress=not args.no_progress,
                             model_path=args.model)
    print(f"wrote {outcome.out_dir / 'summary.md'} ({len(outcome.rows)} cells, {outcome.computed} run here, "
          f"{outcome.elapsed_s:.0f} s on {outcome.backend})\n")
    print(verdict_table(summary(outcome.rows, config), config))
    return 0
