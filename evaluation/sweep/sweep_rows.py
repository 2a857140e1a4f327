"""A sweep's rows: the columns of ``sweep.csv``, their CSV text, the journal of a sweep in progress, a finished sweep.

A row is one cell's result (:mod:`evaluation.sweep.sweep_cells` makes it) as CSV text, floats as
``repr`` so that a row survives a round trip through the journal exactly. Why a module of its own: the
sweep that writes rows and the report that reads them both depend on it, and on nothing of each other.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import os
import threading
from collections.abc import Sequence
from pathlib import Path

from slip_common.atomic_io import atomic_write_text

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
