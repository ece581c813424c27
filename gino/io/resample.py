"""Select, resample and decimate a trajectory for export (as Inertial Explorer's export).

Positions, velocities and sigmas are interpolated linearly (latitude and longitude in
radians, fine at survey rates), attitude by spherical linear interpolation.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from ..earth import llh_to_ecef
from ..errors import InputError
from ..types import Trajectory


def select_time(traj: Trajectory, start_s: float | None = None,
                end_s: float | None = None) -> Trajectory:
    """Epochs with ``start_s <= t <= end_s`` (None = open)."""
    t = traj.time_s
    keep = np.ones(t.size, bool)
    if start_s is not None:
        keep &= t >= start_s
    if end_s is not None:
        keep &= t <= end_s
    if not keep.any():
        raise InputError(f"the time range [{start_s}, {end_s}] holds no epoch of the "
                         f"trajectory ({t[0]:.3f} to {t[-1]:.3f} s)")
    return traj if keep.all() else traj.select(keep)


def interpolate(traj: Trajectory, time_s) -> Trajectory:
    """The trajectory at ``time_s`` (inside its span)."""
    t = np.asarray(time_s, dtype=np.float64)
    if t.size == 0 or t[0] < traj.time_s[0] or t[-1] > traj.time_s[-1]:
        raise InputError("interpolation times must lie inside the trajectory's span")
    if len(traj) == 1:
        return traj.select(np.zeros(t.size, int))

    def lin(a):
        if a is None:
            return None
        flat = a.reshape(a.shape[0], -1)
        out = np.column_stack([np.interp(t, traj.time_s, flat[:, j])
                               for j in range(flat.shape[1])])
        return out.reshape((t.size,) + a.shape[1:])

    lon = np.unwrap(traj.llh[:, 1])
    llh = np.column_stack((np.interp(t, traj.time_s, traj.llh[:, 0]),
                           np.interp(t, traj.time_s, lon),
                           np.interp(t, traj.time_s, traj.llh[:, 2])))
    llh[:, 1] = (llh[:, 1] + np.pi) % (2 * np.pi) - np.pi
    q = Slerp(traj.time_s, Rotation.from_quat(traj.q_nb))(t).as_quat()
    return Trajectory(time_s=t, llh=llh, vel_n=lin(traj.vel_n), q_nb=q,
                      sd_ned_m=lin(traj.sd_ned_m), sd_vel_ned_mps=lin(traj.sd_vel_ned_mps),
                      sd_rpy_rad=lin(traj.sd_rpy_rad), cov=lin(traj.cov), name=traj.name)


#: an output rate may exceed the trajectory's own (median) rate by this factor (clock jitter)
RATE_TOLERANCE = 1.01


def resample(traj: Trajectory, rate_hz: float, key: str = "output.rate_hz") -> Trajectory:
    """The trajectory at whole multiples of ``1 / rate_hz`` inside its span (0 = as is).

    The rate may not exceed the trajectory's own rate (interpolating between epochs adds
    no information, and an unbounded rate would ask for unbounded memory); ``key`` names
    the setting in messages.
    """
    if not rate_hz:
        return traj
    if not np.isfinite(rate_hz) or rate_hz < 0:
        raise InputError(f"{key}: expected an output rate >= 0 Hz, got {rate_hz!r}")
    own = float(1.0 / np.median(np.diff(traj.time_s))) if len(traj) > 1 else 0.0
    if rate_hz > RATE_TOLERANCE * own:
        raise InputError(f"{key}: {rate_hz:.6g} Hz is above the trajectory's own rate "
                         f"({own:.6g} Hz); give at most that, or 0 for every epoch")
    step = 1.0 / rate_hz
    k0 = np.ceil(traj.time_s[0] / step - 1e-9)
    k1 = np.floor(traj.time_s[-1] / step + 1e-9)
    if k1 < k0:
        raise InputError(f"the trajectory ({traj.time_s[-1] - traj.time_s[0]:.3f} s) holds no "
                         f"epoch at {rate_hz:g} Hz")
    t = np.arange(k0, k1 + 1) * step
    t = np.clip(t, traj.time_s[0], traj.time_s[-1])
    return interpolate(traj, t)


def decimate_distance(traj: Trajectory, step_m: float) -> Trajectory:
    """Keep the first epoch and then one each time the path since the last kept one reaches
    ``step_m`` metres (0 = as is); the last epoch is always kept."""
    if not step_m:
        return traj
    pos = llh_to_ecef(traj.llh)
    d = np.concatenate(([0.0], np.cumsum(np.linalg.norm(np.diff(pos, axis=0), axis=1))))
    keep = np.zeros(len(traj), bool)
    keep[0] = keep[-1] = True
    # epochs where the travelled distance crosses a new multiple of the step
    keep[1:] |= np.floor(d[1:] / step_m) > np.floor(d[:-1] / step_m)
    return traj.select(keep)


def prepare(traj: Trajectory, rate_hz: float = 0.0, options=None,
            rate_key: str = "output.rate_hz") -> Trajectory:
    """Time range, then rate, then distance decimation, from the ``[output]`` options
    (:class:`gino.io.output_options.OutputOptions`; None: all epochs); ``rate_key`` names
    the rate in messages."""
    if options is None:
        return resample(traj, rate_hz, rate_key)
    traj = select_time(traj, options.start_s, options.end_s)
    traj = resample(traj, rate_hz, rate_key)
    return decimate_distance(traj, options.decimate_m)
