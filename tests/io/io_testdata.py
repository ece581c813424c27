"""Small synthetic data sets for the IO tests."""

import numpy as np

from gino.rotation import rpy_to_quat
from gino.types import GnssData, ImuData, Trajectory
from gino.units import G0


def static_imu(n=400, rate_hz=100.0, t0=456300.0, seed=0) -> ImuData:
    """A level, static FRD IMU as increments (gravity up: f_z = -g)."""
    rng = np.random.default_rng(seed)
    dt = 1.0 / rate_hz
    t = t0 + np.arange(n) * dt
    gyro = (rng.normal(0, 1e-4, (n, 3)) + [1e-5, 0, -6e-5]) * dt
    accel = (rng.normal(0, 0.01, (n, 3)) + [0.0, 0.0, -G0]) * dt
    return ImuData(time_s=t, gyro=gyro, accel=accel, kind="increment", source="sim")


def gnss(n=50, t0=456300.0, vel=False, seed=1, name="ant1") -> GnssData:
    rng = np.random.default_rng(seed)
    t = t0 + np.arange(n) * 1.0
    llh = np.column_stack((np.radians(45.0 + 1e-5 * np.arange(n)),
                           np.radians(9.0 + rng.normal(0, 1e-7, n)), 120 + rng.normal(0, .01, n)))
    sd = np.column_stack((np.full(n, 0.012), np.full(n, 0.011), np.full(n, 0.025)))
    q = np.where(np.arange(n) % 7 == 3, 2, 1)
    kw = {}
    if vel:
        kw = dict(vel_ned_mps=rng.normal(0, 1, (n, 3)).round(4),
                  sd_vel_ned_mps=np.full((n, 3), 0.03))
    return GnssData(time_s=t, llh=llh, sd_ned_m=sd, quality=q, num_sats=np.full(n, 17),
                    name=name, **kw)


def trajectory(n=300, rate_hz=10.0, t0=456300.0, sigmas=True) -> Trajectory:
    t = t0 + np.arange(n) / rate_hz
    s = np.arange(n) / rate_hz
    llh = np.column_stack((np.radians(45.0) + 1e-6 * s, np.radians(9.0) + 2e-6 * s,
                           100.0 + 0.1 * s))
    rpy = np.column_stack((0.01 * np.sin(s), 0.02 * np.cos(s), (0.3 * s) % (2 * np.pi)))
    kw = {}
    if sigmas:
        kw = dict(sd_ned_m=np.full((n, 3), 0.02) + 1e-4 * s[:, None],
                  sd_vel_ned_mps=np.full((n, 3), 0.005),
                  sd_rpy_rad=np.full((n, 3), np.radians(0.01)))
    return Trajectory(time_s=t, llh=llh, vel_n=np.column_stack((6.4 + 0 * s, 12.7 + 0 * s,
                                                              -0.1 + 0 * s)),
                      q_nb=rpy_to_quat(rpy), name="test", **kw)
