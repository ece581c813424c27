"""The TOML run file: parse, validate, fill defaults, write back.

A run file names the input files and every processing choice (docs/design.md §3).  It holds no
list of keys of its own: every table is declared by its owner (:mod:`gino.settings`),
and this module only assembles them:

=================  =====================================================================
table              declared by
=================  =====================================================================
``[imu]``          :class:`gino.io.options.ImuOptions` (sub-tables: ``csv`` by
                   :mod:`gino.io.text`, ``errors`` by :mod:`gino.grades`, ``calibration``,
                   ``bias``, ``denoise`` by :mod:`gino.preprocess`)
``[[gnss]]``       :class:`gino.io.options.GnssOptions`, one to three tables
``[alignment]``    ``method`` from :data:`gino.alignment.METHODS`, the keys by that method
``[processing]``   ``engine`` from :data:`gino.engines.ENGINES`, the keys by that engine
                   and :class:`gino.engines.ProcessingWindow`
``[static]``       :class:`gino.preprocess.StaticOptions`
``[reference]``    :class:`gino.io.options.ReferenceOptions`
``[output]``       :class:`gino.io.output_options.OutputOptions` (its array
                   ``[[output.sensors]]``: :class:`gino.sensors.SensorOptions`)
``[qc]``           :class:`gino.qc.QcOptions`
=================  =====================================================================

An error names the key (``gnss[2].lever_arm_m: expected 3 numbers, got 2``; ``[[gnss]]``
tables are counted from 1) and an unknown key suggests the closest valid one, or the
table it belongs in.  A key of another engine or alignment method than the selected one is
left out with a warning (:attr:`RunConfig.warnings`).
"""

from __future__ import annotations

import copy
import os
import re
import tomllib
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path

from .errors import RunFileError
from .settings import Options, Registry, declare, setting
from .settings.check import fail, suggest

MAX_ANTENNAS = 3


@declare("")
class RunInfo(Options):
    """The keys before the first table."""

    name: str | None = setting(None, label="Title", help="a title for the run")
    description: str | None = setting(None, label="Notes", help="free notes")


def _tables() -> dict[str, type[Options]]:
    """Every fixed table's options class (the selected ones are in :func:`_selectors`)."""
    from .io.options import GnssOptions, ImuOptions, ReferenceOptions
    from .io.output_options import OutputOptions
    from .preprocess import StaticOptions
    from .qc.options import QcOptions
    return {"imu": ImuOptions, "gnss": GnssOptions, "static": StaticOptions,
            "reference": ReferenceOptions, "output": OutputOptions, "qc": QcOptions}


def _selectors() -> dict[str, tuple[Registry, str, type[Options] | None]]:
    """Tables whose keys depend on a choice: table -> (registry, selector key, common)."""
    from .alignment import METHODS
    from .engines import ENGINES, ProcessingWindow
    return {"alignment": (METHODS, "method", None),
            "processing": (ENGINES, "engine", ProcessingWindow)}


def walk_settings() -> Iterator[tuple[str, object]]:
    """``(table, Setting)`` of every declared key, sub-tables and every choice's keys
    included (``processing[eskf]`` names the keys of one engine): what the reference
    document, the GUI forms and the validation all cover."""
    def sub(table: str, cls) -> Iterator[tuple[str, object]]:
        for s in cls.SETTINGS:
            if s.kind in ("table", "tables"):
                yield from sub(f"{table}.{s.name}", s.table)
            else:
                yield table, s
    yield from sub("", RunInfo)
    for table, cls in _tables().items():
        yield from sub(table, cls)
    for table, (registry, key, common) in _selectors().items():
        if common is not None:
            yield from sub(table, common)
        for c in registry:
            if c.options is not None:
                yield from sub(f"{table}[{c.name}]", c.options)


def _home_of(key: str, here: str) -> str:
    """`` ('key' belongs in [x])`` when ``key`` is declared by another table."""
    for table, s in walk_settings():
        t = table.split("[")[0]
        if s.name == key and t and t != here:
            return f" ({key!r} belongs in [{t}])"
    return ""


