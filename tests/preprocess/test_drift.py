import numpy as np
import pytest

from gino.earth import OMEGA_E, gravity_n
from gino.errors import InputError
from gino.rotation import rpy_to_dcm, rpy_to_quat
from gino.types import ImuData, InitialState
from gino.preprocess.drift import drift_analysis
from gino.units import DEG, DEG_H

LAT, LON, H = 44.8 * DEG, 10.3 * DEG, 60.0


def _static(rng, bias_deg_h, arw_deg_sqrth, duration_s=600.0, fs=100.0, rpy_deg=(2.0, -1.0, 30.0)):
    rpy = np.radians(rpy_deg)
    c_nb = rpy_to_dcm(rpy)
    w_n = np.array([OMEGA_E * np.cos(LAT), 0.0, -OMEGA_E * np.sin(LAT)])
    n = int(duration_s * fs)
    t = np.arange(n) / fs
    gyro = c_nb.T @ w_n + np.asarray(bias_deg_h) * DEG_H
    gyro = gyro + rng.normal(0.0, arw_deg_sqrth * DEG / 60.0 * np.sqrt(fs), (n, 3))
    accel = np.tile(c_nb.T @ -gravity_n(LAT, H), (n, 1))
    imu = ImuData(t, gyro, accel, kind="rate")
    init = InitialState(0.0, np.array([LAT, LON, H]), np.zeros(3), rpy_to_quat(rpy), np.ones(3),
                        np.ones(3), np.ones(3))
    return imu, init


def test_drift_rate_and_random_walk_are_measured():
    bias = np.array([10.0, -5.0, 20.0])
    imu, init = _static(np.random.default_rng(1), bias, 0.5)
    res = drift_analysis(imu, init)
    # near level, roll/pitch/heading drift at the body x/y/z biases
    expected = bias / 60.0
    z = (res.rate_deg_min - expected) / res.rate_sd_deg_min
    assert np.all(np.abs(z) < 3.0), z
    np.testing.assert_allclose(res.random_walk_deg_sqrth, 0.5, rtol=0.1)
    assert set(res.to_dict()) == {"roll", "pitch", "heading", "duration_s"}


def test_bias_free_gyros_do_not_drift_and_the_earth_rate_is_removed():
    imu, init = _static(np.random.default_rng(2), [0.0, 0.0, 0.0], 0.0, duration_s=120.0)
    res = drift_analysis(imu, init)
    np.testing.assert_allclose(res.angle_error_deg, 0.0, atol=1e-6)


def test_full_mechanization_mode_agrees_over_a_short_record():
    imu, init = _static(np.random.default_rng(3), [30.0, 0.0, -30.0], 0.2, duration_s=60.0)
    a = drift_analysis(imu, init, mode="attitude")
    f = drift_analysis(imu, init, mode="full")
    np.testing.assert_allclose(f.rate_deg_min, a.rate_deg_min, atol=0.01)
    with pytest.raises(InputError, match="drift mode"):
        drift_analysis(imu, init, mode="kalman")
