"""The TOML run file: parse, validate, fill defaults, write back.

A run file names the input files and every processing choice (DESIGN §3).  Validation is
driven by the tables of allowed keys below (:data:`SCHEMA`, :data:`ALIGNMENT_KEYS`,
:data:`PROCESSING_KEYS`); an error names the key (``gnss[2].lever_arm_m: expected 3 numbers,
got 2``; ``[[gnss]]`` tables are counted from 1) and an unknown key suggests the closest valid
one.  Sub-tables owned by other areas (``[imu.errors]``, ``[imu.calibration]``, ``[imu.bias]``,
``[imu.denoise]``) are plain tables in the schema: the last three are checked at load time
by :func:`gino.preprocess.validate_imu_tables`, ``[imu.errors]`` by its user.

To add a key, add one :class:`Key` line to the right table.
"""

from __future__ import annotations

import copy
import difflib
import math
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path

from .errors import RunFileError

_REQUIRED = object()     # the key must be present
_OPTIONAL = object()     # no default: absent unless given


@dataclass(frozen=True)
class Key:
    """One allowed key.

    ``kind`` is one of ``str``, ``float``, ``int``, ``bool``, ``vec3`` (3 numbers),
    ``numbers`` (a number or 3 numbers), ``windows`` (list of ``[start, end]``), ``strs``
    (list of strings), ``vecs3`` (list of 3-number lists), ``columns`` (list of names or table
    name -> column), ``table`` (free table), ``quality_table`` (quality name -> number > 0).
    """

    kind: str
    default: object = _OPTIONAL
    choices: tuple = ()
    doc: str = ""
    positive: bool = False


IMU_FORMATS = ("kfgins", "csv", "imr", "auto")
GNSS_FORMATS = ("rtklib-pos", "kfgins", "csv", "nav", "auto")
REFERENCE_FORMATS = ("nav", "sbet", "trajectory-csv", "auto")
OUTPUT_FORMATS = ("csv", "pos-att", "sbet", "kml", "utm", "project")
QUALITY_NAMES = ("fix", "float", "sbas", "dgps", "single", "ppp", "unknown")
IMU_FIELDS = ("time", "date", "gx", "gy", "gz", "ax", "ay", "az", "temperature")
GNSS_FIELDS = ("time", "date", "lat", "lon", "h", "x", "y", "z", "sd_n", "sd_e", "sd_d",
               "vn", "ve", "vd", "sd_vn", "sd_ve", "sd_vd", "quality", "ns")
TIME_FORMATS = ("sow", "unix-gpst", "unix-utc", "datetime", "datetime-utc", "tick-ms")
ACCEL_UNITS = ("m/s^2", "g", "m/s", "counts")
GYRO_UNITS = ("rad/s", "deg/s", "rad", "deg", "counts")
DELIMITERS = ("auto", ",", ";", "whitespace", "\t", "|")


