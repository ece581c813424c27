"""Observations and frames of the seed engines: from :class:`RunInputs` to arrays, and back.

The inertial frame ``i`` coincides with ECEF at the first processed IMU epoch ``t0``
(thesis §2.2), so ``C_eb(t) = C_ei(t - t0) C_ib(t)``.  Attitude errors are small rotations
in the body frame (``C_true = C_hat exp([theta x])``); the alignment and the three-antenna
attitude give theirs in NED (``C_hat = (I + [theta_n x]) C_true``), hence
``cov(theta_b) = C_bn cov(theta_n) C_nb``.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import NamedTuple

import math

import numba
import numpy as np
from scipy.spatial.transform import Rotation

from ...alignment.wahba import euler_jacobian
from ...chunks import run_chunks
from ...earth import OMEGA_E, C_en, C_ne_into, ecef_to_llh_kernel, llh_to_ecef
from ...errors import ProcessingError
from ...estimation.dense import sandwich_into
from ...mechanization import q_ei_t
from ...rotation import dcm_quat, quat_dcm, quat_product, rotvec_quat, skew
from ...types import InitialState, Trajectory
from .bundles import ForceEpochs, GyroEpochs

#: An undetermined initial angle (sigma inf) enters the filters with this sigma (rad).
MAX_INITIAL_ANGLE_SD_RAD = 0.5


@dataclass(frozen=True, eq=False)
class Epochs:
    """IMU epochs and the measured rates of the interval after each.

    Attributes
    ----------
    time_s : (N,) epochs ``t_k``
    dt_s : (N,) ``t_{k+1} - t_k`` (the last repeats the one before)
    omega_m : (N, 3) body rate (rad/s) of ``(t_k, t_{k+1}]``, sample ``k + 1``
    dv_b : (N, 3) velocity increment (m/s) of ``(t_k, t_{k+1}]``
    has_next : (N,) False at the last epoch (no sample after it)
    t0 : float, the epoch where the inertial frame coincides with ECEF
    """

    time_s: np.ndarray
    dt_s: np.ndarray
    omega_m: np.ndarray
    dv_b: np.ndarray
    has_next: np.ndarray
    t0: float

    def gyro(self) -> GyroEpochs:
        """The attitude model's inputs per epoch."""
        return GyroEpochs(self.dt_s, self.omega_m, self.has_next)

    def force(self, a_m, C_eb) -> ForceEpochs:
        """The position model's inputs, with the specific force ``a_m`` (M, 3) rotated by
        ``C_eb`` (M, 3, 3) of every epoch (:func:`specific_force`, M = N) or of one block
        (:class:`ForceRows`)."""
        return ForceEpochs(self.dt_s, a_m, C_eb, self.has_next)


def epochs_from_imu(imu, start_s: float) -> Epochs:
    """The epochs from the IMU sample nearest ``start_s`` onwards."""
    i0 = int(np.clip(np.searchsorted(imu.time_s, start_s - 1e-9), 0, len(imu) - 2))
    t = np.ascontiguousarray(imu.time_s[i0:])
    d_theta, d_vel = imu.increments()
    dt = np.empty_like(t)
    dt[:-1] = np.diff(t)
    dt[-1] = dt[-2]
    omega = np.zeros((t.size, 3))
    dv = np.zeros((t.size, 3))
    omega[:-1] = d_theta[i0 + 1:] / dt[:-1, None]
    dv[:-1] = d_vel[i0 + 1:]
    has_next = np.ones(t.size, bool)
    has_next[-1] = False
    return Epochs(t, dt, omega, dv, has_next, float(t[0]))


def rot_ei(t_rel) -> Rotation:
    """``C_ei`` at ``t_rel`` seconds after ``t0``."""
    t = np.asarray(t_rel, dtype=np.float64)
    return Rotation.from_rotvec(np.multiply.outer(-OMEGA_E * t, [0.0, 0.0, 1.0]))


