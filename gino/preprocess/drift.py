"""Static drift analysis (thesis §6.3, Fig. 6).

A static record is integrated free-inertially from a known (aligned) attitude.  The true
attitude is constant, so the computed roll, pitch and heading drift: a linear trend (the
residual gyro bias) plus a random walk (the white gyro noise).  Per axis the drift is
fitted by a straight line (slope in deg/min with its sigma); the random-walk coefficient
(deg/sqrt(h)) is measured on the residual of that line from the spread of its increments
over ``rw_lag_s`` (a robust spread, so isolated gyro spikes do not dominate it).

Two integrations, both from :mod:`gino.mechanization`:

* ``mode="attitude"`` (default): the attitude alone, with the position held at the static
  site: the closed-form quaternion step of every gyro increment (coning-compensated) and
  the Earth rotation since the start, ``C_nb = C_ne C_ei(t) C_ib`` - the thesis' IMU-only
  attitude;
* ``mode="full"``: :func:`gino.mechanization.mechanize`, whose attitude also feels the
  transport rate of the growing velocity error.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from .. import mechanization as mech
from ..errors import InputError
from ..rotation import quat_mult_kernel, quat_to_rpy, rotvec_to_quat_kernel, wrap_pi
from ..types import ImuData, InitialState
from ..units import DEG
from .bias import fit_polynomial

AXES = ("roll", "pitch", "heading")


@numba.njit(cache=True)
def _attitude_kernel(dtheta, dt, q_ib0, q_ne):
    n = dtheta.shape[0]
    out = np.empty((n + 1, 4))
    q = q_ib0.copy()
    t = 0.0
    out[0] = quat_mult_kernel(q_ne, mech.q_eb_kernel(q, t))
    prev = np.zeros(3)
    zero = np.zeros(3)
    for k in range(n):
        dphi, _ = mech.increments_kernel(dtheta[k], zero, prev, zero, True)
        q = quat_mult_kernel(q, rotvec_to_quat_kernel(dphi))
        q = q / np.sqrt(np.sum(q * q))
        t += dt[k]
        out[k + 1] = quat_mult_kernel(q_ne, mech.q_eb_kernel(q, t))
        prev = dtheta[k]
    return out


def static_attitude(imu: ImuData, initial: InitialState, mode: str = "attitude") -> tuple:
    """Free-inertial ``(time_s, q_nb)`` over a static record from ``initial``."""
    if mode == "full":
        traj = mech.mechanize(imu, initial)
        return traj.time_s, traj.q_nb
    if mode != "attitude":
        raise InputError(f"drift mode must be 'attitude' or 'full', got {mode!r}")
    seg = imu.select(imu.time_s > initial.time_s)
    if len(seg) < 2:
        raise InputError("the static record has fewer than 2 samples after the initial epoch")
    dtheta, _ = seg.increments()
    dt = np.diff(np.concatenate(([initial.time_s], seg.time_s)))
    # scale the first increment to the part of its interval after the initial epoch
    dtheta = np.array(dtheta)
    dtheta[0] *= min(1.0, dt[0] / seg.dt_s[0])
    lat, lon = float(initial.llh[0]), float(initial.llh[1])
    q_en = mech.q_en_kernel(lat, lon)
    q_ne = np.array([-q_en[0], -q_en[1], -q_en[2], q_en[3]])
    q_eb0 = quat_mult_kernel(q_en, np.asarray(initial.q_nb, float))
    q = _attitude_kernel(np.ascontiguousarray(dtheta), dt, q_eb0, q_ne)
    return np.concatenate(([initial.time_s], seg.time_s)), q


@dataclass(frozen=True)
class DriftResult:
    """Drift of the free-inertial attitude of a static record.

    Attributes
    ----------
    time_s : (n,) float64
    angle_error_deg : (n, 3) float64
        Roll, pitch, heading minus their initial values (deg).
    rate_deg_min, rate_sd_deg_min : (3,) float64
        Linear drift and its 1-sigma (deg/min).
    random_walk_deg_sqrth : (3,) float64
        Random-walk coefficient of the residual.
    residual_rms_deg : (3,) float64
        RMS of the residual about the line.
    """

    time_s: np.ndarray
    angle_error_deg: np.ndarray
    rate_deg_min: np.ndarray
    rate_sd_deg_min: np.ndarray
    random_walk_deg_sqrth: np.ndarray
    residual_rms_deg: np.ndarray

    def to_dict(self) -> dict:
        out = {}
        for k, name in enumerate(AXES):
            out[name] = {"drift_deg_min": float(self.rate_deg_min[k]),
                         "drift_sd_deg_min": float(self.rate_sd_deg_min[k]),
                         "random_walk_deg_sqrth": float(self.random_walk_deg_sqrth[k]),
                         "residual_rms_deg": float(self.residual_rms_deg[k])}
        out["duration_s"] = float(self.time_s[-1] - self.time_s[0])
        return out


def random_walk_coefficient(t: np.ndarray, x: np.ndarray, lag_s: float) -> float:
    """Random-walk coefficient (unit/sqrt(s)) of ``x(t)`` from its increments over ``lag_s``.

    The spread of the increments is their median absolute deviation (x 1.4826), so a few
    spikes in the gyros (steps in the angle) do not inflate it.
    """
    step = max(1, int(round(lag_s / float(np.median(np.diff(t))))))
    if x.size <= 2 * step:
        raise InputError(f"the record is too short for a random-walk lag of {lag_s} s")
    d = x[step:] - x[:-step]
    spread = 1.4826 * float(np.median(np.abs(d - np.median(d))))
    return spread / float(np.sqrt(step * float(np.median(np.diff(t)))))


def drift_analysis(imu: ImuData, initial: InitialState, mode: str = "attitude",
                   rw_lag_s: float = 1.0) -> DriftResult:
    """Drift in deg/min and random walk of the free-inertial attitude of a static record."""
    t, q = static_attitude(imu, initial, mode)
    rpy = quat_to_rpy(q)
    err = wrap_pi(rpy - rpy[0])
    err = np.unwrap(err, axis=0) / DEG
    rate = np.empty(3)
    rate_sd = np.empty(3)
    rw = np.empty(3)
    rms = np.empty(3)
    tm = (t - t[0]) / 60.0
    for k in range(3):
        line = fit_polynomial(tm, err[:, k], degree=1)
        # the polynomial is in u = (t - x0) / x_scale: slope per minute = c1 / x_scale
        rate[k] = line.coeffs[1] / line.x_scale
        resid = err[:, k] - line(tm)
        rw[k] = random_walk_coefficient(t, resid, rw_lag_s)
        duration_s = float(t[-1] - t[0])
        # least-squares slope of a random walk: var = 6 sigma_w^2 / (5 T)
        rate_sd[k] = rw[k] * np.sqrt(6.0 / (5.0 * duration_s)) * 60.0
        rms[k] = float(np.sqrt(np.mean(resid ** 2)))
    return DriftResult(t, err, rate, rate_sd, rw * 60.0, rms)
