import numpy as np
import pytest

from gino.errors import InputError, RunFileError
from gino.types import ImuData, StaticWindow
from gino.preprocess.bias import fit_bias, fit_polynomial, parse_bias, remove_bias
from gino.units import DEG_H


def _temperature_record(rng, n=60000, rate_hz=50.0, noise=2e-4):
    t = np.arange(n) / rate_hz
    temp = 20.0 + 20.0 * (1.0 - np.exp(-t / 400.0))       # warm-up 20 -> ~38 degC
    dT = temp - 30.0
    coeffs = np.array([[3e-3, 4e-5, -2e-6], [-1e-3, -6e-5, 3e-6], [5e-4, 2e-5, 0.0]])
    bias = np.stack([c[0] + c[1] * dT + c[2] * dT ** 2 for c in coeffs], axis=1)
    gyro = bias + rng.normal(0.0, noise, (n, 3))
    accel = np.array([0.0, 0.0, -9.8]) + rng.normal(0.0, 1e-2, (n, 3))
    imu = ImuData(t, gyro, accel, kind="rate", temperature_c=temp)
    windows = [StaticWindow(s, s + 60.0) for s in np.arange(0.0, t[-1] - 60.0, 150.0)]
    return imu, windows, coeffs


def test_temperature_dependent_bias_is_recovered_within_its_sigma():
    imu, windows, coeffs = _temperature_record(np.random.default_rng(7))
    model = fit_bias(imu, windows, variable="temperature", sensors=("gyro",))
    assert model.accel is None
    temps = np.array([21.0, 25.0, 30.0, 35.0, 38.0])
    z = []
    for k, poly in enumerate(model.gyro):
        true = np.polynomial.polynomial.polyval(temps - 30.0, coeffs[k])
        z.append((poly(temps) - true) / poly.sigma(temps))
    z = np.array(z)
    assert np.all(np.abs(z) < 3.0)
    assert 0.2 < np.sqrt(np.mean(z ** 2)) < 2.0
    # the axis with a quadratic term needs degree 2, the linear one degree 1
    assert model.gyro[0].degree == 2 and model.gyro[2].degree == 1


def test_removing_the_fitted_bias_leaves_zero_mean_in_every_window():
    imu, windows, _ = _temperature_record(np.random.default_rng(8))
    out = remove_bias(imu, fit_bias(imu, windows, variable="temperature"))
    for w in windows[::5]:
        seg = out.between(w.start_s, w.end_s)
        np.testing.assert_allclose(seg.gyro.mean(axis=0), 0.0, atol=3e-5)
    np.testing.assert_array_equal(out.accel, imu.accel)


def test_increment_data_keep_their_kind():
    imu, windows, _ = _temperature_record(np.random.default_rng(9), n=20000)
    inc = imu.as_kind("increment")
    out = remove_bias(inc, fit_bias(inc, windows[:2], variable="time"))
    assert out.kind == "increment"


def test_aic_and_f_test_agree_on_a_clear_cubic():
    rng = np.random.default_rng(10)
    x = np.linspace(0, 10, 2000)
    y = 1.0 + 0.5 * x - 0.2 * x ** 2 + 0.03 * x ** 3 + rng.normal(0, 0.05, x.size)
    assert fit_polynomial(x, y, 5, "f-test").degree == 3
    assert fit_polynomial(x, y, 5, "aic").degree == 3
    assert fit_polynomial(x, y, 5, degree=1).degree == 1


def test_temperature_fit_without_temperature_is_refused():
    imu, windows, _ = _temperature_record(np.random.default_rng(11), n=3000)
    no_temp = ImuData(imu.time_s, imu.gyro, imu.accel, kind="rate", source="imu.txt")
    with pytest.raises(InputError, match="imu.txt has no temperature"):
        fit_bias(no_temp, [StaticWindow(0.0, 30.0)], variable="temperature")


def test_stored_table_round_trips():
    imu, windows, _ = _temperature_record(np.random.default_rng(12), n=20000)
    model = fit_bias(imu, windows, variable="temperature")
    cfg = parse_bias(model.to_table())
    again = cfg.stored
    for a, b in zip(model.gyro, again.gyro):
        np.testing.assert_allclose(b(imu.temperature_c), a(imu.temperature_c), rtol=1e-12,
                                   atol=1e-9 * DEG_H)
    with pytest.raises(RunFileError, match=r"imu\.bias\.test"):
        parse_bias({"test": "chi2"})
    with pytest.raises(RunFileError, match=r"imu\.bias\.max_degree"):
        parse_bias({"max_degree": 12})
