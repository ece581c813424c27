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
text.  Objects are stored generically: a record of a registered type (:mod:`gino.codecs`)
is a group with its tag in ``__class__``; a dict, list or tuple a group with ``__type__``;
arrays are datasets; numbers, strings and booleans attributes (None an empty attribute).
A list of records with scalar fields (e.g. the outliers) is stored column-wise.

A project file is untrusted input: records are rebuilt only through registered codecs
(never by importing a name), links, external storage and virtual datasets are refused,
every array's size is checked against the bytes the file holds for it before it is read,
and anything damaged (a half-written file, bytes that are not UTF-8, missing members) is a
:class:`~gino.errors.FileFormatError` naming the entry.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from .codecs import UnregisteredRecord, codec_for, codec_named
from .errors import FileFormatError, GinoError, InputError

FORMAT = "gino-project"
#: 2: Result.series_time_s (series at their own epochs), Result.forward once a second
VERSION = 2
_SCALARS = (bool, int, float, str, np.generic)
_META = ("__class__", "__type__", "__len__", "__keys__")
#: a compressed dataset may hold at most this many bytes per stored byte
_MAX_INFLATION = 64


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
    from .io.outputset import disown
    path = Path(path)
    with atomic_path(path, "project-written") as tmp:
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
    disown(path)
    return path


def load_project(path) -> Project:
    """Reopen a project saved by :func:`save_project`.

    Raises
    ------
    FileFormatError
        For anything that is not a whole GINO project, naming the file and the entry.
    """
    from .io.outputset import settle
    path = Path(path)
    settle(path.parent)   # a project in an output set interrupted by a kill
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise FileFormatError(f"not an HDF5 project, or a damaged one ({_reason(exc)}); "
                              f"a project whose save was interrupted cannot be opened: use "
                              f"the previous copy or process the run again", str(path)) from None
    try:
        with f:
            return _read_project(f, path)
    except GinoError:
        raise
    except Exception as exc:  # noqa: BLE001 - any fault of a damaged file is named, not raised
        raise FileFormatError(f"damaged project ({type(exc).__name__}: {_reason(exc)})",
                              str(path)) from None


def _reason(exc: BaseException) -> str:
    return " ".join(str(exc).split())[:200]


def _read_project(f: h5py.File, path: Path) -> Project:
    from .runfile import parse_run
    where = str(path)
    if f.attrs.get("format") != FORMAT:
        raise FileFormatError("not a GINO project (no format = 'gino-project')", where)
    version = f.attrs.get("version", 0)
    if not isinstance(version, (int, np.integer)) or int(version) > VERSION:
        raise FileFormatError(f"project version {version!r} is not one this GINO reads "
                              f"({VERSION} or older)", where)
    text = _get_item(f, "run_toml", where)
    if not isinstance(text, str):
        raise FileFormatError("the project holds no run text (run_toml)", where)
    run_path = _scalar(f.attrs.get("run_path", ""), where)
    if not isinstance(run_path, str):
        raise FileFormatError("run_path is not a text", where)
    run = parse_run(text, run_path if run_path else path.with_suffix(".toml"))
    parts = {k: _get_item(f, k, where) for k in
             ("inputs", "imu", "gnss", "reference", "result", "alignment", "settings",
              "extras")}
    parts["gnss"] = tuple(parts["gnss"] or ())
    for k in ("settings", "extras"):
        if parts[k] is None:
            parts[k] = {}
    _check_parts(parts, where)
    return Project(path=path, run=run, run_text=text, **parts)


