"""``slip-bench sweep``: robustness maps, policies x constant target speeds x robot parameters x seeds.

Each *cell* (:class:`evaluation.sweep.sweep_cells.Cell`) is one policy holding one constant target
speed for ``hops`` hops on one robot from ``reset(seed)``; its row of ``sweep.csv``
(:data:`evaluation.sweep.sweep_rows.SWEEP_COLUMNS`) says whether it fell, after how many hops, how well
it tracked the speed and the stance time, and how long the cell took. Every cell is deterministic from
its seed, so the ``local`` and ``ray`` backends (:mod:`evaluation.shared.backends`) give identical
rows except ``wall_time_s``.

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
import time
from collections.abc import Callable
from pathlib import Path

from evaluation.shared.grid_cli import add_grid_job_arguments, chosen_backend
from evaluation.sweep.sweep_cells import execute_cell, make_cells
from evaluation.sweep.sweep_config import SECTIONS, SweepFile, load_sweep_file, with_overrides
from evaluation.sweep.sweep_rows import SWEEP_COLUMNS, Row, SweepOutcome
from slip_common.atomic_io import check_output_dir
from slip_common.config import default_config_path, parse_overrides

DEFAULT_CONFIG = default_config_path("sweep.yaml")


def work_dir_for(out_dir: Path) -> Path:
    """The hidden folder beside ``out_dir`` that holds the journal of a sweep in progress."""
    return out_dir.with_name(f".{out_dir.name}.sweep")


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
    from evaluation.shared.backends import make_backend
    from evaluation.shared.cell_runs import previous_report_rows, run_cells
    from evaluation.shared.model_file import check_model_file
    from evaluation.shared.work_dirs import remove_cache
    from evaluation.sweep.sweep_report import write_sweep_report

    started = time.perf_counter()
    sweep = config.sweep
    if model_path is not None:
        check_model_file(Path(model_path))
    backend = make_backend(sweep.backend, workers=sweep.workers, ray_address=sweep.ray_address)
    out_dir = check_output_dir(out_dir, force=force)
    cells = make_cells(config, None if model_path is None else str(model_path))
    work_dir = work_dir_for(out_dir)
    previous = previous_report_rows(out_dir / "sweep.csv", SWEEP_COLUMNS) if resume else []
    runs = run_cells(
        cells, execute_cell, backend, work_dir, SWEEP_COLUMNS, resume=resume, previous_rows=previous,
        progress=progress, describe=lambda row: f"{row['policy']} {float(row['speed_m_per_s']):g} m/s", on_row=on_cell,
    )
    outcome = SweepOutcome(runs.rows, runs.computed, runs.reused, time.perf_counter() - started, backend.describe(),
                           out_dir)
    write_sweep_report(outcome, config, force=force, command=command)
    remove_cache(work_dir)
    return outcome


def configure_parser(parser: argparse.ArgumentParser) -> None:
    add_grid_job_arguments(parser, job="sweep", default_config=DEFAULT_CONFIG, default_out=Path("reports") / "sweep",
                           sections=SECTIONS)


def run(args: argparse.Namespace) -> int:
    from evaluation.sweep.sweep_report import summary_table

    path = args.config if args.config is not None else DEFAULT_CONFIG
    config = load_sweep_file(path, parse_overrides(args.overrides))
    backend = chosen_backend(args)
    config = with_overrides(config, backend=backend, ray_address=args.ray_address, workers=args.workers)
    outcome = run_sweep(config, args.out, resume=args.resume, force=args.force, progress=not args.no_progress,
                        model_path=args.model)
    print(f"wrote {outcome.out_dir / 'summary.md'} ({len(outcome.rows)} cells, {outcome.computed} run here, "
          f"{outcome.elapsed_s:.0f} s on {outcome.backend})\n")
    print(summary_table(outcome.rows, config))
    return 0
