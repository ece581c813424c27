"""Generic delimited text (comma, semicolon, bar, whitespace) for IMU and GNSS files.

A description table (``[imu.csv]`` or ``[gnss.csv]`` of the run file, see
:mod:`gino.runfile`) names the columns, the separator, the lines to skip and the units:

- columns: a list of field names in file order (``""`` or ``"-"`` skips a column, which may
  hold any text), or a table ``field = column number (1-based) | "header name"``;
- time: ``sow`` (as written), ``unix-gpst`` / ``unix-utc`` (Unix-style seconds), ``datetime``
  / ``datetime-utc`` (``yyyy/mm/dd hh:mm:ss.sss`` in one field, or ``date`` and ``time``
  columns), ``tick-ms`` (millisecond counter put on GPST by an RTKLIB ``.tag`` file);
- IMU units: accel ``m/s^2``, ``g`` (rates) or ``m/s`` (increments); gyro ``rad/s``,
  ``deg/s`` (rates) or ``rad``, ``deg`` (increments); ``counts`` for raw sensors with
  ``*_scale`` (SI per count) and ``*_offset`` (counts): ``SI = (counts - offset) * scale``;
- an optional temperature column (``C``, ``K`` or ``F``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import FileFormatError, RunFileError
from ..types import GnssData, ImuData
from ..units import DEG, G0
from ._scan import T_DATE, T_DATETIME, T_NUMBER, T_SKIP, T_TIME
from .checks import LoadReport, check_positive, check_time
from .gpstime import GPS_EPOCH_UNIX, gps_seconds_from_unix, sow_from_parts, week_seconds
from .table import (first_data_line, looks_numeric, read_bytes, scan_table, split_fields,
                    split_lines)

_ACCEL = {"m/s^2": (1.0, "rate"), "g": (G0, "rate"), "m/s": (1.0, "increment")}
_GYRO = {"rad/s": (1.0, "rate"), "deg/s": (DEG, "rate"), "rad": (1.0, "increment"),
         "deg": (DEG, "increment")}
_DEFAULTS = {"delimiter": "auto", "skip_header": 0, "skip_footer": 0, "comment": "#",
             "time_format": "sow", "accel_unit": "m/s^2", "gyro_unit": "rad/s",
             "accel_scale": 1.0, "accel_offset": 0.0, "gyro_scale": 1.0, "gyro_offset": 0.0,
             "temperature_unit": "C", "angle_unit": "deg", "sd_up": False,
             "velocity_up": False}


def _opts(cfg: dict) -> dict:
    return {**_DEFAULTS, **cfg}


def _layout(path: str, data: bytes, cfg: dict) -> tuple[dict[str, int], int, str, tuple]:
    """Column index (0-based) of each field, the number of columns, the separator and the
    header names, from the description and the first lines of the file."""
    start, stop, _ = split_lines(data, cfg["skip_header"], cfg["skip_footer"])
    comment = cfg["comment"] or None
    pos, _, text = first_data_line(data, start, stop, comment)
    if not text:
        raise FileFormatError("holds no data lines", path)
    delim = cfg["delimiter"]
    if delim == "auto":
        from .table import guess_delimiter
        delim = guess_delimiter(text)
    fields = split_fields(text, delim)
    names: tuple[str, ...] = ()
    numeric = [looks_numeric(f) for f in fields]
    if not any(numeric):
        names = tuple(fields)
        end = data.find(b"\n", pos, stop)
        _, _, nxt = first_data_line(data, stop if end < 0 else end + 1, stop, comment)
        if not nxt:
            raise FileFormatError("holds a header line but no data lines", path)
        fields = split_fields(nxt, delim)
    ncols = len(fields)
    columns = cfg["columns"]
    index: dict[str, int] = {}
    if isinstance(columns, list):
        for i, name in enumerate(columns):
            if name not in ("", "-"):
                index[name] = i
        if len(columns) > ncols:
            raise FileFormatError(f"the description names {len(columns)} columns but the "
                                  f"first data line has {ncols}", path)
    else:
        for name, col in columns.items():
            if isinstance(col, str):
                if col not in names:
                    raise FileFormatError(f"no column named {col!r} in the header line "
                                          f"({', '.join(names) or 'no header line'})", path)
                index[name] = names.index(col)
            else:
                if col > ncols:
                    raise FileFormatError(f"column {col} of {name!r} is beyond the {ncols} "
                                          f"columns of the first data line", path)
                index[name] = col - 1
    return index, ncols, delim, names


def _scan(path, cfg: dict, report: LoadReport):
    """Parse the file by its description; returns (table, column index)."""
    path = str(path)
    data = read_bytes(path)
    index, ncols, delim, names = _layout(path, data, cfg)
    types = np.full(ncols, T_SKIP, np.int64)
    for name, i in index.items():
        types[i] = T_NUMBER
    tf = cfg["time_format"]
    if tf.startswith("datetime"):
        if "date" in index:
            types[index["date"]], types[index["time"]] = T_DATE, T_TIME
        else:
            types[index["time"]] = T_DATETIME
    tab = scan_table(path, data=data, ncols=ncols, types=types, delimiter=delim,
                     comment=cfg["comment"] or None, skip_header=cfg["skip_header"],
                     skip_footer=cfg["skip_footer"], header="yes" if names else "no",
                     what=f"the {ncols} columns of the first data line")
    report.path = path
    report.columns = list(names) if names else [
        next((n for n, i in index.items() if i == c), "-") for c in range(ncols)]
    return tab, index


def _time(tab, index, cfg, folder, report) -> np.ndarray:
    v = tab.values
    tf = cfg["time_format"]
    col = v[:, index["time"]]
    report.units["time"] = tf
    if tf == "sow":
        return col
    if tf in ("unix-gpst", "unix-utc"):
        g = gps_seconds_from_unix(col, utc=tf == "unix-utc")
        t, report.gps_week = week_seconds(g)
        return t
    if tf.startswith("datetime"):
        system = "utc" if tf == "datetime-utc" else "gpst"
        if "date" in index:
            whole = v[:, index["date"]] + np.floor(col)
            frac = col - np.floor(col)
        else:
            whole, frac = np.floor(col), col - np.floor(col)
        t, report.gps_week = sow_from_parts(whole, frac, system)
        return t
    # tick-ms
    tag = _beside(cfg["time_tag_file"], folder)
    start_unix, span_s = read_time_tag(tag)
    ticks = col
    if ticks.size < 2 or ticks[-1] <= ticks[0]:
        raise FileFormatError("the tick column does not increase from the first to the last "
                              "line", tab.path)
    # the ticks are stretched linearly onto the logging interval of the tag file, as
    # rtklibexplorer's convert_imu_file.py does
    unix = start_unix + (ticks - ticks[0]) / (ticks[-1] - ticks[0]) * span_s
    t, report.gps_week = week_seconds(unix - GPS_EPOCH_UNIX)
    return t


def read_time_tag(path) -> tuple[float, float]:
    """RTKLIB ``.tag`` file: (GPST start of the log as Unix-style seconds, logged span (s)).

    Layout: 60-byte text header (``TIMETAG RTKLIB ...``), uint32 tick, uint32 seconds,
    float64 fraction (the start), then pairs (uint32 ms since the start, uint32 file
    position).
    """
    p = Path(path)
    if not p.exists():
        raise FileFormatError("time-tag file not found (time_tag_file)", str(p))
    data = p.read_bytes()
    if not data.startswith(b"TIMETAG") or len(data) < 84 or (len(data) - 76) % 8:
        raise FileFormatError("not an RTKLIB time-tag file (TIMETAG header, 76 bytes, then "
                              "8-byte pairs)", str(p))
    seconds = int(np.frombuffer(data[64:68], "<u4")[0])
    frac = float(np.frombuffer(data[68:76], "<f8")[0])
    pairs = np.frombuffer(data[76:], "<u4").reshape(-1, 2)
    return seconds + frac, float(pairs[-1, 0]) / 1000.0


def _read(path, cfg, folder, report, fmt):
    """Defaults filled, the report, the table, the column index and the times."""
    cfg = _opts(cfg)
    rep = report if report is not None else LoadReport()
    rep.format = fmt
    tab, index = _scan(path, cfg, rep)
    return cfg, rep, tab, index, _time(tab, index, cfg, folder, rep)


def _beside(name, folder) -> Path:
    """``name`` as a path, relative names taken in ``folder`` (the run file's)."""
    p = Path(name)
    return p if p.is_absolute() or folder is None else Path(folder) / p


def _xyz(v, index, names) -> np.ndarray:
    return v[:, [index[n] for n in names]]


def _to_si(values: np.ndarray, sensor: str, cfg: dict, units: dict, counts_kind: str):
    """``values`` of ``sensor`` ("accel" or "gyro") in SI, and whether they are rates or
    increments, from the unit of ``[imu.csv]`` (raw counts use its offset and scale)."""
    unit = cfg[f"{sensor}_unit"]
    if unit == "counts":
        return ((values - np.asarray(cfg[f"{sensor}_offset"]))
                * np.asarray(cfg[f"{sensor}_scale"]), counts_kind)
    factor, unit_kind = units[unit]
    return values * factor, unit_kind


def read_imu_csv(path, cfg: dict, kind: str = "auto", folder=None,
                 report: LoadReport | None = None) -> ImuData:
    """Read an IMU text file described by ``cfg`` (an ``[imu.csv]`` table)."""
    from .kfgins import imu_from_table
    cfg, rep, tab, index, t = _read(path, cfg, folder, report, "csv-imu")
    v = tab.values
    accel = _xyz(v, index, ("ax", "ay", "az"))
    if "gyro_file" in cfg:
        gpath = _beside(cfg["gyro_file"], folder)
        if not gpath.exists():
            raise FileFormatError("gyro file not found (imu.csv.gyro_file)", str(gpath))
        gtab, gindex = _scan(gpath, {**cfg, "columns": cfg["gyro_columns"]}, LoadReport())
        gt = _time(gtab, gindex, cfg, folder, LoadReport())
        if gt.shape != t.shape or not np.array_equal(gt, t):
            row = int(np.argmax(gt[:t.size] != t[:gt.size])) if min(t.size, gt.size) else 0
            raise FileFormatError(
                f"its time stamps differ from the accelerometer file {Path(path).name} "
                f"({gt.size} against {t.size} lines); both files must hold the same epochs",
                gtab.path, int(gtab.line_no[min(row, gt.size - 1)]))
        gyro = _xyz(gtab.values, gindex, ("gx", "gy", "gz"))
        rep.path = f"{tab.path} + {gtab.path}"
    else:
        gyro = _xyz(v, index, ("gx", "gy", "gz"))
    au, gu = cfg["accel_unit"], cfg["gyro_unit"]
    counts_kind = "rate" if kind == "auto" else kind
    accel, akind = _to_si(accel, "accel", cfg, _ACCEL, counts_kind)
    gyro, gkind = _to_si(gyro, "gyro", cfg, _GYRO, counts_kind)
    if akind != gkind:
        raise RunFileError(f"imu.csv: the accelerometer is read as {akind}s and the gyro as "
                           f"{gkind}s; both must be rates or both increments")
    if kind not in ("auto", akind):
        raise RunFileError(f"imu.kind: {kind!r} disagrees with the units of [imu.csv] "
                           f"({au}, {gu})")
    rep.units.update(accel=au, gyro=gu)
    temp = None
    if "temperature" in index:
        temp = v[:, index["temperature"]]
        unit = cfg["temperature_unit"]
        temp = temp - 273.15 if unit == "K" else (temp - 32.0) / 1.8 if unit == "F" else temp
        rep.units["temperature"] = unit
    return imu_from_table(t, gyro, accel, akind, tab.path, tab.line_no, rep, temp)


def read_gnss_csv(path, cfg: dict, folder=None, report: LoadReport | None = None,
                  lever_arm_b=(0.0, 0.0, 0.0), name: str = "ant1") -> GnssData:
    """Read a GNSS text file described by ``cfg`` (a ``[gnss.csv]`` table)."""
    from ..earth import ecef_to_llh
    cfg, rep, tab, index, t = _read(path, cfg, folder, report, "csv-gnss")
    v = tab.values
    if {"lat", "lon", "h"} <= index.keys():
        f = DEG if cfg["angle_unit"] == "deg" else 1.0
        llh = np.column_stack((v[:, index["lat"]] * f, v[:, index["lon"]] * f,
                               v[:, index["h"]]))
        bad = np.flatnonzero((np.abs(llh[:, 0]) > np.pi / 2) | (np.abs(llh[:, 1]) > 2 * np.pi))
        if bad.size:
            tab.fail(f"latitude/longitude out of range for unit {cfg['angle_unit']}",
                     int(bad[0]), index["lat"] + 1)
        rep.units["position"] = f"{cfg['angle_unit']}, m"
    else:
        llh = ecef_to_llh(_xyz(v, index, ("x", "y", "z")))
        rep.units["position"] = "ECEF m"
    if not {"sd_n", "sd_e", "sd_d"} <= index.keys():
        raise RunFileError("gnss.csv.columns: needs sd_n, sd_e and sd_d (or give sd_m in the "
                           "[[gnss]] table and map them to any numeric column)")
    cols = [index[k] for k in ("sd_n", "sd_e", "sd_d")]
    sd = v[:, cols]
    check_positive(sd, tab.path, tab.line_no, ("sd_n", "sd_e", "sd_d"),
                   tuple(c + 1 for c in cols))
    vel = sd_vel = None
    if {"vn", "ve", "vd"} <= index.keys():
        vel = _xyz(v, index, ("vn", "ve", "vd"))
        if cfg["velocity_up"]:
            vel = vel * [1.0, 1.0, -1.0]
        if {"sd_vn", "sd_ve", "sd_vd"} <= index.keys():
            sd_vel = _xyz(v, index, ("sd_vn", "sd_ve", "sd_vd"))
            if not np.all(sd_vel > 0):
                sd_vel = None
    q = v[:, index["quality"]].astype(np.int64) if "quality" in index else None
    ns = v[:, index["ns"]].astype(np.int64) if "ns" in index else None
    keep = check_time(t, tab.path, tab.line_no, rep, what="GNSS epochs")

    def k(a):
        return None if a is None else a[keep]

    return GnssData(time_s=t[keep], llh=llh[keep], sd_ned_m=sd[keep], quality=k(q),
                    vel_ned_mps=k(vel), sd_vel_ned_mps=k(sd_vel), num_sats=k(ns),
                    lever_arm_b=lever_arm_b, name=name, source=tab.path)
