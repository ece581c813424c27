"""KF-GINS / i2Nav text formats (whitespace separated, no header).

- IMU: ``t dtheta_x dtheta_y dtheta_z dvel_x dvel_y dvel_z`` (s, rad, m/s increments, FRD).
- GNSS: ``t lat_deg lon_deg h_m sd_lat_m sd_lon_m sd_h_m`` and, in i2Nav GNSS-POSVEL files,
  six more: ``vn ve vd sd_vn sd_ve sd_vd`` (m/s).
- Navigation result / truth ``.nav``: ``week t lat_deg lon_deg h_m vn ve vd roll_deg
  pitch_deg yaw_deg``.

Times are GPS seconds of week.
"""

from __future__ import annotations

import numpy as np

from ..errors import FileFormatError
from ..rotation import quat_to_rpy, rpy_to_quat
from ..types import GnssData, ImuData, Trajectory
from ..units import DEG
from ._format import write_table
from .atomic import atomic_write
from .checks import LoadReport, check_imu_range, check_positive, check_time, repeated_samples
from .table import scan_table

IMU_COLUMNS = ("time_s", "dtheta_x_rad", "dtheta_y_rad", "dtheta_z_rad",
               "dvel_x_mps", "dvel_y_mps", "dvel_z_mps")
GNSS_COLUMNS = ("time_s", "lat_deg", "lon_deg", "h_m", "sd_n_m", "sd_e_m", "sd_d_m")
GNSS_VEL_COLUMNS = ("vn_mps", "ve_mps", "vd_mps", "sd_vn_mps", "sd_ve_mps", "sd_vd_mps")
NAV_COLUMNS = ("week", "time_s", "lat_deg", "lon_deg", "h_m", "vn_mps", "ve_mps", "vd_mps",
               "roll_deg", "pitch_deg", "yaw_deg")


def _report(report, path, fmt, columns, units):
    if report is None:
        report = LoadReport()
    report.path, report.format = str(path), fmt
    report.columns, report.units = list(columns), dict(units)
    return report


def read_imu(path, report: LoadReport | None = None) -> ImuData:
    """Read a KF-GINS IMU file (increments, FRD) into :class:`ImuData` (``kind="increment"``).

    Duplicated epochs are dropped (reported); time must increase.
    """
    rep = _report(report, path, "kfgins-imu", IMU_COLUMNS,
                  {"time": "sow", "gyro": "rad", "accel": "m/s"})
    tab = scan_table(path, ncols=7, delimiter="whitespace", header="no",
                     what="t dtheta_x dtheta_y dtheta_z dvel_x dvel_y dvel_z")
    return imu_from_table(tab.values[:, 0], tab.values[:, 1:4], tab.values[:, 4:7],
                          "increment", tab.path, tab.line_no, rep, table=tab.values)


def imu_from_table(t, gyro, accel, kind, path, line_no, report: LoadReport,
                   temperature=None, table=None, physical=("gyro", "accel")) -> ImuData:
    """ImuData from columns already in SI, after the time checks.

    ``table``, when given, is the (n, 7) array ``t gyro accel`` the columns are views of
    (saves a copy in the repeated-sample check).  ``physical`` names the sensors whose
    values are physical (checked against the range of any IMU); raw counts are not.
    """
    keep = check_time(t, path, line_no, report, what="IMU epochs")
    if not keep.all():
        t, gyro, accel = t[keep], gyro[keep], accel[keep]
        temperature = None if temperature is None else temperature[keep]
        line_no = line_no[keep]
        table = None
    if t.size < 2:
        raise FileFormatError(f"holds {t.size} IMU epoch(s); at least 2 are needed", path)
    check_imu_range(t, gyro, accel, kind, path, line_no, physical)
    if table is None:
        k, first = repeated_samples(np.column_stack((gyro, accel)))
    else:
        k, first = repeated_samples(table, 1)
    if k > 0.01 * t.size:
        report.warn(f"{k} samples ({100 * k / t.size:.0f} %) repeat the previous sample "
                    f"exactly (first on line {int(line_no[first])}): the sensor "
                    f"updates more slowly than it is logged")
    return ImuData(time_s=t, gyro=gyro, accel=accel, kind=kind, temperature_c=temperature,
                   source=str(path))


def write_imu(path, imu: ImuData) -> None:
    """Write ``imu`` as a KF-GINS IMU file (increments), atomically."""
    g, a = imu.increments()
    values = np.column_stack((imu.time_s, g, a))
    with atomic_write(path, "wb") as f:
        write_table(f, values, [9] + [12] * 6, sep=" ")