def theta_n_to_b(cov_theta_n, C_nb):
    """Body-frame attitude-error covariance from the NED one."""
    return np.swapaxes(C_nb, -1, -2) @ cov_theta_n @ C_nb


def initial_attitude(initial: InitialState) -> tuple[np.ndarray, np.ndarray]:
    """``q_ib`` (= ``q_eb`` at ``t0``) and the body-frame error covariance (3, 3)."""
    rot_nb = Rotation.from_quat(initial.q_nb)
    rot_en = Rotation.from_matrix(C_en(initial.llh[0], initial.llh[1]))
    sd = np.minimum(np.nan_to_num(initial.sd_rpy_rad, nan=MAX_INITIAL_ANGLE_SD_RAD,
                                  posinf=MAX_INITIAL_ANGLE_SD_RAD), MAX_INITIAL_ANGLE_SD_RAD)
    sd = np.maximum(sd, 1e-6)
    E = euler_jacobian(initial.rpy_rad)
    cov_n = E @ np.diag(sd ** 2) @ E.T
    return (rot_en * rot_nb).as_quat(), theta_n_to_b(cov_n, rot_nb.as_matrix())


def initial_position(initial: InitialState) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """ECEF position, velocity and their covariance (6, 6) at ``t0``."""
    Cen = C_en(initial.llh[0], initial.llh[1])
    x = llh_to_ecef(initial.llh)
    v = Cen @ initial.vel_n
    P = np.zeros((6, 6))
    P[:3, :3] = Cen @ np.diag(np.maximum(initial.sd_ned_m, 1e-3) ** 2) @ Cen.T
    P[3:, 3:] = Cen @ np.diag(np.maximum(initial.sd_vel_ned_mps, 1e-4) ** 2) @ Cen.T
    return x, v, P


# ----------------------------------------------------------------------------- attitude
class AttitudeObs(NamedTuple):
    """Three-antenna attitudes as measurements of the attitude model (a bundle the
    compiled filters and normal equations read, :mod:`.bundles`).

    ``k`` (J,) int epoch index, ``tau`` (J,) seconds after it, ``time_s`` (J,) s,
    ``q_ib`` (J, 4) measured attitude, ``R`` (J, 3, 3) body-frame error covariance (rad^2).
    """

    k: np.ndarray
    tau: np.ndarray
    time_s: np.ndarray
    q_ib: np.ndarray
    R: np.ndarray

    @staticmethod
    def empty() -> "AttitudeObs":
        return AttitudeObs(np.zeros(0, np.int64), np.zeros(0), np.zeros(0), np.zeros((0, 4)),
                           np.zeros((0, 3, 3)))


def _epoch_index(ep: Epochs, t_obs: np.ndarray):
    k = np.searchsorted(ep.time_s, t_obs, side="right") - 1
    ok = (k >= 0) & (k < ep.time_s.size)
    ok &= (t_obs - ep.time_s[np.clip(k, 0, None)]) <= ep.dt_s[np.clip(k, 0, None)] + 1e-9
    ok &= ~((k == ep.time_s.size - 1) & (t_obs > ep.time_s[-1] + 1e-9))
    return np.clip(k, 0, None), ok


def attitude_obs(ep: Epochs, time_s, q_nb, llh, cov_theta_n, sd_floor_rad: float = 0.0
                 ) -> AttitudeObs:
    """Pack per-epoch NED attitudes (``q_nb``, ``cov_theta_n``) as measurements."""
    time_s = np.asarray(time_s, dtype=np.float64)
    k, ok = _epoch_index(ep, time_s)
    ok &= np.all(np.isfinite(q_nb), axis=1)
    if not ok.any():
        return AttitudeObs.empty()
    time_s, k = time_s[ok], k[ok]
    rot_nb = Rotation.from_quat(np.asarray(q_nb)[ok])
    llh = np.asarray(llh)[ok]
    rot_en = Rotation.from_matrix(C_en(llh[:, 0], llh[:, 1]))
    rot_ib = rot_ei(time_s - ep.t0).inv() * rot_en * rot_nb
    R = theta_n_to_b(np.asarray(cov_theta_n)[ok], rot_nb.as_matrix())
    R = R + sd_floor_rad ** 2 * np.eye(3)
    return AttitudeObs(k.astype(np.int64), time_s - ep.time_s[k], time_s,
                       np.ascontiguousarray(rot_ib.as_quat()), np.ascontiguousarray(R))


