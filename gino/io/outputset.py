"""Output sets: every group of files GINO writes into a folder replaces the previous group
as a whole, or not at all.

The rule (documented for users in ``docs/reference/outputs.md``): after any failure, kill or
full disk, an output folder holds the complete previous set of GINO files or the complete
new set, never a mix, and no staging leftovers once GINO has touched the folder again.

How:

1. *Stage.*  The writer fills ``DIR/.gino-stage.<pid>.<random>/`` (any files: the set is
   whatever the writer put there).  A failure here removes the stage; the folder is
   untouched.
2. *Commit.*  Under a lock on the folder, a manifest (the files, and the files of the
   previous set that the new one drops) is written and fsynced inside the stage, which is
   then renamed to ``DIR/.gino-commit.<generation>``.  That one rename is the commit point:
   before it the old set stands, after it the new set will.
3. *Roll forward.*  The files are renamed into ``DIR`` one by one (each rename atomic), the
   dropped files removed, the record ``DIR/.gino-outputs.json`` (the current set) replaced,
   and the commit folder removed.

A process killed during step 3 leaves a commit folder; the next GINO command that writes to
or reads an output set in that folder (:func:`settle`) first finishes it, so every GINO
reader sees a whole set.  Stages of processes that no longer run, and temporary files of
:mod:`gino.io.atomic` left by killed writers, are removed at the same time.

Tests pause a writer at the named points of :func:`fault_point` (environment variable
``GINO_FAULT_PAUSE``) to kill it there.
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import re
import secrets
import shutil
import sys
import time
from pathlib import Path

from ..errors import ProcessingError

RECORD = ".gino-outputs.json"
_STAGE = ".gino-stage."
_COMMIT = ".gino-commit."
_MANIFEST = ".manifest.json"
#: hidden staging folders of GINO before output sets (never cleaned by those versions)
_LEGACY_STAGE = ".gino-output."
#: temporary files of :mod:`gino.io.atomic`: ``.<name>.gino<pid>.<random>.tmp``; older
#: versions wrote ``.<name>.<8 random>.tmp``
_TMP = re.compile(r"^\.(?P<name>.+)\.gino(?P<pid>\d+)\.[A-Za-z0-9_]+\.tmp$")
_LEGACY_TMP = re.compile(r"^\.(?P<name>.+)\.[A-Za-z0-9_]{8}\.tmp$")
_FULL = (errno.ENOSPC, errno.EDQUOT, errno.EFBIG)


def fault_point(name: str) -> None:
    """Pause forever at ``name`` when ``GINO_FAULT_PAUSE`` names it (fault-injection tests
    kill the process there); the line ``gino-fault-pause: NAME`` on stderr says it arrived."""
    if os.environ.get("GINO_FAULT_PAUSE") == name:
        print(f"gino-fault-pause: {name}", file=sys.stderr, flush=True)
        while True:
            time.sleep(60)


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _fsync_dir(folder: Path) -> None:
    with contextlib.suppress(OSError, AttributeError):
        fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


@contextlib.contextmanager
def _locked(folder: Path):
    """An exclusive lock on the folder itself (no lock file is left behind)."""
    try:
        import fcntl
    except ImportError:   # Windows: renames are still atomic, writers are not serialised
        yield
        return
    fd = os.open(folder, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


def read_record(folder) -> dict:
    """The record of the folder's current set (``files``, ``writer``, ``generation``), or
    an empty set when there is none or it is unreadable."""
    try:
        record = json.loads((Path(folder) / RECORD).read_text("utf-8"))
        files = [str(n) for n in record.get("files", []) if _plain_name(str(n))]
        return {**record, "files": files}
    except (OSError, ValueError, AttributeError, TypeError):
        return {"files": [], "generation": 0}


def _plain_name(name: str) -> bool:
    return bool(name) and "/" not in name and "\\" not in name and name not in (".", "..") \
        and not name.startswith(".")


def clean_temporaries(folder, name: str | None = None) -> None:
    """Remove temporary files of :mod:`gino.io.atomic` whose writer no longer runs (of
    ``name`` only, when given)."""
    with contextlib.suppress(OSError):
        for entry in os.scandir(folder):
            m = _TMP.match(entry.name)
            if m:
                stale = not _alive(int(m["pid"]))
            else:
                m = _LEGACY_TMP.match(entry.name)
                stale = m is not None and entry.is_file(follow_symlinks=False)
            if stale and (name is None or m["name"] == name):
                with contextlib.suppress(OSError):
                    os.unlink(entry.path)


def _roll_forward(folder: Path, commit: Path) -> None:
    try:
        manifest = json.loads((commit / _MANIFEST).read_text("utf-8"))
    except (OSError, ValueError):
        manifest = None   # the manifest goes last but one: every file was already moved
    if manifest is not None:
        files = [n for n in manifest["files"] if _plain_name(n)]
        for i, name in enumerate(files):
            src = commit / name
            if src.exists():
                os.replace(src, folder / name)
            if i == 0:
                fault_point("outputs-moving")
        for name in manifest["remove"]:
            if _plain_name(name) and name not in files:
                with contextlib.suppress(FileNotFoundError):
                    os.unlink(folder / name)
        record = {"files": files, "writer": manifest["writer"],
                  "generation": manifest["generation"], "written_utc": manifest["written_utc"]}
        _write_json(folder / RECORD, record)
        _fsync_dir(folder)
        fault_point("outputs-moved")
    shutil.rmtree(commit, ignore_errors=True)


def _write_json(path: Path, obj) -> None:
    from .atomic import atomic_write
    with atomic_write(path) as f:
        json.dump(obj, f, indent=1)


def _generation(name: str) -> int:
    try:
        return int(name[len(_COMMIT):])
    except ValueError:
        return 0


def _recover(folder: Path) -> None:
    commits = sorted((p for p in folder.glob(_COMMIT + "*") if p.is_dir()),
                     key=lambda p: _generation(p.name))
    for commit in commits:
        _roll_forward(folder, commit)
    for stage in folder.glob(_STAGE + "*"):
        pid = stage.name[len(_STAGE):].split(".")[0]
        if not pid.isdigit() or not _alive(int(pid)):
            shutil.rmtree(stage, ignore_errors=True)
    for stage in folder.glob(_LEGACY_STAGE + "*"):
        shutil.rmtree(stage, ignore_errors=True)
    clean_temporaries(folder)


def settle(folder) -> None:
    """Finish an interrupted commit and remove stale stages in ``folder`` (if it exists)."""
    folder = Path(folder)
    if not folder.is_dir():
        return
    names = os.listdir(folder)
    if not any(n.startswith((_STAGE, _COMMIT, _LEGACY_STAGE)) or n.endswith(".tmp")
               for n in names):
        return
    # a reader on a read-only folder still reads; a writer's commit recovers again, raising
    with contextlib.suppress(OSError), _locked(folder):
        _recover(folder)


def _disk_error(exc: OSError, folder: Path) -> Exception:
    if exc.errno in _FULL:
        return ProcessingError(
            f"no space left on the disk of the output folder {folder} ({exc.strerror}); "
            f"the previous outputs there are untouched: free space or choose another "
            f"folder, then run again")
    if exc.filename is None:
        return OSError(exc.errno, f"{exc.strerror} (writing the outputs in {folder})",
                       str(folder))
    return exc


@contextlib.contextmanager
def output_set(folder, writer: str):
    """Stage a new output set for ``folder`` and commit it when the block ends normally.

    Yields the staging folder: write the files of the set there (plain names, no
    sub-folders).  On an exception the stage is removed and the folder keeps its previous
    set; a full disk is reported as :class:`~gino.errors.ProcessingError` naming the folder.

    Parameters
    ----------
    folder : path-like
        The output folder (created when missing).
    writer : str
        Who writes the set (``"gino process"``), kept in the record.
    """
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        settle(folder)
        stage = folder / f"{_STAGE}{os.getpid()}.{secrets.token_hex(4)}"
        stage.mkdir()
    except OSError as exc:
        raise _disk_error(exc, folder) from None
    try:
        try:
            yield stage
            fault_point("outputs-staged")
            _commit(folder, stage, writer)
        except OSError as exc:
            raise _disk_error(exc, folder) from None
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def _commit(folder: Path, stage: Path, writer: str) -> None:
    files = sorted(e.name for e in os.scandir(stage) if e.is_file() and _plain_name(e.name))
    with _locked(folder):
        _recover(folder)
        previous = read_record(folder)
        generation = int(previous.get("generation", 0)) + 1
        manifest = {"files": files, "remove": [n for n in previous["files"] if n not in files],
                    "writer": writer, "generation": generation,
                    "written_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
        _write_json(stage / _MANIFEST, manifest)
        _fsync_dir(stage)
        commit = folder / f"{_COMMIT}{generation}"
        os.rename(stage, commit)
        _fsync_dir(folder)
        fault_point("outputs-committed")
        _roll_forward(folder, commit)


def disown(path) -> None:
    """Take ``path`` out of its folder's output set (a file written on its own over a
    member of a set, e.g. a project saved from the GUI, is then never removed by a later
    set)."""
    path = Path(path)
    record_path = path.parent / RECORD
    if not record_path.exists():
        return
    with contextlib.suppress(OSError), _locked(path.parent):
        record = read_record(path.parent)
        if path.name in record["files"]:
            record["files"].remove(path.name)
            _write_json(record_path, record)
