"""Kinematic (in-motion) alignment for one-antenna users.

On a straight stretch driven faster than ``min_speed_mps`` the vehicle's forward axis follows
the GNSS velocity, and its attitude is constant, so two vector pairs fix it:

* the mean specific force of the stretch, ``f_b``, against ``f_n = a_n - g_n``, where the
  mean acceleration ``a_n`` comes from the GNSS velocities at the ends of the stretch (so the
  vehicle may speed up or brake): roll and pitch;
* the body forward axis ``x_b = [1, 0, 0]`` against the direction of the mean GNSS velocity:
  heading (and pitch, the road slope).

They are solved together as the weighted Wahba problem of :mod:`.wahba` (Davenport), with the
sandwich covariance.  The body frame must be the vehicle's (forward-right-down): set ``[imu]
frame`` and ``sensor_to_body_rpy_deg`` in the run file.

Accuracy of the two directions (1 sigma, rad):

* specific force: the error of the accelerometer mean (the error model, as in
  :mod:`.coarse`) and of the GNSS mean acceleration, ``sqrt(2) sd_v / T``, divided by ``|f|``;
* velocity direction: ``sqrt(mean(sd_perp^2) / N + var(course) + floor^2)`` with ``sd_perp``
  the velocity sigma across the track over the speed, the scatter of the course along the
  stretch, and :data:`HEADING_FLOOR_RAD` for what the GNSS cannot see (side slip, the
  residual yaw of the mounting).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

from ..earth import gravity_n
from ..errors import AlignmentError
from ..rotation import rotation_to_rpy
from ..units import DEG
from .coarse import mean_error_variance
from .position import antenna_velocity_n, antenna_velocity_sd, imu_position_at, imu_velocity_at
from .report import AlignmentReport, make_report
from .wahba import rpy_covariance, sensitivity, solve_rotation
from .windows import given_window

#: Default speed above which the course gives the heading (m/s), ``[alignment] min_speed_mps``.
MIN_SPEED_MPS = 5.0
#: Largest course rate on a "straight" stretch (rad/s).
MAX_COURSE_RATE_RPS = 1.0 * DEG
#: Shortest and longest stretch used (s).
MIN_STRETCH_S = 3.0
MAX_STRETCH_S = 10.0
#: GNSS epochs further apart than this break a stretch (s).
MAX_EPOCH_GAP_S = 1.5
#: Heading sigma floor: side slip and the residual yaw of the IMU mounting (rad).
HEADING_FLOOR_RAD = 0.3 * DEG
#: Roll or pitch beyond this on a straight road means a missing mounting rotation (rad).
IMPLAUSIBLE_TILT_RAD = 20.0 * DEG


def straight_stretches(time_s: np.ndarray, vel_n: np.ndarray, min_speed_mps: float = MIN_SPEED_MPS,
                       max_course_rate_rps: float = MAX_COURSE_RATE_RPS,
                       min_duration_s: float = MIN_STRETCH_S) -> list[tuple[int, int]]:
    """Index ranges ``[i0, i1]`` (inclusive) of GNSS epochs on straight, fast stretches.

    An epoch qualifies when its horizontal speed exceeds ``min_speed_mps`` and the course
    rate (central difference) is below ``max_course_rate_rps``; runs of qualifying epochs
    without gaps longer than :data:`MAX_EPOCH_GAP_S` and lasting ``min_duration_s`` or more
    are returned in time order.
    """
    speed = np.hypot(vel_n[:, 0], vel_n[:, 1])
    course = np.unwrap(np.arctan2(vel_n[:, 1], vel_n[:, 0]))
    rate = np.gradient(course, time_s) if time_s.size > 1 else np.zeros(1)
    good = (speed > min_speed_mps) & (np.abs(rate) < max_course_rate_rps)
    out = []
    i = 0
    n = time_s.size
    while i < n:
        if not good[i]:
            i += 1
            continue
        j = i
        while j + 1 < n and good[j + 1] and time_s[j + 1] - time_s[j] <= MAX_EPOCH_GAP_S:
            j += 1
        if time_s[j] - time_s[i] >= min_duration_s:
            out.append((i, j))
        i = j + 1
    return out


def kinematic_alignment(inputs, cfg: dict) -> AlignmentReport:
    """``method = "kinematic"``: the attitude on the first straight stretch (module docstring).

    The state is at the first IMU epoch of the stretch; position and velocity come from the
    GNSS there, moved to the IMU origin with the lever arm.
    """
    imu = inputs.imu
    if not inputs.gnss:
        raise AlignmentError("kinematic alignment needs GNSS; the run has no antenna data")
    g = inputs.gnss[0]
    window = given_window(cfg, imu) or (float(imu.time_s[0]), float(imu.time_s[-1]))
    min_speed = float(cfg.get("min_speed_mps", MIN_SPEED_MPS))
    k = (g.time_s >= window[0]) & (g.time_s <= window[1])
    tg, vel, sdv = g.time_s[k], antenna_velocity_n(g)[k], antenna_velocity_sd(g)[k]
    stretches = straight_stretches(tg, vel, min_speed)
    if not stretches:
        raise AlignmentError(
            f"kinematic alignment found no straight stretch faster than {min_speed:g} m/s "
            f"lasting {MIN_STRETCH_S:g} s or more between {window[0]:.3f} and {window[1]:.3f} s; "
            f"lower [alignment] min_speed_mps or give start_s/end_s")
    i0, i1 = stretches[0]
    i1 = int(np.searchsorted(tg, min(tg[i1], tg[i0] + MAX_STRETCH_S), side="right")) - 1
    t0, t1 = float(tg[i0]), float(tg[i1])
    seg = imu.between(t0, t1)
    if len(seg) < 10:
        raise AlignmentError(f"kinematic alignment: only {len(seg)} IMU samples in the straight "
                             f"stretch {t0:.3f} to {t1:.3f} s")
    t0, t1 = float(seg.time_s[0]), float(seg.time_s[-1])
    duration = t1 - t0
    w_b, f_b = seg.rates()
    f_mean = f_b.mean(axis=0)

    v0 = np.array([np.interp(t0, tg, vel[:, c]) for c in range(3)])
    v1 = np.array([np.interp(t1, tg, vel[:, c]) for c in range(3)])
    lat = float(np.interp(t0, g.time_s, g.llh[:, 0]))
    h = float(np.interp(t0, g.time_s, g.llh[:, 2]))
    f_n = (v1 - v0) / duration - gravity_n(lat, h)
    v_seg = vel[i0:i1 + 1]
    v_dir = v_seg.mean(axis=0)
    speed = np.hypot(v_seg[:, 0], v_seg[:, 1])
    course = np.unwrap(np.arctan2(v_seg[:, 1], v_seg[:, 0]))

    m = inputs.error_model
    var_f = mean_error_variance(f_mean, duration, m.accel_bias_mps2, m.accel_bias_instability_mps2,
                                m.accel_bias_corr_time_s, m.accel_scale, m.accel_misalignment_rad,
                                m.accel_vrw_mps_sqrts)
    sd_vel = float(np.median(sdv))
    sd_tilt = math.sqrt(float(var_f.mean()) + 2.0 * (sd_vel / duration) ** 2) / np.linalg.norm(f_n)
    perp = np.hypot(sdv[i0:i1 + 1, 0] * np.sin(course), sdv[i0:i1 + 1, 1] * np.cos(course)) / speed
    sd_dir = math.sqrt(float(np.mean(perp ** 2)) / perp.size + float(np.var(course))
                       + HEADING_FLOOR_RAD ** 2)

    s_n = np.stack([f_n / np.linalg.norm(f_n), v_dir / np.linalg.norm(v_dir)])
    r_b = np.stack([f_mean / np.linalg.norm(f_mean), [1.0, 0.0, 0.0]])
    w = np.array([1.0 / sd_tilt ** 2, 1.0 / sd_dir ** 2])
    rot = solve_rotation(s_n, r_b, w)
    C_nb = rot.as_matrix()
    # isotropic direction errors of variance 1/w_j: P = sum_j G_j G_j^T / w_j
    G = sensitivity(r_b @ C_nb.T, w)
    P = np.einsum("jab,jcb,j->ac", G, G, 1.0 / w)
    rpy = rotation_to_rpy(rot)
    sd_rpy = np.sqrt(np.diag(rpy_covariance(P, rpy)))

    llh, sd_pos = imu_position_at(inputs.gnss, t0, C_nb)
    vel0, sd_vel0 = imu_velocity_at(inputs.gnss, t0, C_nb, w_b[0])
    warnings = []
    roll, pitch = (float(a) for a in np.abs(((rpy[:2] + math.pi) % (2 * math.pi)) - math.pi))
    if max(roll, pitch) > IMPLAUSIBLE_TILT_RAD:
        warnings.append(f"roll {np.degrees(rpy[0]):.1f} deg / pitch {np.degrees(rpy[1]):.1f} deg "
                        f"on a straight road: the IMU axes are probably not the vehicle's; set "
                        f"[imu] frame and sensor_to_body_rpy_deg")
    lag = t0 - float(imu.time_s[0])
    if lag > 1.0:
        warnings.append(f"the first straight stretch starts {lag:.1f} s after the first IMU "
                        f"epoch: the initial state is at {t0:.3f} s")
    return make_report(
        time_s=t0, llh=llh, vel_n=vel0, q_nb=rot.as_quat(), sd_ned_m=sd_pos,
        sd_vel_ned_mps=sd_vel0, sd_rpy_rad=sd_rpy, method="kinematic", window=(t0, t1),
        warnings=warnings,
        details={"course_deg": float(np.degrees(np.arctan2(v_dir[1], v_dir[0])) % 360.0),
                 "mean_speed_mps": float(speed.mean()), "n_gnss_epochs": int(i1 - i0 + 1),
                 "n_imu_samples": len(seg), "stretches_found": len(stretches)})