def _hint(here: str):
    return lambda key: _home_of(key, here)


# ----------------------------------------------------------------------------- tables
def _check_selected(table: str, value, warnings: list) -> tuple[str, Options | None,
                                                                 Options | None, dict]:
    """A table whose keys depend on its selector: (choice, its options, the common
    options, the validated table).

    The validated table holds the selector, the common keys (defaults filled) and the keys
    of the choice that were given: the choice's defaults are not written out, so that a
    run file whose engine (method) is edited gets the new one's defaults.  A given value
    the choice does not accept but that is another choice's default (a run file written
    for another engine) is left out with a warning.
    """
    registry, key, common = _selectors()[table]
    if not isinstance(value, Mapping):
        fail(table, f"expected a table, got {value!r}")
    name = value.get(key, registry.default)
    choice = registry.get(name, f"{table}.{key}")
    own = set(choice.keys())
    shared = set(() if common is None else common.keys())
    what = "engine" if table == "processing" else "method"
    mine, other = {}, {}
    for k, v in value.items():
        if k == key:
            continue
        if k in shared:
            mine[k] = v
        elif k in own:
            if _foreign_default(registry, choice, k, v, f"{table}.{k}"):
                warnings.append(f"{table}.{k} = {v!r}: the default of another {what}, not "
                                f"accepted by {what} {name!r}; its default is used")
            else:
                mine[k] = v
        else:
            owners = registry.owners(k)
            if not owners:
                valid = [key, *sorted(shared), *choice.keys()]
                more = suggest(k, valid) or _home_of(k, table)
                fail(f"{table}.{k}", f"unknown key{more}; valid keys: {', '.join(valid)}")
            registry.get(owners[0]).options.setting_named(k).check(f"{table}.{k}", v)
            other[k] = owners
    for k, owners in other.items():
        warnings.append(f"{table}.{k}: not used by {what} {name!r} (only by "
                        f"{', '.join(owners)}); ignored")
    hint = _hint(table)
    common_opts = None if common is None else common.from_table(
        {k: v for k, v in mine.items() if k in shared}, table, hint)
    opts = None if choice.options is None else choice.options.from_table(
        {k: v for k, v in mine.items() if k in own}, table, hint)
    data = {key: name}
    if common_opts is not None:
        data.update(common_opts.to_table())
    if opts is not None:
        data.update(opts.to_table(given_only=True))
    return name, opts, common_opts, data


def _foreign_default(registry: Registry, choice, key: str, value, where: str) -> bool:
    """Whether ``value`` of ``key`` is refused by ``choice`` but is the default of
    another choice that has the key."""
    try:
        choice.options.setting_named(key).check(where, value)
        return False
    except RunFileError:
        for c in registry:
            if c is not choice and key in c.keys() and \
                    _plain(c.options.defaults().get(key)) == value:
                return True
        raise


def _check_gnss(value) -> list:
    from .io.options import GnssOptions
    if isinstance(value, Mapping):
        value = [value]
    if not isinstance(value, list) or not value:
        fail("gnss", "expected one to three [[gnss]] tables")
    if len(value) > MAX_ANTENNAS:
        fail("gnss", f"expected one to three [[gnss]] tables, got {len(value)}")
    out = []
    for i, g in enumerate(value):
        opts = GnssOptions.from_table(g, f"gnss[{i + 1}]", _hint("gnss"))
        out.append(opts if opts.name is not None else opts.replace(name=f"ant{i + 1}"))
    names = [g.name for g in out]
    for i, n in enumerate(names):
        if names.index(n) != i:
            fail(f"gnss[{i + 1}].name", f"antenna name {n!r} used twice")
    return out


