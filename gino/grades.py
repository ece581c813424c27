"""IMU grade profiles and the run file's ``[imu.errors]`` overrides.

The profiles live in ``resources/imu_grades.toml`` in display units (deg/h, mGal, ppm,
deg/sqrt(h), ...), under the same key names a run file uses in ``[imu.errors]``.  This
module is the one place where those keys become an SI :class:`gino.types.ImuErrorModel`.
"""

from __future__ import annotations

import difflib
import math
import tomllib
from functools import lru_cache
from pathlib import Path

from . import units as u
from .errors import RunFileError
from .types import ImuErrorModel

GRADES_FILE = Path(__file__).resolve().parents[1] / "resources" / "imu_grades.toml"

#: display key -> (ImuErrorModel field, factor to SI)
KEYS: dict[str, tuple[str, float]] = {
    "gyro_bias_deg_h": ("gyro_bias_rps", u.DEG_H),
    "gyro_arw_deg_sqrth": ("gyro_arw_rad_sqrts", u.DEG_SQRTH),
    "gyro_bias_instability_deg_h": ("gyro_bias_instability_rps", u.DEG_H),
    "gyro_bias_corr_time_s": ("gyro_bias_corr_time_s", 1.0),
    "gyro_scale_ppm": ("gyro_scale", u.PPM),
    "gyro_misalignment_arcsec": ("gyro_misalignment_rad", u.ARCSEC),
    "gyro_quantization_rad": ("gyro_quantization_rad", 1.0),
    "gyro_temp_coeff_deg_h_per_c": ("gyro_temp_coeff_rps_per_c", u.DEG_H),
    "accel_bias_mgal": ("accel_bias_mps2", u.MGAL),
    "accel_vrw_mps_sqrth": ("accel_vrw_mps_sqrts", u.MPS_SQRTH),
    "accel_bias_instability_mgal": ("accel_bias_instability_mps2", u.MGAL),
    "accel_bias_corr_time_s": ("accel_bias_corr_time_s", 1.0),
    "accel_scale_ppm": ("accel_scale", u.PPM),
    "accel_misalignment_arcsec": ("accel_misalignment_rad", u.ARCSEC),
    "accel_quantization_mps": ("accel_quantization_mps", 1.0),
    "accel_temp_coeff_mgal_per_c": ("accel_temp_coeff_mps2_per_c", u.MGAL),
    "outlier_rate_hz": ("outlier_rate_hz", 1.0),
}
_INFO_KEYS = ("description",)


@lru_cache(maxsize=1)
def _profiles() -> dict[str, dict]:
    try:
        with open(GRADES_FILE, "rb") as f:
            data = tomllib.load(f)
    except FileNotFoundError as exc:
        raise RunFileError(f"IMU grade profiles not found: {GRADES_FILE}") from exc
    except tomllib.TOMLDecodeError as exc:
        raise RunFileError(f"{GRADES_FILE}: {exc}") from exc
    for name, table in data.items():
        missing = sorted(set(KEYS) - set(table))
        if missing:
            raise RunFileError(f"{GRADES_FILE}: grade [{name}] lacks {', '.join(missing)}")
    return data


def grade_names() -> tuple[str, ...]:
    """Names of the grade profiles, in file order."""
    return tuple(_profiles())


def grade_table(name: str) -> dict:
    """The display-unit table of grade ``name`` (a copy), description included."""
    profiles = _profiles()
    if name not in profiles:
        raise RunFileError(f"imu.grade: unknown grade {name!r}; choose one of "
                           f"{', '.join(profiles)}")
    return dict(profiles[name])


def _to_model(values: dict, name: str, where: str) -> ImuErrorModel:
    kwargs = {}
    for key, value in values.items():
        if key in _INFO_KEYS:
            continue
        if key not in KEYS:
            close = difflib.get_close_matches(key, KEYS, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise RunFileError(f"{where}.{key}: unknown error-model key{hint}; valid keys: "
                               f"{', '.join(KEYS)}")
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise RunFileError(f"{where}.{key}: expected a number, got {value!r}")
        value = float(value)
        if math.isnan(value) or value < 0:
            raise RunFileError(f"{where}.{key}: expected a number >= 0, got {value!r}")
        if key.endswith("corr_time_s") and value <= 0:
            raise RunFileError(f"{where}.{key}: correlation time must be > 0, got {value!r}")
        field, factor = KEYS[key]
        kwargs[field] = value * factor
    return ImuErrorModel(name=name, **kwargs)


def load_grade(name: str) -> ImuErrorModel:
    """The SI error model of grade ``name`` (``strategic``, ``navigation``, ``tactical``,
    ``mems``).  Raises :class:`gino.errors.RunFileError` for an unknown name."""
    return _to_model(grade_table(name), name, f"grade {name}")


def error_model(imu_section: dict) -> ImuErrorModel:
    """The error model a run file's ``[imu]`` table describes.

    The profile named by ``grade`` (``tactical`` when absent) with the ``[imu.errors]``
    keys, in display units, overriding it.  Unknown keys, non-numbers and negative
    values raise :class:`gino.errors.RunFileError` naming ``imu.errors.<key>``.
    """
    grade = imu_section.get("grade", "tactical")
    if not isinstance(grade, str):
        raise RunFileError(f"imu.grade: expected a grade name, got {grade!r}")
    table = grade_table(grade)
    overrides = imu_section.get("errors") or {}
    if not isinstance(overrides, dict):
        raise RunFileError(f"imu.errors: expected a table of error-model keys, got {overrides!r}")
    _to_model(overrides, grade, "imu.errors")      # names a bad override as the user wrote it
    table.update(overrides)
    name = grade if not overrides else f"{grade} (modified)"
    return _to_model(table, name, "imu.errors")


def to_display(model: ImuErrorModel) -> dict[str, float]:
    """The model in display units, keyed like ``[imu.errors]`` (for run files and the GUI)."""
    return {key: getattr(model, field) / factor for key, (field, factor) in KEYS.items()}
