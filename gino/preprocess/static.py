"""Static (stationary) windows: automatic detection and the edits a user makes to them.

Detection follows the usual variance test (e.g. Tedaldi et al. 2014): the variance of the
gyro and accelerometer signals over a short sliding window is compared with a threshold
that adapts to the sensor, a multiple of its noise floor.  The noise floor is a low quantile
of the sliding variance over the whole record, so the same defaults work for raw ADC counts,
a MEMS unit and a navigation-grade IMU, provided the record holds some stationary time.

The edit helpers (:func:`merge_windows`, :func:`delete_window`, :func:`edit_window`,
:func:`add_window`) are pure functions on lists of :class:`~gino.types.StaticWindow`, so the
GUI's window editor and the CLI share them.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..errors import InputError
from ..types import ImuData, StaticWindow


@dataclass(frozen=True)
class StaticDetection:
    """Result of :func:`detect_static`.

    Attributes
    ----------
    windows : list of StaticWindow
        The stationary intervals found, in time order.
    gyro_threshold, accel_threshold : float
        Thresholds on the sliding variance (sum over axes) actually used, in squared rate
        units of the input (rad^2/s^2 and m^2/s^4 for SI data).
    gyro_variance, accel_variance : (n,) float64
        The sliding variances, for plots.
    """

    windows: list
    gyro_threshold: float
    accel_threshold: float
    gyro_variance: np.ndarray
    accel_variance: np.ndarray


def sliding_variance(x: np.ndarray, n: int) -> np.ndarray:
    """Variance of ``x`` (n_samples, k) over a centred window of ``n`` samples, summed over axes."""
    # imported here: scipy.ndimage costs 30 ms at start-up of every command
    from scipy.ndimage import uniform_filter1d
    x = np.asarray(x, dtype=np.float64)
    # remove the mean first: raw counts near 32768 would lose digits in E[x^2] - E[x]^2
    x = x - x.mean(axis=0)
    m = uniform_filter1d(x, n, axis=0, mode="nearest")
    m2 = uniform_filter1d(x * x, n, axis=0, mode="nearest")
    return np.maximum(m2 - m * m, 0.0).sum(axis=1)


def _runs(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start and end (exclusive) indices of the runs of True in ``mask``."""
    d = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    return np.flatnonzero(d == 1), np.flatnonzero(d == -1)


def detect_static(imu: ImuData, window_s: float = 1.0, min_duration_s: float = 2.0,
                  threshold_factor: float = 10.0, noise_quantile: float = 0.05,
                  gyro_threshold: float | None = None, accel_threshold: float | None = None,
                  use_accel: bool = True, margin_s: float = 0.0,
                  label: str = "auto") -> StaticDetection:
    """Find the stationary intervals of an IMU record.

    Parameters
    ----------
    imu : ImuData
        Rates or increments (increments are converted to rates).
    window_s : float
        Length of the sliding variance window (s).
    min_duration_s : float
        Shortest interval kept (s).
    threshold_factor : float
        Threshold = factor x noise floor, for each sensor without an explicit threshold.
    noise_quantile : float
        Quantile (0..0.5) of the sliding variance taken as the noise floor.
    gyro_threshold, accel_threshold : float, optional
        Explicit thresholds on the summed sliding variance (squared rate units).
    use_accel : bool
        Require the accelerometer test as well as the gyro test.
    margin_s : float
        Trim this much from both ends of each interval (the sensor settles).
    label : str
        Label given to every window.
    """
    if window_s <= 0 or min_duration_s < 0 or threshold_factor <= 0 or margin_s < 0:
        raise InputError("detect_static: window_s and threshold_factor must be > 0, "
                         "min_duration_s and margin_s >= 0")
    if not 0.0 < noise_quantile <= 0.5:
        raise InputError(f"detect_static: noise_quantile must be in (0, 0.5], got {noise_quantile}")
    gyro, accel = imu.rates()
    n = max(3, int(round(window_s * imu.rate_hz)))
    if n > len(imu):
        raise InputError(f"detect_static: the record ({len(imu)} samples) is shorter than the "
                         f"{window_s} s variance window")
    vg = sliding_variance(gyro, n)
    va = sliding_variance(accel, n)
    thr_g = (float(gyro_threshold) if gyro_threshold is not None
             else threshold_factor * float(np.quantile(vg, noise_quantile)))
    thr_a = (float(accel_threshold) if accel_threshold is not None
             else threshold_factor * float(np.quantile(va, noise_quantile)))
    mask = vg <= thr_g
    if use_accel:
        mask &= va <= thr_a
    t = imu.time_s
    windows = []
    for i0, i1 in zip(*_runs(mask)):
        t0, t1 = t[i0] + margin_s, t[i1 - 1] - margin_s
        if t1 - t0 >= max(min_duration_s, 1e-9):
            windows.append(StaticWindow(float(t0), float(t1), label))
    return StaticDetection(windows, thr_g, thr_a, vg, va)


