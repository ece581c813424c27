"""Column/unit mapping of a generic text file (``[imu.csv]`` / ``[gnss.csv]``), Qt-free.

The mapping dialog edits a :class:`ColumnMap`; :func:`preview` reads the first lines of the
file with the IO helper's readers (:func:`gino.io.text.read_imu_csv` /
:func:`~gino.io.text.read_gnss_csv`), so the user sees exactly what processing will read,
unit checks included.  Keys of the table the dialog does not show (a second gyro file, a
column table by header name) are kept as they were.
"""

from __future__ import annotations

import copy
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from gino.io.text import GNSS_FIELDS, IMU_FIELDS, GnssText, ImuText

SKIP = "-"
#: Lines of the file read for the live preview.
PREVIEW_LINES = 400
#: Default columns of a file of n columns, by kind.
DEFAULT_COLUMNS = {"imu": ("time", "gx", "gy", "gz", "ax", "ay", "az"),
                   "gnss": ("time", "lat", "lon", "h", "sd_n", "sd_e", "sd_d")}
#: What the dialog edits, per kind (everything else of the table is kept as it is).
COMMON_KEYS = ("delimiter", "skip_header", "skip_footer", "comment", "time_format",
               "time_tag_file", "time_tag_method")
#: Keys that apply to millisecond ticks only (left out of the table for other time tags).
TICK_KEYS = ("time_tag_file", "time_tag_method")
KIND_KEYS = {"imu": ("accel_unit", "gyro_unit", "accel_scale", "accel_offset", "gyro_scale",
                     "gyro_offset", "temperature_unit"),
             "gnss": ("angle_unit", "sd_up", "velocity_up")}
#: How each choice reads in the dialog.
TIME_FORMAT_LABELS = {
    "sow": "GPS seconds of week",
    "unix-gpst": "Unix-style seconds on GPS time",
    "unix-utc": "Unix seconds (UTC)",
    "datetime": "date and time, GPS time",
    "datetime-utc": "date and time, UTC",
    "tick-ms": "millisecond ticks + RTKLIB time-tag file",
}
DELIMITER_LABELS = {"auto": "found from the file", ",": "comma", ";": "semicolon",
                    "whitespace": "spaces or tabs", "\t": "tab", "|": "bar"}
UNIT_LABELS = {"m/s^2": "m/s² (rate)", "g": "g (rate)", "m/s": "m/s per sample (increment)",
               "rad/s": "rad/s (rate)", "deg/s": "°/s (rate)", "rad": "rad per sample (increment)",
               "deg": "° per sample (increment)", "counts": "raw counts (scale and offset)"}


def fields_of(kind: str) -> tuple[str, ...]:
    return tuple(f for f in (IMU_FIELDS if kind == "imu" else GNSS_FIELDS))


def _defaults(kind: str) -> dict:
    """The declared defaults of what the dialog edits (run-file values: lists, not tuples)."""
    defaults = (ImuText if kind == "imu" else GnssText).defaults()
    return {k: list(defaults[k]) if isinstance(defaults[k], tuple) else defaults[k]
            for k in COMMON_KEYS + KIND_KEYS[kind] if defaults.get(k) is not None}


@dataclass
class ColumnMap:
    """What the user chose; :meth:`table` is the run-file table.

    Attributes
    ----------
    kind : {"imu", "gnss"}
    columns : list of str
        Field of each column (``SKIP`` for none).
    options : dict
        The other keys the dialog edits (delimiter, lines to skip, time format, time-tag
        file, units, counts scale and offset), run-file names and values.
    kept : dict
        Keys of the table the dialog does not edit, written back unchanged.
    column_table : dict or None
        The run file's ``columns`` when it was a table (field -> column number or header
        name): written back as it was unless the columns are changed.
    """

    kind: str
    columns: list[str] = field(default_factory=list)
    options: dict = field(default_factory=dict)
    kept: dict = field(default_factory=dict)
    column_table: dict | None = None
    _shown_columns: list[str] = field(default_factory=list, repr=False)

    @classmethod
    def from_table(cls, kind: str, table: dict | None, ncols: int,
                   header: tuple[str, ...] = ()) -> "ColumnMap":
        t = copy.deepcopy(dict(table or {}))
        cols = t.pop("columns", None)
        column_table = None
        if isinstance(cols, dict):
            column_table = cols
            cols = columns_from_table(cols, header, ncols)
        elif not isinstance(cols, list):
            default = DEFAULT_COLUMNS[kind]
            cols = [default[i] if i < len(default) else SKIP for i in range(ncols)]
        cols = [c if c else SKIP for c in cols] + [SKIP] * max(0, ncols - len(cols))
        edited = COMMON_KEYS + KIND_KEYS[kind]
        options = {**_defaults(kind), **{k: t.pop(k) for k in edited if k in t}}
        return cls(kind, cols, options, t, column_table, list(cols))

    def set(self, key: str, value) -> None:
        """Set an edited option (None removes an optional one: the time-tag file)."""
        if key not in COMMON_KEYS + KIND_KEYS[self.kind]:
            raise KeyError(key)
        if value is None:
            self.options.pop(key, None)
        else:
            self.options[key] = value

    def table(self) -> dict:
        cols = list(self.columns)
        while cols and cols[-1] == SKIP:
            cols.pop()
        if self.column_table is not None and self.columns == self._shown_columns:
            columns = copy.deepcopy(self.column_table)
        else:
            columns = ["" if c == SKIP else c for c in cols]
        t = {"columns": columns, **copy.deepcopy(self.kept)}
        for k, v in self.options.items():
            if k in TICK_KEYS and self.options.get("time_format") != "tick-ms":
                continue
            t[k] = copy.deepcopy(v)
        return t