# ----------------------------------------------------------------------------- public API
@dataclass(frozen=True, eq=False)
class RunConfig:
    """A validated run file: frozen, typed options for every table.

    Attributes
    ----------
    path : Path or None
        The run file; relative paths inside it are relative to its folder (to the current
        folder when None).
    data : dict
        The validated tables with defaults filled in, as TOML would hold them (for
        writing and for editing in the GUI; do not mutate: use :meth:`updated`).
    info : RunInfo
    imu : gino.io.options.ImuOptions
    gnss : tuple of gino.io.options.GnssOptions
    alignment_method : str
    alignment : Options
        The options of the alignment method.
    engine : str
    processing : gino.engines.ProcessingWindow
        Processing window and simulated outages.
    engine_options : Options
        The options of the engine.
    static : gino.preprocess.StaticOptions
    reference : gino.io.options.ReferenceOptions or None
    output : gino.io.output_options.OutputOptions
    qc : gino.qc.QcOptions
        The thresholds of the quality checks (defaults when the run file has no ``[qc]``).
    warnings : tuple of str
        Keys left out because they belong to another engine or alignment method.
    """

    path: Path | None
    data: dict
    info: Options
    imu: Options
    gnss: tuple
    alignment_method: str
    alignment: Options
    engine: str
    processing: Options
    engine_options: Options
    static: Options
    reference: Options | None
    output: Options
    qc: Options
    warnings: tuple[str, ...] = ()

    @property
    def folder(self) -> Path:
        return Path.cwd() if self.path is None else self.path.parent

    def resolve(self, p) -> Path:
        """``p`` as an absolute path (relative paths are relative to the run file)."""
        p = Path(p).expanduser()
        return p if p.is_absolute() else (self.folder / p).resolve()

    def to_toml(self) -> str:
        """The run file as TOML text (defaults written out)."""
        return _dumps(self.data)

    def updated(self, changes: dict, path=None) -> "RunConfig":
        """A new validated run with ``changes`` merged in (tables merged key by key;
        ``gnss`` replaced as a whole).  A change of engine or alignment method goes
        through :func:`switch`."""
        data = copy.deepcopy(self.data)
        for table, (_, key, _) in _selectors().items():
            new = changes.get(table, {}).get(key) if isinstance(changes.get(table), dict) else None
            if new is not None and table in data:
                data[table] = switch(data[table], table, new)
        _merge(data, changes)
        return validate(data, self.path if path is None else Path(path).resolve(),
                        need_gnss=bool(self.gnss))


def validate(data: Mapping, path: Path | None = None, need_gnss: bool = True) -> RunConfig:
    """The :class:`RunConfig` of a run-file table.

    ``need_gnss=False`` accepts a run without ``[[gnss]]``: the IMU record of a calibration
    session on a table, which has no GNSS (``gino calibrate``, the GUI's calibration page).

    Raises
    ------
    RunFileError
        Naming the first wrong key.
    """
    if not isinstance(data, Mapping):
        raise RunFileError(f"run file: expected a table, got {type(data).__name__}")
    tables = _tables()
    top = [*RunInfo.keys(), "imu", "gnss", "alignment", "processing", "static", "reference",
           "output", "qc"]
    for k in data:
        if k not in top:
            raise RunFileError(f"{k}: unknown table or key{suggest(k, top)}; valid: "
                               f"{', '.join(top)}")
    if "imu" not in data:
        raise RunFileError("imu: missing (required): the run file needs an [imu] table")
    if "gnss" not in data and need_gnss:
        raise RunFileError("gnss: missing (required): the run file needs at least one "
                           "[[gnss]] table")
    warnings: list[str] = []
    info = RunInfo.from_table({k: data[k] for k in RunInfo.keys() if k in data}, "")
    imu = tables["imu"].from_table(data["imu"], "imu", _hint("imu"))
    gnss = _check_gnss(data["gnss"]) if "gnss" in data else []
    method, alignment, _, align_data = _check_selected("alignment", data.get("alignment", {}),
                                                       warnings)
    engine, engine_opts, window, proc_data = _check_selected("processing",
                                                             data.get("processing", {}),
                                                             warnings)
    static = tables["static"].from_table(data.get("static", {}), "static", _hint("static"))
    reference = (None if "reference" not in data else
                 tables["reference"].from_table(data["reference"], "reference",
                                                _hint("reference")))
    output = tables["output"].from_table(data.get("output", {}), "output", _hint("output"))
    qc = tables["qc"].from_table(data.get("qc", {}), "qc", _hint("qc"))
    out = {**info.to_table(), "imu": imu.to_table(), "gnss": [g.to_table() for g in gnss],
           "alignment": align_data, "processing": proc_data}
    if not gnss:
        del out["gnss"]         # an IMU-only session stays one when written
    if "static" in data:
        out["static"] = static.to_table()
    if reference is not None:
        out["reference"] = reference.to_table()
    out["output"] = output.to_table()
    if "qc" in data:
        out["qc"] = qc.to_table()
    return RunConfig(path=path, data=out, info=info, imu=imu, gnss=tuple(gnss),
                     alignment_method=method, alignment=alignment, engine=engine,
                     processing=window, engine_options=engine_opts, static=static,
                     reference=reference, output=output, qc=qc, warnings=tuple(warnings))


