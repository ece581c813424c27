"""IMU gaps longer than an engine can bridge: split the run there and restart from GNSS.

An engine integrates the sample after a gap as if the vehicle had held its last rates for
the whole gap, and its covariance grows only by the sensor noise of that one step: after 10 s
of missing data the solution is metres off while its sigma says centimetres, and the GNSS
that would pull it back is rejected as outliers.  So the pipeline cuts the run at every gap
longer than ``[qc] imu_gap_bridge_s`` and runs the engine on each piece from a new initial
state at the first epoch after the gap (:func:`restart_state`):

* position and velocity from the GNSS around that epoch (the antennas' solutions moved to the
  IMU origin by their lever arms), or, without GNSS there, the state before the gap carried
  across it at constant velocity;
* attitude from the three-antenna solution when the run has three antennas, otherwise
  roll and pitch carried across the gap and the heading from the GNSS course over ground when
  the vehicle moves;
* sigmas that say honestly what the gap did: what the carried parts may have changed by in
  the gap (:data:`ANGULAR_RATE_RPS`, :data:`ACCELERATION_MPS2` of a road vehicle), or the
  GNSS's own.

The pieces' results are joined into one (:func:`join_results`); the QC flags the epochs after
each restart until the solution has converged (:mod:`gino.qc.imu`).  This is engine-agnostic:
every engine starts from an :class:`~gino.types.InitialState` with sigmas.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .earth import C_en, ecef_to_llh, llh_to_ecef
from .errors import AlignmentError
from .progress import check_stop, sub_progress
from .result import Result
from .result_join import join
from .rotation import quat_to_rpy, rpy_to_quat
from .types import InitialState, Trajectory

#: Angular rate a road vehicle may have held unseen during a gap (rad/s): the heading sigma
#: grows by it per second of gap; roll and pitch by a tenth of it, capped at
#: :data:`MAX_TILT_SD_RAD` (a vehicle does not stay tilted).
ANGULAR_RATE_RPS = math.radians(20.0)
MAX_TILT_SD_RAD = math.radians(5.0)
#: Acceleration a road vehicle may have held unseen during a gap (m/s^2).
ACCELERATION_MPS2 = 3.0
#: Speed above which the GNSS course gives the heading at a restart (m/s).
COURSE_SPEED_MPS = 3.0
#: Sigma of a heading taken from the course over ground (rad): side slip and the mounting's
#: residual yaw.
COURSE_HEADING_SD_RAD = math.radians(5.0)
#: Antenna attitudes are used when one lies this close to the restart epoch (s).
ANTENNA_ATTITUDE_TOLERANCE_S = 1.0


@dataclass(frozen=True)
class Restart:
    """A new start of the solution after an IMU gap.

    Attributes
    ----------
    time_s : float
        Epoch of the new initial state (first IMU sample after the gap).
    gap_s : float
        Length of the gap before it.
    position, attitude : str
        Where the new state came from: ``"gnss"`` or ``"carried"``; ``"antennas"``,
        ``"course"`` or ``"carried"``.
    """

    time_s: float
    gap_s: float
    position: str
    attitude: str

    def to_dict(self) -> dict:
        return {"time_s": self.time_s, "gap_s": round(self.gap_s, 6),
                "position": self.position, "attitude": self.attitude}


def gap_breaks(time_s: np.ndarray, bridge_s: float) -> np.ndarray:
    """Indices ``k`` of the samples that follow a gap longer than ``bridge_s`` (and than two
    nominal intervals)."""
    dt = np.diff(time_s)
    limit = max(float(bridge_s), 2.0 * float(np.median(dt)))
    return np.flatnonzero(dt > limit) + 1


def _antenna_attitude(gnss, t_s: float):
    """``(q_nb, sd_rpy)`` of the three-antenna solution nearest ``t_s``, or None."""
    if len(gnss) < 3:
        return None
    from .alignment import three_antenna_attitude
    near = [g.select((g.time_s >= t_s - 5.0) & (g.time_s <= t_s + 5.0)) for g in gnss]
    if any(len(g) == 0 for g in near):
        return None
    try:
        att = three_antenna_attitude(near)
    except AlignmentError:
        return None
    ok = np.flatnonzero(att.used & (np.abs(att.time_s - t_s) <= ANTENNA_ATTITUDE_TOLERANCE_S))
    if ok.size == 0:
        return None
    j = ok[np.argmin(np.abs(att.time_s[ok] - t_s))]
    dt = abs(att.time_s[j] - t_s)
    sd = np.hypot(att.sd_rpy_rad[j], ANGULAR_RATE_RPS * dt)
    return att.q_nb[j], sd


def restart_state(gnss, t_s: float, gap_s: float, last: Trajectory) -> tuple[InitialState,
                                                                                Restart]:
    """The initial state at ``t_s`` after a gap of ``gap_s`` seconds.

    Parameters
    ----------
    gnss : sequence of GnssData
        The antennas (lever arms set).
    t_s : float
        The first IMU epoch after the gap.
    gap_s : float
    last : Trajectory
        The solution before the gap (its last epoch is used).
    """
    k = len(last) - 1
    rpy = quat_to_rpy(last.q_nb[k])
    sd_rpy = (np.full(3, math.pi) if last.sd_rpy_rad is None
              else np.array(last.sd_rpy_rad[k], dtype=float))
    tilt = np.hypot(sd_rpy[:2], 0.1 * ANGULAR_RATE_RPS * gap_s)
    sd_rpy[:2] = np.minimum(tilt, np.maximum(sd_rpy[:2], MAX_TILT_SD_RAD))
    sd_rpy[2] = math.hypot(sd_rpy[2], ANGULAR_RATE_RPS * gap_s)
    q_nb = rpy_to_quat(rpy)
    attitude = "carried"
    antennas = _antenna_attitude(gnss, t_s)
    vel, sd_vel, moving = _gnss_velocity(gnss, t_s, q_nb)
    if antennas is not None:
        q_nb, sd_rpy = antennas
        attitude = "antennas"
    elif moving:
        rpy[2] = math.atan2(vel[1], vel[0])
        q_nb = rpy_to_quat(rpy)
        sd_rpy[2] = COURSE_HEADING_SD_RAD
        attitude = "course"
    if sd_rpy[2] >= math.pi:
        sd_rpy[2] = math.inf            # the engines' "heading not determined"
    C_nb = _dcm(q_nb)
    position = "gnss"
    try:
        from .alignment.position import imu_position_at
        llh, sd_ned = imu_position_at(gnss, t_s, C_nb)
        lever = max((float(np.linalg.norm(g.lever_arm_b)) for g in gnss), default=0.0)
        sd_ned = np.hypot(sd_ned, lever * min(float(np.max(sd_rpy)), 1.0))
    except AlignmentError:
        position = "carried"
        v0 = last.vel_n[k]
        r_e = llh_to_ecef(last.llh[k]) + C_en(last.llh[k, 0], last.llh[k, 1]) @ v0 * gap_s
        llh = ecef_to_llh(r_e)
        sd_p = np.zeros(3) if last.sd_ned_m is None else last.sd_ned_m[k]
        sd_v = np.zeros(3) if last.sd_vel_ned_mps is None else last.sd_vel_ned_mps[k]
        sd_ned = np.sqrt(sd_p ** 2 + (sd_v * gap_s) ** 2
                         + (0.5 * ACCELERATION_MPS2 * gap_s ** 2) ** 2)
    if vel is None:
        vel = np.array(last.vel_n[k])
        sd_v = np.zeros(3) if last.sd_vel_ned_mps is None else last.sd_vel_ned_mps[k]
        sd_vel = np.hypot(sd_v, ACCELERATION_MPS2 * gap_s)
    initial = InitialState(time_s=t_s, llh=llh, vel_n=vel, q_nb=q_nb, sd_ned_m=sd_ned,
                           sd_vel_ned_mps=sd_vel, sd_rpy_rad=sd_rpy,
                           method=f"restart after a {gap_s:.3f} s IMU gap")
    return initial, Restart(float(t_s), float(gap_s), position, attitude)


def _dcm(q_nb) -> np.ndarray:
    from scipy.spatial.transform import Rotation
    return Rotation.from_quat(q_nb).as_matrix()


def _gnss_velocity(gnss, t_s: float, q_nb):
    """GNSS velocity of the IMU at ``t_s``, its sigma and whether the vehicle moves; Nones
    when no antenna has solutions around ``t_s``."""
    from .alignment.position import imu_velocity_at
    near = [g.select((g.time_s >= t_s - 3.0) & (g.time_s <= t_s + 3.0)) for g in gnss]
    near = [g for g in near if len(g) >= 2]
    try:
        vel, sd = imu_velocity_at(near, t_s, _dcm(q_nb))
    except AlignmentError:
        return None, None, False
    sd = np.hypot(sd, ACCELERATION_MPS2 * 0.5)
    return vel, sd, bool(np.hypot(vel[0], vel[1]) > COURSE_SPEED_MPS)


def join_results(results: list[Result]) -> Result:
    """One result from the results of consecutive pieces of a run (``results``, which
    this empties)."""
    if len(results) == 1:
        return results.pop()
    return join(results)


def run_in_segments(engine, inputs, initial: InitialState, options, bridge_s: float,
                    progress=None, should_stop=None) -> tuple[Result, list[Restart]]:
    """Run ``engine`` (with its ``options``) on the pieces of ``inputs`` between IMU gaps
    longer than ``bridge_s``, each after the first from :func:`restart_state`; the joined
    result and the restarts."""
    imu = inputs.imu
    i_start = int(np.searchsorted(imu.time_s, initial.time_s - 1e-6))
    breaks = [int(b) for b in gap_breaks(imu.time_s, bridge_s) if b > i_start + 1]
    if not breaks:
        return engine(inputs, initial, options, progress, should_stop), []
    bounds = list(zip([0] + breaks, breaks + [len(imu)]))
    results, restarts = [], []
    for j, (a, b) in enumerate(bounds):
        check_stop(should_stop)
        piece = imu.select(slice(a, b))
        if j > 0:
            if b - a < 2:
                continue
            gap = float(imu.time_s[a] - imu.time_s[a - 1])
            initial, restart = restart_state(inputs.gnss, float(imu.time_s[a]), gap,
                                             results[-1].trajectory)
            restarts.append(restart)
        t0, t1 = piece.time_s[0], piece.time_s[-1]
        # an antenna without an epoch in the piece is left out (GnssData holds at least one)
        inside = [(g, (g.time_s >= t0) & (g.time_s <= t1)) for g in inputs.gnss]
        part = replace(inputs, imu=piece, gnss=tuple(g.select(m) for g, m in inside if m.any()))
        results.append(engine(part, initial, options,
                              sub_progress(progress, j / len(bounds), (j + 1) / len(bounds)),
                              should_stop))
    return join_results(results), restarts