def _check_parts(parts: dict, where: str) -> None:
    """Each top-level entry holds what it must (a forged file may put anything there)."""
    from .pipeline import RunInputs
    from .result import Result
    from .types import GnssData, ImuData, Trajectory
    expected = {"inputs": RunInputs, "imu": ImuData, "reference": Trajectory,
                "result": Result, "settings": dict, "extras": dict}
    for key, cls in expected.items():
        if parts[key] is not None and not isinstance(parts[key], cls):
            raise FileFormatError(f"project entry /{key} holds a "
                                  f"{getattr(parts[key], 'tag', type(parts[key]).__name__)}, "
                                  f"not a {cls.__name__}; the file is damaged or forged", where)
    if not all(isinstance(g, GnssData) for g in parts["gnss"]):
        raise FileFormatError("project entry /gnss holds something other than GNSS data; the "
                              "file is damaged or forged", where)
# ----------------------------------------------------------------------------- encoding

def _escape(key: str) -> str:
    return key.replace("%", "%25").replace("/", "%2F")


def _unescape(key: str) -> str:
    return key.replace("%2F", "/").replace("%25", "%")


def _record(value):
    """(tag, members) of a value stored as a record, or None."""
    if isinstance(value, UnregisteredRecord):
        return value.tag, value.members
    codec = codec_for(value)
    return None if codec is None else (codec.tag, codec.encode(value))


def _is_flat_record_list(value) -> bool:
    if not value:
        return False
    cls = type(value[0])
    if any(type(v) is not cls for v in value) or codec_for(value[0]) is None:
        return False
    return all(isinstance(v, _SCALARS) for v in codec_for(value[0]).encode(value[0]).values())


def _put(group: h5py.Group, key: str, value) -> None:
    name = _escape(key)
    record = None if isinstance(value, (np.ndarray, dict, list, tuple, *_SCALARS)) or \
        value is None else _record(value)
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
    elif record is not None:
        sub = group.create_group(name, track_order=True)
        sub.attrs["__class__"] = record[0]
        for k, v in record[1].items():
            _put(sub, k, v)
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
            tag, _ = _record(value[0])
            sub.attrs["__type__"] = kind + "-records"
            sub.attrs["__class__"] = tag
            rows = [_record(v)[1] for v in value]
            for field_name in rows[0]:
                col = [r[field_name] for r in rows]
                if isinstance(col[0], str):
                    sub.create_dataset(field_name,
                                       data=np.array(col, dtype=h5py.string_dtype()))
                else:
                    sub.create_dataset(field_name, data=np.array(col))
        else:
            sub.attrs["__type__"] = kind
            sub.attrs["__len__"] = len(value)
            for i, v in enumerate(value):
                _put(sub, str(i), v)
    else:
        raise InputError(f"project: cannot save {key} of type {type(value).__name__} "
                         f"(no codec registered in gino.codecs)")


# ----------------------------------------------------------------------------- decoding

def _get_item(group: h5py.Group, key: str, path: str):
    name = _escape(key)
    link = group.get(name, getlink=True)
    if link is not None:
        return _get(_member(group, name, path), path)
    if name in group.attrs:
        return _scalar(group.attrs[name], path)
    return None


def _member(group: h5py.Group, name: str, path: str):
    """``group[name]`` when it is a member stored in this file (no soft or external link,
    no external storage, no virtual dataset, no array larger than its stored bytes)."""
    link = group.get(name, getlink=True)
    if not isinstance(link, h5py.HardLink):
        raise FileFormatError(f"project entry {group.name.rstrip('/')}/{name} is a link to "
                              f"elsewhere; a GINO project holds its data itself", path)
    node = group[name]
    if isinstance(node, h5py.Dataset):
        _check_dataset(node, path)
    return node


