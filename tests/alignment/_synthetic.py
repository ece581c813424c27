"""Analytic static and GNSS inputs for the alignment tests (seeded, vectorised over runs)."""

import math

import numpy as np

from gino.earth import C_en, OMEGA_IE_E, ecef_to_llh, gravity_e, llh_to_ecef
from gino.rotation import rpy_to_dcm
from gino.types import GnssData
from gino.units import DEG

LLH_45N = np.array([45.0 * DEG, 10.0 * DEG, 100.0])


def static_truth(rpy, llh=LLH_45N):
    """True specific force and rate (body) of an IMU at rest with attitude ``rpy``."""
    C_eb = C_en(llh[0], llh[1]) @ rpy_to_dcm(rpy)
    return C_eb.T @ -gravity_e(llh_to_ecef(llh)), C_eb.T @ OMEGA_IE_E


def sensor_errors(rng, runs, n, rate_hz, x_true, bias, scale, misalignment, white):
    """(runs, n, 3) samples: turn-on bias, scale, misalignment and white noise of density
    ``white`` applied to the constant true vector ``x_true``."""
    S = (np.eye(3) + rng.normal(size=(runs, 3))[:, :, None] * scale * np.eye(3)
         + rng.normal(size=(runs, 3, 3)) * misalignment * (1.0 - np.eye(3)))
    b = rng.normal(size=(runs, 1, 3)) * bias
    noise = rng.normal(size=(runs, n, 3)) * white * math.sqrt(rate_hz)
    return (S @ x_true)[:, None, :] + b + noise


def static_gnss(llh_imu, rpy, lever_b, t0, t1, sd_m=0.02, rate_hz=1.0, rng=None, name="ant1"):
    """A static antenna at the IMU position plus its lever arm, with white noise."""
    t = np.arange(t0, t1 + 1e-9, 1.0 / rate_hz)
    C = C_en(llh_imu[0], llh_imu[1])
    p = llh_to_ecef(llh_imu) + C @ rpy_to_dcm(rpy) @ np.asarray(lever_b, float)
    noise = np.zeros((t.size, 3)) if rng is None else rng.normal(size=(t.size, 3)) * sd_m
    pos = p + noise @ C.T
    return GnssData(time_s=t, llh=ecef_to_llh(pos), sd_ned_m=np.full((t.size, 3), sd_m),
                    lever_arm_b=lever_b, name=name)