def columns_from_table(table: dict, header: tuple[str, ...], ncols: int) -> list[str]:
    """A column table (field -> 1-based number or header name) as a list by position."""
    cols = [SKIP] * ncols
    for name, col in table.items():
        i = col - 1 if isinstance(col, int) else (header.index(col) if col in header else -1)
        if 0 <= i:
            cols.extend([SKIP] * (i + 1 - len(cols)))
            cols[i] = name
    return cols


#: longest line kept for the preview (a file without newlines is not read whole)
PREVIEW_LINE_BYTES = 1 << 16


def head_lines(path, n: int = PREVIEW_LINES) -> list[str]:
    """The first ``n`` lines of a text file (undecodable bytes replaced, a byte-order mark
    dropped, each line at most :data:`PREVIEW_LINE_BYTES`)."""
    out = []
    with open(path, "rb") as f:
        for i in range(n):
            line = f.readline(PREVIEW_LINE_BYTES)
            if not line:
                break
            out.append(line.decode("utf-8-sig" if i == 0 else "utf-8", "replace")
                       .rstrip("\r\n"))
    return out


def _data_lines(lines: list[str], cmap: ColumnMap) -> list[str]:
    comment = cmap.options.get("comment", "#")
    blanks = " \t\r"      # the readers' own blanks (gino.io._scan.BLANKS)
    return [ln for ln in lines[int(cmap.options.get("skip_header", 0)):]
            if ln.strip(blanks) and not (comment and ln.lstrip(blanks).startswith(comment))]


def split_rows(lines: list[str], cmap: ColumnMap, rows: int = 12) -> list[list[str]]:
    """The first data rows split into fields as the reader will (for the column table)."""
    from gino.io.table import guess_delimiter, split_fields
    data = _data_lines(lines, cmap)
    if not data:
        return []
    delim = cmap.options.get("delimiter", "auto")
    delim = guess_delimiter(data[-1]) if delim == "auto" else delim
    return [split_fields(ln, delim) for ln in data[:rows]]


def header_names(lines: list[str], cmap: ColumnMap) -> tuple[str, ...]:
    """The header line's names when the first data line is not numeric."""
    from gino.io.table import looks_numeric
    rows = split_rows(lines, cmap, 1)
    return tuple(rows[0]) if rows and not any(looks_numeric(f) for f in rows[0]) else ()


def suggested_tag(path) -> str | None:
    """The RTKLIB time-tag file beside a data file (``imu.csv`` -> ``imu.csv.tag``)."""
    tag = Path(str(path) + ".tag")
    return str(tag.resolve()) if tag.is_file() else None


@dataclass
class Preview:
    """What the reader made of the first lines: ``ok``, a summary, warnings or the error."""

    ok: bool
    summary: str
    warnings: list[str] = field(default_factory=list)


