"""The hidden work folders a job keeps beside its ``--out`` until its report is written (a run cache, a sweep journal).

Why one home: every job creates, reuses and removes them by the same rule, so a user's folder of the
same name is never written into or deleted (only one the tool marked, or an empty one).
"""

from __future__ import annotations

import shutil
from pathlib import Path

from slip_common.atomic_io import REPORT_MARKER, OutputError, write_marker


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


def remove_cache(cache_dir: Path) -> None:
    """Delete a run cache, but only one the tool made (it holds the marker, or nothing at all)."""
    if not (cache_dir.exists() or cache_dir.is_symlink()):
        return
    if cache_dir.is_dir() and not cache_dir.is_symlink() and (cache_dir / REPORT_MARKER).is_file():
        shutil.rmtree(cache_dir)
    elif cache_dir.is_dir() and not cache_dir.is_symlink() and not any(cache_dir.iterdir()):
        cache_dir.rmdir()
    else:
        raise OutputError(f"{cache_dir} is not a slip-bench run cache; refusing to remove it")