def _text_table(fields: tuple[str, ...], accel_gyro: bool) -> dict[str, Key]:
    """Keys of a generic delimited text description (``[imu.csv]``, ``[[gnss]] csv``)."""
    keys = {
        "columns": Key("columns", _REQUIRED, fields,
                       "list of field names in column order ('' or '-' skips a column), or a "
                       "table field -> 1-based column number or header name"),
        "delimiter": Key("str", "auto", DELIMITERS, "field separator"),
        "skip_header": Key("int", 0, doc="lines to skip at the top (after them, a header "
                                          "line is recognised when it is not numeric)"),
        "skip_footer": Key("int", 0, doc="lines to skip at the end"),
        "comment": Key("str", "#", doc="lines starting with this are ignored"),
        "time_format": Key("str", "sow", TIME_FORMATS,
                           "sow: seconds as written (GPS seconds of week); unix-gpst / "
                           "unix-utc: Unix-style seconds -> GPS seconds of week; datetime / "
                           "datetime-utc: 'yyyy/mm/dd hh:mm:ss.sss' (date and time may be two "
                           "columns); tick-ms: millisecond ticks put on GPST by time_tag_file"),
        "time_tag_file": Key("str", doc="RTKLIB .tag file for time_format = 'tick-ms'"),
    }
    if accel_gyro:
        keys.update({
            "accel_unit": Key("str", "m/s^2", ACCEL_UNITS,
                              "m/s^2 or g (rates), m/s (increments), counts (raw)"),
            "gyro_unit": Key("str", "rad/s", GYRO_UNITS,
                             "rad/s or deg/s (rates), rad or deg (increments), counts (raw)"),
            "accel_scale": Key("numbers", 1.0,
                               doc="counts: m/s^2 (or m/s) per count, 1 or 3 numbers"),
            "accel_offset": Key("numbers", 0.0, doc="counts: zero offset in counts"),
            "gyro_scale": Key("numbers", 1.0, doc="counts: rad/s (or rad) per count"),
            "gyro_offset": Key("numbers", 0.0, doc="counts: zero offset in counts"),
            "temperature_unit": Key("str", "C", ("C", "K", "F")),
            "gyro_file": Key("str", doc="gyro samples in a second file with the same time "
                                        "stamps and layout options (e.g. raw Xsens records)"),
            "gyro_columns": Key("columns", _OPTIONAL, fields,
                                "columns of gyro_file (as 'columns'): time, gx, gy, gz"),
        })
    else:
        keys.update({
            "angle_unit": Key("str", "deg", ("deg", "rad"), "unit of lat and lon"),
            "sd_up": Key("bool", False, doc="the sd_d column is the up sigma (same value)"),
            "velocity_up": Key("bool", False, doc="the vd column holds the up velocity"),
        })
    return keys


