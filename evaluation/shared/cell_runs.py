"""Run a grid job's cells on a backend with a journal: resume exactly, keep every finished cell through a kill.

The loop the sweep (:mod:`evaluation.sweep`) and the robustness benchmark (:mod:`evaluation.robustness`)
share. A cell is any picklable task with a ``fingerprint`` (everything that determines its row); its
row is appended to the journal in the hidden work folder as soon as it arrives. With ``resume`` the
journal's rows (and a previous report's) whose fingerprint is wanted are reused and only the others
run, so an interrupted job continues where it stopped and ends with the rows of an uninterrupted one.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from tqdm import tqdm

from evaluation.shared.backends import Backend
from evaluation.shared.journal import Row, RowJournal, parse_rows
from evaluation.shared.work_dirs import prepare_cache_dir, remove_cache
from slip_common.atomic_io import is_report

#: The journal's file name inside a job's work folder.
JOURNAL_NAME = "cells.csv"


@dataclasses.dataclass(frozen=True)
class CellRuns:
    """The rows of every cell in the cells' order, how many ran here and how many were reused."""

    rows: list[Row]
    computed: int
    reused: int


def previous_report_rows(report_csv: Path, columns: Sequence[str]) -> list[Row]:
    """The rows of a previous report's CSV (only inside a slip-bench report folder), else none."""
    if not (is_report(report_csv.parent) and report_csv.is_file()):
        return []
    try:
        return parse_rows(report_csv.read_text(), columns)
    except ValueError:
        return []


def run_cells(
    cells: Sequence[Any],
    execute: Callable[[Any], Row],
    backend: Backend,
    work_dir: Path,
    columns: Sequence[str],
    *,
    resume: bool,
    previous_rows: Sequence[Row] = (),
    progress: bool = True,
    describe: Callable[[Row], str] | None = None,
    on_row: Callable[[Row], None] | None = None,
) -> CellRuns:
    """Run every cell not already done on ``backend``; journal each new row in ``work_dir`` at once.

    Without ``resume`` the work folder is emptied first. ``on_row(row)`` is called after each new row is
    saved (an exception from it, KeyboardInterrupt included, stops the job like Ctrl-C). On Ctrl-C or
    an error the journal keeps every finished cell and the exception propagates. The caller writes its
    report from the rows, then removes ``work_dir`` (:func:`evaluation.shared.work_dirs.remove_cache`).
    """
    if not resume:
        remove_cache(work_dir)
    prepare_cache_dir(work_dir)
    journal = RowJournal(work_dir / JOURNAL_NAME, columns)
    wanted = {cell.fingerprint for cell in cells}
    done: dict[str, Row] = {}
    if resume:
        for row in journal.read():
            if row["fingerprint"] in wanted:
                done[row["fingerprint"]] = row
        for row in previous_rows:
            if row["fingerprint"] in wanted and row["fingerprint"] not in done:
                done[row["fingerprint"]] = row
                journal.append(row)  # so that it survives an interruption of this run too
    reused = len(done)
    pending = [cell for cell in cells if cell.fingerprint not in done]
    bar = tqdm(total=len(cells), initial=reused, desc="cells", unit="cell", disable=not progress)

    def finish(row: Row) -> None:
        journal.append(row)
        done[row["fingerprint"]] = row
        if describe is not None:
            bar.set_postfix_str(describe(row))
        bar.update()
        if on_row is not None:
            on_row(row)

    try:
        backend.run(pending, execute, finish)
    except BaseException:
        if not journal.path.is_file():
            remove_cache(work_dir)  # nothing to resume: leave no empty folder behind
        raise
    finally:
        bar.close()
    return CellRuns([done[cell.fingerprint] for cell in cells], len(pending), reused)
