"""Position and velocity of the IMU origin from the GNSS antennas, for the initial state."""

from __future__ import annotations

import numpy as np

from ..earth import C_en, C_ne, ecef_to_llh
from ..errors import AlignmentError
from ..types import GnssData

#: Longest GNSS gap (s) across which an antenna position is interpolated: with the file's
#: velocities (cubic Hermite, exact for constant acceleration) and without (linear).
MAX_INTERPOLATION_GAP_S = 1.5
MAX_LINEAR_GAP_S = 0.3
#: An antenna standing still is interpolated linearly across gaps up to this long (s): two
#: solutions that agree within :data:`STILL_FACTOR` sigmas bracket no motion worth a
#: curve, whatever the receiver rate and whether or not the file has velocities.
MAX_STILL_GAP_S = 10.0
STILL_FACTOR = 3.0


def antenna_pos_e_at(gnss: GnssData, t_s: np.ndarray,
                     max_gap_s: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """ECEF position (m) of one antenna at ``t_s`` by interpolation, and a validity mask.

    With velocities in the file the track is interpolated by a cubic Hermite polynomial
    (positions and velocities at both ends), otherwise linearly.  An epoch is valid when it
    lies between two solutions at most ``max_gap_s`` apart (default
    :data:`MAX_INTERPOLATION_GAP_S` or :data:`MAX_LINEAR_GAP_S`), or between two solutions
    at most :data:`MAX_STILL_GAP_S` apart that show the antenna still (their distance within
    :data:`STILL_FACTOR` sigmas of their difference, interpolated linearly: a parked
    vehicle's antennas at offset 1 Hz epochs without velocities), or coincides with a
    solution within 1 ms.
    """
    t_s = np.atleast_1d(np.asarray(t_s, dtype=np.float64))
    tg = gnss.time_s
    pos = gnss.pos_e()
    if tg.size == 1:
        ok = np.abs(t_s - tg[0]) < 1e-3
        return np.broadcast_to(pos[0], (t_s.size, 3)).copy(), ok
    hermite = gnss.vel_ned_mps is not None
    if max_gap_s is None:
        max_gap_s = MAX_INTERPOLATION_GAP_S if hermite else MAX_LINEAR_GAP_S
    i = np.clip(np.searchsorted(tg, t_s), 1, tg.size - 1)
    t0, t1 = tg[i - 1], tg[i]
    h = t1 - t0
    a = np.clip((t_s - t0) / h, 0.0, 1.0)[:, None]
    if hermite:
        v_e = np.einsum("nab,nb->na", C_en(gnss.llh[:, 0], gnss.llh[:, 1]), gnss.vel_ned_mps)
        h00, h10 = 2 * a ** 3 - 3 * a ** 2 + 1, a ** 3 - 2 * a ** 2 + a
        h01, h11 = -2 * a ** 3 + 3 * a ** 2, a ** 3 - a ** 2
        out = (h00 * pos[i - 1] + h10 * h[:, None] * v_e[i - 1] + h01 * pos[i]
               + h11 * h[:, None] * v_e[i])
    else:
        out = pos[i - 1] + a * (pos[i] - pos[i - 1])
    step = np.linalg.norm(pos[i] - pos[i - 1], axis=1)
    sd_step = np.sqrt(np.sum(gnss.sd_ned_m[i - 1] ** 2 + gnss.sd_ned_m[i] ** 2, axis=1))
    still = (h <= MAX_STILL_GAP_S) & (step <= STILL_FACTOR * sd_step)
    out = np.where((still & (h > max_gap_s))[:, None],
                   pos[i - 1] + a * (pos[i] - pos[i - 1]), out)
    inside = (t_s >= t0 - 1e-3) & (t_s <= t1 + 1e-3)
    ok = inside & ((h <= max_gap_s) | still | (np.abs(t_s - t0) < 1e-3)
                   | (np.abs(t_s - t1) < 1e-3))
    return out, ok


def imu_position_static(gnss_list, t0: float, t1: float,
                        C_nb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """IMU origin (llh) and its 1-sigma NED (m) from the antennas' solutions in ``[t0, t1]``.

    Each antenna's mean ECEF position over the window, moved to the IMU origin with its lever
    arm and the attitude ``C_nb``, then averaged over the antennas.  The sigma is the median of
    the solutions' sigmas: GNSS errors are correlated over a window, so averaging does not
    reduce them.
    """
    points, sds = [], []
    for g in gnss_list:
        k = (g.time_s >= t0) & (g.time_s <= t1)
        if not k.any():
            continue
        p = g.pos_e()[k].mean(axis=0)
        llh = ecef_to_llh(p)
        points.append(p - C_en(llh[0], llh[1]) @ C_nb @ g.lever_arm_b)
        sds.append(g.sd_ned_m[k])
    if not points:
        raise AlignmentError(f"no GNSS solution between {t0:.3f} and {t1:.3f} s to position "
                             f"the alignment window")
    return ecef_to_llh(np.mean(points, axis=0)), np.median(np.concatenate(sds), axis=0)


def antenna_velocity_n(gnss: GnssData) -> np.ndarray:
    """(m, 3) NED velocity (m/s) of an antenna at its epochs.

    The file's velocity when it has one, otherwise central differences of the ECEF positions
    (one-sided at the ends) rotated to the local NED frame.
    """
    if gnss.vel_ned_mps is not None:
        return np.array(gnss.vel_ned_mps)
    if len(gnss) < 2:
        raise AlignmentError(f"antenna {gnss.name}: one epoch cannot give a velocity")
    v_e = np.gradient(gnss.pos_e(), gnss.time_s, axis=0)
    return np.einsum("nij,nj->ni", C_ne(gnss.llh[:, 0], gnss.llh[:, 1]), v_e)


def antenna_velocity_sd(gnss: GnssData) -> np.ndarray:
    """(m, 3) 1-sigma of :func:`antenna_velocity_n`: the file's, or the sigma of a central
    difference of two independent positions."""
    if gnss.sd_vel_ned_mps is not None:
        return np.array(gnss.sd_vel_ned_mps)
    dt = np.gradient(gnss.time_s) if len(gnss) > 1 else np.ones(1)
    return gnss.sd_ned_m * np.sqrt(2.0) / (2.0 * dt[:, None])


def imu_position_at(gnss_list, t_s: float, C_nb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """IMU origin (llh) and its 1-sigma NED (m) at ``t_s``: the mean over the antennas that
    have a solution there (interpolated), each moved by its lever arm."""
    points, sds = [], []
    for g in gnss_list:
        p, ok = antenna_pos_e_at(g, np.array([t_s]))
        if not ok[0]:
            continue
        llh_a = ecef_to_llh(p[0])
        points.append(p[0] - C_en(llh_a[0], llh_a[1]) @ C_nb @ g.lever_arm_b)
        sds.append([np.interp(t_s, g.time_s, g.sd_ned_m[:, k]) for k in range(3)])
    if not points:
        raise AlignmentError(f"no antenna has a GNSS solution near t = {t_s:.3f} s")
    return ecef_to_llh(np.mean(points, axis=0)), np.mean(sds, axis=0)


def imu_velocity_at(gnss_list, t_s: float, C_nb: np.ndarray,
                    omega_nb_b: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """IMU NED velocity (m/s) and its 1-sigma at ``t_s`` from the antennas.

    The antennas' velocities interpolated to ``t_s`` and averaged; ``omega_nb_b`` (rad/s),
    when given, removes the lever-arm velocity ``C_nb (w x l)`` of each antenna.
    """
    vels, sds = [], []
    for g in gnss_list:
        if not g.time_s[0] <= t_s <= g.time_s[-1] or len(g) < 2:
            continue
        v = antenna_velocity_n(g)
        sd = antenna_velocity_sd(g)
        vel = np.array([np.interp(t_s, g.time_s, v[:, k]) for k in range(3)])
        if omega_nb_b is not None:
            vel = vel - C_nb @ np.cross(omega_nb_b, g.lever_arm_b)
        vels.append(vel)
        sds.append([np.interp(t_s, g.time_s, sd[:, k]) for k in range(3)])
    if not vels:
        raise AlignmentError(f"no antenna has GNSS solutions around t = {t_s:.3f} s to give a "
                             f"velocity")
    return np.mean(vels, axis=0), np.mean(sds, axis=0)
