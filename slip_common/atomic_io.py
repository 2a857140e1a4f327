"""Whole-or-nothing writes that never touch what the tool did not make.

A report folder is built in a staging folder beside its target and swapped in whole. On Linux the
swap is one ``renameat2(RENAME_EXCHANGE)``: the old and the new report trade names atomically, so the
target names one whole report at every instant. Where the kernel or file system lacks it, the old
report is renamed aside and the new one renamed in right after (a window of two renames); the next
write to that target renames an orphaned old report back first, so an interrupt there loses nothing.

Every report folder holds :data:`REPORT_MARKER`; that file is how the tool knows a folder is its own.
Anything else at a target (a file, a symlink, a folder of the user's) is refused with
:class:`OutputError`, and even a previous report is replaced only when the caller passes ``force``.
Staging folders carry the writer's process id, so leftovers of a killed writer are removed by the
next write and a live writer's are left alone. Folders and files get the usual permissions (0o777 /
0o666 less the umask), not the 0o700 / 0o600 of ``tempfile``.
"""

from __future__ import annotations

import ctypes
import errno
import json
import os
import shutil
import sys
import uuid
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

#: The file whose presence marks a folder as one the tool wrote (a report, a run cache, a run folder).
REPORT_MARKER = ".slip-bench-report"


class OutputError(ValueError):
    """An output path the tool may not write: a user's file or folder, an unwritable place, a bad name."""


def _umask() -> int:
    # os.umask is the only portable way to read the mask; set it back at once.
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def is_report(path: str | Path) -> bool:
    """True if ``path`` is a real folder (not a symlink) holding :data:`REPORT_MARKER`."""
    path = Path(path)
    return path.is_dir() and not path.is_symlink() and (path / REPORT_MARKER).is_file()


def write_marker(folder: Path, kind: str) -> None:
    """Mark ``folder`` as the tool's (``kind`` says what it holds: report, runs, run, training)."""
    atomic_write_text(folder / REPORT_MARKER, json.dumps({"tool": "slip-bench", "kind": kind}) + "\n")


def _normalise(target: str | Path, what: str) -> Path:
    raw = Path(target)
    if raw.name in ("", ".", ".."):
        raise OutputError(f"{what} must name a folder to write, got {str(target)!r}")
    return Path(os.path.abspath(raw))


def _check_parent(target: Path, what: str) -> None:
    ancestor = target.parent
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise OutputError(f"{what} {target}: {ancestor} is not a folder")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise OutputError(f"{what} {target}: no permission to write in {ancestor}")


def check_output_dir(target: str | Path, *, force: bool = False, what: str = "--out") -> Path:
    """Refuse an output folder the tool may not write; returns its absolute path.

    Allowed: a path that does not exist yet (its first existing ancestor writable), an empty folder,
    and, with ``force``, a folder holding a previous slip-bench report. Refused with
    :class:`OutputError` (nothing touched): a file or symlink, a folder with anything else in it, a
    previous report without ``force``, ``.``/``..``. Why: the caller checks this before any long
    computation, so a refusal costs nothing.
    """
    path = _normalise(target, what)
    _recover_orphan(path)
    if path.is_symlink() or (path.exists() and not path.is_dir()):
        raise OutputError(
            f"{what} {path} is an existing file, not a slip-bench report folder; refusing to replace it "
            "(choose another path)"
        )
    if path.is_dir():
        if is_report(path):
            if not force:
                raise OutputError(f"{what} {path} holds a previous slip-bench report; pass --force to replace it")
        elif any(path.iterdir()):
            raise OutputError(
                f"{what} {path} holds files slip-bench did not write; refusing to replace it "
                "(--force replaces only a previous slip-bench report)"
            )
    _check_parent(path, what)
    return path


def _siblings(target: Path, tag: str) -> list[tuple[Path, int]]:
    """``(path, pid)`` of this target's ``.NAME.TAG-PID-HEX`` siblings."""
    found = []
    if not target.parent.is_dir():
        return found
    prefix = f".{target.name}.{tag}-"
    for entry in target.parent.iterdir():
        if entry.name.startswith(prefix):
            pid_text = entry.name[len(prefix):].split("-", 1)[0]
            if pid_text.isdigit():
                found.append((entry, int(pid_text)))
    return found


