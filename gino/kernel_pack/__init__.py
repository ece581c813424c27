"""Compiled kernels shipped with the package: the first run loads instead of compiling.

The first run after an installation spends a minute or more compiling the numerical
kernels (:mod:`gino.kernel_cache`).  The platform wheel (``tools/build_wheel.py``) carries
them already compiled, as a *kernel pack* in ``gino/_kernel_pack/``: numba's cache files of
the runs users start with, and a ``manifest.json`` saying what they were built with.

:mod:`gino.kernel_pack.build` makes a pack (``python -m gino.kernel_pack build DIR``).

:func:`unpack` (``import gino`` calls it, after :func:`gino.kernel_cache.install`) copies
a shipped pack into the kernel folder of this process (:func:`gino.kernel_cache.location`,
under the names numba's locator for that folder expects), once per package stamp (a marker
file), when the manifest matches this process: the package stamp, numba's and llvmlite's
versions, the Python implementation and version, the platform, and the CPU target in force
(:mod:`gino.cpu_target`).  Anything else -- no pack, a mismatch, an I/O error -- means no
pack: the first run compiles as without one.  Files are written under a temporary name and
renamed, a kernel's data files before its index, so a process starting at the same time
never reads half a file nor an index whose data are not there.  A kernel already compiled
in that folder for this very package is left as it is.  The environment variable
``GINO_KERNEL_PACK`` names another pack folder (the tests use it).
"""

from __future__ import annotations

import json
import os
import pickle
import platform
import shutil
import sys
import sysconfig
import tempfile
from pathlib import Path

from .. import kernel_cache

#: The package folder as Python imported it (numba names cache folders after that path,
#: not after the resolved one).
SOURCE_DIR = Path(os.path.dirname(os.path.abspath(kernel_cache.__file__)))
#: Where the platform wheel carries its pack.
SHIPPED = SOURCE_DIR / "_kernel_pack"
MANIFEST = "manifest.json"
#: The environment variable naming a pack folder in place of :data:`SHIPPED`.
PACK_ENV = "GINO_KERNEL_PACK"
FORMAT = 1


def target() -> dict:
    """What this process compiles with, as a pack's manifest records it."""
    import llvmlite
    import numba
    from llvmlite import binding
    from numba.core import codegen, config
    features = config.CPU_FEATURES
    if features is None:
        features = codegen.get_host_cpu_features()
    return {
        "format": FORMAT,
        "package_stamp": kernel_cache.package_stamp().hex(),
        "numba": numba.__version__,
        "llvmlite": llvmlite.__version__,
        "python": sys.implementation.cache_tag,
        "platform": sysconfig.get_platform(),
        "machine": platform.machine(),
        "cpu_name": config.CPU_NAME or binding.get_host_cpu_name(),
        "cpu_features": features,
    }


def _read_index(path: Path):
    """(numba version, stamp, overloads) of a numba index file."""
    with open(path, "rb") as f:
        version = pickle.load(f)
        stamp, overloads = pickle.loads(f.read())
    return version, stamp, overloads


def pack_folder() -> Path:
    """The pack this process would use: ``GINO_KERNEL_PACK`` or the shipped one."""
    return Path(os.environ[PACK_ENV]) if os.environ.get(PACK_ENV) else SHIPPED


def matches(manifest: dict) -> bool:
    """True when a pack of ``manifest`` loads in this process (module docstring)."""
    here = target()
    return all(manifest.get(key) == value for key, value in here.items())


def _cache_folder(kind: str, source_folder: Path) -> Path:
    """The folder numba's locator of ``kind`` (:class:`gino.kernel_cache.CacheLocation`)
    keeps the kernels of ``source_folder``'s modules in."""
    locator = {"NUMBA_CACHE_DIR": kernel_cache.UserProvidedLocator,
               "package": kernel_cache.InTreeLocator,
               "user": kernel_cache.UserFolderLocator,
               "temporary": kernel_cache.TemporaryFolderLocator}[kind]
    # a locator reads its function's first line number only
    return Path(locator(_cache_folder, str(source_folder / "__init__.py")).get_cache_path())


def _marker(kind: str, stamp: str) -> Path:
    return _cache_folder(kind, SOURCE_DIR) / f"gino-kernel-pack-{stamp[:16]}"


def _copy(src: Path, dst: Path) -> None:
    """``src`` to ``dst`` under a temporary name, then renamed (atomic on one file
    system)."""
    dst.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=dst.parent, prefix=f".{dst.name}.")
    try:
        with os.fdopen(fd, "wb") as f, open(src, "rb") as s:
            shutil.copyfileobj(s, f)
        os.replace(tmp, dst)
    except BaseException:
        os.unlink(tmp)
        raise


def _current(index: Path, manifest: dict) -> bool:
    """True when ``index`` exists and was written for this package by this numba."""
    try:
        version, stamp, _ = _read_index(index)
    except Exception:  # noqa: BLE001 - absent or unreadable: replaced by the pack's
        return False
    return version == manifest["numba"] and stamp == bytes.fromhex(manifest["package_stamp"])


def unpack() -> bool:
    """Copy the pack into this process's kernel folder when it fits and is not there yet
    (module docstring); True when it copied.  Never raises."""
    try:
        return _unpack(pack_folder())
    except Exception:  # noqa: BLE001 - no usable pack: the first run compiles
        return False


def _unpack(pack: Path) -> bool:
    manifest_file = pack / MANIFEST
    if not manifest_file.is_file():
        return False
    manifest = json.loads(manifest_file.read_text())
    kind = kernel_cache.location().kind
    marker = _marker(kind, manifest["package_stamp"])
    if marker.exists() or not matches(manifest):
        return False
    for kernel in manifest["kernels"]:
        rel_folder, name = kernel["index"].rsplit("/", 1)
        folder = _cache_folder(kind, SOURCE_DIR / rel_folder)
        if _current(folder / name, manifest):
            continue            # compiled here already: its data files are its own
        for data in kernel["data"]:
            _copy(pack / "files" / data, folder / data.rsplit("/", 1)[1])
        _copy(pack / "files" / kernel["index"], folder / name)
    marker.parent.mkdir(parents=True, exist_ok=True)
    marker.touch()
    return True
