"""Rows of a grid job as CSV text, and the journal of a job in progress (the sweep's, the robustness benchmark's).

A row is one cell's result as CSV text, floats as ``repr`` so that a row survives a round trip through
the journal exactly. Why shared: every grid job must keep its finished cells through a kill by the same
rule, and the rule is subtle (whole lines only, synced, a cut last line dropped).
"""

from __future__ import annotations

import csv
import io
import os
import threading
from collections.abc import Sequence
from pathlib import Path

from slip_common.atomic_io import atomic_write_text

#: A cell's row: column -> its CSV text (floats as ``repr``, so a row survives a round trip exactly).
Row = dict[str, str]


def format_rows(rows: Sequence[Row], columns: Sequence[str]) -> str:
    """``rows`` as CSV text with the ``columns`` header."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, list(columns), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buffer.getvalue()


def parse_rows(text: str, columns: Sequence[str]) -> list[Row]:
    """Rows of a CSV with the ``columns`` header; a line that is not a whole row (a write cut by a kill) is left out.

    Raises ValueError if the header is not ``columns`` (a file of another version or tool).
    """
    columns = tuple(columns)
    lines = text.split("\n")
    complete = lines[:-1]  # the text after the last newline is a cut line (or "")
    if not complete:
        return []
    header = next(csv.reader([complete[0]]))
    if tuple(header) != columns:
        raise ValueError(f"columns {header}, expected {list(columns)}")
    rows = []
    for fields in csv.reader(complete[1:]):
        if len(fields) == len(columns):
            rows.append(dict(zip(columns, fields, strict=True)))
    return rows


class RowJournal:
    """The finished cells of a job in progress: a CSV (header ``columns``) that only grows, one whole line per cell.

    Each row is appended by one ``write`` of the complete line and synced to disk before the cell
    counts as done, so a killed job leaves every finished row readable; a line cut by the kill itself
    is dropped by :func:`parse_rows` and cut off the file before the next append.
    """

    def __init__(self, path: Path, columns: Sequence[str]) -> None:
        self.path = path
        self.columns = tuple(columns)
        self._lock = threading.Lock()

    def read(self) -> list[Row]:
        """The rows on disk; a journal of another version is discarded (its cells will be recomputed)."""
        if not self.path.is_file():
            return []
        text = self.path.read_text()
        try:
            rows = parse_rows(text, self.columns)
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
                atomic_write_text(self.path, format_rows([], self.columns))
            line = format_rows([row], self.columns).split("\n", 1)[1].encode()
            fd = os.open(self.path, os.O_WRONLY | os.O_APPEND)
            try:
                written = os.write(fd, line)
                while written < len(line):  # a short write (rare, e.g. a signal): finish the line
                    written += os.write(fd, line[written:])
                os.fsync(fd)
            finally:
                os.close(fd)