#: Keys of every table.  ``alignment`` and ``processing`` are in their own tables below.
SCHEMA: dict[str, dict[str, Key]] = {
    "": {
        "name": Key("str", doc="a title for the run"),
        "description": Key("str", doc="free notes"),
    },
    "imu": {
        "file": Key("str", _REQUIRED, doc="IMU data file"),
        "format": Key("str", "auto", IMU_FORMATS, "auto: detected from the content"),
        "kind": Key("str", "auto", ("increment", "rate", "auto"),
                    "increment (rad, m/s per sample) or rate (rad/s, m/s^2); auto: from the "
                    "format (kfgins: increment, csv: from the units, imr: from its header)"),
        "frame": Key("str", "frd", ("frd", "flu", "rfu"),
                     "axes of the sensor as recorded; converted to forward-right-down"),
        "sensor_to_body_rpy_deg": Key("vec3", [0.0, 0.0, 0.0],
                                      doc="mounting: roll, pitch, yaw (ZYX) of C_bs, the "
                                          "rotation from the sensor axes (after 'frame') to "
                                          "the FRD body frame; applied at read time"),
        "grade": Key("str", "tactical", ("strategic", "navigation", "tactical", "mems"),
                     "error profile of resources/imu_grades.toml"),
        "time_offset_s": Key("float", 0.0, doc="added to the IMU time tags (gino sync)"),
        "rate_hz": Key("float", 0.0, doc="expected sample rate, checked; 0 = not checked"),
        "unit_checks": Key("bool", True, doc="stop when the accelerometer/gyro magnitudes "
                                             "say the units or the kind are wrong"),
        "csv": Key("table", doc="[imu.csv]: description of a delimited text file"),
        "errors": Key("table", doc="[imu.errors]: error-model overrides (grades)"),
        "calibration": Key("table", doc="[imu.calibration] (preprocess)"),
        "bias": Key("table", doc="[imu.bias] (preprocess)"),
        "denoise": Key("table", doc="[imu.denoise] (preprocess)"),
    },
    "imu.csv": _text_table(IMU_FIELDS, accel_gyro=True),
    "gnss": {
        "file": Key("str", _REQUIRED, doc="GNSS solution file of this antenna"),
        "format": Key("str", "auto", GNSS_FORMATS, "auto: detected from the content"),
        "lever_arm_m": Key("vec3", [0.0, 0.0, 0.0],
                           doc="antenna phase centre in the body frame (FRD, m)"),
        "name": Key("str", doc="antenna name; default ant1, ant2, ..."),
        "sd_scale": Key("quality_table",
                        doc="multiply the file's sigmas by quality: fix, float, sbas, dgps, "
                            "single, ppp, unknown"),
        "sd_m": Key("vec3", doc="sigma north, east, down (m) replacing the file's (needed "
                                "for formats without sigmas, e.g. nav)"),
        "qualities": Key("strs", list(QUALITY_NAMES), QUALITY_NAMES,
                         "solution qualities to use; other epochs are dropped"),
        "csv": Key("table", doc="[gnss.csv]: description of a delimited text file"),
    },
    "gnss.csv": _text_table(GNSS_FIELDS, accel_gyro=False),
    "static": {
        "windows": Key("windows", [], doc="stationary windows [[start_s, end_s], ...]"),
    },
    "reference": {
        "file": Key("str", _REQUIRED, doc="reference trajectory to compare with"),
        "format": Key("str", "auto", REFERENCE_FORMATS,
                      "nav (KF-GINS/i2Nav), sbet (+ smrmsg), trajectory-csv (GINO output)"),
        "smrmsg_file": Key("str", doc="smrmsg of an SBET reference (its sigmas)"),
        "time_offset_s": Key("float", 0.0, doc="added to the reference time tags"),
    },
    "output": {
        "dir": Key("str", "out", doc="output folder (relative to the run file)"),
        "formats": Key("strs", ["csv"], OUTPUT_FORMATS,
                       "csv (trajectory.csv, always written), pos-att (the thesis' ASCII "
                       "position and attitude files), sbet (+ smrmsg), kml, utm (projected, "
                       "see epsg), project (HDF5)"),
        "rate_hz": Key("float", 0.0, doc="output rate; 0 = every epoch"),
        "epsg": Key("int", 0, doc="projected CRS for 'utm'; 0 = the UTM zone of the start"),
        "crs": Key("str", doc="projected CRS for 'utm' as text (EPSG:xxxx, WKT or PROJ); "
                              "overrides epsg"),
        "decimate_m": Key("float", 0.0, doc="keep an epoch every this many metres; 0 = off"),
        "start_s": Key("float", doc="first output epoch"),
        "end_s": Key("float", doc="last output epoch"),
    },
}

_WINDOW = {"start_s": Key("float", doc="start of the alignment window (found when absent)"),
           "end_s": Key("float", doc="end of the alignment window")}

#: Alignment keys per method; ``method`` is common.  The alignment helper owns the meaning.
ALIGNMENT_KEYS: dict[str, dict[str, Key]] = {
    "given": {
        "lat_deg": Key("float", _REQUIRED), "lon_deg": Key("float", _REQUIRED),
        "h_m": Key("float", _REQUIRED),
        "vel_ned_mps": Key("vec3", [0.0, 0.0, 0.0]),
        "roll_deg": Key("float", _REQUIRED), "pitch_deg": Key("float", _REQUIRED),
        "heading_deg": Key("float", _REQUIRED),
        **{k: Key("float", positive=True) for k in (
            "sd_n_m", "sd_e_m", "sd_d_m", "sd_vn_mps", "sd_ve_mps", "sd_vd_mps",
            "sd_roll_deg", "sd_pitch_deg", "sd_heading_deg")},
        "time_s": Key("float", doc="epoch of the state (default: processing start_s)"),
    },
    "static-coarse": {**_WINDOW},
    "antennas": {
        **_WINDOW,
        "antenna_b": Key("vecs3", doc="antenna positions in the vehicle (antenna) frame "
                                      "(m), in [[gnss]] order; default: their lever arms"),
        "vehicle_to_body_rpy_deg": Key("vec3", doc="calibrated vehicle-to-IMU rotation"),
    },
    "kinematic": {
        **_WINDOW,
        "min_speed_mps": Key("float", positive=True, doc="speed above which heading is "
                                                         "taken from the GNSS course"),
    },
}
ALIGNMENT_METHODS = tuple(ALIGNMENT_KEYS)

