"""Boresight from the IMU's own specific force, before any navigation solution exists.

With three antennas the vehicle attitude ``C_nv`` is known at every epoch, and the GNSS
velocities give the acceleration of an antenna.  Over each GNSS interval
(static and kinematic alike) the IMU must then measure

    f_b + w_dot x l + w x (w x l)  =  C_bv C_vn (a_1 - g_n)

with ``a_1`` the mean acceleration of the first antenna between two of its epochs (from the
file's velocities, no interpolation) and ``l`` its nominal lever arm: one vector pair per
pair of epochs for the weighted Wahba problem (:mod:`.wahba`).  The IMU samples of a block are
referred to the body frame at its centre with the gyros.  Gravity fixes the roll and pitch
of ``C_bv``; the yaw needs
horizontal accelerations (starts, stops, turns) and is weaker: its sigma says how weak.

Errors of a block's pair (target frame ``b``): the antenna attitude error turns ``f_n`` by
``theta`` (``d r = C_vn [f_n x] theta``), the GNSS acceleration has ``2 sd_v^2 / T^2`` and the
accelerometer mean ``q^2 / T``; they are propagated with the sandwich form, scaled by the
a-posteriori variance factor of the residuals across the vectors and by their time
correlation, and the accelerometer bias, common to every block, is added as a systematic
term.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

from ..earth import gravity_n
from ..errors import AlignmentError
from ..rotation import rotation_to_rpy, skew
from .antennas import three_antenna_attitude
from .kinematic import relative_attitude_kernel
from .position import antenna_velocity_n, antenna_velocity_sd
from .wahba import ar1_inflation, rpy_covariance, sensitivity, solve_rotation

#: Longest block (s): consecutive epochs of the first antenna further apart are skipped.
MAX_BLOCK_S = 1.5


def boresight_from_imu(imu, gnss_list, model,
                       antenna_v=None) -> tuple[np.ndarray, np.ndarray, int]:
    """``C_bv`` from the IMU and three antennas, without a trajectory: (C_bv, sd_rpy_rad, n).

    Parameters
    ----------
    imu : ImuData
        The IMU record (body frame).
    gnss_list : sequence of GnssData
        Three or more antennas; the first one's velocities and lever arm give the
        accelerations.
    model : ImuErrorModel
        Error model (accelerometer noise and bias).
    antenna_v : (m, 3) float64, optional
        Vehicle-frame antenna coordinates; default their lever arms.
    """
    gnss_list = tuple(gnss_list)
    g1 = gnss_list[0]
    t = imu.time_s
    starts, ends = g1.time_s[:-1], g1.time_s[1:]
    keep = ((ends - starts) <= MAX_BLOCK_S) & (starts >= t[0]) & (ends <= t[-1])
    starts, ends = starts[keep], ends[keep]
    vel = antenna_velocity_n(g1)
    sd_v = np.sqrt(np.mean(antenna_velocity_sd(g1) ** 2, axis=1))
    v0, v1 = vel[:-1][keep], vel[1:][keep]
    sd0, sd1 = sd_v[:-1][keep], sd_v[1:][keep]
    centres = 0.5 * (starts + ends)
    att = three_antenna_attitude(gnss_list, centres, antenna_v=antenna_v)
    i0 = np.searchsorted(t, starts)
    i1 = np.searchsorted(t, ends)
    ok = att.used & (i1 - i0 >= 5)
    if ok.sum() < 3:
        raise AlignmentError("boresight from the IMU: fewer than 3 GNSS intervals where every "
                             "antenna has a solution")
    dtheta, dvel = imu.increments()
    dt = imu.dt_s
    lever = g1.lever_arm_b
    s, r, cov = [], [], []
    for k in np.flatnonzero(ok):
        a, b = int(i0[k]), int(i1[k])
        R = Rotation.from_quat(relative_attitude_kernel(np.ascontiguousarray(dtheta[a:b])))
        to_centre = R[(b - a) // 2].inv() * R
        f_b = to_centre.apply(dvel[a:b] / dt[a:b, None]).mean(axis=0)
        w = dtheta[a:b] / dt[a:b, None]
        half = (b - a) // 2
        block_s = ends[k] - starts[k]
        w_dot = (w[half:].mean(axis=0) - w[:half].mean(axis=0)) / (block_s / 2)
        w_c = w.mean(axis=0)
        s.append(f_b + np.cross(w_dot, lever) + np.cross(w_c, np.cross(w_c, lever)))
        C_vn = Rotation.from_quat(att.q_nb[k]).inv().as_matrix()
        f_n = (v1[k] - v0[k]) / block_s - gravity_n(att.llh[k, 0], att.llh[k, 2])
        r.append(C_vn @ f_n)
        F = C_vn @ skew(f_n)
        cov.append((F @ att.cov_theta_n[k] @ F.T, (sd0[k] ** 2 + sd1[k] ** 2) / block_s ** 2
                    + model.accel_vrw_mps_sqrts ** 2 / block_s))
    s, r = np.array(s), np.array(r)
    rot = solve_rotation(s, r, np.ones(len(s)))
    C_bv = rot.as_matrix()
    cov_eps = np.array([C_bv @ c_att @ C_bv.T + c_iso * np.eye(3) for c_att, c_iso in cov])
    w = 3.0 / np.trace(cov_eps, axis1=1, axis2=2)
    rot = solve_rotation(s, r, w)
    C_bv = rot.as_matrix()
    fit = r @ C_bv.T
    G = sensitivity(fit, w)
    P = np.einsum("kab,kbc,kdc->ad", G, cov_eps, G)
    # only the residual across each vector says anything about the rotation (its length
    # mismatch is scale error and vibration): two degrees of freedom per pair
    u = fit / np.linalg.norm(fit, axis=1)[:, None]
    across = np.eye(3) - np.einsum("ka,kb->kab", u, u)
    e = np.einsum("kab,kb->ka", across, s - fit)
    cov_t = across @ cov_eps @ across
    chi2 = float(np.einsum("ka,kab,kb->", e, np.linalg.pinv(cov_t, hermitian=True), e))
    P *= max(1.0, chi2 / (2 * len(s) - 3)) * ar1_inflation(e)
    G_sum = G.sum(axis=0)
    bias2 = model.accel_bias_mps2 ** 2 + model.accel_bias_instability_mps2 ** 2
    P += bias2 * G_sum @ G_sum.T
    rpy = rotation_to_rpy(rot)
    return C_bv, np.sqrt(np.diag(rpy_covariance(P, rpy))), len(s)


def calibrate_from_imu(inputs, antenna_v=None):
    """A :class:`.boresight.Calibration` from the IMU and three antennas, without a trajectory.

    The boresight comes from :func:`boresight_from_imu`; each lever arm is the nominal
    centroid lever arm plus the rotated vehicle-frame offset of the antenna from the centroid
    (the translation between the IMU and the antennas is not observable without a
    trajectory, so it keeps the run file's value), its sigma the rotation's largest sigma
    times the offset.  ``rms_residual_m`` is NaN.
    """
    from .boresight import Calibration
    gnss = tuple(inputs.gnss)
    if len(gnss) < 3:
        raise AlignmentError(f"boresight from the IMU needs three antennas, the run has "
                             f"{len(gnss)}; give a trajectory (--trajectory or [reference]) "
                             f"to calibrate lever arms")
    C_bv, sd, n = boresight_from_imu(inputs.imu, gnss, inputs.error_model, antenna_v)
    r_v = (np.array([g.lever_arm_b for g in gnss]) if antenna_v is None
           else np.asarray(antenna_v, dtype=np.float64))
    nominal = np.mean([g.lever_arm_b for g in gnss], axis=0)
    off_b = (r_v - r_v.mean(axis=0)) @ C_bv.T
    sd_angle = float(np.max(sd))
    # a rotation error of sd_angle moves each offset by at most |offset| sd_angle
    sd_lever = np.repeat(np.linalg.norm(off_b, axis=1)[:, None] * sd_angle, 3, axis=1)
    return Calibration(names=tuple(g.name for g in gnss), lever_arm_b=nominal + off_b,
                       sd_lever_arm_m=sd_lever, n_epochs=np.full(len(gnss), n, np.int64),
                       rms_residual_m=np.full(len(gnss), math.nan), C_bv=C_bv,
                       sd_boresight_rpy_rad=sd, n_attitude_epochs=n)
