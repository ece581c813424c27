"""Small synthetic records for GUI tests (seeded): static - moving - static."""

from __future__ import annotations

import numpy as np

from gino.types import ImuData

G = 9.80665


def static_moving_static(seed: int = 1, rate_hz: float = 100.0, duration_s: float = 120.0,
                         static_s: float = 25.0) -> ImuData:
    """Rates: stationary for ``static_s`` at both ends, swinging in between."""
    rng = np.random.default_rng(seed)
    t = 1000.0 + np.arange(int(duration_s * rate_hz)) / rate_hz
    moving = (t - t[0] > static_s) & (t[-1] - t > static_s)
    gyro = rng.normal(0.0, 1e-4, (t.size, 3)) + np.array([2e-5, -1e-5, 3e-5])
    accel = rng.normal(0.0, 2e-3, (t.size, 3)) + np.array([0.0, 0.0, -G])
    swing = np.sin(2 * np.pi * 0.5 * t)[:, None] * np.array([0.3, 0.2, 0.5])
    gyro[moving] += swing[moving]
    accel[moving] += 2.0 * swing[moving]
    temp = 20.0 + 5.0 * (t - t[0]) / duration_s
    return ImuData(t, gyro, accel, kind="rate", temperature_c=temp, source="synthetic")


def six_face_session(seed: int = 2, rate_hz: float = 50.0, hold_s: float = 20.0,
                     turn_s: float = 6.0, lat_deg: float = 45.0,
                     accel_bias=(0.02, -0.01, 0.03), accel_scale=(1e-3, -2e-3, 5e-4)) -> ImuData:
    """Rates of an IMU held still on each face (x+, x-, y+, y-, z+, z-) with turns between.

    The accelerometer measures ``b + (1 + s) f`` with f = +g on the axis pointing up.
    """
    from gino.preprocess.calibration import local_gravity
    rng = np.random.default_rng(seed)
    g = local_gravity(np.radians(lat_deg))
    faces = [(0, 1), (0, -1), (1, 1), (1, -1), (2, 1), (2, -1)]
    chunks_t, chunks_g, chunks_a = [], [], []
    t0 = 0.0
    n_hold, n_turn = int(hold_s * rate_hz), int(turn_s * rate_hz)
    for i, (axis, sign) in enumerate(faces):
        f = np.zeros(3)
        f[axis] = sign * g
        t = t0 + np.arange(n_hold + n_turn) / rate_hz
        a = np.tile(f, (t.size, 1))
        w = np.zeros((t.size, 3))
        w[n_hold:, (axis + 1) % 3] = 0.8 * np.sin(np.pi * np.arange(n_turn) / n_turn)[:, None].ravel()
        a[n_hold:] += rng.normal(0, 0.5, (n_turn, 3))
        chunks_t.append(t)
        chunks_g.append(w)
        chunks_a.append(a)
        t0 = t[-1] + 1.0 / rate_hz
    t = np.concatenate(chunks_t)
    accel = np.concatenate(chunks_a) * (1 + np.array(accel_scale)) + np.array(accel_bias)
    accel += rng.normal(0, 1e-3, accel.shape)
    gyro = np.concatenate(chunks_g) + rng.normal(0, 1e-4, accel.shape)
    return ImuData(t, gyro, accel, kind="rate", source="six-face synthetic")


def multi_pose_session(seed: int = 7, rate_hz: float = 50.0, poses: int = 14,
                       hold_s: float = 5.0, turn_s: float = 2.0,
                       accel_bias=(0.05, -0.03, 0.02), accel_scale=(2e-3, -1e-3, 3e-3)):
    """Rates of an IMU put in ``poses`` random attitudes, turned at a constant body rate
    between them (gravity only; the Earth rate is left out)."""
    from scipy.spatial.transform import Rotation
    rng = np.random.default_rng(seed)
    f_n = np.array([0.0, 0.0, -G])
    n_hold, n_turn = int(hold_s * rate_hz), int(turn_s * rate_hz)
    att = Rotation.identity()
    gyro, accel = [], []
    for k in range(poses):
        f_b = att.inv().apply(f_n)
        gyro.append(np.zeros((n_hold, 3)))
        accel.append(np.tile(f_b, (n_hold, 1)))
        if k == poses - 1:
            break
        axis = rng.normal(size=3)
        w_b = axis / np.linalg.norm(axis) * np.radians(rng.uniform(40, 80)) / turn_s
        for i in range(n_turn):
            att = att * Rotation.from_rotvec(w_b / rate_hz)
            gyro.append(w_b[None, :])
            accel.append(att.inv().apply(f_n)[None, :])
    gyro = np.concatenate(gyro) + rng.normal(0, 1e-4, (sum(len(g) for g in gyro), 3))
    accel = np.concatenate(accel)
    accel = accel * (1 + np.array(accel_scale)) + np.array(accel_bias)
    accel += rng.normal(0, 1e-3, accel.shape)
    t = np.arange(len(accel)) / rate_hz
    return ImuData(t, gyro, accel, kind="rate", source="multi-pose synthetic")