def preview(path, cmap: ColumnMap, lines: list[str] | None = None) -> Preview:
    """Read the first lines of ``path`` with the mapping and the unit checks, as
    processing would: lines to skip at the end count only when the lines are the whole
    file, and millisecond ticks are stretched as those of the whole file."""
    from gino.errors import GinoError
    from gino.io.checks import LoadReport, check_imu_units
    from gino.io.text import file_tick_range, read_gnss_csv, read_imu_csv
    whole = lines is None or len(lines) < PREVIEW_LINES
    lines = head_lines(path) if lines is None else lines
    rep = LoadReport()
    name = Path(path).name
    cls, where = (ImuText, "imu.csv") if cmap.kind == "imu" else (GnssText, "gnss.csv")
    with tempfile.TemporaryDirectory(prefix="gino-preview-") as tmp:
        sample = Path(tmp) / name
        sample.write_text("\n".join(lines) + "\n", encoding="utf-8")
        try:
            opts = cls.from_table(cmap.table(), where)
            ticks = file_tick_range(path, opts) if opts.time_format == "tick-ms" else None
            part = opts if whole else opts.replace(skip_footer=0)
            folder = Path(path).parent
            if cmap.kind == "imu":
                imu = read_imu_csv(sample, part, folder=folder, report=rep, tick_range=ticks)
                gyro, accel = imu.rates()
                check_imu_units(gyro, accel, 1.0 / imu.rate_hz, str(path), rep)
                summary = _imu_summary(imu)
            else:
                g = read_gnss_csv(sample, part, folder=folder, report=rep, tick_range=ticks)
                summary = _gnss_summary(g)
        except (GinoError, OSError) as exc:
            return Preview(False, _plain(str(exc).replace(str(sample), name)))
    warnings = [w.replace(str(sample), name) for w in rep.warnings]
    if ticks is not None and not whole and opts.time_tag_method == "write-times":
        # the device clock is fitted under the tag's write times of the whole file only
        warnings.append("The preview stretches the ticks between the tag's start and end; "
                        "the clock under the tag's write times is fitted when the whole file "
                        "is read (see the inspection report for its first time and rate).")
    return Preview(True, summary, warnings)


#: run-file names in the reader's messages -> the dialog's labels
_DIALOG_WORDS = ((r"(imu|gnss)\.csv\.time_tag_file: missing \(required with time_format = "
                  r"'tick-ms'\)", "Choose the time-tag file: millisecond ticks need the RTKLIB "
                                  ".tag file of the log"),
                 (r"\(time_tag_file\)", "(the time-tag file)"),
                 (r"(imu|gnss)\.csv\.columns", "the columns"),
                 (r"(imu|gnss)\.csv\.(\w+)", r"\2"), (r"\[(imu|gnss)\.csv\]", "the description"),
                 (r"time_format", "the time tags"))


def _plain(text: str) -> str:
    """A reader's message with the run-file names replaced by the dialog's."""
    import re
    for pattern, words in _DIALOG_WORDS:
        text = re.sub(pattern, words, text)
    return text


def _xyz(values, names: str = "xyz") -> str:
    """``x 1.000, y -0.500, z 9.810``: three numbers as a surveyor reads them."""
    return ", ".join(f"{n} {v:.3f}" for n, v in zip(names, values))


def _imu_summary(imu) -> str:
    import numpy as np

    from gino.units import DEG
    gyro, accel = imu.rates()
    return (f"the first {len(imu)} samples, from {imu.time_s[0]:.3f} s of the GPS week, at "
            f"{imu.rate_hz:.4g} Hz as {imu.kind}s; first sample: gyro {_xyz(gyro[0] / DEG)} °/s, "
            f"accel {_xyz(accel[0])} m/s²; mean |f| = "
            f"{np.linalg.norm(accel, axis=1).mean():.4f} m/s²")


def _gnss_summary(g) -> str:
    import numpy as np
    lat, lon, h = np.degrees(g.llh[0, 0]), np.degrees(g.llh[0, 1]), g.llh[0, 2]
    return (f"the first {len(g)} epochs, from {g.time_s[0]:.3f} s of the GPS week; lat "
            f"{lat:.8f}°, lon {lon:.8f}°, h {h:.3f} m, σ {_xyz(g.sd_ned_m[0], 'NED')} m")


#: The choices of the dialog's boxes, from the declarations of [imu.csv] and [gnss.csv].
CHOICES = {s.name: s.allowed() for cls in (ImuText, GnssText) for s in cls.SETTINGS
           if s.name in ("delimiter", "time_format", "accel_unit", "gyro_unit", "angle_unit",
                         "temperature_unit", "time_tag_method")}
TAG_METHOD_LABELS = {"stretch": "first and last tick on the tag's start and end",
                     "write-times": "device clock fitted under the tag's write times"}
LABELS = {"delimiter": DELIMITER_LABELS, "time_format": TIME_FORMAT_LABELS,
          "time_tag_method": TAG_METHOD_LABELS,
          "accel_unit": UNIT_LABELS, "gyro_unit": UNIT_LABELS,
          "angle_unit": {"deg": "degrees", "rad": "radians"},
          "temperature_unit": {"C": "°C", "K": "K", "F": "°F"}}


def parse_numbers(text: str) -> float | list[float]:
    """A counts scale or offset as typed: one number, or three separated by commas/spaces."""
    from gino.errors import InputError
    parts = text.replace(",", " ").split()
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise InputError(f"{text!r}: expected one number or three (x, y, z)") from None
    if len(values) not in (1, 3):
        raise InputError(f"{text!r}: expected one number or three (x, y, z)")
    return values[0] if len(values) == 1 else values


def format_numbers(value) -> str:
    if isinstance(value, (list, tuple)):
        return ", ".join(f"{float(v):.10g}" for v in value)
    return f"{float(value):.10g}"
