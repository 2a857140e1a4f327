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
from pathlib import Path

from evaluation.shared.grid_cli import add_grid_job_arguments, config_from_args, finished_line
from evaluation.shared.grid_job import GridJob
from evaluation.sweep.sweep_cells import execute_cell, make_cells
from evaluation.sweep.sweep_config import SECTIONS, SweepFile, load_sweep_file, with_overrides
from evaluation.sweep.sweep_rows import SWEEP_COLUMNS, SweepOutcome
from slip_common.config import default_config_path

DEFAULT_CONFIG = default_config_path("sweep.yaml")


def _write_report(outcome: SweepOutcome, config: SweepFile, *, force: bool, command: str) -> None:
    from evaluation.sweep.sweep_report import write_sweep_report

    write_sweep_report(outcome, config, force=force, command=command)


#: The sweep as a grid job (:mod:`evaluation.shared.grid_job`).
SWEEP_JOB = GridJob(
    name="sweep", section="sweep", report_csv="sweep.csv", columns=SWEEP_COLUMNS, make_cells=make_cells,
    execute_cell=execute_cell, write_report=_write_report,
    describe=lambda row: f"{row['policy']} {float(row['speed_m_per_s']):g} m/s",
)


#: Run the sweep of ``config`` on its backend and write its report into ``out_dir``
#: (:meth:`evaluation.shared.grid_job.GridJob.run`: ``resume``, ``force``, ``progress``, ``model_path``,
#: ``on_cell``, ``command``); the journal of a sweep in progress is in ``work_dir_for(out_dir)``.
run_sweep = SWEEP_JOB.run
work_dir_for = SWEEP_JOB.work_dir_for


def configure_parser(parser: argparse.ArgumentParser) -> None:
    add_grid_job_arguments(parser, job="sweep", default_config=DEFAULT_CONFIG, default_out=Path("reports") / "sweep",
                           sections=SECTIONS)


def run(args: argparse.Namespace) -> int:
    from evaluation.sweep.sweep_report import summary_table

    config = config_from_args(args, DEFAULT_CONFIG, load_sweep_file, with_overrides)
    outcome = run_sweep(config, args.out, resume=args.resume, force=args.force, progress=not args.no_progress,
                        model_path=args.model)
    print(finished_line(outcome))
    print(summary_table(outcome.rows, config))
    return 0
