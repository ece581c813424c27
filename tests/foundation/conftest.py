"""Shared simulated sessions of the foundation tests (simulated once per session)."""

import pytest

from gino.simulate import GnssOptions, simulate_mmv


@pytest.fixture(scope="session")
def ideal_mmv():
    """A noise-free 10-minute MMV run, increments at 100 Hz, ideal GNSS."""
    return simulate_mmv(600.0, imu_rate_hz=100.0, grade=None, seed=11, static_start_s=60.0,
                        static_end_s=30.0, gnss=GnssOptions.ideal())


@pytest.fixture(scope="session")
def tactical_mmv():
    """A 10-minute tactical MMV run with GNSS faults switched on."""
    return simulate_mmv(600.0, imu_rate_hz=100.0, grade="tactical", seed=5,
                        gnss=GnssOptions(height_jumps_per_h=12.0, outlier_prob=0.01, float_per_h=20.0))