def switch(table_data: Mapping, table: str, new: str) -> dict:
    """``[processing]`` (or ``[alignment]``) ``table_data`` with its engine (method) changed
    to ``new``: the keys of the old choice that still hold its defaults are dropped, so
    the new choice's defaults apply, and so are values the new choice does not accept."""
    registry, key, common = _selectors()[table]
    out = dict(table_data)
    old_name = out.get(key, registry.default)
    out[key] = new
    if old_name not in registry or new not in registry:
        return out
    old, fresh = registry.get(old_name).options, registry.get(new).options
    old_defaults = {} if old is None else old.defaults()
    for k in list(out):
        if k == key or (common is not None and k in common.keys()):
            continue
        if k in old_defaults and out[k] == _plain(old_defaults[k]):
            del out[k]
        elif fresh is not None and k in fresh.keys():
            try:
                fresh.setting_named(k).check(f"{table}.{k}", out[k])
            except RunFileError:
                del out[k]
    return out


def _plain(v):
    return [_plain(x) for x in v] if isinstance(v, tuple) else v


@dataclass(frozen=True)
class PreprocessSteps:
    """``[imu.calibration]``, ``[imu.bias]``, ``[imu.denoise]`` (None when absent)."""

    calibration: Options | None
    bias: Options | None
    denoise: Options | None


@dataclass(frozen=True)
class ImuConfig:
    """What preprocessing needs of a run (:func:`gino.preprocess.prepare_imu`): its IMU
    steps and ``[static]``, available before the run is complete."""

    imu: PreprocessSteps
    static: Options


def imu_config(data: Mapping) -> ImuConfig:
    """Validate only the preprocessing tables of run-file ``data``."""
    tables = _tables()
    imu = data.get("imu", {})
    steps = {}
    for key in ("calibration", "bias", "denoise"):
        s = tables["imu"].setting_named(key)
        steps[key] = None if imu.get(key) is None else s.check(f"imu.{key}", imu[key])
    return ImuConfig(PreprocessSteps(**steps),
                     tables["static"].from_table(data.get("static", {}), "static"))


def prune(data: dict) -> dict:
    """A copy of run-file ``data`` without the ``[processing]`` and ``[alignment]`` keys of
    the engines and methods not selected (the GUI keeps them while the user switches)."""
    out = copy.deepcopy(data)
    for table, (registry, key, common) in _selectors().items():
        t = out.get(table)
        if not isinstance(t, dict):
            continue
        name = t.get(key, registry.default)
        if name not in registry:
            continue
        keep = {key, *registry.get(name).keys(), *(() if common is None else common.keys())}
        for k in [k for k in t if k not in keep and registry.owners(k)]:
            del t[k]
    return out


_MULTILINE_ARRAY = re.compile(r"\[\n((?:[ ]+(?:[^\[\]\n]|\[[^\[\]\n]*\])+,\n)+)[ ]*\]")