def antenna_attitude_obs(inputs, ep: Epochs, opts) -> AttitudeObs:
    """The three-antenna attitude measurements of a run, when it has three antennas
    (``opts``: the engine's :class:`~.params.SeedOptions`)."""
    if len(inputs.gnss) < 3 or not opts.use_antenna_attitude:
        return AttitudeObs.empty()
    from ...alignment.antennas import three_antenna_attitude

    # the antennas are not sampled at the same instants: let the attitude interpolate
    # the other antennas across one solution interval
    gap = 1.1 * max(float(np.median(np.diff(g.time_s))) if len(g) > 1 else 0.0
                    for g in inputs.gnss)
    # the correlated part of the GNSS error is common to the antennas (:mod:`.consider`):
    # it moves them together and leaves the attitude alone
    att = three_antenna_attitude(inputs.gnss, max_gap_s=max(gap, 0.3),
                                 common_fraction=opts.gnss_corr_fraction).select_used()
    if len(att) == 0:
        return AttitudeObs.empty()
    cov = att.cov_theta_n
    if opts.attitude_sd_deg is not None:
        cov = np.broadcast_to(np.radians(opts.attitude_sd_deg) ** 2 * np.eye(3),
                              cov.shape)
    return attitude_obs(ep, att.time_s, att.q_nb, att.llh, cov)


# ----------------------------------------------------------------------------- position
class GnssObs(NamedTuple):
    """GNSS antenna positions reduced to the IMU origin, sorted by epoch (a bundle the
    compiled filter and normal equations read, :mod:`.bundles`).

    ``k`` (J,) int epoch index, ``tau`` (J,) seconds after it, ``time_s`` (J,) s,
    ``antenna`` (J,) int index of the run's antenna, ``z`` (J, 3) ECEF position (m) minus
    the rotated lever arm, ``R`` (J, 3, 3) its ECEF covariance (m^2: GNSS sigma plus the
    lever arm's attitude part).
    """

    k: np.ndarray
    tau: np.ndarray
    time_s: np.ndarray
    antenna: np.ndarray
    z: np.ndarray
    R: np.ndarray


def antenna_names(gnss) -> tuple[str, ...]:
    """The names of the run's antennas, by the index :attr:`GnssObs.antenna`."""
    return tuple(g.name for g in gnss)


def attitude_at(ep: Epochs, q_ib, omega, k, tau) -> Rotation:
    """``C_eb`` at ``t_k + tau`` from the attitude and rate of epoch ``k``."""
    rot_ib = Rotation.from_quat(q_ib[k]) * Rotation.from_rotvec(omega[k] * tau[:, None])
    return rot_ei(ep.time_s[k] + tau - ep.t0) * rot_ib


