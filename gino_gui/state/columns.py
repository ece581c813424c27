"""Column/unit mapping of a generic text file (``[imu.csv]`` / ``[gnss.csv]``), Qt-free.

The mapping dialog edits a :class:`ColumnMap`; :func:`preview` reads the first lines of the
file with the IO helper's readers (:func:`gino.io.text.read_imu_csv` /
:func:`~gino.io.text.read_gnss_csv`), so the user sees exactly what processing will read,
unit checks included.
"""

from __future__ import annotations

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


def fields_of(kind: str) -> tuple[str, ...]:
    return tuple(f for f in (IMU_FIELDS if kind == "imu" else GNSS_FIELDS))


@dataclass
class ColumnMap:
    """What the user chose; :meth:`table` is the run-file table."""

    kind: str
    columns: list[str] = field(default_factory=list)
    delimiter: str = "auto"
    skip_header: int = 0
    comment: str = "#"
    time_format: str = "sow"
    accel_unit: str = "m/s^2"
    gyro_unit: str = "rad/s"
    angle_unit: str = "deg"

    @classmethod
    def from_table(cls, kind: str, table: dict | None, ncols: int) -> "ColumnMap":
        t = dict(table or {})
        cols = t.get("columns")
        if not isinstance(cols, list):
            default = DEFAULT_COLUMNS[kind]
            cols = [default[i] if i < len(default) else SKIP for i in range(ncols)]
        cols = [c if c else SKIP for c in cols] + [SKIP] * max(0, ncols - len(cols))
        keys = ("delimiter", "skip_header", "comment", "time_format", "accel_unit",
                "gyro_unit", "angle_unit")
        return cls(kind, cols, **{k: t[k] for k in keys if k in t})

    def table(self) -> dict:
        cols = list(self.columns)
        while cols and cols[-1] == SKIP:
            cols.pop()
        t = {"columns": ["" if c == SKIP else c for c in cols], "delimiter": self.delimiter,
             "skip_header": int(self.skip_header), "comment": self.comment,
             "time_format": self.time_format}
        if self.kind == "imu":
            t.update(accel_unit=self.accel_unit, gyro_unit=self.gyro_unit)
        else:
            t["angle_unit"] = self.angle_unit
        return t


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


def split_rows(lines: list[str], cmap: ColumnMap, rows: int = 12) -> list[list[str]]:
    """The first data rows split into fields as the reader will (for the column table)."""
    from gino.io.table import guess_delimiter, split_fields
    blanks = " \t\r"      # the readers' own blanks (gino.io._scan.BLANKS)
    data = [ln for ln in lines[cmap.skip_header:] if ln.strip(blanks) and
            not (cmap.comment and ln.lstrip(blanks).startswith(cmap.comment))]
    if not data:
        return []
    delim = guess_delimiter(data[-1]) if cmap.delimiter == "auto" else cmap.delimiter
    return [split_fields(ln, delim) for ln in data[:rows]]


@dataclass
class Preview:
    """What the reader made of the first lines: ``ok``, a summary, warnings or the error."""

    ok: bool
    summary: str
    warnings: list[str] = field(default_factory=list)


def preview(path, cmap: ColumnMap, lines: list[str] | None = None) -> Preview:
    """Read the first lines of ``path`` with the mapping and the unit checks, as
    processing would."""
    from gino.errors import GinoError
    from gino.io.checks import LoadReport, check_imu_units
    from gino.io.text import read_gnss_csv, read_imu_csv
    lines = head_lines(path) if lines is None else lines
    rep = LoadReport()
    with tempfile.TemporaryDirectory(prefix="gino-preview-") as tmp:
        sample = Path(tmp) / Path(path).name
        sample.write_text("\n".join(lines) + "\n", encoding="utf-8")
        try:
            if cmap.kind == "imu":
                imu = read_imu_csv(sample, cmap.table(), folder=Path(path).parent, report=rep)
                gyro, accel = imu.rates()
                check_imu_units(gyro, accel, 1.0 / imu.rate_hz, str(path), rep)
                summary = _imu_summary(imu)
            else:
                g = read_gnss_csv(sample, cmap.table(), folder=Path(path).parent, report=rep)
                summary = _gnss_summary(g)
        except (GinoError, OSError) as exc:
            return Preview(False, str(exc).replace(str(sample), Path(path).name))
    return Preview(True, summary, [w.replace(str(sample), Path(path).name)
                                   for w in rep.warnings])


def _imu_summary(imu) -> str:
    import numpy as np
    gyro, accel = imu.rates()
    return (f"{len(imu)} samples read at {imu.rate_hz:.4g} Hz as {imu.kind}s; first sample: "
            f"gyro {np.array2string(gyro[0], precision=5)} rad/s, accel "
            f"{np.array2string(accel[0], precision=4)} m/s²; mean |f| = "
            f"{np.linalg.norm(accel, axis=1).mean():.4f} m/s²")


def _gnss_summary(g) -> str:
    import numpy as np
    lat, lon, h = np.degrees(g.llh[0, 0]), np.degrees(g.llh[0, 1]), g.llh[0, 2]
    return (f"{len(g)} epochs; first: lat {lat:.8f}°, lon {lon:.8f}°, h {h:.3f} m, σ NED "
            f"{np.array2string(g.sd_ned_m[0], precision=3)} m")


#: The choices of the dialog's boxes, from the declarations of [imu.csv] and [gnss.csv].
CHOICES = {s.name: s.allowed() for cls in (ImuText, GnssText) for s in cls.SETTINGS
           if s.name in ("delimiter", "time_format", "accel_unit", "gyro_unit", "angle_unit")}
