"""Where the compiled numba kernels of GINO are kept between runs.

Every kernel is compiled at its first call and kept on disk (``cache=True``), so only the
first run after an installation or an upgrade compiles.  numba's own rule for the folder
is ``NUMBA_CACHE_DIR`` when set, else ``__pycache__`` beside the source file when writable,
else ``~/.cache/numba``; when none is writable it refuses to import the module
(``RuntimeError: cannot cache function ...: no locator available``).  For GINO's modules
the order is:

1. ``NUMBA_CACHE_DIR`` when set (numba's rule, for every numba user in the process);
2. the package folder (``__pycache__`` beside each module) when writable: a venv, a
   per-user installation, a checkout;
3. the ``kernels`` folder in GINO's per-user cache folder
   (:func:`platformdirs.user_cache_dir`: ``$XDG_CACHE_HOME/gino`` or ``~/.cache/gino`` on
   Linux, ``~/Library/Caches/gino`` on macOS, ``%LOCALAPPDATA%\\gino\\Cache`` on Windows):
   a system-wide or read-only installation;
4. else a temporary folder of this process, removed when it exits: the kernels work but
   are compiled again by every process (as matplotlib does with its cache).
   :func:`location` says so, and the ``gino`` command prints it as one warning line.

:func:`install` adds the locators of steps 3 and 4 to numba (for GINO's source files only);
``gino/__init__.py`` calls it before any kernel is defined, and then
:func:`gino.kernel_pack.unpack`, which fills the folder of :func:`location` from the
platform wheel's precompiled kernels at the first start.  The kernels are compiled for
the CPU target of :mod:`gino.cpu_target`.

A kept kernel is valid for the whole of GINO's source, not only its own file: numba stamps
a cache entry with the hash of the file that defines the function, so a kernel whose
callee in another file changed (an upgrade that rewrites some files, an edit in a
checkout) would load its old machine code and compute with the old callee, without a
word.  GINO's locators stamp every entry with :func:`package_stamp` instead, the hash of
all of GINO's Python sources, so any change of the package compiles every kernel again.
"""

from __future__ import annotations

import atexit
import hashlib
import os
import shutil
import tempfile
import threading
from dataclasses import dataclass
from pathlib import Path

from numba.core import caching, config

#: The folder of the ``gino`` package: its kernels are the ones placed here.
PACKAGE_DIR = Path(__file__).resolve().parent


@dataclass(frozen=True)
class CacheLocation:
    """Where this process keeps the compiled kernels of the ``gino`` package.

    Attributes
    ----------
    kind : str
        ``"NUMBA_CACHE_DIR"``, ``"package"``, ``"user"`` or ``"temporary"`` (compiled
        again by every process).
    path : Path
        The folder (for ``package``: the package folder, whose subfolders each hold a
        ``__pycache__``).
    """

    kind: str
    path: Path

    @property
    def persistent(self) -> bool:
        return self.kind != "temporary"

    def warning(self) -> str | None:
        """One line for the user when the kernels cannot be kept, else None."""
        if self.persistent:
            return None
        return (f"no writable folder for the compiled kernels (the package folder "
                f"{PACKAGE_DIR} and {user_folder()} are read-only): every run compiles "
                f"them again; set NUMBA_CACHE_DIR to a writable folder to keep them")


def user_folder() -> Path:
    """GINO's kernel folder in the per-user cache folder of the platform."""
    from platformdirs import user_cache_dir
    return Path(user_cache_dir("gino", appauthor=False)) / "kernels"