def gnss_obs(gnss, ep: Epochs, q_ib, omega, cov_theta_b) -> GnssObs:
    """Pack every antenna's positions with the attitude ``q_ib``, ``omega`` (N, ...)."""
    parts = []
    for j, g in enumerate(gnss):
        k, ok = _epoch_index(ep, g.time_s)
        if not ok.any():
            continue
        k = k[ok]
        t = g.time_s[ok]
        tau = t - ep.time_s[k]
        rot_eb = attitude_at(ep, q_ib, omega, k, tau)
        C_eb = rot_eb.as_matrix()
        lever_e = C_eb @ g.lever_arm_b
        llh = g.llh[ok]
        Cen = C_en(llh[:, 0], llh[:, 1])
        R = Cen @ (g.sd_ned_m[ok, :, None] ** 2 * np.eye(3)) @ np.swapaxes(Cen, 1, 2)
        L = C_eb @ skew(g.lever_arm_b)
        R = R + L @ cov_theta_b[k] @ np.swapaxes(L, 1, 2)
        parts.append((k, tau, t, np.full(k.size, j), g.pos_e()[ok] - lever_e, R))
    if not parts:
        return GnssObs(np.zeros(0, np.int64), np.zeros(0), np.zeros(0), np.zeros(0, np.int64),
                       np.zeros((0, 3)), np.zeros((0, 3, 3)))
    cols = [np.concatenate(c) for c in zip(*parts)]
    order = np.lexsort((cols[3], cols[0]))
    k, tau, t, ant, z, R = (np.ascontiguousarray(c[order]) for c in cols)
    return GnssObs(k.astype(np.int64), tau, t, ant.astype(np.int64), z, R)


@numba.njit(cache=True, nogil=True)
def _specific_force_kernel(t_rel, dt, dv_b, q_ib, omega, cov_theta_b, white_var, a_m, R, C_all,
                           k0, k1):
    A = np.zeros((3, 3))
    cov_e = np.empty((3, 3))
    scratch = np.empty((3, 3))
    for k in range(k0, k1):
        half = 0.5 * dt[k]
        w = omega[k]
        q_mid = quat_product(q_ib[k], rotvec_quat((w[0] * half, w[1] * half, w[2] * half)))
        C = C_all[k]
        rows = quat_dcm(quat_product(q_ei_t(t_rel[k] + half), q_mid))
        for i in range(3):
            C[i, 0], C[i, 1], C[i, 2] = rows[i]
        a = a_m[k]
        for i in range(3):
            a[i] = (C[i, 0] * dv_b[k, 0] + C[i, 1] * dv_b[k, 1] + C[i, 2] * dv_b[k, 2]) / dt[k]
        sandwich_into(C, cov_theta_b[k], scratch, cov_e)
        A[0, 1], A[0, 2], A[1, 2] = -a[2], a[1], -a[0]
        A[1, 0], A[2, 0], A[2, 1] = a[2], -a[1], a[0]
        sandwich_into(A, cov_e, scratch, R[k])
        for i in range(3):
            R[k, i, i] += white_var[k]


class ForceRows:
    """``a_m = C_eb f_b`` at mid-interval, its covariance ``R`` and ``C_eb`` from the
    attitude ``q_ib``, ``omega``, ``cov_theta_b`` (all epochs), computed for the epochs
    ``k0 .. k1 - 1`` when called (``(a_m, R, C_eb)``, row ``k - k0``, new arrays): the
    position filter and its smoother compute each block's as they filter it instead of
    keeping every epoch's (21 floats per epoch); :meth:`fill` writes them into arrays of
    every epoch (seed-batch, :func:`specific_force`).

    The covariance holds the accelerometer white noise ``white_var`` (N,) and the
    attitude error: ``[a x] cov(theta_e) [a x]'`` with ``cov(theta_e) = C_eb cov(theta_b)
    C_be``.
    """

    def __init__(self, ep: Epochs, q_ib, omega, cov_theta_b, white_var):
        self._ep = ep
        self._white = _white_variance(ep, white_var)
        c = np.ascontiguousarray
        self._att = (c(q_ib), c(omega), c(cov_theta_b))

    def __call__(self, k0: int, k1: int):
        m = k1 - k0
        out = (np.empty((m, 3)), np.empty((m, 3, 3)), np.empty((m, 3, 3)))
        self._into(k0, k1, *out)
        return out

    def fill(self, k0: int, k1: int, a_m, R, C_eb) -> None:
        """Rows ``k0 .. k1 - 1`` of ``a_m`` (N, 3), ``R`` and ``C_eb`` (N, 3, 3)."""
        self._into(k0, k1, a_m[k0:k1], R[k0:k1], C_eb[k0:k1])

    def _into(self, k0: int, k1: int, a_m, R, C_eb) -> None:
        """The epochs ``k0 .. k1 - 1`` into arrays of those epochs (row ``k - k0``)."""
        ep, (q_ib, omega, cov) = self._ep, self._att
        _specific_force_kernel(ep.time_s[k0:k1] - ep.t0, ep.dt_s[k0:k1], ep.dv_b[k0:k1],
                               q_ib[k0:k1], omega[k0:k1], cov[k0:k1], self._white[k0:k1],
                               a_m, R, C_eb, 0, k1 - k0)


