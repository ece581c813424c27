"""Inertial data treatment before integration (thesis §5, §6.2-6.4).

Modules: :mod:`.static` (stationary windows), :mod:`.calibration` (six-face, applied
calibration), :mod:`.multipos` (multi-position calibration), :mod:`.bias` (bias polynomials),
:mod:`.denoise` (FIR and wavelet), :mod:`.allan` (Allan deviation and noise fit),
:mod:`.drift` (static drift), :mod:`.sync` (IMU-GNSS time offset).

:func:`prepare_imu` is the one preprocessing path: it applies a run's
``[imu.calibration]``, ``[imu.bias]`` and ``[imu.denoise]`` in that order, up to a stage,
so that every analysis (the command line's and the GUI's) computes on what processing
will use: a bias is fitted on the calibrated IMU, denoising previewed on the de-biased
one, the static drift measured on the fully prepared one.
"""

from __future__ import annotations

from ..errors import InputError
from ..settings import Options, Windows, declare, setting
from ..settings.ranges import TIME_S
from ..types import ImuData, StaticWindow
from .bias import BiasConfig, fit_bias, parse_bias, remove_bias
from .calibration import Calibration, parse_calibration
from .denoise import DenoiseConfig, check_rate, denoise_imu, parse_denoise
from .static import detect_static_windows

#: The stages of :func:`prepare_imu`, in order.
STAGES = ("raw", "calibrated", "debiased", "denoised")


@declare("static")
class StaticOptions(Options):
    """``[static]``: the stationary windows of the record."""

    windows: Windows = setting((), unit="s", **TIME_S, label="Static windows", gui=False,
                               help="stationary windows [[start_s, end_s], ...] (the Static "
                                    "tab, gino static); used by alignment, ZUPT and the bias "
                                    "fit")

    def static_windows(self) -> list[StaticWindow]:
        return [StaticWindow(a, b, "given") for a, b in self.windows]


def _static_windows(run, imu: ImuData) -> list[StaticWindow]:
    return run.static.static_windows() or detect_static_windows(imu)


def prepare_imu(imu: ImuData, run, stage: str = "denoised") -> ImuData:
    """``imu`` (as read) calibrated, de-biased and denoised as ``run`` says, up to
    ``stage`` (one of :data:`STAGES`; each step is the identity when its table is absent).

    The bias polynomial is either stored in ``[imu.bias]`` (from ``gino bias``) or fitted
    here, on the calibrated IMU, in the run's ``[static] windows`` (detected automatically
    when there are none).
    """
    if stage not in STAGES:  # pragma: no cover - a caller's typo
        raise ValueError(f"stage must be one of {STAGES}, got {stage!r}")
    steps = STAGES.index(stage)
    cfg = run.imu
    out = imu
    if steps >= 1 and cfg.calibration is not None:
        out = cfg.calibration.to_calibration().apply(out)
    if steps >= 2 and cfg.bias is not None:
        model = cfg.bias.stored
        if model is None:
            windows = _static_windows(run, out)
            if not windows:
                raise InputError("[imu.bias] asks for a bias polynomial fitted in static windows, "
                                 "but the run has no [static] windows and none were detected")
            b = cfg.bias
            model = fit_bias(out, windows, b.variable, b.sensors, b.max_degree, b.test, b.alpha)
        out = remove_bias(out, model)
    if steps >= 3 and cfg.denoise is not None:
        check_rate(cfg.denoise, imu.rate_hz)
        out = denoise_imu(out, cfg.denoise)
    return out


__all__ = ["STAGES", "BiasConfig", "Calibration", "DenoiseConfig", "StaticOptions",
           "detect_static_windows", "parse_bias", "parse_calibration", "parse_denoise",
           "prepare_imu"]
