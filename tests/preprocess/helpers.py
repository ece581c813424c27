"""Analytic IMU signals for the preprocessing tests (seeded, no simulator needed)."""

import numpy as np

from gino.types import ImuData


def static_imu(rng, n=2000, rate_hz=100.0, gyro_sd=1e-3, accel_sd=1e-2, f_b=(0.0, 0.0, -9.8),
               t0=0.0):
    t = t0 + np.arange(n) / rate_hz
    gyro = rng.normal(0.0, gyro_sd, (n, 3))
    accel = np.asarray(f_b) + rng.normal(0.0, accel_sd, (n, 3))
    return ImuData(t, gyro, accel, kind="rate")


def poses_record(rng, segments, rate_hz=100.0, gyro_sd=1e-3, accel_sd=1e-2, move_rate=1.0):
    """Static poses separated by rotations: ``segments`` = [(static_s, move_s), ...]."""
    parts_t, parts_g, parts_a = [], [], []
    t = 0.0
    for static_s, move_s in segments:
        for dur, moving in ((static_s, False), (move_s, True)):
            n = int(round(dur * rate_hz))
            if n == 0:
                continue
            tt = t + np.arange(n) / rate_hz
            g = rng.normal(0.0, gyro_sd, (n, 3))
            a = np.array([0.0, 0.0, -9.8]) + rng.normal(0.0, accel_sd, (n, 3))
            if moving:
                g += move_rate * np.sin(np.pi * (tt - t) / dur)[:, None] * np.array([1.0, -0.5, 0.3])
                a += 2.0 * np.sin(2 * np.pi * (tt - t) / dur)[:, None]
            parts_t.append(tt)
            parts_g.append(g)
            parts_a.append(a)
            t += n / rate_hz
    return ImuData(np.concatenate(parts_t), np.concatenate(parts_g), np.concatenate(parts_a),
                   kind="rate")
