"""Measurements of the ``eskf`` engine: the schedule (built in numpy) and the models (numba).

A schedule is a time-sorted table of observations of every kind; each row has a type code,
a time, a payload of up to :data:`PAYLOAD` numbers and the chi-square gate of its test.
The compiled filter loop applies a row at the first IMU epoch at or after its time and
evaluates the model of its type there (:func:`model`).

Payloads
--------
``GNSS_POS``   x, y, z (ECEF antenna position, m), sd N, E, D (m), lever arm (3, body, m)
``GNSS_VEL``   vN, vE, vD (antenna velocity, m/s), sd N, E, D (m/s), lever arm (3),
               latency (s): the velocity is that of this long before its epoch
``ATTITUDE``   rotation vector of C_nb (3, rad), covariance of the small NED attitude
               error (rad^2: xx, yy, zz, xy, xz, yz), from three or more antennas
``ZUPT``       sd (m/s): the IMU is at rest, velocity NED = 0
``ZARU``       mean measured angular rate over the preceding interval (3, rad/s), sd (3):
               at rest the gyros see only the Earth rate
``NHC``        sd lateral, sd vertical (m/s): no sideways or vertical body velocity; with
               the pitch compliance, the mean forward (x) body specific force around the
               epoch (m/s^2)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
from scipy.special import chdtri

from ...earth import OMEGA_E, C_ne_kernel, ecef_to_llh_kernel, gravity_ecef_kernel
from ...estimation.dense import put, put_vector
from ...rotation import quat_to_dcm_kernel, rotvec_to_quat_kernel
from .model import ATT, BG, POS, VEL

GNSS_POS, GNSS_VEL, ATTITUDE, ZUPT, ZARU, NHC = range(6)
TYPE_NAMES = ("gnss_pos", "gnss_vel", "attitude", "zupt", "zaru", "nhc")
TYPE_DIMS = np.array([3, 3, 3, 3, 3, 2], np.int64)
COMPONENTS = (("N", "E", "D"), ("vN", "vE", "vD"), ("N", "E", "D"),
              ("vN", "vE", "vD"), ("wx", "wy", "wz"), ("vy", "vz"))
PAYLOAD = 10
#: Velocity sigma when a file gives velocities without sigmas (m/s).
GNSS_VEL_SD_MPS = 0.05

@dataclass(frozen=True, eq=False)
class Schedule:
    """Observations of every kind, sorted by time.

    Attributes
    ----------
    time_s : (m,) float64
    kind : (m,) int64
        Type code (:data:`GNSS_POS` ...).
    payload : (m, PAYLOAD) float64
    gate : (m,) float64
        Chi-square threshold of the innovation test (0: not tested).
    source : tuple of str
        Per row, the name reported for outliers (antenna name or type name).
    """

    time_s: np.ndarray
    kind: np.ndarray
    payload: np.ndarray
    gate: np.ndarray
    source: tuple

    def __len__(self):
        return self.time_s.size


def chi2_gate(alpha: float, dims) -> np.ndarray:
    """Chi-square thresholds at significance ``alpha`` for innovation sizes ``dims``."""
    return chdtri(np.asarray(dims, dtype=float), alpha)


def build_schedule(parts: list[tuple[np.ndarray, int, np.ndarray, str]],
                   alpha: float | None) -> Schedule:
    """Merge ``(time_s, kind, payload, source)`` blocks into one time-sorted schedule.

    ``alpha`` is the significance of the chi-square test (None: no test).  ZUPT and ZARU
    are tested too: a detected static window may include the last metres of a smooth
    stop, and a rejected ZUPT says so.  The NHC is a model, not an observation, and is
    never tested.
    """
    parts = [p for p in parts if p[0].size]
    if not parts:
        return Schedule(np.zeros(0), np.zeros(0, np.int64), np.zeros((0, PAYLOAD)),
                        np.zeros(0), ())
    t = np.concatenate([p[0] for p in parts])
    kind = np.concatenate([np.full(p[0].size, p[1], np.int64) for p in parts])
    payload = np.zeros((t.size, PAYLOAD))
    row = 0
    for p in parts:
        payload[row:row + p[0].size, :p[2].shape[1]] = p[2]
        row += p[0].size
    sources = [s for p in parts for s in [p[3]] * p[0].size]
    gate = np.zeros(t.size)
    if alpha is not None:
        tested = kind != NHC
        gate[tested] = chi2_gate(alpha, TYPE_DIMS[kind[tested]])
    order = np.argsort(t, kind="stable")
    return Schedule(t[order], kind[order], payload[order], gate[order],
                    tuple(sources[i] for i in order))


def gnss_parts(gnss, use_velocity: bool, velocity_latency_s: float = 0.0):
    """Schedule blocks of the position (and velocity) of each antenna.

    The sigmas are the file's, scaled by quality when the run file says so (``[[gnss]]
    sd_scale``, applied by the reader).  ``velocity_latency_s``: how long the receiver's
    velocities lag its positions.
    """
    from ...earth import llh_to_ecef
    parts = []
    for g in gnss:
        lever = np.broadcast_to(g.lever_arm_b, (len(g), 3))
        pay = np.column_stack([llh_to_ecef(g.llh), g.sd_ned_m, lever])
        parts.append((g.time_s, GNSS_POS, pay, g.name))
        if use_velocity and g.vel_ned_mps is not None:
            sd = (g.sd_vel_ned_mps if g.sd_vel_ned_mps is not None
                  else np.full((len(g), 3), GNSS_VEL_SD_MPS))
            ok = np.all(np.isfinite(g.vel_ned_mps), axis=1)
            pay = np.column_stack([g.vel_ned_mps, sd, lever,
                                   np.full(len(g), velocity_latency_s)])[ok]
            parts.append((g.time_s[ok], GNSS_VEL, pay, g.name + "_vel"))
    return parts


def static_parts(imu_time, gyro_rate, windows, rate_hz: float, zupt_sd: float,
                 arw_rad_sqrts: float, zaru: bool = True):
    """ZUPT and (when ``zaru``) zero-angular-rate blocks at ``rate_hz`` inside each static
    window.

    The ZARU value at an epoch is the mean gyro rate since the previous epoch of the same
    window; its sd per axis is the standard error of that mean from the scatter of the
    samples themselves (what the sensor does at rest, engine vibration included), never
    below the white noise of the error model.
    """
    t_all, zaru_t, zaru_pay = [], [], []
    dt_s = np.gradient(imu_time)
    zero = np.zeros((1, 3))
    s1 = np.vstack([zero, np.cumsum(gyro_rate, axis=0)])
    s2 = np.vstack([zero, np.cumsum(gyro_rate ** 2, axis=0)])
    step = 1.0 / rate_hz
    for w in windows:
        tz = np.arange(w.start_s + step, w.end_s + 1e-9, step)
        if tz.size == 0:
            continue
        t_all.append(tz)
        edges = np.concatenate(([tz[0] - step], tz))
        idx = np.clip(np.searchsorted(imu_time, edges), 0, imu_time.size - 1)
        a, b = idx[:-1] + 1, idx[1:] + 1          # samples a .. b-1 cover the interval
        n = (b - a).astype(float)
        ok = n >= 3
        mean = (s1[b] - s1[a])[ok] / n[ok, None]
        var = np.maximum((s2[b] - s2[a])[ok] / n[ok, None] - mean ** 2, 0.0)
        sem = np.sqrt(var / (n[ok, None] - 1.0))
        white = max(arw_rad_sqrts, 1e-12) / np.sqrt(n[ok] * np.median(dt_s))
        zaru_t.append(tz[ok])
        zaru_pay.append(np.column_stack([mean, np.maximum(sem, white[:, None])]))
    if not t_all:
        return []
    tz = np.concatenate(t_all)
    parts = [(tz, ZUPT, np.full((tz.size, 1), zupt_sd), "zupt")]
    if zaru and zaru_t:
        parts.append((np.concatenate(zaru_t), ZARU, np.vstack(zaru_pay), "zaru"))
    return parts


def nhc_parts(imu_time, windows, rate_hz: float, sd: float, specific_force=None):
    """NHC epochs at ``rate_hz`` outside the static windows.

    With ``specific_force`` (n, 3; body, m/s^2, at ``imu_time``) each row also carries the
    mean of its forward (x) component over the NHC interval centred on the epoch, from
    which the pitch compliance takes the longitudinal acceleration (a mean, because a
    single sample of a car's accelerometers is mostly vibration).
    """
    t = np.arange(imu_time[0] + 1.0 / rate_hz, imu_time[-1], 1.0 / rate_hz)
    keep = np.ones(t.size, bool)
    for w in windows:
        keep &= ~((t >= w.start_s) & (t <= w.end_s))
    t = t[keep]
    if specific_force is None:
        return [(t, NHC, np.full((t.size, 2), sd), "nhc")]
    s1 = np.concatenate([[0.0], np.cumsum(specific_force[:, 0])])
    a = np.searchsorted(imu_time, t - 0.5 / rate_hz)
    b = np.maximum(np.searchsorted(imu_time, t + 0.5 / rate_hz), a + 1)
    mean_x = (s1[b] - s1[a]) / (b - a)
    return [(t, NHC, np.column_stack([np.full((t.size, 2), sd), mean_x]), "nhc")]


def antenna_parts(gnss, attitude):
    """Blocks of the three-antenna solution: IMU position and attitude per epoch.

    ``attitude`` is a :class:`gino.alignment.AntennaAttitude`.  At its used epochs the
    antennas' own positions are replaced by the solution's IMU position, which carries
    the same information, so that nothing is counted twice; elsewhere each antenna's
    position is observed with its lever arm.
    """
    from ...earth import llh_to_ecef
    from scipy.spatial.transform import Rotation
    att = attitude.select_used()
    parts = []
    if len(att):
        pos = np.column_stack([llh_to_ecef(att.llh), att.sd_ned_m, np.zeros((len(att), 3))])
        parts.append((att.time_s, GNSS_POS, pos, "antennas"))
        c = att.cov_theta_n
        pay = np.column_stack([Rotation.from_quat(att.q_nb).as_rotvec(), c[:, 0, 0],
                               c[:, 1, 1], c[:, 2, 2], c[:, 0, 1], c[:, 0, 2], c[:, 1, 2]])
        parts.append((att.time_s, ATTITUDE, pay, "attitude"))
    for g in gnss:
        keep = ~np.isin(g.time_s, att.time_s)
        if keep.any():
            parts += gnss_parts([g.select(keep)], False)
    return parts


# ----------------------------------------------------------------------- compiled models

@numba.njit(cache=True)
def _cross(a, b):
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


@numba.njit(cache=True)
def _minus_skew_times(M, a, out, r0, c0):
    """out[r0:r0+3, c0:c0+3] = -M @ [a x]."""
    for i in range(3):
        out[r0 + i, c0 + 0] = -(M[i, 1] * a[2] - M[i, 2] * a[1])
        out[r0 + i, c0 + 1] = -(M[i, 2] * a[0] - M[i, 0] * a[2])
        out[r0 + i, c0 + 2] = -(M[i, 0] * a[1] - M[i, 1] * a[0])


@numba.njit(cache=True)
def _skew(a):
    S = np.zeros((3, 3))
    S[0, 1] = -a[2]
    S[0, 2] = a[1]
    S[1, 0] = a[2]
    S[1, 2] = -a[0]
    S[2, 0] = -a[1]
    S[2, 1] = a[0]
    return S


@numba.njit(cache=True)
def _antenna_velocity(v_e, C_eb, w_b, lever):
    """ECEF velocity of the antenna and its derivative by the attitude error (3, 3).

    ``d/dt (r + C_eb l) = v + C_eb (w_eb x l)`` with ``w_eb = w_b - C_be w_ie``, i.e.
    ``v + C_eb (w_b x l) - w_ie x (C_eb l)``; with ``C_true = (I + [phi x]) C_eb`` the
    two lever terms change by ``-[C_eb (w_b x l) x] phi + [w_ie x][C_eb l x] phi``.
    """
    l_e = C_eb @ lever
    wl_e = C_eb @ _cross(w_b, lever)
    w_ie = np.array([0.0, 0.0, OMEGA_E])
    J = -_skew(wl_e) + _skew(w_ie) @ _skew(l_e)
    return v_e + wl_e - _cross(w_ie, l_e), J


@numba.njit(cache=True)
def _nhc_rows(v, C, CV, pay, y, H, R):
    """Lateral and vertical rows of the NHC: velocity ``v`` (3,) in the constrained frame,
    its derivatives ``C`` by the ECEF velocity and ``CV`` by the attitude error."""
    for i in range(2):
        y[i] = -v[1 + i]
        R[i, i] = pay[i] ** 2
        for j in range(3):
            H[i, VEL + j] = C[1 + i, j]
            H[i, ATT + j] = CV[1 + i, j]


@numba.njit(cache=True)
def model(kind, pay, tau, r_e, v_e, q_eb, w_b, f_b, err, lay):
    """Innovation ``y`` (m,), Jacobian ``H`` (m, nx) and noise ``R`` (m, m) of one row.

    ``tau`` is how long ago the observation was made (s, >= 0): positions are carried
    back with the antenna velocity, velocities with the acceleration, over ``tau`` plus
    the GNSS time delay (slot ``lay.td`` of ``err``, when estimated) and for velocities
    their latency (the payload's).  ``w_b``/``f_b``
    are the corrected angular rate (rad/s) and specific force (m/s^2) of the latest
    sample; ``err`` (nx,) the nominal values of the non-navigation states (gyro bias,
    time delay, NHC boresight ...), ``lay`` the
    :class:`gino.engines.eskf.model.StateLayout`.
    """
    nx = lay.nx
    C_eb = quat_to_dcm_kernel(q_eb)
    lat, lon, _ = ecef_to_llh_kernel(r_e[0], r_e[1], r_e[2])
    C_ne = C_ne_kernel(lat, lon)
    m = 2 if kind == NHC else 3
    y = np.zeros(m)
    H = np.zeros((m, nx))
    R = np.zeros((m, m))
    delay = tau + (err[lay.td] if lay.td >= 0 else 0.0)
    if kind == GNSS_POS:
        lever = pay[6:9]
        l_e = C_eb @ lever
        put(H, 0, POS, C_ne)
        if lay.td >= 0:
            v_ant, J = _antenna_velocity(v_e, C_eb, w_b, lever)
            pred = r_e + l_e - v_ant * delay
            put(H, 0, VEL, -delay * C_ne)
            put(H, 0, ATT, -C_ne @ _skew(l_e) - delay * (C_ne @ J))
            put(H, 0, lay.td, (-(C_ne @ v_ant)).reshape((3, 1)))
        else:
            # the sample interval (tau) is too short for the lever-arm velocity to matter
            pred = r_e + l_e - v_e * tau
            _minus_skew_times(C_ne, l_e, H, 0, ATT)
        put_vector(y, 0, C_ne @ (pay[0:3] - pred))
        for i in range(3):
            R[i, i] = pay[3 + i] ** 2
    elif kind == GNSS_VEL:
        v_ant, J = _antenna_velocity(v_e, C_eb, w_b, pay[6:9])
        # acceleration of the IMU in ECEF: specific force, gravity, Coriolis
        f_e = C_eb @ f_b
        gx, gy, gz = gravity_ecef_kernel(r_e[0], r_e[1], r_e[2])
        w_ie = np.array([0.0, 0.0, OMEGA_E])
        a_e = f_e + np.array([gx, gy, gz]) - 2.0 * _cross(w_ie, v_e)
        back = delay + pay[9]
        pred = v_ant - a_e * back
        put_vector(y, 0, pay[0:3] - C_ne @ pred)
        put(H, 0, VEL, C_ne @ (np.eye(3) + 2.0 * back * _skew(w_ie)))
        put(H, 0, ATT, C_ne @ (J + back * _skew(f_e)))
        if lay.td >= 0:
            put(H, 0, lay.td, (-(C_ne @ a_e)).reshape((3, 1)))
        for i in range(3):
            R[i, i] = pay[3 + i] ** 2
    elif kind == ATTITUDE:
        # eps_n = vee(C_nb_meas C_nb') and C_nb_true = (I + [C_ne phi_e x]) C_nb
        C_nb = C_ne @ C_eb
        D = quat_to_dcm_kernel(rotvec_to_quat_kernel(pay[0:3])) @ C_nb.T
        y[0] = 0.5 * (D[2, 1] - D[1, 2])
        y[1] = 0.5 * (D[0, 2] - D[2, 0])
        y[2] = 0.5 * (D[1, 0] - D[0, 1])
        put(H, 0, ATT, C_ne)
        R[0, 0], R[1, 1], R[2, 2] = pay[3], pay[4], pay[5]
        R[0, 1] = R[1, 0] = pay[6]
        R[0, 2] = R[2, 0] = pay[7]
        R[1, 2] = R[2, 1] = pay[8]
    elif kind == ZUPT:
        put_vector(y, 0, -(C_ne @ v_e))
        put(H, 0, VEL, C_ne)
        for i in range(3):
            R[i, i] = pay[0] ** 2
    elif kind == ZARU:
        C_be = C_eb.T
        w_ie = np.array([0.0, 0.0, OMEGA_E])
        put_vector(y, 0, pay[0:3] - err[BG:BG + 3] - C_be @ w_ie)
        for i in range(3):
            H[i, BG + i] = 1.0
            R[i, i] = pay[3 + i] ** 2
        # C_be_true w_ie = C_be w_ie + C_be [w_ie x] phi
        put(H, 0, ATT, C_be @ _skew(w_ie))
    elif kind == NHC:
        C_be = C_eb.T
        v_b = C_be @ v_e
        CV = C_be @ _skew(v_e)
        if lay.nb >= 0:
            # vehicle-frame velocity v_v = (I - [beta x]) v_b, beta = (0, pitch, yaw) the
            # boresight (small-angle model, linear in beta); own names, so that the arrays
            # above keep their layout (and their sums their rounding) when it is off
            Vb = _skew(v_b)
            pitch = err[lay.nb]
            a_x = 0.0
            da_x = np.zeros(3)
            if lay.nc >= 0:
                # the compliance adds k a_x to the pitch, a_x = (f_b + C_be g_e)_x the
                # longitudinal acceleration from the interval's mean specific force
                gx, gy, gz = gravity_ecef_kernel(r_e[0], r_e[1], r_e[2])
                a_x = pay[2] + C_be[0, 0] * gx + C_be[0, 1] * gy + C_be[0, 2] * gz
                pitch += err[lay.nc] * a_x
                # a_x by the attitude error, through the gravity it adds back:
                # C_be_true g_e = C_be g_e + C_be [g_e x] phi
                da_x = (C_be @ _skew(np.array([gx, gy, gz])))[0]
            C_vb = np.eye(3) - _skew(np.array([0.0, pitch, err[lay.nb + 1]]))
            _nhc_rows(C_vb @ v_b, C_vb @ C_be, C_vb @ CV, pay, y, H, R)
            for i in range(2):
                H[i, lay.nb] = Vb[1 + i, 1]
                H[i, lay.nb + 1] = Vb[1 + i, 2]
                if lay.nc >= 0:
                    H[i, lay.nc] = Vb[1 + i, 1] * a_x
                    for j in range(3):
                        H[i, ATT + j] += Vb[1 + i, 1] * err[lay.nc] * da_x[j]
        else:
            _nhc_rows(v_b, C_be, CV, pay, y, H, R)
    return y, H, R