def detect_static_windows(imu: ImuData, **options) -> list[StaticWindow]:
    """The stationary intervals of ``imu`` (see :func:`detect_static` for the options)."""
    return detect_static(imu, **options).windows


def window_mask(time_s: np.ndarray, windows) -> np.ndarray:
    """Boolean mask of the samples of ``time_s`` inside any of ``windows``."""
    t = np.asarray(time_s, dtype=np.float64)
    mask = np.zeros(t.shape, bool)
    for w in windows:
        mask |= (t >= w.start_s) & (t <= w.end_s)
    return mask


def window_slices(time_s: np.ndarray, windows) -> list[slice]:
    """Index slices of ``time_s`` covered by each window (in the given order)."""
    t = np.asarray(time_s, dtype=np.float64)
    out = []
    for w in windows:
        i0 = int(np.searchsorted(t, w.start_s, side="left"))
        i1 = int(np.searchsorted(t, w.end_s, side="right"))
        out.append(slice(i0, i1))
    return out


def sort_windows(windows) -> list[StaticWindow]:
    return sorted(windows, key=lambda w: (w.start_s, w.end_s))


def merge_windows(windows, max_gap_s: float = 0.0) -> list[StaticWindow]:
    """Merge windows that overlap or are separated by at most ``max_gap_s``.

    A merged window keeps the label of its first member.
    """
    out: list[StaticWindow] = []
    for w in sort_windows(windows):
        if out and w.start_s - out[-1].end_s <= max_gap_s:
            last = out[-1]
            out[-1] = replace(last, end_s=max(last.end_s, w.end_s))
        else:
            out.append(w)
    return out


def _check_index(windows, index: int) -> None:
    if not -len(windows) <= index < len(windows):
        raise InputError(f"static window index {index} is out of range (there are "
                         f"{len(windows)} windows)")


def delete_window(windows, index: int) -> list[StaticWindow]:
    """The windows without the one at ``index``."""
    windows = list(windows)
    _check_index(windows, index)
    del windows[index]
    return windows


def edit_window(windows, index: int, start_s: float | None = None, end_s: float | None = None,
                label: str | None = None) -> list[StaticWindow]:
    """The windows with the one at ``index`` given new bounds and/or label."""
    windows = list(windows)
    _check_index(windows, index)
    w = windows[index]
    windows[index] = StaticWindow(w.start_s if start_s is None else float(start_s),
                                  w.end_s if end_s is None else float(end_s),
                                  w.label if label is None else label)
    return windows


def add_window(windows, start_s: float, end_s: float, label: str = "user") -> list[StaticWindow]:
    """The windows with a new one, kept in time order."""
    return sort_windows([*windows, StaticWindow(float(start_s), float(end_s), label)])


def windows_to_list(windows) -> list[list[float]]:
    """``[[start_s, end_s], ...]``, the form of the run file's ``[static] windows``."""
    return [[float(w.start_s), float(w.end_s)] for w in windows]