#: ``[processing]`` keys: the common ones and every engine's options (one table).
PROCESSING_KEYS: dict[str, Key] = {
    "engine": Key("str", "eskf", ("eskf", "seed-kalman", "seed-batch", "free-inertial")),
    "smoother": Key("bool", True, doc="run the backward smoother"),
    "start_s": Key("float", doc="processing window start (run clock)"),
    "end_s": Key("float", doc="processing window end"),
    "gnss_outages": Key("windows", [], doc="drop GNSS in these windows (outage simulation)"),
    # ESKF
    "states": Key("int", 21, (15, 21), "15: pos, vel, att, gyro and accel bias; 21: + scales"),
    "zupt": Key("bool", False, doc="zero-velocity updates in static windows"),
    "zaru": Key("bool", doc="with zupt: zero angular-rate updates in the same windows "
                            "(default true)"),
    "nhc": Key("bool", False, doc="non-holonomic constraint (no lateral/vertical velocity)"),
    "zupt_sd_mps": Key("float", positive=True, doc="ZUPT measurement sigma"),
    "nhc_sd_mps": Key("float", positive=True, doc="NHC measurement sigma"),
    "outlier_test": Key("str", "chi2", ("none", "chi2", "slippage", "w-test"),
                        "statistical test on the innovations"),
    "gating_chi2": Key("float", positive=True, doc="chi-square gate of the innovation test"),
    "outlier_alpha": Key("float", positive=True, doc="significance level of the tests"),
    "gnss_velocity": Key("bool", False, doc="use GNSS velocity when the file has it"),
    "gnss_corr_fraction": Key("float", doc="fraction of the GNSS sigma that is "
                                           "time-correlated (default 0.5; 0: white)"),
    "gnss_corr_time_s": Key("float", doc="correlation time of that part (default 120 s)"),
    # seed engines
    "use_antenna_attitude": Key("bool", True,
                                doc="three-antenna attitude measurements when 3 antennas"),
    "attitude_sd_deg": Key("float", positive=True, doc="sigma of an antenna attitude"),
    "omega_process_sd_rps": Key("float", positive=True,
                                doc="random-walk sigma of omega per step (attitude filter)"),
    "accel_process_sd_mps2": Key("float", positive=True,
                                 doc="random-walk sigma of a per step (position filter)"),
    # free-inertial
    "coning_sculling": Key("bool", True, doc="free-inertial: two-sample coning and sculling "
                                             "corrections of the increments"),
}


# ----------------------------------------------------------------------------- checking

def _fail(where: str, message: str):
    raise RunFileError(f"{where}: {message}")


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _number(where, v, positive=False) -> float:
    if not _is_number(v):
        _fail(where, f"expected a number, got {v!r}")
    if not math.isfinite(v):
        _fail(where, f"expected a finite number, got {v!r}")
    if positive and v <= 0:
        _fail(where, f"expected a number > 0, got {v!r}")
    return float(v)


def _numbers(where, v, n) -> list[float]:
    if not isinstance(v, list):
        _fail(where, f"expected {n} numbers, got {v!r}")
    if len(v) != n:
        _fail(where, f"expected {n} numbers, got {len(v)}")
    return [_number(f"{where}[{i + 1}]", x) for i, x in enumerate(v)]


