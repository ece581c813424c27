"""Which data an alignment uses, and whether a static window really was static."""

from __future__ import annotations

import math

import numpy as np

from ..errors import AlignmentError, InputError
from ..settings import Options, declare, setting
from ..settings.ranges import TIME_S
from ..types import ImuData, ImuErrorModel

#: Shortest static window accepted when windows are found automatically (s).
MIN_STATIC_S = 10.0
#: Below this length a static window gets a warning (s).
RECOMMENDED_STATIC_S = 60.0
#: Sample scatter above this multiple of the noise model means motion or vibration.
MOTION_FACTOR = 3.0


@declare("alignment")
class AlignmentWindow(Options):
    """The optional window of the methods that look for their data themselves."""

    start_s: float | None = setting(None, unit="s", **TIME_S, label="Window start",
                                    help="start of the data the alignment uses; absent: "
                                         "found automatically")
    end_s: float | None = setting(None, unit="s", **TIME_S, label="Window end",
                                  help="end of the data the alignment uses")

    def check(self, where: str) -> None:
        if self.start_s is not None and self.end_s is not None and not self.start_s < self.end_s:
            from ..settings.check import fail
            fail(f"{where}.end_s", "must be after start_s")


def given_window(cfg: AlignmentWindow, imu: ImuData) -> tuple[float, float] | None:
    """``[alignment] start_s/end_s`` clipped to the IMU record, or None when absent."""
    if cfg.start_s is None and cfg.end_s is None:
        return None
    t0 = float(imu.time_s[0] if cfg.start_s is None else cfg.start_s)
    t1 = float(imu.time_s[-1] if cfg.end_s is None else cfg.end_s)
    lo, hi = max(t0, imu.time_s[0]), min(t1, imu.time_s[-1])
    if not lo < hi:
        raise InputError(f"alignment window [{t0}, {t1}] s is outside the IMU record "
                         f"({imu.time_s[0]:.3f} to {imu.time_s[-1]:.3f} s)")
    return lo, hi


def static_window(cfg: AlignmentWindow, imu: ImuData,
                  static_windows=()) -> tuple[tuple[float, float], str]:
    """The static window for ``static-coarse`` and where it came from.

    In order: ``[alignment] start_s/end_s``; the first ``[static] windows`` entry of at least
    :data:`MIN_STATIC_S` inside the record; the first window of that length found by
    :func:`gino.preprocess.static.detect_static_windows`.
    """
    win = given_window(cfg, imu)
    if win is not None:
        return win, "alignment.start_s/end_s"
    t_lo, t_hi = imu.time_s[0], imu.time_s[-1]
    for w in static_windows:
        lo, hi = max(w.start_s, t_lo), min(w.end_s, t_hi)
        if hi - lo >= MIN_STATIC_S:
            return (lo, hi), "[static] windows"
    from ..preprocess.static import detect_static_windows
    for w in detect_static_windows(imu):
        if w.duration_s >= MIN_STATIC_S:
            return (w.start_s, w.end_s), "detected"
    raise AlignmentError(f"static-coarse alignment found no static window of {MIN_STATIC_S:.0f} s "
                         f"or more in the IMU record; give [alignment] start_s and end_s, or use "
                         f"method = \"kinematic\" or \"antennas\"")


def static_warnings(imu: ImuData, model: ImuErrorModel) -> list[str]:
    """Warnings about a static window: too short, moved, vibrating."""
    out = []
    duration = float(imu.time_s[-1] - imu.time_s[0])
    if duration < RECOMMENDED_STATIC_S:
        out.append(f"static window is only {duration:.1f} s long ({RECOMMENDED_STATIC_S:.0f} s "
                   f"or more recommended): the attitude sigma grows as 1/sqrt(length)")
    w_b, f_b = imu.rates()
    rate = imu.rate_hz
    for name, x, q, unit in (("gyro", w_b, model.gyro_arw_rad_sqrts, "rad/s"),
                             ("accelerometer", f_b, model.accel_vrw_mps_sqrts, "m/s^2")):
        if q <= 0 or len(x) < 10:
            continue
        expected = q * math.sqrt(rate)
        ratio = float(np.max(x.std(axis=0, ddof=1))) / expected
        if ratio > MOTION_FACTOR:
            out.append(f"the IMU moved or vibrated during the static window: the {name} "
                       f"scatter is {ratio:.1f} times the noise of the error model")
    half = len(f_b) // 2
    if half >= 5:
        a, b = f_b[:half].mean(axis=0), f_b[half:].mean(axis=0)
        tilt = math.acos(min(1.0, float(a @ b) / (np.linalg.norm(a) * np.linalg.norm(b))))
        # the two half-window means differ by white noise of sigma 2 q / sqrt(T)
        noise = max(model.accel_vrw_mps_sqrts, 1e-12) * 2.0 / math.sqrt(duration)
        if tilt > 5.0 * noise / np.linalg.norm(a) and tilt > math.radians(0.01):
            out.append(f"the IMU tilted by {math.degrees(tilt):.3f} deg between the two halves "
                       f"of the static window: it was not at rest")
    return out
