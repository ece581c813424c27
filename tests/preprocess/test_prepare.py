import numpy as np
import pytest

from gino.errors import RunFileError
from gino.runfile import parse_run
from gino.types import ImuData
from gino.preprocess import prepare_imu
from gino.units import DEG_H, MGAL


def _run(imu_tables=None, windows=None):
    data = {"imu": {"file": "imu.txt", "format": "kfgins", **(imu_tables or {})},
            "gnss": [{"file": "ant1.pos", "format": "rtklib-pos"}]}
    if windows is not None:
        data["static"] = {"windows": windows}
    return parse_run(data)


def _imu(rng, n=6000, fs=100.0):
    t = np.arange(n) / fs
    gyro = np.array([100.0, -50.0, 20.0]) * DEG_H + 2e-5 * (t[:, None] / 60.0) \
        + rng.normal(0.0, 1e-4, (n, 3))
    accel = np.array([0.0, 0.0, -9.8]) * (1 + 300e-6) + np.array([50.0, -20.0, 10.0]) * MGAL \
        + rng.normal(0.0, 1e-3, (n, 3))
    return ImuData(t, gyro, accel, kind="rate")


def test_without_tables_the_imu_is_returned_unchanged():
    imu = _imu(np.random.default_rng(1))
    assert prepare_imu(imu, _run()) is imu


def test_calibration_then_bias_then_denoise_are_applied_in_order():
    imu = _imu(np.random.default_rng(2))
    run = _run({"calibration": {"gyro_bias_deg_h": [100.0, -50.0, 20.0],
                                "accel_bias_mgal": [50.0, -20.0, 10.0],
                                "accel_scale_ppm": [0.0, 0.0, 300.0]},
                "bias": {"variable": "time", "max_degree": 2},
                "denoise": {"method": "moving-average", "window_samples": 11}},
               windows=[[0.0, 59.0]])
    out = prepare_imu(imu, run)
    # the calibration removed the constant bias, the polynomial the linear drift
    np.testing.assert_allclose(out.gyro.mean(axis=0), 0.0, atol=3e-6)
    np.testing.assert_allclose(out.gyro[3000:3100].mean(axis=0), 0.0, atol=1e-5)
    np.testing.assert_allclose(out.accel.mean(axis=0), [0.0, 0.0, -9.8], atol=2e-4)
    # the moving average cut the white noise by about sqrt(11)
    assert out.gyro.std(axis=0).max() < 0.45e-4


def test_bias_fit_without_windows_detects_them():
    imu = _imu(np.random.default_rng(3))
    out = prepare_imu(imu, _run({"bias": {"variable": "time"}}))
    np.testing.assert_allclose(out.gyro.mean(axis=0), 0.0, atol=3e-6)


@pytest.mark.parametrize("tables, message", [
    ({"denoise": {"method": "wavelet", "level": 0}},
     r"imu\.denoise\.level: expected a whole number 1 to 10, got 0"),
    ({"bias": {"variable": "pressure"}}, r"imu\.bias\.variable"),
    ({"calibration": {"gyro_scale_ppm": [1, 2]}}, r"imu\.calibration\.gyro_scale_ppm"),
    ({"denoise": "fir"}, r"imu\.denoise: expected a table"),
])
def test_bad_tables_name_the_key(tables, message):
    with pytest.raises(RunFileError, match=message):
        prepare_imu(_imu(np.random.default_rng(4), n=200), _run(tables))