def _check_dataset(ds: h5py.Dataset, path: str) -> None:
    where = f"project entry {ds.name}"
    if ds.is_virtual:
        raise FileFormatError(f"{where} is a virtual dataset (data in other files); refused",
                              path)
    if ds.id.get_create_plist().get_external_count():
        raise FileFormatError(f"{where} keeps its data in external files; refused", path)
    if ds.shape is None or ds.size == 0:
        return
    stored = ds.id.get_storage_size()
    # a variable-length element stores at least a heap reference of one byte or more
    vlen = ds.dtype.kind == "O" or h5py.check_vlen_dtype(ds.dtype) is not None
    need = ds.size if vlen else ds.size * ds.dtype.itemsize
    filtered = ds.id.get_create_plist().get_nfilters() > 0
    if need > stored * (_MAX_INFLATION if filtered else 1):
        raise FileFormatError(f"{where} declares {need} bytes ({ds.shape}, {ds.dtype}) but "
                              f"the file holds {stored} bytes for it: the project is "
                              f"damaged or forged", path)


def _scalar(value, path: str = ""):
    if isinstance(value, h5py.Empty):
        return None
    if isinstance(value, bytes):
        return _text(value, path)
    if isinstance(value, np.generic):
        return value.item()
    return value


def _text(value: bytes, path: str) -> str:
    try:
        return value.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise FileFormatError(f"a text in the project is not UTF-8 (byte {exc.start}); the "
                              f"file is damaged", path) from None


def _members(group: h5py.Group, path: str) -> dict:
    out = {}
    for k, v in group.attrs.items():
        if k not in _META:
            out[_unescape(k)] = _scalar(v, path)
    for k in group:
        out[_unescape(k)] = _get(_member(group, k, path), path)
    return out


def _decode(tag, members: dict, node, path: str):
    if not isinstance(tag, str):
        raise FileFormatError(f"project entry {node.name} has an unreadable type tag", path)
    codec = codec_named(tag)
    if codec is None:
        return UnregisteredRecord(tag, members)
    try:
        return codec.decode(members)
    except GinoError as exc:
        raise FileFormatError(f"project entry {node.name} ({codec.cls.__name__}): {exc}",
                              path) from None
    except (TypeError, ValueError) as exc:
        raise FileFormatError(f"project entry {node.name} is not a valid "
                              f"{codec.cls.__name__} ({_reason(exc)}); the file is damaged",
                              path) from None


def _get(node, path: str):
    if isinstance(node, h5py.Dataset):
        value = node[()]
        if isinstance(value, bytes):
            return _text(value, path)
        return np.asarray(value)
    kind = _scalar(node.attrs.get("__type__"), path)
    tag = _scalar(node.attrs.get("__class__"), path)
    if tag is not None and kind is None:
        return _decode(tag, _members(node, path), node, path)
    if kind == "dict":
        members = _members(node, path)
        keys = json.loads(_scalar(node.attrs["__keys__"], path))
        if not isinstance(keys, list) or sorted(map(str, keys)) != sorted(members):
            raise FileFormatError(f"project entry {node.name}: its keys do not match its "
                                  f"members; the file is damaged", path)
        return {k: members[k] for k in keys}
    if kind in ("list", "tuple"):
        members = _members(node, path)
        n = int(_scalar(node.attrs["__len__"], path))
        if n != len(members) or set(members) != {str(i) for i in range(n)}:
            raise FileFormatError(f"project entry {node.name}: {n} items declared, "
                                  f"{len(members)} stored; the file is damaged", path)
        items = [members[str(i)] for i in range(n)]
        return tuple(items) if kind == "tuple" else items
    if kind in ("list-records", "tuple-records"):
        cols = {}
        for k in node:
            data = _member(node, k, path)[()]
            cols[_unescape(k)] = [_text(x, path) if isinstance(x, bytes) else x.item()
                                  for x in np.atleast_1d(data)]
        lengths = {len(c) for c in cols.values()}
        if len(lengths) > 1:
            raise FileFormatError(f"project entry {node.name}: columns of unequal length; "
                                  f"the file is damaged", path)
        n = lengths.pop() if lengths else 0
        items = [_decode(tag, {k: c[i] for k, c in cols.items()}, node, path)
                 for i in range(n)]
        return tuple(items) if kind.startswith("tuple") else items
    raise FileFormatError(f"unreadable project entry {node.name}", path)