def _white_variance(ep: Epochs, white_var) -> np.ndarray:
    """The accelerometer white-noise variance ``white_var`` (scalar or (N,)) per epoch."""
    return np.ascontiguousarray(np.broadcast_to(white_var, ep.dt_s.shape), dtype=np.float64)


def specific_force(ep: Epochs, q_ib, omega, cov_theta_b, white_var):
    """:class:`ForceRows` of all epochs: ``(a_m, R, C_eb)``, in two halves at once."""
    force = ForceRows(ep, q_ib, omega, cov_theta_b, white_var)
    n, m = ep.time_s.size, ep.time_s.size // 2
    out = (np.empty((n, 3)), np.empty((n, 3, 3)), np.empty((n, 3, 3)))
    with ThreadPoolExecutor(2) as pool:
        list(pool.map(lambda r: force.fill(*r, *out), [(0, m), (m, n)]))
    return out


# ----------------------------------------------------------------------------- output
@numba.njit(cache=True)
def _rotated_sd(C, P, out, extra):
    """Square roots of the diagonal of ``C P C'`` (3x3) plus the variances ``extra`` (3,)
    into ``out`` (3,)."""
    for i in range(3):
        t = 0.0
        for a in range(3):
            u = 0.0
            for b in range(3):
                u += P[a, b] * C[i, b]
            t += C[i, a] * u
        out[i] = math.sqrt(max(t, 0.0) + extra[i])


@numba.njit(cache=True)
def _euler_sd(C_nb, cov_theta_b, out, M, extra):
    """Standard deviations of roll, pitch, heading: :func:`gino.alignment.wahba.rpy_covariance` of
    ``C_nb cov_theta_b C_bn``, with its closed-form inverse Euler Jacobian, per epoch,
    plus the variances ``extra`` (3,) (``M`` is (3, 3) scratch)."""
    cp = math.sqrt(max(1.0 - C_nb[2, 0] * C_nb[2, 0], 1e-300))
    tp = -C_nb[2, 0] / cp
    h = math.atan2(C_nb[1, 0], C_nb[0, 0])
    ch, sh = math.cos(h), math.sin(h)
    E_inv = ((ch / cp, sh / cp, 0.0), (-sh, ch, 0.0), (ch * tp, sh * tp, 1.0))
    for i in range(3):
        for j in range(3):
            M[i, j] = E_inv[i][0] * C_nb[0, j] + E_inv[i][1] * C_nb[1, j] + E_inv[i][2] * C_nb[2, j]
    _rotated_sd(M, cov_theta_b, out, extra)