def _dumps(data: dict) -> str:
    """TOML text by tomli-w, with short arrays of scalars on one line."""
    import tomli_w
    text = tomli_w.dumps(data)

    def one_line(m):
        items = [s.strip().rstrip(",") for s in m.group(1).splitlines()]
        joined = "[" + ", ".join(items) + "]"
        return joined if len(joined) <= 90 else m.group(0)

    compact, previous = text, None
    while compact != previous:
        previous, compact = compact, _MULTILINE_ARRAY.sub(one_line, compact)
    return compact if tomllib.loads(compact) == tomllib.loads(text) else text


def _merge(into: dict, changes: dict):
    for k, v in changes.items():
        if isinstance(v, dict) and isinstance(into.get(k), dict):
            _merge(into[k], v)
        else:
            into[k] = copy.deepcopy(v)


def path_keys() -> tuple[tuple[str, str], ...]:
    """``(table, key)`` of every file-name key (kind ``path``), from the declarations;
    ``table`` is dotted for sub-tables (``imu.csv``)."""
    return tuple((table, s.name) for table, s in walk_settings()
                 if s.kind == "path" and "[" not in table)


def _subtables(data: dict, name: str) -> list:
    """The tables of ``data`` called ``name`` (dotted for sub-tables; one per antenna for
    ``gnss``)."""
    head, _, rest = name.partition(".")
    found = data.get(head)
    found = found if isinstance(found, list) else [found]
    if rest:
        found = [t.get(rest) for t in found if isinstance(t, dict)]
    return [t for t in found if isinstance(t, dict)]


def file_settings(data: dict) -> Iterator[tuple[str, str, dict]]:
    """``(table, key, the table holding it)`` for every file-name key that ``data`` sets."""
    for table, key in path_keys():
        for t in _subtables(data, table):
            if key in t:
                yield table, key, t


def rebase(data: dict, old: Path, new: Path) -> dict:
    """``data`` with its relative file paths rewritten from folder ``old`` to ``new``."""
    data = copy.deepcopy(data)
    for _, key, t in file_settings(data):
        if not Path(t[key]).is_absolute():
            t[key] = Path(os.path.relpath(old / t[key], new)).as_posix()
    return data


def parse_run(dict_or_toml_text, path=None, need_gnss: bool = True) -> RunConfig:
    """Validate a run given as a dict or TOML text; ``path`` is where it lives (for
    relative paths and messages); ``need_gnss`` as for :func:`validate`."""
    where = str(path) if path is not None else "run file"
    if isinstance(dict_or_toml_text, str):
        try:
            data = tomllib.loads(dict_or_toml_text)
        except tomllib.TOMLDecodeError as exc:
            raise RunFileError(f"{where}: not valid TOML: {exc}") from None
    else:
        data = dict_or_toml_text
    p = None if path is None else Path(path).expanduser().resolve()
    try:
        return validate(data, p, need_gnss)
    except RunFileError as exc:
        if path is None:
            raise
        raise RunFileError(f"{path}: {exc}") from None


def load_run(path, need_gnss: bool = True) -> RunConfig:
    """Read and validate a run file (``need_gnss`` as for :func:`validate`)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")   # a byte-order mark is not TOML
    except UnicodeDecodeError:
        raise RunFileError(f"{path}: not a text (UTF-8) file") from None
    return parse_run(text, path, need_gnss)


def write_run(run: RunConfig | dict, path, need_gnss: bool = True) -> Path:
    """Write ``run`` (validated first when a dict, ``need_gnss`` as for :func:`validate`) as
    TOML, atomically."""
    from .io.atomic import atomic_write
    path = Path(path)
    if not isinstance(run, RunConfig):
        run = parse_run(run, path, need_gnss)
    new_folder = path.expanduser().resolve().parent
    data = run.data
    if run.path is not None and new_folder != run.folder:
        data = rebase(data, run.folder, new_folder)
    text = _dumps(data)
    with atomic_write(path) as f:
        f.write(text)
    return path
