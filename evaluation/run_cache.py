"""The run cache: one CSV per finished run, written atomically and read back only if its fingerprint matches."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from evaluation.episode import RunLog
from evaluation.run_spec import LOG_COLUMNS, RunSpec, StaleRunError
from slip_common.atomic_io import REPORT_MARKER, OutputError, atomic_write_text, write_marker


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


def prepare_cache_dir(cache_dir: Path) -> None:
    """Create the run cache (marked as the tool's); an existing folder must be one the tool made."""
    foreign = cache_dir.exists() and not (cache_dir / REPORT_MARKER).is_file()
    if foreign and (not cache_dir.is_dir() or any(cache_dir.iterdir())):
        raise OutputError(f"run cache {cache_dir} exists and is not a slip-bench run cache; refusing to use it")
    try:
        cache_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create the run cache {cache_dir} ({exc.strerror})") from exc
    write_marker(cache_dir, "runs")