@numba.njit(cache=True, nogil=True)
def _trajectory_chunk(k0, k1, t_rel, q_ib, cov_theta_b, pos_e, vel_e, cov_pos_e, cov_vel_e,
                      consider, out):
    """Epochs ``k0 <= k < k1`` of the outputs ``out = (llh, vel_n, q_nb, sd_ned, sd_vel,
    sd_rpy)``."""
    llh, vel_n, q_nb, sd_ned, sd_vel, sd_rpy = out
    Cne = np.empty((3, 3))
    C_nb = np.empty((3, 3))
    M = np.empty((3, 3))
    for k in range(k0, k1):
        lat, lon, h = ecef_to_llh_kernel(pos_e[k, 0], pos_e[k, 1], pos_e[k, 2])
        llh[k, 0], llh[k, 1], llh[k, 2] = lat, lon, h
        C_ne_into(lat, lon, Cne)
        for i in range(3):
            vel_n[k, i] = (Cne[i, 0] * vel_e[k, 0] + Cne[i, 1] * vel_e[k, 1]
                           + Cne[i, 2] * vel_e[k, 2])
        _rotated_sd(Cne, cov_pos_e[k], sd_ned[k], consider[0:3])
        _rotated_sd(Cne, cov_vel_e[k], sd_vel[k], consider[3:6])
        x, y, z, w = quat_product(dcm_quat(Cne), quat_product(q_ei_t(t_rel[k]), q_ib[k]))
        norm = math.sqrt(x * x + y * y + z * z + w * w)
        q = q_nb[k]
        q[0], q[1], q[2], q[3] = x / norm, y / norm, z / norm, w / norm
        rows = quat_dcm(q)
        for i in range(3):
            C_nb[i, 0], C_nb[i, 1], C_nb[i, 2] = rows[i]
        _euler_sd(C_nb, cov_theta_b[k], sd_rpy[k], M, consider[6:9])


def trajectory_arrays(n: int) -> tuple[np.ndarray, ...]:
    """Empty outputs of ``n`` epochs for :func:`convert_rows`: ``(llh, vel_n, q_nb,
    sd_ned, sd_vel, sd_rpy)``."""
    return (np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 4)), np.empty((n, 3)),
            np.empty((n, 3)), np.empty((n, 3)))


def convert_rows(t_rel, q_ib, cov_theta_b, pos_e, vel_e, cov_pos_e, cov_vel_e, consider,
                 out) -> None:
    """The outputs ``out`` (:func:`trajectory_arrays`, the rows of these epochs) from the
    ECEF states and covariances of the same epochs (``t_rel``: seconds after ``t0``), with
    the variances ``consider`` (9,) added (None: none)."""
    if not np.all(np.isfinite(pos_e)):
        raise ProcessingError("the seed engine diverged (non-finite position); check the "
                              "initial state and the IMU error model")
    c = np.ascontiguousarray
    args = (t_rel, c(q_ib), c(cov_theta_b), c(pos_e), c(vel_e), c(cov_pos_e), c(cov_vel_e),
            np.zeros(9) if consider is None else c(consider, dtype=np.float64), out)
    run_chunks(lambda k0, k1: _trajectory_chunk(k0, k1, *args), t_rel.size)


def trajectory_of(time_s, out, name: str) -> Trajectory:
    """The :class:`Trajectory` at ``time_s`` of the outputs ``out`` of :func:`convert_rows`."""
    llh, vel_n, q_nb, sd_ned, sd_vel, sd_rpy = out
    return Trajectory(time_s=time_s, llh=llh, vel_n=vel_n, q_nb=q_nb, sd_ned_m=sd_ned,
                      sd_vel_ned_mps=sd_vel, sd_rpy_rad=sd_rpy, name=name)


def trajectory(ep: Epochs, q_ib, cov_theta_b, pos_e, vel_e, cov_pos_e, cov_vel_e,
               name: str, consider=None, rows: slice = slice(None)) -> Trajectory:
    """A :class:`Trajectory` (IMU origin, NED) from the ECEF states and covariances, with
    the variances ``consider`` (9,: NED position, NED velocity, roll pitch heading) added
    to the standard deviations (:mod:`.consider`), at the epochs ``rows`` of ``ep``."""
    time_s = ep.time_s[rows]
    out = trajectory_arrays(time_s.size)
    convert_rows(time_s - ep.t0, q_ib[rows], cov_theta_b[rows], pos_e[rows], vel_e[rows],
                 cov_pos_e[rows], cov_vel_e[rows], consider, out)
    return trajectory_of(time_s, out, name)