def _check_value(where: str, key: Key, v):
    kind = key.kind
    if kind == "str":
        if not isinstance(v, str):
            _fail(where, f"expected a string, got {v!r}")
        out = v
    elif kind == "float":
        out = _number(where, v, key.positive)
    elif kind == "int":
        if not isinstance(v, int) or isinstance(v, bool):
            _fail(where, f"expected a whole number, got {v!r}")
        if key.choices == () and v < 0:
            _fail(where, f"expected a whole number >= 0, got {v!r}")
        out = v
    elif kind == "bool":
        if not isinstance(v, bool):
            _fail(where, f"expected true or false, got {v!r}")
        out = v
    elif kind == "vec3":
        out = _numbers(where, v, 3)
    elif kind == "numbers":
        out = _number(where, v) if _is_number(v) else _numbers(where, v, 3)
    elif kind == "vecs3":
        if not isinstance(v, list) or not v:
            _fail(where, f"expected a list of [x, y, z], got {v!r}")
        out = [_numbers(f"{where}[{i + 1}]", x, 3) for i, x in enumerate(v)]
    elif kind == "windows":
        if not isinstance(v, list):
            _fail(where, f"expected a list of [start_s, end_s], got {v!r}")
        out = []
        for i, w in enumerate(v):
            a, b = _numbers(f"{where}[{i + 1}]", w, 2)
            if not a < b:
                _fail(f"{where}[{i + 1}]", f"start {a} must be before end {b}")
            out.append([a, b])
    elif kind == "strs":
        if isinstance(v, str):
            v = [v]
        if not isinstance(v, list) or not all(isinstance(s, str) for s in v):
            _fail(where, f"expected a list of strings, got {v!r}")
        out = list(v)
        for s in out:
            _check_choice(where, key, s)
        return out
    elif kind == "table":
        if not isinstance(v, dict):
            _fail(where, f"expected a table, got {v!r}")
        out = copy.deepcopy(v)
    elif kind == "quality_table":
        if not isinstance(v, dict):
            _fail(where, f"expected a table quality = factor, got {v!r}")
        for q in v:
            if q not in QUALITY_NAMES:
                _fail(f"{where}.{q}", f"unknown quality{_suggest(q, QUALITY_NAMES)}; "
                                      f"expected one of {', '.join(QUALITY_NAMES)}")
        out = {q: _number(f"{where}.{q}", x, positive=True) for q, x in v.items()}
    elif kind == "columns":
        out = _check_columns(where, key.choices, v)
        return out
    else:  # pragma: no cover - a schema typo
        raise AssertionError(f"unknown key kind {kind!r}")
    _check_choice(where, key, out)
    return out


def _check_choice(where, key: Key, value):
    if key.choices and value not in key.choices:
        shown = ", ".join(str(c) for c in key.choices)
        _fail(where, f"{value!r} is not allowed{_suggest(str(value), key.choices)}; "
                     f"expected one of {shown}")


def _check_columns(where, fields, v):
    if isinstance(v, list):
        names = [c for c in v if c not in ("", "-")]
        for i, c in enumerate(v):
            if not isinstance(c, str):
                _fail(f"{where}[{i + 1}]", f"expected a field name, got {c!r}")
            if c not in ("", "-") and c not in fields:
                _fail(f"{where}[{i + 1}]", f"unknown field {c!r}{_suggest(c, fields)}; "
                                           f"expected one of {', '.join(fields)}")
        dup = {c for c in names if names.count(c) > 1}
        if dup:
            _fail(where, f"field {sorted(dup)[0]!r} named twice")
        return list(v)
    if isinstance(v, dict):
        for name, col in v.items():
            if name not in fields:
                _fail(f"{where}.{name}", f"unknown field{_suggest(name, fields)}; "
                                         f"expected one of {', '.join(fields)}")
            if isinstance(col, bool) or not (isinstance(col, str) or
                                             (isinstance(col, int) and col >= 1)):
                _fail(f"{where}.{name}",
                      f"expected a column number >= 1 or a header name, got {col!r}")
        return dict(v)
    _fail(where, f"expected a list of field names or a table field -> column, got {v!r}")


def _suggest(word: str, candidates) -> str:
    close = difflib.get_close_matches(word, [str(c) for c in candidates], n=1, cutoff=0.5)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _where_else(key: str, here: str) -> str:
    """`` (it belongs in [x])`` when ``key`` is a valid key of another table."""
    for table, keys in SCHEMA.items():
        if table and table != here and key in keys:
            return f" ({key!r} belongs in [{table}])"
    if here != "processing" and key in PROCESSING_KEYS:
        return f" ({key!r} belongs in [processing])"
    return ""


