"""Inertial data treatment before integration (thesis §5, §6.2-6.4).

Modules: :mod:`.static` (stationary windows), :mod:`.calibration` (six-face, applied
calibration), :mod:`.multipos` (multi-position calibration), :mod:`.bias` (bias polynomials),
:mod:`.denoise` (FIR and wavelet), :mod:`.allan` (Allan deviation and noise fit),
:mod:`.drift` (static drift), :mod:`.sync` (IMU-GNSS time offset).

:func:`prepare_imu` applies a run file's ``[imu.calibration]``, ``[imu.bias]`` and
``[imu.denoise]`` in that order; each is the identity when absent.
"""

from __future__ import annotations

from ..errors import InputError, RunFileError
from ..types import ImuData, StaticWindow
from .bias import BiasConfig, fit_bias, parse_bias, remove_bias
from .calibration import Calibration, parse_calibration
from .denoise import DenoiseConfig, denoise_imu, parse_denoise
from .static import detect_static_windows


def validate_imu_tables(imu_section: dict, rate_hz: float | None = None):
    """Validate the ``[imu.calibration]``, ``[imu.bias]``, ``[imu.denoise]`` tables.

    Returns ``(Calibration | None, BiasConfig | None, DenoiseConfig)``; raises
    :class:`~gino.errors.RunFileError` naming the key (``imu.denoise.level: ...``).
    """
    for key in ("calibration", "bias", "denoise"):
        if key in imu_section and not isinstance(imu_section[key], dict):
            raise RunFileError(f"imu.{key}: expected a table, got {imu_section[key]!r}")
    return (parse_calibration(imu_section.get("calibration")),
            parse_bias(imu_section.get("bias")),
            parse_denoise(imu_section.get("denoise"), rate_hz))


def _static_windows(run, imu: ImuData) -> list[StaticWindow]:
    given = run.data.get("static", {}).get("windows", ())
    if given:
        return [StaticWindow(float(a), float(b), "given") for a, b in given]
    return detect_static_windows(imu)


def prepare_imu(imu: ImuData, run) -> ImuData:
    """Calibrate, remove the bias polynomial and denoise ``imu`` as the run file says.

    The bias polynomial is either stored in ``[imu.bias]`` (from ``gino bias``) or fitted
    here in the run's ``[static] windows`` (detected automatically when there are none).
    """
    cal, bias, den = validate_imu_tables(run.imu, imu.rate_hz)
    out = imu if cal is None else cal.apply(imu)
    if bias is not None:
        model = bias.stored
        if model is None:
            windows = _static_windows(run, out)
            if not windows:
                raise InputError("[imu.bias] asks for a bias polynomial fitted in static windows, "
                                 "but the run has no [static] windows and none were detected")
            model = fit_bias(out, windows, bias.variable, bias.sensors, bias.max_degree,
                             bias.test, bias.alpha)
        out = remove_bias(out, model)
    return denoise_imu(out, den)


__all__ = ["BiasConfig", "Calibration", "DenoiseConfig", "detect_static_windows", "prepare_imu",
           "validate_imu_tables"]
