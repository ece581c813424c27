"""HDF5 project (``.h5``): a run saved with its inputs, settings and results.

A project holds the run-file text, the input arrays as loaded (IMU, GNSS antennas,
reference), every setting (the run file holds calibration, static windows, denoising,
alignment and engine parameters; ``settings`` adds anything else, e.g. detected static
windows or a calibration result) and every :class:`gino.result.Result` (trajectory with
sigmas and covariance, forward/backward solutions, outliers, innovations, series,
summary), plus the alignment report and free ``extras`` for the GUI.  Reopening gives the
same arrays bit for bit.  Files are written to a temporary name and renamed, so a crash or
a full disk never leaves a damaged project.

Layout: the root has ``format = "gino-project"`` and ``version``; ``run_toml`` is the run
text.  Objects are stored generically: a dataclass is a group with its class name in
``__class__``; a dict, list or tuple a group with ``__type__``; arrays are datasets;
numbers, strings and booleans attributes (None an empty attribute).  A list of dataclasses
with scalar fields (e.g. the outliers) is stored column-wise.  Only classes of the ``gino``
packages are rebuilt on load.
"""

from __future__ import annotations

import dataclasses
import importlib
import json
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from .errors import FileFormatError, InputError

FORMAT = "gino-project"
VERSION = 1
_SCALARS = (bool, int, float, str, np.generic)
_ALLOWED_MODULES = ("gino.", "gino_gui.")


@dataclass(frozen=True, eq=False)
class Project:
    """A reopened project.

    Attributes
    ----------
    path : Path
    run : gino.runfile.RunConfig
        The run, validated (its ``path`` is the run file it was saved from, if any).
    run_text : str
        The run file text as saved.
    inputs : gino.pipeline.RunInputs or None
    imu : ImuData or None
        The IMU samples as loaded.
    gnss : tuple of GnssData
    reference : Trajectory or None
    result : gino.result.Result or None
    alignment : object or None
        The alignment report (:class:`gino.alignment.AlignmentReport`).
    settings : dict
    extras : dict
    """

    path: Path
    run: object
    run_text: str
    inputs: object = None
    imu: object = None
    gnss: tuple = ()
    reference: object = None
    result: object = None
    alignment: object = None
    settings: dict = field(default_factory=dict)
    extras: dict = field(default_factory=dict)


def save_project(path, run, inputs=None, result=None, settings=None, *, imu=None, gnss=None,
                 reference=None, alignment=None, extras=None) -> Path:
    """Save a project atomically.

    Parameters
    ----------
    path : path-like
        The ``.h5`` file.
    run : gino.runfile.RunConfig
    inputs : gino.pipeline.RunInputs, optional
        When given, ``imu``, ``gnss`` and ``reference`` default to its arrays as loaded
        (``imu_raw``, ``gnss_all``, ``reference``).
    result : gino.result.Result, optional
    settings, extras : dict, optional
        JSON-like values and numpy arrays.
    imu, gnss, reference, alignment : optional
        Loaded inputs and the alignment report, when there is no ``inputs``.
    """
    from .io.atomic import atomic_path
    from .runfile import RunConfig
    if not isinstance(run, RunConfig):
        raise InputError("save_project: run must be a validated RunConfig")
    if inputs is not None:
        imu = imu if imu is not None else (inputs.imu_raw or inputs.imu)
        gnss = gnss if gnss is not None else (inputs.gnss_all or inputs.gnss)
        reference = reference if reference is not None else inputs.reference
    path = Path(path)
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w", track_order=True) as f:
            f.attrs["format"] = FORMAT
            f.attrs["version"] = VERSION
            f.attrs["run_path"] = "" if run.path is None else str(run.path)
            f.create_dataset("run_toml", data=run.to_toml())
            parts = {"inputs": inputs, "imu": imu, "gnss": tuple(gnss or ()),
                     "reference": reference, "result": result, "alignment": alignment,
                     "settings": dict(settings or {}), "extras": dict(extras or {})}
            for key, value in parts.items():
                _put(f, key, value)
    return path


def load_project(path) -> Project:
    """Reopen a project saved by :func:`save_project`."""
    from .runfile import parse_run
    path = Path(path)
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise FileFormatError(f"not an HDF5 project ({exc})", str(path)) from None
    with f:
        if f.attrs.get("format") != FORMAT:
            raise FileFormatError("not a GINO project (no format = 'gino-project')", str(path))
        if int(f.attrs.get("version", 0)) > VERSION:
            raise FileFormatError(f"project version {int(f.attrs['version'])} is newer than "
                                  f"this GINO reads ({VERSION})", str(path))
        text = f["run_toml"][()].decode()
        run_path = f.attrs.get("run_path") or None
        run = parse_run(text, run_path if run_path else path.with_suffix(".toml"))
        parts = {k: _get_item(f, k, str(path)) for k in
                 ("inputs", "imu", "gnss", "reference", "result", "alignment", "settings",
                  "extras")}
    return Project(path=path, run=run, run_text=text, **parts)


# ----------------------------------------------------------------------------- encoding

def _escape(key: str) -> str:
    return key.replace("%", "%25").replace("/", "%2F")


def _unescape(key: str) -> str:
    return key.replace("%2F", "/").replace("%25", "%")