def _check_table(where: str, table: str, keys: dict[str, Key], value) -> dict:
    if not isinstance(value, dict):
        _fail(where or "run file", f"expected a table, got {value!r}")
    out = {}
    for k, v in value.items():
        sub = f"{where}.{k}" if where else k
        if k not in keys:
            hint = _suggest(k, keys) or _where_else(k, table)
            _fail(sub, f"unknown key{hint}; valid keys: {', '.join(keys)}")
        out[k] = _check_value(sub, keys[k], v)
    for k, key in keys.items():
        if k in out:
            continue
        sub = f"{where}.{k}" if where else k
        if key.default is _REQUIRED:
            _fail(sub, "missing (required)")
        if key.default is not _OPTIONAL:
            out[k] = copy.deepcopy(key.default)
    return out


def _check_text(where: str, table: str, value) -> dict:
    out = _check_table(where, table, SCHEMA[table], value)
    if out["time_format"] == "tick-ms" and "time_tag_file" not in out:
        _fail(f"{where}.time_tag_file", "required with time_format = 'tick-ms'")
    cols = out["columns"]
    names = set(cols)
    needed = ("time", "gx", "gy", "gz", "ax", "ay", "az") if table == "imu.csv" else ("time",)
    if ("gyro_file" in out) != ("gyro_columns" in out):
        _fail(f"{where}.gyro_columns", "gyro_file and gyro_columns go together")
    if "gyro_file" in out:
        needed = ("time", "ax", "ay", "az")
        for f in ("time", "gx", "gy", "gz"):
            if f not in set(out["gyro_columns"]):
                _fail(f"{where}.gyro_columns", f"no {f!r} column")
    for f in needed:
        if f not in names:
            _fail(f"{where}.columns", f"no {f!r} column")
    if table == "gnss.csv" and not ({"lat", "lon", "h"} <= names or {"x", "y", "z"} <= names):
        _fail(f"{where}.columns", "needs lat, lon, h or x, y, z columns")
    if "date" in names and not out["time_format"].startswith("datetime"):
        _fail(f"{where}.time_format", "a 'date' column needs time_format = 'datetime' or "
                                      "'datetime-utc'")
    return out


def _check_imu(value) -> dict:
    out = _check_table("imu", "imu", SCHEMA["imu"], value)
    if out["format"] == "csv" and "csv" not in out:
        _fail("imu.csv", "format = 'csv' needs an [imu.csv] table (columns, units)")
    if "csv" in out:
        out["csv"] = _check_text("imu.csv", "imu.csv", out["csv"])
        units_inc = (out["csv"]["accel_unit"] == "m/s", out["csv"]["gyro_unit"] in ("rad", "deg"))
        counts = (out["csv"]["accel_unit"] == "counts", out["csv"]["gyro_unit"] == "counts")
        if not any(counts) and units_inc[0] != units_inc[1]:
            _fail("imu.csv", "accel_unit and gyro_unit disagree: one is an increment (m/s, "
                             "rad, deg), the other a rate")
        if not any(counts):
            kind = "increment" if units_inc[0] else "rate"
            if out["kind"] not in ("auto", kind):
                _fail("imu.kind", f"{out['kind']!r} disagrees with the units of [imu.csv] "
                                  f"({out['csv']['accel_unit']}, {out['csv']['gyro_unit']})")
    if out["rate_hz"] < 0:
        _fail("imu.rate_hz", f"expected a number >= 0, got {out['rate_hz']}")
    return out


