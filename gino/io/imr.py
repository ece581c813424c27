"""NovAtel Inertial Explorer IMR binary IMU files: reader and writer.

A 512-byte packed header, then 32-byte records (float64 time, int32 gx gy gz ax ay az).

Header fields used (byte offset): ``$IMURAW\\0`` (0), byte-order flag (8: 0 Intel, 1
Motorola), version (9, float64), delta-theta flag (17, int32), delta-velocity flag (21,
int32), data rate (25, float64 Hz), gyro scale factor (33, float64), accel scale factor (41,
float64), time type (49, int32: 0 unknown, 1 UTC, 2 GPS), receiver/corrected time (53),
time-tag bias (57, float64 s), IMU name (65, 32 chars), program name (101, 32 chars),
creation time (133), lever-arm flag (145) and offsets (146-157, int32 mm).

Scaled gyro values are degrees per sample (delta theta) or deg/s, accelerometer values m/s
per sample (delta velocity) or m/s^2.  The axes of an IMR file are right-forward-up, as
Inertial Explorer expects; the reader returns forward-right-down and the writer converts
back.  UTC time tags are moved to GPS time with the current leap seconds (a warning).
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

from ..errors import FileFormatError
from ..types import ImuData
from ..units import DEG
from .atomic import atomic_write
from .checks import LoadReport, check_time

HEADER_SIZE = 512
MAGIC = b"$IMURAW\x00"
_HEAD = struct.Struct("<8sbdiidddiid32s4s32s12s?iii")
#: RFU (IMR) <-> FRD: swap the first two axes and flip the third (its own inverse)
_RFU_FRD = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
_GPS_MINUS_UTC_S = 18.0


def _record_dtype(big_endian: bool) -> np.dtype:
    e = ">" if big_endian else "<"
    return np.dtype([("time", e + "f8"), ("gyro", e + "i4", 3), ("accel", e + "i4", 3)])


def read_header(data: bytes, path: str) -> dict:
    if len(data) < HEADER_SIZE or not data.startswith(MAGIC):
        raise FileFormatError("not an IMR file (no '$IMURAW' 512-byte header)", path)
    order = data[8]
    if order not in (0, 1):
        raise FileFormatError(f"byte-order flag {order} is neither 0 (Intel) nor 1 (Motorola)",
                              path)
    fmt = ("<" if order == 0 else ">") + _HEAD.format[1:]
    v = struct.unpack_from(fmt, data, 0)
    head = dict(big_endian=order == 1, version=v[2], delta_theta=bool(v[3]),
                delta_velocity=bool(v[4]), rate_hz=v[5], gyro_scale=v[6], accel_scale=v[7],
                time_type=v[8], corrected_time=v[9], time_bias_s=v[10],
                imu_name=v[11].split(b"\0")[0].decode("latin-1"),
                program=v[13].split(b"\0")[0].decode("latin-1"))
    for key in ("gyro_scale", "accel_scale"):
        if not (np.isfinite(head[key]) and head[key] > 0):
            raise FileFormatError(f"header {key.replace('_', ' ')} factor is {head[key]!r}; "
                                  f"it must be a number > 0", path)
    if not (np.isfinite(head["rate_hz"]) and head["rate_hz"] >= 0):
        raise FileFormatError(f"header data rate is {head['rate_hz']!r} Hz", path)
    return head


def read_imr(path, report: LoadReport | None = None) -> ImuData:
    """Read an IMR file into :class:`ImuData` (FRD axes, SI units)."""
    path = str(path)
    if Path(path).is_dir():
        raise FileFormatError("is a folder, expected a file", path)
    data = Path(path).read_bytes()
    head = read_header(data, path)
    body = len(data) - HEADER_SIZE
    if body % 32:
        raise FileFormatError(f"the data after the header ({body} bytes) is not a whole "
                              f"number of 32-byte records: the file is truncated", path,
                              body // 32 + 1)
    rec = np.frombuffer(data, _record_dtype(head["big_endian"]), offset=HEADER_SIZE)
    rep = report if report is not None else LoadReport()
    rep.path, rep.format = path, "imr"
    rep.columns = ["time", "gx", "gy", "gz", "ax", "ay", "az"]
    t = rec["time"].astype(np.float64) + head["time_bias_s"]
    if not np.all(np.isfinite(t)):
        raise FileFormatError("time tag is not finite", path, int(np.argmin(np.isfinite(t))) + 1)
    if head["time_type"] == 1:
        t = t + _GPS_MINUS_UTC_S
        rep.warn(f"UTC time tags moved to GPS time with {_GPS_MINUS_UTC_S:g} leap seconds")
    gyro = rec["gyro"].astype(np.float64) * (head["gyro_scale"] * DEG)
    accel = rec["accel"].astype(np.float64) * head["accel_scale"]
    records = np.arange(1, len(rec) + 1)
    keep = check_time(t, path, records, rep, what="IMR records")
    t, gyro, accel = t[keep], gyro[keep], accel[keep]
    if t.size < 2:
        raise FileFormatError(f"holds {t.size} record(s); at least 2 are needed", path)
    dt = np.concatenate(([np.median(np.diff(t))], np.diff(t)))[:, None]
    # one kind for both sensors: increments unless both are rates
    kind = "increment" if head["delta_theta"] or head["delta_velocity"] else "rate"
    if kind == "increment":
        gyro = gyro if head["delta_theta"] else gyro * dt
        accel = accel if head["delta_velocity"] else accel * dt
    rep.units = {"gyro": "deg" if head["delta_theta"] else "deg/s",
                 "accel": "m/s" if head["delta_velocity"] else "m/s^2",
                 "time": {0: "unknown", 1: "utc", 2: "gps"}.get(head["time_type"], "?"),
                 "axes": "rfu (converted to frd)"}
    if head["rate_hz"] and abs(1.0 / np.median(np.diff(t)) - head["rate_hz"]) > 0.1 * head["rate_hz"]:
        rep.warn(f"the header says {head['rate_hz']:g} Hz but the time tags give "
                 f"{1.0 / np.median(np.diff(t)):.4g} Hz")
    return ImuData(time_s=t, gyro=gyro @ _RFU_FRD.T, accel=accel @ _RFU_FRD.T, kind=kind,
                   source=path)


def _scale(values: np.ndarray) -> float:
    """A scale factor using most of the int32 range."""
    big = float(np.max(np.abs(values))) if values.size else 0.0
    return big / 2.0e9 if big > 0 else 1.0e-9


def write_imr(path, imu: ImuData, imu_name: str = "GINO", gyro_scale: float | None = None,
              accel_scale: float | None = None) -> dict:
    """Write ``imu`` as an IMR file (increments, GPS time, RFU axes), atomically.

    Returns the header fields written (the scale factors give the quantisation).
    """
    g, a = imu.increments()
    g = (g @ _RFU_FRD.T) / DEG
    a = a @ _RFU_FRD.T
    gs = gyro_scale or _scale(g)
    as_ = accel_scale or _scale(a)
    gi, ai = np.rint(g / gs), np.rint(a / as_)
    if np.max(np.abs(gi), initial=0) >= 2**31 or np.max(np.abs(ai), initial=0) >= 2**31:
        raise FileFormatError("the scale factor is too small for the values (int32 overflow)",
                              str(path))
    rec = np.zeros(len(imu), _record_dtype(False))
    rec["time"] = imu.time_s
    rec["gyro"] = gi.astype(np.int32)
    rec["accel"] = ai.astype(np.int32)
    head = _HEAD.pack(MAGIC, 0, 3.0, 1, 1, float(imu.rate_hz), gs, as_, 2, 1, 0.0,
                      imu_name.encode("latin-1")[:31], b"\0" * 4, b"GINO", b"\0" * 12,
                      False, 0, 0, 0)
    with atomic_write(path, "wb") as f:
        f.write(head.ljust(HEADER_SIZE, b"\0"))
        f.write(rec.tobytes())
    return dict(gyro_scale=gs, accel_scale=as_, rate_hz=float(imu.rate_hz))
