"""Attitude from three (or more) GNSS antennas on the vehicle roof (thesis §3, §6.1).

At each epoch where every antenna has a solution, the antenna positions relative to their
centroid, rotated to the local NED frame, are matched to the antenna coordinates in the vehicle
frame by the exact weighted least-squares rotation (:mod:`.wahba`, the roto-translation
problem of Sansò 1973).  The antennas are not sampled at the same instants: a solution within
``match_tolerance_s`` of the epoch is used as it is, otherwise the antenna track is
interpolated (:func:`.position.antenna_pos_e_at`: cubic Hermite with the file's velocities,
linear without) across gaps of at most ``max_gap_s``.

Accuracy: with weights ``w_j`` and the weighted centroid removed, the centroid error drops
out of the rotation and ``theta = -sum_j G_j C_ne dp_j`` (:func:`.wahba.sensitivity`), so
``P = sum_j G_j S_j G_j^T`` with ``S_j`` the NED covariance of antenna ``j``.  For baselines
of length ``L`` and horizontal sigma ``s`` the heading sigma is of the order of ``s / L``.
For the same reason an error common to all antennas (reference station, atmosphere) moves
the centroid but not the attitude: with ``common_fraction`` ``f`` of a fixed solution's sigma
common to the antennas, ``S_j`` of a fix is ``(1 - f^2)`` times its reported covariance, in
the attitude covariance and in the rigid-geometry test, while the position's sigma counts it
whole (the antennas' own errors average in their centroid, the common one does not).
An interpolated position keeps the sigma of the nearest solution: real GNSS errors are
correlated from epoch to epoch, so interpolation does not average them away.

Robustness: the residuals of the rigid fit have ``3 m - 6`` degrees of freedom (3 for three
antennas).  An epoch whose residual chi-square exceeds the ``1 - alpha`` quantile is not
used; the antenna whose distances to the others disagree most with the vehicle geometry is
recorded as the likely culprit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation
from scipy.special import chdtri

from ..earth import C_en, C_ne, ecef_to_llh, llh_to_ecef
from ..errors import AlignmentError, InputError
from ..rotation import rotation_to_rpy, rpy_to_dcm, skew
from ..settings import Choice, declare, setting
from ..settings.ranges import ANGLE_DEG, LEVER_M
from ..types import Q_FIX
from ..units import DEG
from .position import (MAX_INTERPOLATION_GAP_S, MAX_LINEAR_GAP_S, antenna_pos_e_at,
                       antenna_velocity_n, imu_velocity_at)
from .report import AlignmentReport, make_report
from .wahba import davenport_quat, mean_rotation, rpy_covariance, sensitivity
from .windows import AlignmentWindow, given_window

#: A solution closer than this to the epoch is used without interpolation (s).
MATCH_TOLERANCE_S = 0.005
#: Significance level of the rigid-geometry residual test.
ALPHA = 0.001


@dataclass(frozen=True, eq=False)
class AntennaAttitude:
    """Per-epoch attitude from the antennas.

    Arrays cover every candidate epoch; where ``used`` is False the estimates are NaN.

    Attributes
    ----------
    time_s : (n,) float64
        Epochs.
    used : (n,) bool
        Every antenna had a solution and the rigid-geometry test passed.
    q_nb : (n, 4) float64
        Attitude of the body frame (scalar-last quaternion of ``C_nb``).
    cov_theta_n : (n, 3, 3) float64
        Covariance (rad^2) of the small attitude error rotation in NED.
    sd_rpy_rad : (n, 3) float64
        1-sigma roll, pitch, heading (rad).
    llh : (n, 3) float64
        IMU origin (lat, lon rad, h m): antenna centroid minus the rotated mean lever arm.
    sd_ned_m : (n, 3) float64
        Its 1-sigma NED (m).
    chi2 : (n,) float64
        Residual chi-square of the rigid fit (``3 m - 6`` degrees of freedom).
    bad_antenna : (n,) int64
        Index of the antenna blamed for a failed test, -1 otherwise.
    available : (n,) bool
        Every antenna had a solution (before the test).
    """

    time_s: np.ndarray
    used: np.ndarray
    q_nb: np.ndarray
    cov_theta_n: np.ndarray
    sd_rpy_rad: np.ndarray
    llh: np.ndarray
    sd_ned_m: np.ndarray
    chi2: np.ndarray
    bad_antenna: np.ndarray
    available: np.ndarray

    def __len__(self) -> int:
        return self.time_s.size

    def select_used(self) -> "AntennaAttitude":
        """The epochs with ``used`` True only."""
        k = self.used
        return AntennaAttitude(*(getattr(self, f)[k] for f in (
            "time_s", "used", "q_nb", "cov_theta_n", "sd_rpy_rad", "llh", "sd_ned_m", "chi2",
            "bad_antenna", "available")))


def _antenna_coordinates(gnss_list, antenna_v) -> np.ndarray:
    r = (np.array([g.lever_arm_b for g in gnss_list]) if antenna_v is None
         else np.asarray(antenna_v, dtype=np.float64))
    if r.shape != (len(gnss_list), 3):
        raise InputError(f"alignment.antenna_b must hold {len(gnss_list)} positions of 3 "
                         f"numbers (one per antenna), got shape {r.shape}")
    centred = r - r.mean(axis=0)
    sv = np.linalg.svd(centred, compute_uv=False)
    if sv[1] < 0.05:
        raise AlignmentError(f"the antennas' vehicle-frame positions are (nearly) on one line "
                             f"(second singular value {sv[1]:.3f} m): their lever arms cannot "
                             f"give an attitude")
    return r


def three_antenna_attitude(gnss_list, time_s=None, antenna_v=None, C_bv=None,
                           match_tolerance_s: float = MATCH_TOLERANCE_S,
                           max_gap_s: float | None = None, robust: bool = True,
                           alpha: float = ALPHA, common_fraction: float = 0.0
                           ) -> AntennaAttitude:
    """Attitude and position of the IMU at each epoch from three or more antennas.

    Parameters
    ----------
    gnss_list : sequence of GnssData
        The antennas (at least 3), lever arms set.
    time_s : (n,) float64, optional
        Epochs to evaluate; default the epochs of the first antenna.
    antenna_v : (m, 3) float64, optional
        Antenna coordinates in the vehicle frame (m); default their lever arms (then the
        vehicle frame is the body frame).
    C_bv : (3, 3) float64, optional
        Rotation from the vehicle frame to the IMU body frame (boresight); default identity.
    match_tolerance_s, max_gap_s : float
        Use a solution as it is within this distance of the epoch / interpolate across
        gaps up to this long (default: that of :func:`.position.antenna_pos_e_at`).
    robust : bool
        Reject epochs that fail the rigid-geometry chi-square test.
    alpha : float
        Significance level of that test.
    common_fraction : float
        Fraction (0 to 1) of the sigma of a fixed solution that is common to all antennas
        and so drops out of the attitude (``[processing] gnss_corr_fraction`` of the
        engines); 0 counts every antenna's error as its own.
    """
    gnss_list = tuple(gnss_list)
    m = len(gnss_list)
    if m < 3:
        raise AlignmentError(f"three-antenna attitude needs at least 3 antennas, the run has {m}")
    r_v = _antenna_coordinates(gnss_list, antenna_v)
    C_bv = np.eye(3) if C_bv is None else np.asarray(C_bv, dtype=np.float64)
    lever_b = np.array([g.lever_arm_b for g in gnss_list])
    t = np.asarray(gnss_list[0].time_s if time_s is None else time_s, dtype=np.float64)
    n = t.size

    pos = np.empty((m, n, 3))
    var = np.empty((m, n, 3))
    own = np.ones((m, n))         # share of each variance that is the antenna's own
    ok = np.ones(n, bool)
    for j, g in enumerate(gnss_list):
        i = np.clip(np.searchsorted(g.time_s, t), 0, len(g) - 1)
        before = np.maximum(i - 1, 0)          # an antenna of one epoch has no neighbour
        near = np.where(np.abs(g.time_s[before] - t) <= np.abs(g.time_s[i] - t), before, i)
        exact = np.abs(g.time_s[near] - t) <= match_tolerance_s
        p_int, ok_int = antenna_pos_e_at(g, t, max_gap_s)
        pos[j] = np.where(exact[:, None], g.pos_e()[near], p_int)
        var[j] = g.sd_ned_m[near] ** 2
        own[j] = np.where(g.quality[near] == Q_FIX, 1.0 - common_fraction ** 2, 1.0)
        ok &= exact | ok_int
    available = ok.copy()

    w = 1.0 / var.mean(axis=2)                                            # (m, n)
    W = w.sum(axis=0)
    centroid = np.einsum("jn,jna->na", w, pos) / W[:, None]
    llh_c = ecef_to_llh(centroid)
    Cne = C_ne(llh_c[:, 0], llh_c[:, 1])                                  # (n, 3, 3)
    s = np.einsum("nab,jnb->nja", Cne, pos - centroid[None])              # (n, m, 3)
    wT = w.T                                                              # (n, m)
    r_c = r_v[None] - np.einsum("nj,ja->na", wT, r_v)[:, None] / W[:, None, None]
    B = np.einsum("nj,nja,njb->nab", wT, s, r_c)
    q_nv = davenport_quat(B)
    rot_nb = Rotation.from_quat(q_nv) * Rotation.from_matrix(C_bv.T)
    C_nv = Rotation.from_quat(q_nv).as_matrix()

    fit = np.einsum("nab,njb->nja", C_nv, r_c)
    resid = s - fit
    var_own = var * own[:, :, None]
    chi = np.einsum("nja,nja,jna->n", resid, resid, 1.0 / var_own)
    dof = 3 * m - 6
    limit = chdtri(dof, alpha) if dof > 0 else np.inf   # upper-tail chi-square quantile
    failed = ok & (chi > limit)
    bad = np.full(n, -1, np.int64)
    if failed.any():
        # the antenna whose distances to the others are most distorted
        d_obs = np.linalg.norm(s[:, :, None] - s[:, None], axis=-1)
        d_veh = np.linalg.norm(r_v[:, None] - r_v[None], axis=-1)
        blame = np.abs(d_obs - d_veh).sum(axis=2)
        bad = np.where(failed, np.argmax(blame, axis=1), -1)
    used = ok & ~failed if robust else ok

    G = sensitivity(fit, wT)                                              # (n, m, 3, 3)
    S = np.einsum("jna,ab->njab", var_own, np.eye(3))
    P = np.einsum("njab,njbc,njdc->nad", G, S, G)
    rpy = rotation_to_rpy(rot_nb)
    sd_rpy = np.sqrt(np.diagonal(rpy_covariance(P, rpy), axis1=-2, axis2=-1))

    # IMU origin: centroid minus the rotated weighted-mean lever arm
    C_nb = rot_nb.as_matrix()
    lever_c = np.einsum("nj,ja->na", wT, lever_b) / W[:, None]
    lever_n = np.einsum("nab,nb->na", C_nb, lever_c)
    Cen = C_en(llh_c[:, 0], llh_c[:, 1])
    llh = ecef_to_llh(centroid - np.einsum("nab,nb->na", Cen, lever_n))
    # the antennas' own errors average in the centroid, the common one does not
    sd_common = np.sqrt(var - var_own)
    var_c = (np.einsum("jn,jna->na", w ** 2, var_own) / W[:, None] ** 2
             + (np.einsum("jn,jna->na", w, sd_common) / W[:, None]) ** 2)
    L = skew(lever_n)
    var_pos = var_c + np.diagonal(L @ P @ np.swapaxes(L, -1, -2), axis1=-2, axis2=-1)

    nan = ~used
    q_nb = rot_nb.as_quat()
    for a in (q_nb, P, sd_rpy, llh, var_pos):
        a[nan] = np.nan
    return AntennaAttitude(time_s=t, used=used, q_nb=q_nb, cov_theta_n=P, sd_rpy_rad=sd_rpy,
                           llh=llh, sd_ned_m=np.sqrt(var_pos), chi2=chi, bad_antenna=bad,
                           available=available)


#: A heading sigma above this gets a "weak antenna geometry" warning (rad).
WEAK_HEADING_SD_RAD = 1.0 * DEG
#: GNSS speed below which the vehicle is taken as standing still (m/s).
STATIC_SPEED_MPS = 0.1
#: Baselines shorter than this get a warning (m).
SHORT_BASELINE_M = 0.5


def _missing_antennas(gnss, t_s) -> str:
    """Why no epoch has every antenna: the antennas that cannot be placed at any of ``t_s``."""
    names = [g.name for g in gnss if not antenna_pos_e_at(g, t_s)[1].any()]
    return (f"no epoch where all antennas have a solution (none usable for "
            f"{', '.join(names) or 'all of them at once'}; a moving antenna is interpolated "
            f"across at most {MAX_INTERPOLATION_GAP_S:g} s with the file's velocities, "
            f"{MAX_LINEAR_GAP_S:g} s without)")


@declare("alignment")
class AntennasOptions(AlignmentWindow):
    """``[alignment]`` keys of method ``antennas``."""

    antenna_b: tuple[tuple[float, float, float], ...] | None = setting(
        None, kind="vecs3", unit="m", **LEVER_M, label="Antenna coordinates", gui=False,
        help="the antennas' positions in the vehicle (antenna) frame, in [[gnss]] order; "
             "absent: their lever arms (vehicle frame = body frame)")
    vehicle_to_body_rpy_deg: tuple[float, float, float] | None = setting(
        None, kind="vec3", unit="deg", **ANGLE_DEG, label="Vehicle-to-IMU rotation",
        help="the calibrated rotation from the antenna frame to the IMU body frame (roll, "
             "pitch, yaw), from gino boresight")


METHOD = Choice("antennas", "Three antennas",
                "attitude from three GNSS antennas with known positions on the vehicle "
                "(thesis §3, §6.1): works standing or moving, needs three antennas",
                AntennasOptions, facts={"min_antennas": 3})


def antennas_alignment(inputs, cfg: AntennasOptions) -> AlignmentReport:
    """``method = "antennas"``: the three-antenna attitude at the first usable IMU epoch.

    The state is at the first IMU epoch of the window (``[alignment] start_s/end_s``, default
    the whole record) next to a solution of the first antenna (of any antenna when the
    first has none in the window) where every antenna has a solution (interpolated) that
    passes the rigid-geometry test.  While the vehicle stands still from there on (GNSS speed below
    :data:`STATIC_SPEED_MPS`), those epochs are averaged (:func:`.wahba.mean_rotation`); the
    position sigma is not reduced, GNSS errors being correlated in time.  ``antenna_b``
    gives the antennas' vehicle-frame coordinates and
    ``vehicle_to_body_rpy_deg`` the boresight ``C_bv`` (both default to "vehicle = body",
    coordinates = lever arms).
    """
    imu = inputs.imu
    window = given_window(cfg, imu) or (float(imu.time_s[0]), float(imu.time_s[-1]))
    C_bv = (None if cfg.vehicle_to_body_rpy_deg is None
            else rpy_to_dcm(np.radians(cfg.vehicle_to_body_rpy_deg)))
    gnss = inputs.gnss
    t_imu = imu.time_s[(imu.time_s >= window[0]) & (imu.time_s <= window[1])]
    # candidate epochs: the IMU epochs next to the first antenna's solutions, or to any
    # antenna's when the first has none in a short window
    t_all = [g.time_s for g in gnss] or [np.zeros(0)]
    t_ant = t_all[0][(t_all[0] >= window[0]) & (t_all[0] <= window[1])]
    if t_ant.size == 0:
        t_all = np.concatenate(t_all)
        t_ant = t_all[(t_all >= window[0]) & (t_all <= window[1])]
    if t_imu.size == 0 or t_ant.size == 0:
        raise AlignmentError(f"antennas alignment: no IMU and GNSS data in the window "
                             f"[{window[0]:.3f}, {window[1]:.3f}] s")
    cand = np.unique(t_imu[np.clip(np.searchsorted(t_imu, t_ant), 0, t_imu.size - 1)])
    att = three_antenna_attitude(gnss, cand, antenna_v=cfg.antenna_b, C_bv=C_bv)
    if not att.used.any():
        reason = ("every epoch failed the rigid-geometry test (check the lever arms)"
                  if att.available.any() else _missing_antennas(gnss, cand))
        raise AlignmentError(f"antennas alignment in [{window[0]:.3f}, {window[1]:.3f}] s: "
                             f"{reason}")
    k = int(np.argmax(att.used))
    # while the vehicle stands still from the first usable epoch on, average those epochs
    speed = np.linalg.norm(antenna_velocity_n(gnss[0])[:, :2], axis=1)
    still = np.interp(att.time_s, gnss[0].time_s, speed) < STATIC_SPEED_MPS
    run = k
    while run + 1 < len(att) and still[run + 1] and still[k] and att.used[run + 1]:
        run += 1
    use = np.arange(k, run + 1)
    t = float(att.time_s[k])
    C_all = Rotation.from_quat(att.q_nb[use]).as_matrix()
    if use.size > 1:
        C_nb, P = mean_rotation(C_all, att.cov_theta_n[use])
    else:
        C_nb, P = C_all[0], att.cov_theta_n[k]
    rot = Rotation.from_matrix(C_nb)
    sd = np.sqrt(np.diag(rpy_covariance(P, rotation_to_rpy(rot))))
    llh = att.llh[k] if use.size == 1 else ecef_to_llh(llh_to_ecef(att.llh[use]).mean(axis=0))
    i = int(np.searchsorted(imu.time_s, t))
    w_b, _ = imu.rates()
    vel, sd_vel = imu_velocity_at(gnss, t, C_nb, w_b[min(i, len(imu) - 1)])

    warnings = []
    r_v = _antenna_coordinates(gnss, cfg.antenna_b)
    base = np.linalg.norm(r_v[:, None] - r_v[None], axis=-1)[np.triu_indices(len(gnss), 1)]
    if sd[2] > WEAK_HEADING_SD_RAD:
        warnings.append(f"weak antenna geometry: heading sigma {np.degrees(sd[2]):.2f} deg "
                        f"(baselines {base.min():.2f} to {base.max():.2f} m)")
    if base.min() < SHORT_BASELINE_M:
        warnings.append(f"an antenna baseline is only {base.min():.2f} m long")
    rejected = att.available & ~att.used
    if rejected.sum() > 0.1 * max(att.available.sum(), 1):
        warnings.append(f"{int(rejected.sum())} of {int(att.available.sum())} antenna epochs "
                        f"failed the rigid-geometry test")
    lag = t - float(imu.time_s[0])
    if lag > 1.0:
        warnings.append(f"the first usable antenna epoch is {lag:.1f} s after the first IMU "
                        f"epoch: the initial state is at {t:.3f} s")
    return make_report(
        time_s=t, llh=llh, vel_n=vel, q_nb=rot.as_quat(),
        sd_ned_m=np.median(att.sd_ned_m[use], axis=0),
        sd_vel_ned_mps=sd_vel, sd_rpy_rad=sd, method="antennas",
        window=(t, float(att.time_s[run])),
        warnings=warnings,
        details={"n_epochs_available": int(att.available.sum()),
                 "n_epochs_rejected": int(rejected.sum()),
                 "n_epochs_averaged": int(use.size), "baselines_m": base.tolist()})
