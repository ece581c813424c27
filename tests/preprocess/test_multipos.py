import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from gino.errors import InputError
from gino.types import ImuData, StaticWindow
from gino.preprocess.multipos import accel_matrix, multi_position

G = 9.80665


def _accel_poses(rng, n_poses=20, per_pose=200):
    theta = np.array([0.004, -0.006, 0.002, 1 / 1000.0, 1 / 1020.0, 1 / 980.0])
    bias = np.array([32768.0, 32700.0, 32900.0])
    m_inv = np.linalg.inv(accel_matrix(theta))
    dirs = Rotation.random(n_poses, random_state=rng.integers(1 << 31)).apply([0.0, 0.0, -G])
    t, a, windows = [], [], []
    for i, f in enumerate(dirs):
        tt = i * 10.0 + np.arange(per_pose) / 100.0
        raw = m_inv @ f + bias
        t.append(tt)
        a.append(raw + rng.normal(0.0, 2.0, (per_pose, 3)))
        windows.append(StaticWindow(tt[0], tt[-1]))
    a = np.concatenate(a)
    imu = ImuData(np.concatenate(t), np.zeros_like(a), a, kind="rate")
    return imu, windows, theta, bias


def test_accelerometer_parameters_are_recovered_on_synthetic_poses():
    imu, windows, theta, bias = _accel_poses(np.random.default_rng(1))
    res = multi_position(imu, windows, gravity_mps2=G, nominal_offset=32768.0, nominal_scale=None,
                         calibrate_gyro=False)
    np.testing.assert_allclose(res.accel_theta[:3], theta[:3], atol=2e-4)
    np.testing.assert_allclose(res.accel_theta[3:6], theta[3:6], rtol=2e-4)
    np.testing.assert_allclose(res.accel_theta[6:9], bias, atol=0.3)
    assert res.rms_after < 1e-4 < res.rms_before


def test_too_few_poses_are_refused():
    imu, windows, *_ = _accel_poses(np.random.default_rng(2), n_poses=6)
    with pytest.raises(InputError, match="at least 9 static poses"):
        multi_position(imu, windows, calibrate_gyro=False)


def test_xsens_record_is_calibrated_below_half_a_percent_of_g(xsens_imu):
    # the IMU-TK demo's gravity for this record
    res = multi_position(xsens_imu, gravity_mps2=9.81744, nominal_offset=32768.0,
                         nominal_scale=None)
    assert 36 <= len(res.windows) <= 40
    assert res.rms_after < 0.005
    assert res.rms_before > 10 * res.rms_after          # about 10 % of g with one common scale
    assert res.gyro_rms_after < res.gyro_rms_before
    # a calibrated pose reads g in magnitude
    cal = res.calibration.apply(xsens_imu)
    w = res.windows[5]
    f = cal.between(w.start_s, w.end_s).accel.mean(axis=0)
    assert abs(np.linalg.norm(f) - 9.81744) < 0.005 * 9.81744
    # the calibrated gyros read rad/s: the static poses show (almost) no rotation
    assert np.abs(cal.between(w.start_s, w.end_s).gyro.mean(axis=0)).max() < 0.01


def test_the_misalignment_sigmas_cover_the_truth_on_synthetic_poses():
    # five noise draws of the same poses: every estimate within 4 sigma of the truth, and
    # the sigma of the size the scatter of the estimates says
    est, sd = [], []
    for seed in range(5):
        imu, windows, theta, _ = _accel_poses(np.random.default_rng(10 + seed))
        res = multi_position(imu, windows, gravity_mps2=G, nominal_offset=32768.0,
                             nominal_scale=None, calibrate_gyro=False)
        est.append(res.accel_theta[:3])
        sd.append(res.accel_theta_sd[:3])
        assert np.all(np.isnan(res.gyro_theta_sd))
    est, sd = np.array(est), np.array(sd)
    assert np.all(np.abs(est - theta[:3]) < 4 * sd)
    assert np.all(sd < 2e-4)                               # 40 arcsec
    spread = np.sqrt(np.mean((est - theta[:3]) ** 2, axis=0))
    assert np.all(spread < 3 * sd.mean(axis=0)) and np.all(spread > sd.mean(axis=0) / 3)


def test_the_xsens_fit_reports_a_sigma_for_every_misalignment(xsens_imu):
    res = multi_position(xsens_imu, gravity_mps2=9.81744, nominal_offset=32768.0,
                         nominal_scale=None)
    assert np.all(np.isfinite(res.accel_theta_sd)) and np.all(res.accel_theta_sd > 0)
    assert np.all(np.isfinite(res.gyro_theta_sd)) and np.all(res.gyro_theta_sd > 0)
    lines = res.describe()
    assert "± 1 sigma" in lines[1] and lines[1].count("±") == 4
    assert lines[-1].count("±") == 7
