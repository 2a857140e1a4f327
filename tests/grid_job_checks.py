"""What every grid job must do alike, checked the same way for each (shared by the sweep and robustness tests).

A grid job (``slip-bench sweep``, ``slip-bench robustness``) gives the same rows on the local and the
Ray backend, and an interrupted run keeps its finished cells and resumes to the rows of an
uninterrupted one. Each job's test module calls these checks with its own command, config and columns.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import pytest

from evaluation.shared.journal import RowJournal
from slip_bench.cli import main


def table(path: Path) -> list[dict[str, str]]:
    """The rows of the CSV at ``path``."""
    return list(csv.DictReader(io.StringIO(path.read_text())))


def deterministic(rows: list[dict[str, str]], columns: Sequence[str]) -> list[tuple[str, ...]]:
    """Each row's values of ``columns`` (a job's deterministic columns: all but the wall time)."""
    return [tuple(row[c] for c in columns) for row in rows]


def check_ray_gives_the_local_rows(
    command: str, config_path: Path, reference: Path, out: Path, csv_name: str, columns: Sequence[str]
) -> None:
    """``slip-bench COMMAND --backend ray`` writes the ``columns`` of the local ``reference`` report, and shuts
    down the Ray instance it started."""
    import ray

    assert main([command, "--config", str(config_path), "--backend", "ray", "--out", str(out), "--no-progress"]) == 0
    assert not ray.is_initialized(), f"the Ray instance started for the {command} must be shut down"
    assert deterministic(table(out / csv_name), columns) == deterministic(table(reference / csv_name), columns)
    assert "on ray (local instance, 2 CPUs)" in (out / "summary.md").read_text()


def check_an_interrupted_run_resumes(
    run_job: Callable[..., Any],
    config: Any,
    out: Path,
    work_dir: Path,
    reference_csv: Path,
    journal_columns: Sequence[str],
    columns: Sequence[str],
    cells: int,
) -> None:
    """``run_job`` stopped by Ctrl-C after three cells leaves no report and a journal of the finished cells
    in ``work_dir``; ``resume`` then runs only the others (of ``cells``) and ends with the ``columns`` of
    the uninterrupted ``reference_csv``, the kept cells' rows reused as they were."""
    seen: list[str] = []

    def interrupt_after_three(row: dict[str, str]) -> None:
        seen.append(row["fingerprint"])
        if len(seen) == 3:
            raise KeyboardInterrupt  # what Ctrl-C does in the middle of the run

    with pytest.raises(KeyboardInterrupt):
        run_job(config, out, progress=False, on_cell=interrupt_after_three)
    assert not out.exists(), "no report before the run is complete"
    kept = {row["fingerprint"]: row for row in RowJournal(work_dir / "cells.csv", journal_columns).read()}
    assert set(seen) <= set(kept) and 3 <= len(kept) < cells
    outcome = run_job(config, out, resume=True, progress=False)
    assert (outcome.reused, outcome.computed) == (len(kept), cells - len(kept))
    rows = table(out / reference_csv.name)
    assert deterministic(rows, columns) == deterministic(table(reference_csv), columns)
    for row in rows:  # the kept cells were reused, not run again: their wall times are the first run's
        if row["fingerprint"] in kept:
            assert row["wall_time_s"] == kept[row["fingerprint"]]["wall_time_s"]
    assert not work_dir.exists()
