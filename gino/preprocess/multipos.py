"""Multi-position calibration without external equipment (Tedaldi, Pretto & Menegatti, ICRA 2014).

The IMU is held still in many arbitrary orientations.  In every static pose the calibrated
specific force must have the magnitude of local gravity, which fixes the accelerometer's

    f = T_a K_a (a_raw - b_a),   T_a = [[1, -a_yz, a_zy], [0, 1, -a_zx], [0, 0, 1]]

(bias, scale, three non-orthogonality angles; nine parameters) by nonlinear least squares
on ``|f| - g``.  The gyros (``w = T_g K_g (w_raw - b_g)``, ``T_g`` with six misalignment
angles) are then calibrated by integrating the rotation between consecutive poses and
asking that it carries the gravity direction measured in one pose into the next.  The
gyro bias is the mean over the static poses.  Works on raw counts or SI data alike.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
from scipy.optimize import least_squares

from ..errors import InputError
from ..rotation import quat_mult_kernel, quat_to_dcm_kernel, rotvec_to_quat_kernel
from ..types import ImuData
from ..units import ARCSEC, G0
from .calibration import Calibration
from .static import detect_static_windows, window_slices


def accel_matrix(theta: np.ndarray) -> np.ndarray:
    """``T_a K_a`` from ``[a_yz, a_zy, a_zx, kx, ky, kz]``."""
    a_yz, a_zy, a_zx, kx, ky, kz = theta[:6]
    t = np.array([[1.0, -a_yz, a_zy], [0.0, 1.0, -a_zx], [0.0, 0.0, 1.0]])
    return t @ np.diag([kx, ky, kz])


def gyro_matrix(theta: np.ndarray) -> np.ndarray:
    """``T_g K_g`` from ``[g_yz, g_zy, g_xz, g_zx, g_xy, g_yx, kx, ky, kz]``."""
    g_yz, g_zy, g_xz, g_zx, g_xy, g_yx, kx, ky, kz = theta
    t = np.array([[1.0, -g_yz, g_zy], [g_xz, 1.0, -g_zx], [-g_xy, g_yx, 1.0]])
    return t @ np.diag([kx, ky, kz])


def _ellipsoid_start(means: np.ndarray, g: float) -> np.ndarray:
    """Axis-aligned ellipsoid through the pose means (linear least squares) as a start."""
    c = means.mean(axis=0)
    s = means.std(axis=0)
    s = np.where(s > 0, s, 1.0)
    x = (means - c) / s
    # quadric sum u_i x_i^2 - 2 v_i x_i + w = 0: the null vector of the design matrix
    a = np.column_stack([x ** 2, -2.0 * x, np.ones(len(x))])
    sol = np.linalg.svd(a)[2][-1]
    if sol[0] < 0:
        sol = -sol
    u, v, w = sol[:3], sol[3:6], sol[6]
    if np.any(u <= 0):
        raise InputError("multi-position calibration: the static poses do not cover enough "
                         "orientations to fit the accelerometer (move the IMU to more poses)")
    b = v / u
    r2 = np.sum(v * v / u) - w
    k = np.sqrt(u / r2) * g          # counts-normalised -> m/s^2
    return np.concatenate([[0.0, 0.0, 0.0], k / s, c + b * s])


def _accel_residual(theta, means, g):
    m = accel_matrix(theta)
    return np.linalg.norm((means - theta[6:9]) @ m.T, axis=1) - g


@numba.njit(cache=True)
def _interval_rotations(omega_raw, dt, m, b, starts, ends):
    """DCM ``C_{b_i b_j}`` of each interval (start, end] from calibrated gyro rates."""
    out = np.empty((starts.size, 3, 3))
    phi = np.empty(3)
    for j in range(starts.size):
        q = np.array([0.0, 0.0, 0.0, 1.0])
        for k in range(starts[j] + 1, ends[j] + 1):
            for r in range(3):
                phi[r] = (m[r, 0] * (omega_raw[k, 0] - b[0]) + m[r, 1] * (omega_raw[k, 1] - b[1])
                          + m[r, 2] * (omega_raw[k, 2] - b[2])) * dt[k]
            q = quat_mult_kernel(q, rotvec_to_quat_kernel(phi))
        out[j] = quat_to_dcm_kernel(q)
    return out


@dataclass(frozen=True)
class MultiPositionResult:
    """Result of :func:`multi_position`.

    Attributes
    ----------
    calibration : Calibration
        Raw-form calibration (bias in raw units, matrices to SI).
    windows : list of StaticWindow
        The static poses used.
    accel_theta, gyro_theta : (9,) float64
        Parameters as defined by :func:`accel_matrix` (+ bias) and :func:`gyro_matrix`.
    rms_before, rms_after : float
        RMS of ``|f| - g`` over the poses, as a fraction of ``g``, with the nominal
        conversion and after calibration.
    gyro_rms_before, gyro_rms_after : float
        RMS gravity-direction mismatch (rad) after integrating between poses, with the
        starting gyro scale and after calibration.
    accel_theta_sd, gyro_theta_sd : (9,) float64
        1-sigma of ``accel_theta`` and ``gyro_theta`` (:func:`parameter_sd`); NaN for the
        gyros when they were not calibrated.
    """

    calibration: Calibration
    windows: list
    accel_theta: np.ndarray
    gyro_theta: np.ndarray
    rms_before: float
    rms_after: float
    gyro_rms_before: float
    gyro_rms_after: float
    accel_theta_sd: np.ndarray
    gyro_theta_sd: np.ndarray

    def summary(self) -> dict:
        return {"poses": len(self.windows), "accel_rms_before_pct_g": 100 * self.rms_before,
                "accel_rms_after_pct_g": 100 * self.rms_after,
                "gyro_direction_rms_before_deg": float(np.degrees(self.gyro_rms_before)),
                "gyro_direction_rms_after_deg": float(np.degrees(self.gyro_rms_after))}

    def describe(self) -> tuple[str, ...]:
        """The fit in sentences (``gino calibrate``, the GUI's calibration page): the poses,
        ``|f| - g`` before and after, the axis misalignments (arcsec) and the gyro fit."""
        s = self.summary()
        lines = [f"{s['poses']} static poses; |f| - g RMS: before "
                 f"{s['accel_rms_before_pct_g']:.3f} % of g, after "
                 f"{s['accel_rms_after_pct_g']:.4f} % of g",
                 "accelerometer axis misalignment (arcsec, ± 1 sigma): "
                 + _angles(("yz", "zy", "zx"), self.accel_theta, self.accel_theta_sd)]
        if np.isfinite(self.gyro_rms_before):
            angles = _angles(("yz", "zy", "xz", "zx", "xy", "yx"), self.gyro_theta,
                             self.gyro_theta_sd)
            lines += [f"gravity direction after integrating the gyros between poses: RMS "
                      f"{s['gyro_direction_rms_before_deg']:.3f} deg before, "
                      f"{s['gyro_direction_rms_after_deg']:.3f} deg after",
                      f"gyro axis misalignment (arcsec, ± 1 sigma): {angles}"]
        return tuple(lines)


def _angles(names, theta, sd) -> str:
    return ", ".join(f"{n} {v:.0f} ± {e:.0f}" for n, v, e in
                     zip(names, np.asarray(theta) / ARCSEC, np.asarray(sd) / ARCSEC))


def parameter_sd(sol) -> np.ndarray:
    """1-sigma of the parameters of a :func:`scipy.optimize.least_squares` solution: the
    Gauss-Newton covariance ``s^2 (J' J)^-1`` at the solution, with the residuals' variance
    ``s^2`` estimated from their own scatter (residuals minus parameters degrees of
    freedom), since the poses' noise is not known beforehand."""
    J, r = sol.jac, sol.fun
    s2 = float(r @ r) / max(r.size - J.shape[1], 1)
    return np.sqrt(np.maximum(np.diag(np.linalg.pinv(J.T @ J)), 0.0) * s2)


def _gyro_scale_start(res_fn, scales) -> float:
    costs = [np.sum(res_fn(np.array([0, 0, 0, 0, 0, 0, k, k, k])) ** 2) for k in scales]
    return float(scales[int(np.argmin(costs))])


def multi_position(imu: ImuData, windows=None, gravity_mps2: float = G0,
                   nominal_offset: float = 0.0, nominal_scale: float | None = 1.0,
                   gyro_scale_guess: float | None = None, min_duration_s: float = 2.0,
                   calibrate_gyro: bool = True) -> MultiPositionResult:
    """Calibrate accelerometers (and gyros) from many static poses.

    Parameters
    ----------
    imu : ImuData
        The session as read (rates in raw units: counts, or SI).
    windows : sequence of StaticWindow, optional
        The static poses; detected with :func:`~gino.preprocess.static.detect_static_windows`
        when not given.
    gravity_mps2 : float
        Local gravity magnitude.
    nominal_offset, nominal_scale : float
        The "before" conversion ``(raw - offset) * scale`` used to report the deviation
        before calibration; ``nominal_scale=None`` takes the single scale that makes the mean
        magnitude equal to ``g`` (for raw counts without a data sheet).
    gyro_scale_guess : float, optional
        Starting gyro scale (SI per raw unit); found by a coarse search when not given.
    calibrate_gyro : bool
        Also calibrate the gyros.
    """
    if windows is None:
        windows = detect_static_windows(imu, min_duration_s=min_duration_s)
    windows = list(windows)
    if len(windows) < 9:
        raise InputError(f"multi-position calibration needs at least 9 static poses (12 or more "
                         f"recommended), found {len(windows)}")
    gyro_raw, accel_raw = imu.rates()
    slices = window_slices(imu.time_s, windows)
    if any(sl.stop - sl.start < 2 for sl in slices):
        raise InputError("a static pose holds fewer than 2 IMU samples")
    means = np.array([accel_raw[sl].mean(axis=0) for sl in slices])
    g = float(gravity_mps2)

    raw_norm = np.linalg.norm(means - nominal_offset, axis=1)
    scale0 = g / raw_norm.mean() if nominal_scale is None else nominal_scale
    rms_before = float(np.sqrt(np.mean((raw_norm * scale0 - g) ** 2)) / g)

    start = _ellipsoid_start(means, g)
    sol = least_squares(_accel_residual, start, args=(means, g), method="lm",
                        x_scale=np.abs(start) + 1e-3)
    a_theta, a_sd = sol.x, parameter_sd(sol)
    rms_after = float(np.sqrt(np.mean(_accel_residual(a_theta, means, g) ** 2)) / g)
    a_m = accel_matrix(a_theta)
    a_b = a_theta[6:9]

    n_samples = np.array([sl.stop - sl.start for sl in slices], float)
    g_b = np.sum([gyro_raw[sl].sum(axis=0) for sl in slices], axis=0) / n_samples.sum()
    g_theta = np.array([0, 0, 0, 0, 0, 0, 1.0, 1.0, 1.0])
    g_rms0 = g_rms1 = float("nan")
    g_sd = np.full(9, np.nan)
    if calibrate_gyro:
        f_poses = (means - a_b) @ a_m.T
        u = f_poses / np.linalg.norm(f_poses, axis=1)[:, None]
        starts = np.array([sl.stop - 1 for sl in slices[:-1]], np.int64)
        ends = np.array([sl.start for sl in slices[1:]], np.int64)
        dt = np.concatenate(([0.0], np.diff(imu.time_s)))
        w = np.ascontiguousarray(gyro_raw)

        def residual(theta):
            c = _interval_rotations(w, dt, gyro_matrix(theta), g_b, starts, ends)
            pred = np.einsum("nji,nj->ni", c, u[:-1])     # C^T u_i
            return (u[1:] - pred).ravel()

        if gyro_scale_guess is None:
            coarse = 10.0 ** np.arange(-9.0, 2.01, 0.1)
            k0 = _gyro_scale_start(residual, coarse)
            k0 = _gyro_scale_start(residual, k0 * 10.0 ** np.arange(-0.1, 0.1001, 0.005))
        else:
            k0 = float(gyro_scale_guess)
        g0 = np.array([0, 0, 0, 0, 0, 0, k0, k0, k0])
        g_rms0 = float(np.sqrt(np.mean(residual(g0) ** 2)))
        sol_g = least_squares(residual, g0, method="lm",
                              x_scale=np.array([1e-2] * 6 + [abs(k0)] * 3))
        g_theta, g_sd = sol_g.x, parameter_sd(sol_g)
        g_rms1 = float(np.sqrt(np.mean(residual(g_theta) ** 2)))
    cal = Calibration(accel_bias=a_b, accel_matrix=a_m, gyro_bias=g_b,
                      gyro_matrix=gyro_matrix(g_theta), method="multi-position", pulses=True,
                      stats={"poses": len(windows), "accel_rms_before_pct_g": 100 * rms_before,
                             "accel_rms_after_pct_g": 100 * rms_after})
    return MultiPositionResult(cal, windows, a_theta, g_theta, rms_before, rms_after,
                               g_rms0, g_rms1, a_sd, g_sd)

