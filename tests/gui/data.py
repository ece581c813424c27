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