def _check_gnss(value) -> list[dict]:
    if isinstance(value, dict):
        value = [value]
    if not isinstance(value, list) or not value:
        _fail("gnss", "expected one to three [[gnss]] tables")
    if len(value) > 3:
        _fail("gnss", f"expected one to three [[gnss]] tables, got {len(value)}")
    out = []
    for i, g in enumerate(value):
        where = f"gnss[{i + 1}]"
        d = _check_table(where, "gnss", SCHEMA["gnss"], g)
        d.setdefault("name", f"ant{i + 1}")
        if d["format"] == "csv" and "csv" not in d:
            _fail(f"{where}.csv", "format = 'csv' needs a [gnss.csv] table (columns, units)")
        if "csv" in d:
            d["csv"] = _check_text(f"{where}.csv", "gnss.csv", d["csv"])
        out.append(d)
    names = [g["name"] for g in out]
    for i, n in enumerate(names):
        if names.index(n) != i:
            _fail(f"gnss[{i + 1}].name", f"antenna name {n!r} used twice")
    return out


def _check_alignment(value) -> dict:
    if not isinstance(value, dict):
        _fail("alignment", f"expected a table, got {value!r}")
    method = value.get("method", "static-coarse")
    if method not in ALIGNMENT_KEYS:
        _fail("alignment.method", f"{method!r} is not allowed{_suggest(str(method), ALIGNMENT_METHODS)}; "
                                  f"expected one of {', '.join(ALIGNMENT_METHODS)}")
    keys = ALIGNMENT_KEYS[method]
    rest = {k: v for k, v in value.items() if k != "method"}
    for k in rest:
        if k not in keys:
            users = [m for m, ks in ALIGNMENT_KEYS.items() if k in ks]
            if users:
                _fail(f"alignment.{k}", f"not used by method {method!r} (only by "
                                        f"{', '.join(users)})")
    out = _check_table("alignment", "alignment", keys, rest)
    if "start_s" in out and "end_s" in out and not out["start_s"] < out["end_s"]:
        _fail("alignment.end_s", "must be after start_s")
    return {"method": method, **out}


def _check_processing(value) -> dict:
    out = _check_table("processing", "processing", PROCESSING_KEYS, value)
    if "start_s" in out and "end_s" in out and not out["start_s"] < out["end_s"]:
        _fail("processing.end_s", f"must be after start_s ({out['start_s']})")
    return out


def _check_output(value) -> dict:
    out = _check_table("output", "output", SCHEMA["output"], value)
    if "csv" not in out["formats"]:
        out["formats"] = ["csv", *out["formats"]]
    for k in ("rate_hz", "decimate_m"):
        if out[k] < 0:
            _fail(f"output.{k}", f"expected a number >= 0, got {out[k]}")
    if "start_s" in out and "end_s" in out and not out["start_s"] < out["end_s"]:
        _fail("output.end_s", "must be after start_s")
    return out


_SECTIONS = {
    "imu": _check_imu,
    "gnss": _check_gnss,
    "alignment": _check_alignment,
    "processing": _check_processing,
    "static": lambda v: _check_table("static", "static", SCHEMA["static"], v),
    "reference": lambda v: _check_table("reference", "reference", SCHEMA["reference"], v),
    "output": _check_output,
}
_TOP_TABLES = tuple(_SECTIONS)
_OPTIONAL_SECTIONS = ("static", "reference")


def validate(data: dict) -> dict:
    """The validated copy of a run-file dict, defaults filled in.

    Raises
    ------
    RunFileError
        Naming the first wrong key.
    """
    if not isinstance(data, dict):
        raise RunFileError(f"run file: expected a table, got {type(data).__name__}")
    top = {**SCHEMA[""], **{t: Key("table") for t in _TOP_TABLES}}
    for k in data:
        if k not in top:
            raise RunFileError(f"{k}: unknown table or key{_suggest(k, top)}; valid: "
                               f"{', '.join(top)}")
    if "imu" not in data:
        raise RunFileError("imu: missing (required): the run file needs an [imu] table")
    if "gnss" not in data:
        raise RunFileError("gnss: missing (required): the run file needs at least one "
                           "[[gnss]] table")
    out = {k: _check_value(k, SCHEMA[""][k], v) for k, v in data.items() if k in SCHEMA[""]}
    for name, check in _SECTIONS.items():
        if name in data:
            out[name] = check(data[name])
        elif name not in _OPTIONAL_SECTIONS:
            out[name] = check({})
    # the preprocess area owns these tables' keys; checked here so that a bad key is
    # reported when the run is loaded, not when it is processed (lazy: preprocess imports
    # this module)
    from .preprocess import validate_imu_tables
    validate_imu_tables(out["imu"])
    return out


