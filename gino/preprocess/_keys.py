"""Validation of the preprocessing tables of a run file; every error names its key."""

from __future__ import annotations

import math

import numpy as np

from ..errors import RunFileError

SENSORS = ("gyro", "accel")


def check_keys(table: dict, prefix: str, allowed) -> None:
    unknown = sorted(set(table) - set(allowed))
    if unknown:
        raise RunFileError(f"{prefix}.{unknown[0]}: unknown key; expected one of "
                           f"{', '.join(sorted(allowed))}")


def _is_number(v) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool)


def get_float(table, prefix, key, default, lo=None, hi=None, open_lo=False):
    if key not in table:
        return default
    v = table[key]
    if not _is_number(v) or not math.isfinite(v) or (lo is not None and (v < lo or (open_lo and v == lo))) \
            or (hi is not None and v > hi):
        rng = f"{'>' if open_lo else '>='} {lo}" if hi is None else f"{lo}..{hi}"
        raise RunFileError(f"{prefix}.{key}: expected a number {rng}, got {v!r}")
    return float(v)


def get_int(table, prefix, key, default, lo, hi):
    if key not in table:
        return default
    v = table[key]
    if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or not lo <= v <= hi:
        raise RunFileError(f"{prefix}.{key}: expected an integer {lo}..{hi}, got {v!r}")
    return int(v)


def get_choice(table, prefix, key, choices, default):
    if key not in table:
        return default
    v = table[key]
    if not isinstance(v, str) or (choices is not None and v not in choices):
        want = "a string" if choices is None else "one of " + ", ".join(repr(c) for c in choices)
        raise RunFileError(f"{prefix}.{key}: expected {want}, got {v!r}")
    return v


def get_sensors(table, prefix, default):
    if "sensors" not in table:
        return tuple(default)
    v = table["sensors"]
    if isinstance(v, str):
        v = [v]
    if not isinstance(v, (list, tuple)) or not v or any(s not in SENSORS for s in v):
        raise RunFileError(f"{prefix}.sensors: expected a list of 'gyro' and/or 'accel', got {v!r}")
    return tuple(dict.fromkeys(v))


def get_vector(table, prefix, key, default=None, size=3):
    if key not in table:
        return default
    v = table[key]
    arr = None
    if isinstance(v, (list, tuple)) and len(v) == size and all(_is_number(x) for x in v):
        arr = np.array(v, dtype=np.float64)
    if arr is None or not np.all(np.isfinite(arr)):
        raise RunFileError(f"{prefix}.{key}: expected a list of {size} numbers, got {v!r}")
    return arr


def get_matrix(table, prefix, key, default=None):
    if key not in table:
        return default
    v = table[key]
    ok = (isinstance(v, (list, tuple)) and len(v) == 3
          and all(isinstance(r, (list, tuple)) and len(r) == 3 and all(_is_number(x) for x in r)
                  for r in v))
    if not ok:
        raise RunFileError(f"{prefix}.{key}: expected a 3x3 matrix [[..], [..], [..]], got {v!r}")
    m = np.array(v, dtype=np.float64)
    if not np.all(np.isfinite(m)) or abs(np.linalg.det(m)) < 1e-300:
        raise RunFileError(f"{prefix}.{key}: the matrix must be finite and invertible")
    return m
