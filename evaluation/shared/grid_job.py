"""A grid job from config to report folder (the sweep's, the robustness benchmark's): one sequence of steps.

Why one home: every grid job checks ``--model`` and ``--out`` before any cell, runs its cells with a
journal in the hidden work folder ``.NAME.JOB`` beside ``--out`` (:mod:`evaluation.shared.cell_runs`),
writes its report whole and only then removes the journal; a job only says what its cells, rows and
report are (:class:`GridJob`).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from evaluation.shared.journal import Row


@dataclasses.dataclass(frozen=True)
class GridOutcome:
    """A finished grid job: its rows in grid order, what this invocation ran, and how long it took.

    ``computed`` cells ran here and ``reused`` came from a journal or a previous report; ``elapsed_s``
    is the invocation's wall time, ``backend`` the backend's description, ``out_dir`` the report folder.
    """

    rows: list[Row]
    computed: int
    reused: int
    elapsed_s: float
    backend: str
    out_dir: Path


@dataclasses.dataclass(frozen=True)
class GridJob:
    """What makes one grid job: its name, its grid section, its report CSV and columns, its cells and its report.

    ``section`` is the config's attribute that holds the grid (its ``backend``, ``workers`` and
    ``ray_address``); ``make_cells(config, model_path)`` lists every cell (each with a ``fingerprint``);
    ``execute_cell(cell)`` runs one in a backend's worker; ``describe(row)`` is the progress bar's note;
    ``write_report(outcome, config, force=..., command=...)`` writes the report folder whole.
    """

    name: str
    section: str
    report_csv: str
    columns: tuple[str, ...]
    make_cells: Callable[[Any, str | None], Sequence[Any]]
    execute_cell: Callable[[Any], Row]
    describe: Callable[[Row], str]
    write_report: Callable[..., None]

    def work_dir_for(self, out_dir: Path) -> Path:
        """The hidden folder ``.NAME.JOB`` beside ``out_dir`` that holds the journal of the job in progress."""
        return out_dir.with_name(f".{out_dir.name}.{self.name}")

    def run(
        self,
        config: Any,
        out_dir: Path,
        *,
        resume: bool = False,
        force: bool = False,
        progress: bool = True,
        model_path: str | Path | None = None,
        on_cell: Callable[[Row], None] | None = None,
        command: str | None = None,
    ) -> GridOutcome:
        """Run the cells of ``config`` on the backend its grid section names and write the report into ``out_dir``.

        Raises :class:`slip_common.atomic_io.OutputError` before any cell if ``out_dir`` may not be written,
        and :class:`slip_common.config.ConfigError` if ``model_path`` is no model zip. With ``resume`` the
        cells of the journal (and of a previous report at ``out_dir``, which ``force`` then replaces) whose
        fingerprint matches are reused; without it the job starts afresh. ``on_cell(row)`` is called after
        each new row is saved (for progress hooks; an exception from it, KeyboardInterrupt included, stops
        the job like Ctrl-C). On Ctrl-C or an error the journal keeps every finished cell and the exception
        propagates. ``command`` (default ``slip-bench NAME``) is what the report says made it.
        """
        from evaluation.shared.backends import make_backend
        from evaluation.shared.cell_runs import previous_report_rows, run_cells
        from evaluation.shared.model_file import check_model_file
        from evaluation.shared.work_dirs import remove_cache
        from slip_common.atomic_io import check_output_dir

        started = time.perf_counter()
        grid = getattr(config, self.section)
        if model_path is not None:
            check_model_file(Path(model_path))
        backend = make_backend(grid.backend, workers=grid.workers, ray_address=grid.ray_address)
        out_dir = check_output_dir(out_dir, force=force)
        cells = self.make_cells(config, None if model_path is None else str(model_path))
        work_dir = self.work_dir_for(out_dir)
        previous = previous_report_rows(out_dir / self.report_csv, self.columns) if resume else []
        runs = run_cells(
            cells, self.execute_cell, backend, work_dir, self.columns, resume=resume, previous_rows=previous,
            progress=progress, describe=self.describe, on_row=on_cell,
        )
        outcome = GridOutcome(runs.rows, runs.computed, runs.reused, time.perf_counter() - started,
                              backend.describe(), out_dir)
        self.write_report(outcome, config, force=force, command=command or f"slip-bench {self.name}")
        remove_cache(work_dir)
        return outcome