# ----------------------------------------------------------------------------- public API

@dataclass(frozen=True, eq=False)
class RunConfig:
    """A validated run file.

    Attributes
    ----------
    path : Path or None
        The run file; relative paths inside it are relative to its folder (to the current
        folder when None).
    data : dict
        The validated content with defaults filled in (do not mutate it; use
        :meth:`updated`).
    """

    path: Path | None
    data: dict

    @property
    def folder(self) -> Path:
        return Path.cwd() if self.path is None else self.path.parent

    @property
    def imu(self) -> dict:
        return copy.deepcopy(self.data["imu"])

    @property
    def gnss(self) -> list[dict]:
        return copy.deepcopy(self.data["gnss"])

    @property
    def alignment(self) -> dict:
        return copy.deepcopy(self.data["alignment"])

    @property
    def processing(self) -> dict:
        return copy.deepcopy(self.data["processing"])

    @property
    def output(self) -> dict:
        return copy.deepcopy(self.data["output"])

    @property
    def static(self) -> dict:
        return copy.deepcopy(self.data.get("static", {"windows": []}))

    @property
    def reference(self) -> dict | None:
        ref = self.data.get("reference")
        return None if ref is None else copy.deepcopy(ref)

    def resolve(self, p) -> Path:
        """``p`` as an absolute path (relative paths are relative to the run file)."""
        p = Path(p).expanduser()
        return p if p.is_absolute() else (self.folder / p).resolve()

    def to_toml(self) -> str:
        """The run file as TOML text (defaults written out)."""
        return _dumps(self.data)

    def updated(self, changes: dict, path=None) -> "RunConfig":
        """A new validated run with ``changes`` merged in (tables merged key by key;
        ``gnss`` replaced as a whole)."""
        data = copy.deepcopy(self.data)
        _merge(data, changes)
        return RunConfig(self.path if path is None else Path(path).resolve(), validate(data))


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


def _rebase(data: dict, old: Path, new: Path) -> dict:
    """``data`` with its relative file paths rewritten from folder ``old`` to ``new``."""
    import os
    data = copy.deepcopy(data)

    def fix(table, key):
        if table is not None and key in table and not Path(table[key]).is_absolute():
            table[key] = Path(os.path.relpath(old / table[key], new)).as_posix()

    tables = [data.get("imu"), data.get("reference"), *data.get("gnss", [])]
    for t in tables:
        fix(t, "file")
        fix(t, "smrmsg_file")
        if t is not None:
            fix(t.get("csv"), "time_tag_file")
            fix(t.get("csv"), "gyro_file")
    fix(data.get("output"), "dir")
    return data


def parse_run(dict_or_toml_text, path=None) -> RunConfig:
    """Validate a run given as a dict or TOML text; ``path`` is where it lives (for
    relative paths and messages)."""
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
        return RunConfig(p, validate(data))
    except RunFileError as exc:
        if path is None:
            raise
        raise RunFileError(f"{path}: {exc}") from None


def load_run(path) -> RunConfig:
    """Read and validate a run file."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise RunFileError(f"{path}: not a text (UTF-8) file") from None
    return parse_run(text, path)


def write_run(run: RunConfig | dict, path) -> Path:
    """Write ``run`` (validated first when a dict) as TOML, atomically."""
    from .io.atomic import atomic_write
    path = Path(path)
    if not isinstance(run, RunConfig):
        run = parse_run(run, path)
    new_folder = path.expanduser().resolve().parent
    data = run.data
    if run.path is not None and new_folder != run.folder:
        data = _rebase(data, run.folder, new_folder)
    text = _dumps(data)
    with atomic_write(path) as f:
        f.write(text)
    return path
