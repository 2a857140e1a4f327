"""A sweep's rows: the columns of ``sweep.csv``, their CSV text, the journal of a sweep in progress, a finished sweep.

A row is one cell's result (:mod:`evaluation.sweep.sweep_cells` makes it) as CSV text, floats as
``repr`` so that a row survives a round trip through the journal exactly (the text and the journal are
:mod:`evaluation.shared.journal`'s, shared with the other grid jobs). Why a module of its own: the
sweep that writes rows and the report that reads them both depend on it, and on nothing of each other.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from evaluation.shared.cell_outcome import RESULT_COLUMNS
from evaluation.shared.grid_job import GridOutcome
from evaluation.shared.journal import Row, RowJournal, format_rows, parse_rows

__all__ = ["DETERMINISTIC_COLUMNS", "GRID_COLUMNS", "RESULT_COLUMNS", "SWEEP_COLUMNS", "CellJournal", "Row",
           "SweepOutcome", "format_csv", "parse_csv"]

#: The grid coordinates of a cell, in CSV order (SI units).
GRID_COLUMNS: tuple[str, ...] = ("policy", "speed_m_per_s", "leg_rest_length_m", "mass_kg", "seed")
SWEEP_COLUMNS: tuple[str, ...] = (*GRID_COLUMNS, *RESULT_COLUMNS, "fingerprint")
#: The columns that two runs of the same cells must agree on exactly (all but the wall time).
DETERMINISTIC_COLUMNS: tuple[str, ...] = tuple(c for c in SWEEP_COLUMNS if c != "wall_time_s")


def format_csv(rows: Sequence[Row]) -> str:
    """``rows`` as CSV text with the :data:`SWEEP_COLUMNS` header."""
    return format_rows(rows, SWEEP_COLUMNS)


def parse_csv(text: str) -> list[Row]:
    """Rows of a sweep CSV (:func:`evaluation.shared.journal.parse_rows` with :data:`SWEEP_COLUMNS`)."""
    return parse_rows(text, SWEEP_COLUMNS)


class CellJournal(RowJournal):
    """The journal of a sweep in progress (:class:`evaluation.shared.journal.RowJournal` of :data:`SWEEP_COLUMNS`)."""

    def __init__(self, path: Path) -> None:
        super().__init__(path, SWEEP_COLUMNS)


#: A finished sweep: its rows in grid order, what this invocation ran, and how long it took.
SweepOutcome = GridOutcome