def _writable(folder: Path) -> bool:
    """True when ``folder`` exists or can be made, and a file can be created in it (the
    test numba's locators make)."""
    try:
        os.makedirs(folder, exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
    except OSError:
        return False
    return True


_temporary: Path | None = None
_temporary_lock = threading.Lock()


def _temporary_folder() -> Path:
    """This process's kernel folder of last resort, made at the first call."""
    global _temporary
    with _temporary_lock:
        if _temporary is None:
            _temporary = Path(tempfile.mkdtemp(prefix="gino-kernels-"))
            atexit.register(shutil.rmtree, _temporary, ignore_errors=True)
        return _temporary


def location() -> CacheLocation:
    """Where the kernels of this process are kept (the order of the module docstring)."""
    if config.CACHE_DIR and _writable(Path(config.CACHE_DIR)):
        return CacheLocation("NUMBA_CACHE_DIR", Path(config.CACHE_DIR))
    if _writable(PACKAGE_DIR / "__pycache__"):
        return CacheLocation("package", PACKAGE_DIR)
    if _writable(user_folder()):
        return CacheLocation("user", user_folder())
    return CacheLocation("temporary", _temporary_folder())


_stamp: bytes | None = None
_stamp_lock = threading.Lock()


def package_stamp() -> bytes:
    """SHA-256 of every ``.py`` file of the package (names and contents), computed once
    per process: the stamp of every GINO kernel's cache entry.

    The data package ``gino.resources`` (no kernels; ``resources/`` beside the package in
    a checkout, ``gino/resources`` once installed) is left out, so that a checkout and a
    wheel built from it have the same stamp (:mod:`gino.kernel_pack` relies on it)."""
    global _stamp
    with _stamp_lock:
        if _stamp is None:
            h = hashlib.sha256()
            for path in sorted(PACKAGE_DIR.rglob("*.py")):
                if path.relative_to(PACKAGE_DIR).parts[0] == "resources":
                    continue
                h.update(str(path.relative_to(PACKAGE_DIR)).encode())
                h.update(hashlib.sha256(path.read_bytes()).digest())
            _stamp = h.digest()
        return _stamp


def _in_package(py_file: str) -> bool:
    try:
        Path(py_file).resolve().relative_to(PACKAGE_DIR)
    except ValueError:
        return False
    return True


class _GinoSources:
    """A locator mixin: GINO's source files only, each entry stamped with
    :func:`package_stamp` (module docstring)."""

    def get_source_stamp(self):
        return package_stamp()

    @classmethod
    def from_function(cls, py_func, py_file):
        if not _in_package(py_file):
            return None
        return super().from_function(py_func, py_file)


def _only_gino(numba_locator):
    """``numba_locator`` for GINO's source files, with the package stamp."""
    name = f"Gino{numba_locator.__name__.lstrip('_')}"
    return type(name, (_GinoSources, numba_locator),
                {"__qualname__": name, "__module__": __name__})


_NUMBA_USER_PROVIDED = (getattr(caching, "UserProvidedCacheLocator", None)
                        or caching._UserProvidedCacheLocator)
_NUMBA_IN_TREE = getattr(caching, "InTreeCacheLocator", None) or caching._InTreeCacheLocator
#: Steps 1 and 2 for GINO's files: numba's own rules, with the package stamp.
UserProvidedLocator = _only_gino(_NUMBA_USER_PROVIDED)
InTreeLocator = _only_gino(_NUMBA_IN_TREE)


class _FolderLocator(_GinoSources, caching._SourceFileBackedLocatorMixin,
                     caching._CacheLocator):
    """A numba cache locator for GINO's source files under :meth:`root`, one subfolder
    per source folder (named as numba names them)."""

    def __init__(self, py_func, py_file):
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = str(self.root() / self.get_suitable_cache_subpath(py_file))

    @classmethod
    def root(cls) -> Path:
        raise NotImplementedError

    def get_cache_path(self):
        return self._cache_path


class UserFolderLocator(_FolderLocator):
    """Step 3: the per-user cache folder."""

    @classmethod
    def root(cls) -> Path:
        return user_folder()


class TemporaryFolderLocator(_FolderLocator):
    """Step 4: a temporary folder of this process."""

    @classmethod
    def root(cls) -> Path:
        return _temporary_folder()


def install() -> None:
    """Put GINO's locators into numba's list (idempotent): steps 1 and 2 just before
    numba's own (which keep serving every other package), steps 3 and 4 right after
    numba's package-folder one."""
    impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl
    classes = impl._locator_classes
    if UserFolderLocator in classes:
        return
    classes.insert(classes.index(_NUMBA_USER_PROVIDED), UserProvidedLocator)
    classes.insert(classes.index(_NUMBA_IN_TREE), InTreeLocator)
    at = classes.index(_NUMBA_IN_TREE) + 1
    classes[at:at] = [UserFolderLocator, TemporaryFolderLocator]
