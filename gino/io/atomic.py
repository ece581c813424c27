"""Atomic file writes: a crash or a full disk never leaves a half-written output.

Write to a temporary file in the destination folder, flush and fsync it, then rename it
over the destination (atomic on POSIX and Windows for files on one volume).  The temporary
name carries the writer's process id, so the temporaries of a killed writer are recognised
and removed by the next write of the same file (and by :func:`gino.io.outputset.settle`).
Groups of files that belong together go through :mod:`gino.io.outputset`.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path


def _read_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


# mkstemp creates files readable by the owner only; outputs get the usual permissions
_FILE_MODE = 0o666 & ~_read_umask()


def _temporary(path: Path) -> tuple[int, str]:
    from .outputset import clean_temporaries
    path.parent.mkdir(parents=True, exist_ok=True)
    clean_temporaries(path.parent, path.name)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.gino{os.getpid()}.", suffix=".tmp",
                               dir=path.parent)
    os.chmod(tmp, _FILE_MODE)
    return fd, tmp


@contextlib.contextmanager
def atomic_write(path, mode: str = "w", encoding: str | None = "utf-8", newline: str | None = None):
    """Context manager yielding a file object whose content replaces ``path`` on success.

    On any exception inside the block the temporary file is removed and ``path`` is left
    as it was.  ``mode`` is ``"w"`` (text) or ``"wb"`` (binary).
    """
    path = Path(path)
    fd, tmp = _temporary(path)
    try:
        if "b" in mode:
            f = os.fdopen(fd, mode)
        else:
            f = os.fdopen(fd, mode, encoding=encoding, newline=newline)
        with f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


@contextlib.contextmanager
def atomic_path(path, fault_point_name: str | None = None):
    """Yield a temporary path to write (e.g. with h5py) that is renamed to ``path`` on
    success.  ``fault_point_name`` names the :func:`~gino.io.outputset.fault_point` between
    the complete temporary file and the rename."""
    from .outputset import fault_point
    path = Path(path)
    fd, tmp = _temporary(path)
    os.close(fd)
    try:
        yield Path(tmp)
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        if fault_point_name:
            fault_point(fault_point_name)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