def read_gnss(path, report: LoadReport | None = None, lever_arm_b=(0.0, 0.0, 0.0),
              name: str = "ant1") -> GnssData:
    """Read a KF-GINS GNSS file (7 columns) or an i2Nav GNSS-POSVEL file (13 columns)."""
    tab = scan_table(path, delimiter="whitespace", header="no",
                     what="t lat lon h sd_lat sd_lon sd_h [vn ve vd sd_vn sd_ve sd_vd]")
    k = tab.values.shape[1]
    if k not in (7, 13):
        tab.fail(f"expected 7 fields (t lat lon h sd_lat sd_lon sd_h) or 13 (plus vn ve vd "
                 f"and their sigmas), found {k}", 0)
    cols = GNSS_COLUMNS + (GNSS_VEL_COLUMNS if k == 13 else ())
    rep = _report(report, path, "kfgins-gnss", cols,
                  {"time": "sow", "lat/lon": "deg", "h": "m", "sd": "m"})
    v = tab.values
    _check_latlon(v[:, 1], v[:, 2], tab)
    check_positive(v[:, 4:7], tab.path, tab.line_no, GNSS_COLUMNS[4:7], (5, 6, 7))
    vel = sd_vel = None
    if k == 13:
        check_positive(v[:, 10:13], tab.path, tab.line_no, GNSS_VEL_COLUMNS[3:], (11, 12, 13))
        vel, sd_vel = v[:, 7:10], v[:, 10:13]
    keep = check_time(v[:, 0], tab.path, tab.line_no, rep, what="GNSS epochs")
    v = v[keep]
    llh = np.column_stack((v[:, 1] * DEG, v[:, 2] * DEG, v[:, 3]))
    return GnssData(time_s=v[:, 0], llh=llh, sd_ned_m=v[:, 4:7],
                    vel_ned_mps=None if vel is None else vel[keep],
                    sd_vel_ned_mps=None if sd_vel is None else sd_vel[keep],
                    lever_arm_b=lever_arm_b, name=name, source=str(path))


def _check_latlon(lat_deg, lon_deg, tab) -> None:
    for c, (vals, lim, what) in enumerate(((lat_deg, 90.0, "latitude"),
                                           (lon_deg, 180.0, "longitude"))):
        bad = np.flatnonzero(np.abs(vals) > lim)
        if bad.size:
            tab.fail(f"{what} {vals[bad[0]]!r} is outside +-{lim:g} degrees", int(bad[0]), c + 2)
    # radians read as degrees put the survey within 1.6 deg of 0 N 0 E (the Gulf of Guinea)
    if lat_deg.size > 1 and np.all(np.abs(lat_deg) < np.pi / 2) and \
            np.all(np.abs(lon_deg) < np.pi) and np.any(lon_deg != 0) and \
            np.ptp(lat_deg) < 0.05 and np.ptp(lon_deg) < 0.05:
        tab.fail("latitude and longitude look like radians; this format holds degrees", 0, 2)


def write_gnss(path, gnss: GnssData) -> None:
    """Write ``gnss`` as KF-GINS GNSS (7 columns, 13 with velocity), atomically."""
    cols = [gnss.time_s, np.degrees(gnss.llh[:, 0]), np.degrees(gnss.llh[:, 1]),
            gnss.llh[:, 2], gnss.sd_ned_m]
    dec = [6, 10, 10, 4, 4, 4, 4]
    if gnss.vel_ned_mps is not None:
        sd_v = gnss.sd_vel_ned_mps if gnss.sd_vel_ned_mps is not None else \
            np.full((len(gnss), 3), np.nan)
        cols += [gnss.vel_ned_mps, sd_v]
        dec += [4] * 6
    with atomic_write(path, "wb") as f:
        write_table(f, np.column_stack(cols), dec, sep=" ")


def read_nav(path, report: LoadReport | None = None) -> Trajectory:
    """Read a KF-GINS / i2Nav navigation file (``.nav``) into a :class:`Trajectory`."""
    rep = _report(report, path, "kfgins-nav", NAV_COLUMNS,
                  {"time": "sow", "lat/lon": "deg", "attitude": "deg"})
    tab = scan_table(path, ncols=11, delimiter="whitespace", header="no",
                     what="week t lat lon h vn ve vd roll pitch yaw")
    v = tab.values
    _check_latlon(v[:, 2], v[:, 3], tab)
    weeks = np.unique(v[:, 0])
    if weeks.size > 1:
        rep.warn(f"the week column changes ({weeks[0]:g} to {weeks[-1]:g}); times are "
                 f"continued across the week boundary")
    t = v[:, 1] + (v[:, 0] - v[0, 0]) * 604800.0
    rep.gps_week = int(v[0, 0]) if v[0, 0] > 0 else None
    keep = check_time(t, tab.path, tab.line_no, rep, what="navigation epochs")
    v, t = v[keep], t[keep]
    return Trajectory(time_s=t, llh=np.column_stack((v[:, 2] * DEG, v[:, 3] * DEG, v[:, 4])),
                      vel_n=v[:, 5:8], q_nb=rpy_to_quat(v[:, 8:11] * DEG), name=str(path))


def write_nav(path, traj: Trajectory, week: int = 0) -> None:
    """Write ``traj`` as a KF-GINS ``.nav`` file (yaw in [0, 360)), atomically."""
    rpy = np.degrees(quat_to_rpy(traj.q_nb))
    values = np.column_stack((np.full(len(traj), float(week)), traj.time_s,
                              np.degrees(traj.llh[:, 0]), np.degrees(traj.llh[:, 1]),
                              traj.llh[:, 2], traj.vel_n, rpy))
    with atomic_write(path, "wb") as f:
        write_table(f, values, [0, 6, 10, 10, 4, 4, 4, 4, 6, 6, 6], sep=" ")
