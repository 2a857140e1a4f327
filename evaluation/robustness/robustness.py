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
from pathlib import Path

from evaluation.robustness.robustness_cells import ROBUSTNESS_COLUMNS, execute_cell, make_cells
from evaluation.robustness.robustness_config import SECTIONS, RobustnessFile, load_robustness_file, with_overrides
from evaluation.robustness.robustness_report import RobustnessOutcome
from evaluation.shared.grid_cli import add_grid_job_arguments, config_from_args, finished_line
from evaluation.shared.grid_job import GridJob
from slip_common.config import ConfigError, default_config_path

DEFAULT_CONFIG = default_config_path("robustness.yaml")
#: The statistics preset ``--full`` selects: >= 200 paired runs per policy at each verdict point.
FULL_CONFIG = default_config_path("robustness_full.yaml")


def _write_report(outcome: RobustnessOutcome, config: RobustnessFile, *, force: bool, command: str) -> None:
    from evaluation.robustness.robustness_report import write_robustness_report

    write_robustness_report(outcome, config, force=force, command=command)


#: The robustness benchmark as a grid job (:mod:`evaluation.shared.grid_job`).
ROBUSTNESS_JOB = GridJob(
    name="robustness", section="robustness", report_csv="robustness.csv", columns=ROBUSTNESS_COLUMNS,
    make_cells=make_cells, execute_cell=execute_cell, write_report=_write_report,
    describe=lambda row: f"{row['policy']} {row['disturbance']} {float(row['magnitude']):g}",
)


#: Run the benchmark of ``config`` on its backend and write its report into ``out_dir``
#: (:meth:`evaluation.shared.grid_job.GridJob.run`: ``resume``, ``force``, ``progress``, ``model_path``,
#: ``on_cell``, ``command``); the journal of a benchmark in progress is in ``work_dir_for(out_dir)``.
run_robustness = ROBUSTNESS_JOB.run
work_dir_for = ROBUSTNESS_JOB.work_dir_for


def configure_parser(parser: argparse.ArgumentParser) -> None:
    add_grid_job_arguments(
        parser, job="robustness run", default_config=DEFAULT_CONFIG, default_out=Path("reports") / "robustness",
        sections=SECTIONS,
    )
    parser.add_argument("--full", action="store_true",
                        help=f"the statistics preset: --config {FULL_CONFIG} (>= 200 paired runs per verdict point)")


def run(args: argparse.Namespace) -> int:
    from evaluation.robustness.robustness_report import verdict_table
    from evaluation.robustness.robustness_stats import summary

    if getattr(args, "full", False):
        if args.config is not None:
            raise ConfigError(f"--full is --config {FULL_CONFIG}; give one of --full and --config {args.config}")
        args.config = FULL_CONFIG
    config = config_from_args(args, DEFAULT_CONFIG, load_robustness_file, with_overrides)
    outcome = run_robustness(config, args.out, resume=args.resume, force=args.force, progress=not args.no_progress,
                             model_path=args.model)
    print(finished_line(outcome))
    print(verdict_table(summary(outcome.rows, config), config))
    print(f"\nwall time: {outcome.elapsed_s:.1f} s")
    return 0