def _recover_orphan(target: Path) -> None:
    # Only the fallback swap can leave the target absent with the old report aside: put it back.
    if target.exists() or target.is_symlink():
        return
    for path, pid in _siblings(target, "previous"):
        if not _pid_alive(pid) and is_report(path):
            os.rename(path, target)
            return


def clean_stale_staging(target: str | Path) -> list[Path]:
    """Remove the staging folders of killed writers of ``target``; returns what was removed.

    Only folders named ``.NAME.writing-PID-*`` / ``.NAME.previous-PID-*`` of a process that is gone
    are removed: those names are the tool's and no one else is writing them.
    """
    target = Path(os.path.abspath(target))
    removed = []
    for tag in ("writing", "previous"):
        for path, pid in _siblings(target, tag):
            if pid != os.getpid() and not _pid_alive(pid):
                if path.is_dir() and not path.is_symlink():
                    shutil.rmtree(path, ignore_errors=True)
                else:
                    path.unlink(missing_ok=True)
                removed.append(path)
    return removed


def _staging_name(target: Path, tag: str, suffix: str = "") -> Path:
    return target.with_name(f".{target.name}.{tag}-{os.getpid()}-{uuid.uuid4().hex[:12]}{suffix}")


def _exchange(a: Path, b: Path) -> bool:
    """Atomically swap the names ``a`` and ``b``; False where the platform cannot."""
    if not sys.platform.startswith("linux"):
        return False
    libc = ctypes.CDLL(None, use_errno=True)
    renameat2 = getattr(libc, "renameat2", None)
    if renameat2 is None:
        return False
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    at_fdcwd, rename_exchange = -100, 2
    if renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.EINVAL, errno.ENOSYS, errno.EOPNOTSUPP):
        return False
    raise OSError(code, os.strerror(code), str(a), None, str(b))


def swap_in(staging: Path, target: Path) -> None:
    """Put the finished folder ``staging`` at ``target``, removing what was there (see the module doc)."""
    if not (target.exists() or target.is_symlink()):
        os.rename(staging, target)
        return
    if _exchange(staging, target):
        shutil.rmtree(staging, ignore_errors=True)  # it now holds the old report
        return
    aside = _staging_name(target, "previous")
    os.rename(target, aside)
    os.rename(staging, target)
    shutil.rmtree(aside, ignore_errors=True)


@contextmanager
def atomic_directory(target: str | Path, *, force: bool = False, kind: str = "report") -> Iterator[Path]:
    """Yield a fresh staging folder beside ``target``; on success it replaces ``target`` whole.

    ``target`` must pass :func:`check_output_dir` (else :class:`OutputError`, nothing touched). The
    finished folder gets :data:`REPORT_MARKER`. If the block raises, the staging folder is removed and
    ``target`` (if it existed) is untouched.
    """
    target = check_output_dir(target, force=force)
    clean_stale_staging(target)
    staging = _staging_name(target, "writing")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        os.mkdir(staging)  # mode 0o777 less the umask, unlike tempfile.mkdtemp's 0o700
    except OSError as exc:
        raise OutputError(f"--out {target}: cannot create a folder there ({exc.strerror})") from exc
    try:
        yield staging
        write_marker(staging, kind)
        check_output_dir(target, force=force)  # the target may have changed during the (long) block
        swap_in(staging, target)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise


@contextmanager
def atomic_file(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path`` (same suffix); on success it replaces ``path`` by one rename.

    For writers that take a path (``model.save``, ``imageio``): a crash leaves ``path`` as it was. The
    file gets 0o666 less the umask.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = _staging_name(path, "writing", path.suffix)
    try:
        yield partial
        os.chmod(partial, 0o666 & ~_umask())
        os.replace(partial, path)
    finally:
        partial.unlink(missing_ok=True)


def atomic_write_text(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file in the same folder and a rename."""
    with atomic_file(path) as partial, open(partial, "w") as handle:
        handle.write(text)
        handle.flush()
        os.fsync(handle.fileno())


def claim_output_dir(target: str | Path, *, force: bool = False, kind: str = "run") -> Path:
    """Create (or take back) a folder the tool writes *into* (``slip-bench run``'s report root).

    New or empty folders are created and marked; a folder the tool marked before is reused only with
    ``force``; anything else is refused like :func:`check_output_dir`.
    """
    path = check_output_dir(target, force=force)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"--out {path}: cannot create a folder there ({exc.strerror})") from exc
    write_marker(path, kind)
    return path
