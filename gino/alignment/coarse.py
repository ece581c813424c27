"""Coarse self-alignment from a static window (thesis §3).

At rest the accelerometers measure ``a_b = -C_be g_e`` and the gyros ``w_b = C_be w_ie_e``.
With ``c = g_e x w_ie_e`` and ``c_b = -a_b x w_b``, every epoch gives three vector pairs

    [-g_e, w_ie_e, c_e]  ~  C_eb [a_b, w_b, -a_b x w_b]

and the rotation ``C_eb`` is the weighted least-squares solution over all epochs, found exactly
as the eigenvector of the largest eigenvalue of Davenport's 4x4 matrix (:mod:`.wahba`), with
no orthonormalisation.  The classic analytic solution ``C_eb = M_e M_b^-1`` of the window
means, followed by orthonormalisation, is computed as well for comparison.

Accuracy
--------
Over a window of length ``T`` the mean of the specific force has, per body axis ``i``, the
error ``b_i + s_i f_i + sum_j m_ij f_j + n_i`` (turn-on bias, scale factor, axis
misalignment, white noise); its variance is

    var_i = sb^2 + sgm^2 k(T/tau) + ss^2 f_i^2 + sm^2 (|f|^2 - f_i^2) + q^2 / T + d^2 N / (12 T^2)

with ``sb, sgm, tau, ss, sm, q, d`` the error model's turn-on bias, Gauss-Markov instability
and correlation time, scale, misalignment, white-noise density and increment resolution (the
thesis: the accuracy depends on the noise and on the resolution of the output), ``N`` the
number of samples, and
``k(x) = 2 (x - 1 + exp(-x)) / x^2`` the variance reduction of a Gauss-Markov process
averaged over ``T``.  The gyros are treated the same way.  These errors propagate to the
small attitude error ``theta`` linearly through the least-squares normal equations; the
cross-product pair carries the errors of both sensors,
``d c_e = [w_ie x] eps_a + [g_e x] eps_w``, so the covariance of ``theta`` is

    P = J_a S_a J_a^T + J_w S_w J_w^T,   J_a = G_a + G_c [w_ie x],   J_w = G_w + G_c [g_e x]

with the sensitivities ``G`` of :func:`.wahba.sensitivity` and ``S`` the covariances above
rotated to ECEF.  For a level IMU this gives the textbook limits: roll and pitch
``~ sigma_a / g`` and heading ``~ sigma_w,east / (w_e cos(lat))``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ..earth import C_ne, OMEGA_E, OMEGA_IE_E, gravity_e, llh_to_ecef
from ..errors import AlignmentError, InputError
from ..rotation import quat_to_rpy, rotation_to_rpy, skew
from ..settings import Choice, declare
from ..types import ImuErrorModel
from ..units import DEG, DEG_H
from .position import imu_position_static
from .report import AlignmentReport, make_report
from .wahba import davenport_quat, rpy_covariance, sensitivity
from .windows import AlignmentWindow, static_warnings, static_window

#: Heading sigma above which the static heading is refused (the gyros cannot see north).
MAX_HEADING_SD_RAD = 10.0 * DEG


@dataclass(frozen=True, eq=False)
class CoarseAlignment:
    """Result of :func:`coarse_attitude`; leading batch dimensions ``...`` as the input.

    Attributes
    ----------
    q_nb : (..., 4) float64
        Attitude (scalar-last quaternion of ``C_nb``), Davenport solution.
    rpy_rad : (..., 3) float64
        Roll, pitch, heading (rad), heading in [0, 2 pi).
    sd_rpy_rad : (..., 3) float64
        1-sigma roll, pitch, heading (rad); heading ``inf`` when not determined.
    cov_theta_n : (..., 3, 3) float64
        Covariance of the small attitude error rotation in NED (rad^2).
    q_nb_analytic : (..., 4) float64
        The classic solution (matrix inverse, then nearest rotation), for comparison.
    heading_determined : (...,) bool
        False where the gyro error hides the horizontal Earth rate.
    heading_sd_estimate_rad : (...,) float64
        The heading sigma the error model gives, also where it is too large to be used.
    sd_accel_mps2, sd_gyro_rps : (..., 3) float64
        1-sigma error of the window means per body axis used in the weights and ``P``.
    """

    q_nb: np.ndarray
    rpy_rad: np.ndarray
    sd_rpy_rad: np.ndarray
    cov_theta_n: np.ndarray
    q_nb_analytic: np.ndarray
    heading_determined: np.ndarray
    heading_sd_estimate_rad: np.ndarray
    sd_accel_mps2: np.ndarray
    sd_gyro_rps: np.ndarray


def _gm_average_factor(duration_s: float, tau_s: float) -> float:
    """Variance of a unit Gauss-Markov process averaged over ``duration_s``."""
    x = duration_s / tau_s
    if x < 1e-6:
        return 1.0
    return 2.0 * (x - 1.0 + math.exp(-x)) / (x * x)


def mean_error_variance(mean_b: np.ndarray, duration_s: float, bias: float, instability: float,
                        tau_s: float, scale: float, misalignment: float,
                        white: float, quantum: float = 0.0, n_samples: int = 1) -> np.ndarray:
    """Per-axis variance of the error of a window mean (see the module docstring).

    ``mean_b`` is the (..., 3) mean measurement; the others are one sensor's error model,
    ``quantum`` its increment resolution (rad or m/s) over ``n_samples`` samples.
    """
    f2 = mean_b * mean_b
    total = np.sum(f2, axis=-1, keepdims=True)
    return (bias ** 2 + instability ** 2 * _gm_average_factor(duration_s, tau_s)
            + scale ** 2 * f2 + misalignment ** 2 * (total - f2) + white ** 2 / duration_s
            + quantum ** 2 * n_samples / (12.0 * duration_s ** 2))


def _nearest_rotation(M: np.ndarray) -> np.ndarray:
    U, _, Vt = np.linalg.svd(M)
    d = np.sign(np.linalg.det(U @ Vt))
    U = U.copy()
    U[..., :, 2] *= d[..., None]
    return U @ Vt


def coarse_attitude(f_b: np.ndarray, w_b: np.ndarray, llh: np.ndarray, duration_s: float,
                    model: ImuErrorModel,
                    max_heading_sd_rad: float = MAX_HEADING_SD_RAD) -> CoarseAlignment:
    """Attitude of a static IMU from its specific force and angular rate samples.

    Parameters
    ----------
    f_b, w_b : (..., N, 3) float64
        Specific force (m/s^2) and angular rate (rad/s) of the samples of one static window
        (a leading batch dimension solves many windows at once).
    llh : (3,) float64
        Position of the IMU (rad, rad, m): gravity and the Earth rate direction.
    duration_s : float
        Window length (s), for the white-noise part of the accuracy.
    model : ImuErrorModel
        Error model of the IMU.  Where its white noise is zero, the scatter of the samples
        is used instead.
    max_heading_sd_rad : float
        Heading sigma above which the heading is reported as undetermined (``inf``).
    """
    f_b = np.asarray(f_b, dtype=np.float64)
    w_b = np.asarray(w_b, dtype=np.float64)
    if f_b.shape != w_b.shape or f_b.ndim < 2 or f_b.shape[-1] != 3 or f_b.shape[-2] < 2:
        raise InputError(f"coarse_attitude: f_b and w_b must both be (..., N >= 2, 3), got "
                         f"{f_b.shape} and {w_b.shape}")
    if not duration_s > 0:
        raise InputError(f"coarse_attitude: duration_s must be > 0, got {duration_s}")
    llh = np.asarray(llh, dtype=np.float64).reshape(3)
    n = f_b.shape[-2]
    g_e = gravity_e(llh_to_ecef(llh))
    s_e = np.stack([-g_e, OMEGA_IE_E, np.cross(g_e, OMEGA_IE_E)])        # (3, 3) pairs
    f_mean = f_b.mean(axis=-2)
    w_mean = w_b.mean(axis=-2)

    white_a = model.accel_vrw_mps_sqrts
    white_g = model.gyro_arw_rad_sqrts
    if white_a == 0.0:
        white_a = f_b.std(axis=-2, ddof=1) * math.sqrt(duration_s / n)
    if white_g == 0.0:
        white_g = w_b.std(axis=-2, ddof=1) * math.sqrt(duration_s / n)
    var_a = mean_error_variance(f_mean, duration_s, model.accel_bias_mps2,
                                model.accel_bias_instability_mps2, model.accel_bias_corr_time_s,
                                model.accel_scale, model.accel_misalignment_rad, white_a,
                                model.accel_quantization_mps, n)
    var_g = mean_error_variance(w_mean, duration_s, model.gyro_bias_rps,
                                model.gyro_bias_instability_rps, model.gyro_bias_corr_time_s,
                                model.gyro_scale, model.gyro_misalignment_rad, white_g,
                                model.gyro_quantization_rad, n)
    # the weights are the inverse variances of each pair's error (isotropic part)
    va = np.maximum(var_a.mean(axis=-1), 1e-30)
    vg = np.maximum(var_g.mean(axis=-1), 1e-30)
    g2 = float(g_e @ g_e)
    w = np.stack([1.0 / va, 1.0 / vg, 1.0 / (g2 * vg + OMEGA_E ** 2 * va)], axis=-1)

    # per-epoch pairs summed: B = sum_k sum_j w_j s_j r_jk^T
    c_b = -np.cross(f_b, w_b)
    r_sum = np.stack([f_b.sum(axis=-2), w_b.sum(axis=-2), c_b.sum(axis=-2)], axis=-2) / n
    B = np.einsum("...j,ja,...jb->...ab", w, s_e, r_sum)
    rot_eb = Rotation.from_quat(davenport_quat(B).reshape(-1, 4))
    C_eb = rot_eb.as_matrix().reshape(f_b.shape[:-2] + (3, 3))

    # accuracy: sandwich propagation of the window-mean errors (module docstring)
    G = sensitivity(s_e, w)                                              # (..., 3, 3, 3)
    J_a = G[..., 0, :, :] + G[..., 2, :, :] @ skew(OMEGA_IE_E)
    J_g = G[..., 1, :, :] + G[..., 2, :, :] @ skew(g_e)
    S_a = C_eb @ (var_a[..., :, None] * np.eye(3)) @ np.swapaxes(C_eb, -1, -2)
    S_g = C_eb @ (var_g[..., :, None] * np.eye(3)) @ np.swapaxes(C_eb, -1, -2)
    P_e = J_a @ S_a @ np.swapaxes(J_a, -1, -2) + J_g @ S_g @ np.swapaxes(J_g, -1, -2)
    Cne = C_ne(llh[0], llh[1])
    P_n = Cne @ P_e @ Cne.T

    C_nb = Cne @ C_eb
    rot_nb = Rotation.from_matrix(C_nb.reshape(-1, 3, 3))
    rpy = rotation_to_rpy(rot_nb).reshape(f_b.shape[:-2] + (3,))
    sd = np.sqrt(np.diagonal(rpy_covariance(P_n, rpy), axis1=-2, axis2=-1)).copy()
    heading_sd = sd[..., 2].copy()
    determined = heading_sd <= max_heading_sd_rad
    sd[..., 2] = np.where(determined, sd[..., 2], np.inf)

    M_e = s_e.T
    M_b = np.stack([f_mean, w_mean, -np.cross(f_mean, w_mean)], axis=-1)
    C_eb_an = _nearest_rotation(M_e @ np.linalg.inv(M_b))
    q_an = Rotation.from_matrix((Cne @ C_eb_an).reshape(-1, 3, 3)).as_quat()

    shape4 = f_b.shape[:-2] + (4,)
    return CoarseAlignment(q_nb=rot_nb.as_quat().reshape(shape4), rpy_rad=rpy, sd_rpy_rad=sd,
                           cov_theta_n=P_n, q_nb_analytic=q_an.reshape(shape4),
                           heading_determined=determined, heading_sd_estimate_rad=heading_sd,
                           sd_accel_mps2=np.sqrt(var_a),
                           sd_gyro_rps=np.sqrt(var_g))


def heading_refusal(llh: np.ndarray, sd_gyro_rps: np.ndarray, duration_s: float,
                    heading_sd_rad: float) -> str:
    """The one-line reason why the static heading is refused."""
    horizontal = OMEGA_E * abs(math.cos(float(llh[0])))
    sd_h = ("above 90" if not math.isfinite(heading_sd_rad) or heading_sd_rad > 90 * DEG
            else f"{heading_sd_rad / DEG:.0f}")
    return (f"static-coarse alignment cannot determine the heading: the gyro error "
            f"({float(np.max(sd_gyro_rps)) / DEG_H:.3g} deg/h over the {duration_s:.0f} s window, "
            f"bias included) hides the horizontal Earth rate ({horizontal / DEG_H:.3g} deg/h at "
            f"latitude {math.degrees(float(llh[0])):.1f} deg), so the heading sigma would be "
            f"{sd_h} deg (limit {MAX_HEADING_SD_RAD / DEG:.0f} deg); use [alignment] method = "
            f"\"antennas\" (three GNSS antennas) or \"kinematic\" (GNSS course over ground)")


#: 1-sigma of the zero velocity of a static alignment (m/s).
STATIC_VEL_SD_MPS = 0.01


@declare("alignment")
class StaticCoarseOptions(AlignmentWindow):
    """``[alignment]`` keys of method ``static-coarse``: its window only."""


METHOD = Choice("static-coarse", "Coarse self-alignment (static)",
                "roll, pitch and heading from gravity and the Earth rate in a static window "
                "(thesis §3); heading needs a gyro that senses the Earth rate",
                StaticCoarseOptions)


def static_coarse_alignment(inputs, cfg: StaticCoarseOptions) -> AlignmentReport:
    """``method = "static-coarse"``: :func:`coarse_attitude` on the run's static window.

    The state is at the first IMU epoch of the window; the position is the GNSS mean over the
    window moved to the IMU origin.

    Raises
    ------
    AlignmentError
        No static window, no GNSS in it, or a heading the gyros cannot determine.
    """
    (t0, t1), source = static_window(cfg, inputs.imu, inputs.static_windows)
    win = inputs.imu.between(t0, t1)
    if len(win) < 10:
        raise AlignmentError(f"static window [{t0:.3f}, {t1:.3f}] s holds only {len(win)} IMU "
                             f"samples")
    w_b, f_b = win.rates()
    duration = float(win.time_s[-1] - win.time_s[0]) + float(np.median(np.diff(win.time_s)))
    llh0, _ = imu_position_static(inputs.gnss, t0, t1, np.eye(3))
    res = coarse_attitude(f_b, w_b, llh0, duration, inputs.error_model)
    if not bool(res.heading_determined):
        roll, pitch = np.degrees(res.rpy_rad[:2])
        raise AlignmentError(
            heading_refusal(llh0, res.sd_gyro_rps, duration, float(res.heading_sd_estimate_rad))
            + f" (roll {roll:.3f} deg and pitch {pitch:.3f} deg were determined)")
    C_nb = Rotation.from_quat(res.q_nb).as_matrix()
    llh, sd_pos = imu_position_static(inputs.gnss, t0, t1, C_nb)
    warnings = static_warnings(win, inputs.error_model)
    lag = float(win.time_s[0] - inputs.imu.time_s[0])
    if lag > 1.0:
        warnings.append(f"the static window starts {lag:.1f} s after the first IMU epoch: the "
                        f"initial state is at {win.time_s[0]:.3f} s and earlier data are not used")
    an = np.degrees(quat_to_rpy(res.q_nb_analytic))
    return make_report(
        time_s=float(win.time_s[0]), llh=llh, vel_n=np.zeros(3), q_nb=res.q_nb,
        sd_ned_m=sd_pos, sd_vel_ned_mps=np.full(3, STATIC_VEL_SD_MPS), sd_rpy_rad=res.sd_rpy_rad,
        method="static-coarse", window=(float(win.time_s[0]), float(win.time_s[-1])),
        warnings=warnings,
        details={"window_source": source, "n_samples": len(win),
                 "analytic_roll_deg": float(an[0]), "analytic_pitch_deg": float(an[1]),
                 "analytic_heading_deg": float(an[2]),
                 "sd_accel_mean_mps2": res.sd_accel_mps2.tolist(),
                 "sd_gyro_mean_deg_h": (res.sd_gyro_rps / DEG_H).tolist()})
