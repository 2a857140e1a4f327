"""The run cache: one CSV per finished run, written atomically and read back only if its fingerprint matches."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from evaluation.runs.run_spec import RunLog, RunSpec, StaleRunError
from evaluation.shared.episode import LOG_COLUMNS
from slip_common.atomic_io import atomic_write_text


def write_run_csv(log: RunLog, path: Path) -> None:
    """Write a run's log atomically; the termination is the closing comment line (its absence marks a cut file).

    The first line is ``# fingerprint=...`` (the spec's :func:`run_fingerprint`, empty if unknown).
    """
    buffer = io.StringIO()
    buffer.write(f"# fingerprint={log.spec.fingerprint}\n")
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(LOG_COLUMNS)
    for index in range(log.hops):
        writer.writerow([repr(float(log.columns[name][index])) for name in LOG_COLUMNS])
    buffer.write(f"# termination={log.termination or ''}\n")
    atomic_write_text(path, buffer.getvalue())


def read_run_csv(spec: RunSpec, path: Path) -> RunLog:
    """Read a log written by :func:`write_run_csv`; a file without its closing line is rejected.

    Raises :class:`StaleRunError` if ``spec`` has a fingerprint and the file's differs.
    """
    lines = path.read_text().splitlines()
    if not lines or not lines[-1].startswith("# termination="):
        raise ValueError(f"run log {path} is incomplete (no closing termination line)")
    stored = lines.pop(0).split("=", 1)[1] if lines[0].startswith("# fingerprint=") else ""
    if spec.fingerprint and stored != spec.fingerprint:
        raise StaleRunError(f"run log {path} was made by another configuration")
    termination = lines[-1].split("=", 1)[1] or None
    rows = list(csv.reader(lines[:-1]))
    header, body = rows[0], rows[1:]
    if tuple(header) != LOG_COLUMNS:
        raise ValueError(f"run log {path} has columns {header}, expected {list(LOG_COLUMNS)}")
    data = np.array(body, dtype=float).reshape(len(body), len(header))
    return RunLog(spec, {name: data[:, i] for i, name in enumerate(header)}, termination)