def _class_name(obj) -> str:
    cls = type(obj)
    return f"{cls.__module__}:{cls.__qualname__}"


def _is_flat_record_list(value) -> bool:
    if not value or not all(dataclasses.is_dataclass(v) and not isinstance(v, type)
                            for v in value):
        return False
    cls = type(value[0])
    if any(type(v) is not cls for v in value):
        return False
    return all(isinstance(getattr(value[0], f.name), _SCALARS)
               for f in dataclasses.fields(cls))


def _put(group: h5py.Group, key: str, value) -> None:
    name = _escape(key)
    if value is None:
        group.attrs[name] = h5py.Empty("f")
    elif isinstance(value, (bool, np.bool_)):
        group.attrs[name] = np.bool_(value)
    elif isinstance(value, _SCALARS):
        group.attrs[name] = value
    elif isinstance(value, np.ndarray):
        if value.dtype == object:
            raise InputError(f"project: {key} is an object array, which cannot be saved")
        group.create_dataset(name, data=value)
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        sub = group.create_group(name, track_order=True)
        sub.attrs["__class__"] = _class_name(value)
        for f in dataclasses.fields(value):
            _put(sub, f.name, getattr(value, f.name))
    elif isinstance(value, dict):
        sub = group.create_group(name, track_order=True)
        sub.attrs["__type__"] = "dict"
        sub.attrs["__keys__"] = json.dumps(list(value))
        for k, v in value.items():
            if not isinstance(k, str):
                raise InputError(f"project: key {k!r} of {key} is not a string")
            _put(sub, k, v)
    elif isinstance(value, (list, tuple)):
        sub = group.create_group(name, track_order=True)
        kind = "tuple" if isinstance(value, tuple) else "list"
        if _is_flat_record_list(value):
            sub.attrs["__type__"] = kind + "-records"
            sub.attrs["__class__"] = _class_name(value[0])
            for f in dataclasses.fields(value[0]):
                col = [getattr(v, f.name) for v in value]
                if isinstance(col[0], str):
                    sub.create_dataset(f.name, data=np.array(col, dtype=h5py.string_dtype()))
                else:
                    sub.create_dataset(f.name, data=np.array(col))
        else:
            sub.attrs["__type__"] = kind
            sub.attrs["__len__"] = len(value)
            for i, v in enumerate(value):
                _put(sub, str(i), v)
    else:
        raise InputError(f"project: cannot save {key} of type {type(value).__name__}")


def _get_item(group: h5py.Group, key: str, path: str):
    name = _escape(key)
    if name in group:
        return _get(group[name], path)
    if name in group.attrs:
        return _scalar(group.attrs[name])
    return None


def _scalar(value):
    if isinstance(value, h5py.Empty):
        return None
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.generic):
        return value.item()
    return value


def _members(group: h5py.Group, path: str) -> dict:
    out = {}
    for k, v in group.attrs.items():
        if k not in ("__class__", "__type__", "__len__", "__keys__"):
            out[_unescape(k)] = _scalar(v)
    for k in group:
        out[_unescape(k)] = _get(group[k], path)
    return out


def _load_class(name: str, path: str):
    module, _, qual = name.partition(":")
    if not module.startswith(_ALLOWED_MODULES):
        raise FileFormatError(f"refuses to rebuild class {name} (not part of GINO)", path)
    try:
        obj = importlib.import_module(module)
        for part in qual.split("."):
            obj = getattr(obj, part)
    except (ImportError, AttributeError):
        raise FileFormatError(f"holds a {name}, which this GINO does not have", path) from None
    return obj


def _build(cls, values: dict):
    """An instance of dataclass ``cls`` holding exactly the stored values."""
    names = [f.name for f in dataclasses.fields(cls)]
    kwargs = {k: values[k] for k in names if k in values}
    try:
        obj = cls(**kwargs)
    except Exception:  # noqa: BLE001 - a saved state is restored even if checks changed
        obj = object.__new__(cls)
    for k, v in kwargs.items():
        if isinstance(v, np.ndarray):
            v.setflags(write=False)
        object.__setattr__(obj, k, v)
    return obj


def _get(node, path: str):
    if isinstance(node, h5py.Dataset):
        value = node[()]
        if isinstance(value, bytes):
            return value.decode()
        return np.asarray(value)
    kind = node.attrs.get("__type__")
    if "__class__" in node.attrs and kind is None:
        return _build(_load_class(node.attrs["__class__"], path), _members(node, path))
    if kind == "dict":
        members = _members(node, path)
        return {k: members[k] for k in json.loads(node.attrs["__keys__"])}
    if kind in ("list", "tuple"):
        members = _members(node, path)
        items = [members[str(i)] for i in range(int(node.attrs["__len__"]))]
        return tuple(items) if kind == "tuple" else items
    if kind in ("list-records", "tuple-records"):
        cls = _load_class(node.attrs["__class__"], path)
        cols = {}
        for k in node:
            data = node[k][()]
            cols[k] = [x.decode() if isinstance(x, bytes) else x.item() for x in data]
        n = len(next(iter(cols.values()))) if cols else 0
        items = [_build(cls, {k: c[i] for k, c in cols.items()}) for i in range(n)]
        return tuple(items) if kind.startswith("tuple") else items
    raise FileFormatError(f"unreadable project entry {node.name}", path)
