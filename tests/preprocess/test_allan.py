import numpy as np
import pytest
from scipy.signal import lfilter

from gino.errors import InputError
from gino.grades import load_grade
from gino.types import ImuData
from gino.preprocess.allan import allan_deviation, allan_imu, fit_noise, gauss_markov_avar

FS = 5.0


def _noise(rng, n, white, gm_sigma=0.0, gm_time=1.0, rrw=0.0, fs=FS):
    dt = 1.0 / fs
    x = rng.standard_normal(n) * white / np.sqrt(dt)
    if gm_sigma > 0:
        phi = np.exp(-dt / gm_time)
        e = rng.standard_normal(n) * gm_sigma * np.sqrt(1 - phi ** 2)
        x += lfilter([1.0], [1.0, -phi], e, zi=[phi * rng.standard_normal() * gm_sigma])[0]
    if rrw > 0:
        x += np.cumsum(rng.standard_normal(n) * rrw * np.sqrt(dt))
    return x


def test_white_noise_follows_one_over_root_tau_and_intervals_cover_68_percent():
    rng = np.random.default_rng(1)
    x = np.column_stack([_noise(rng, 20000, 0.01) for _ in range(20)])
    ad = allan_deviation(x, 1.0 / FS)
    expected = (0.01 / np.sqrt(ad.tau_s))[:, None]
    coverage = ((ad.lo <= expected) & (expected <= ad.hi)).mean()
    assert 0.58 < coverage < 0.78
    np.testing.assert_allclose(ad.adev[:10].mean(axis=1), expected[:10, 0], rtol=0.03)
    assert np.all(ad.lo <= ad.adev) and np.all(ad.adev <= ad.hi)


def test_gauss_markov_allan_variance_limits():
    tau = np.array([1e-3, 1e4])
    v = gauss_markov_avar(tau, 2.0, 10.0)
    # short tau: a rate random walk K^2 tau / 3 with K^2 = 2 sigma^2 / T
    np.testing.assert_allclose(v[0], 2 * 4.0 / 10.0 * 1e-3 / 3, rtol=1e-2)
    # long tau: white noise N^2 / tau with N^2 = 2 sigma^2 T
    np.testing.assert_allclose(v[1], 2 * 4.0 * 10.0 / 1e4, rtol=2e-3)


def test_grade_like_noise_terms_are_fitted_within_10_percent():
    rng = np.random.default_rng(2)
    mems = load_grade("mems")
    # a day at 2 Hz: ~300 correlation times, so the Gauss-Markov std itself is known to ~4 %
    fs = 2.0
    n = int(24 * 3600 * fs)
    gyro = np.column_stack([_noise(rng, n, mems.gyro_arw_rad_sqrts, mems.gyro_bias_instability_rps,
                                   mems.gyro_bias_corr_time_s, fs=fs) for _ in range(3)])
    accel = np.column_stack([_noise(rng, n, mems.accel_vrw_mps_sqrts,
                                    mems.accel_bias_instability_mps2, mems.accel_bias_corr_time_s,
                                    fs=fs) for _ in range(3)]) + np.array([0.0, 0.0, -9.8])
    imu = ImuData(np.arange(n) / fs, gyro, accel, kind="rate")
    res = allan_imu(imu, terms=("white", "gauss-markov"))
    for fit in res.gyro_fit:
        np.testing.assert_allclose(fit.white, mems.gyro_arw_rad_sqrts, rtol=0.1)
        np.testing.assert_allclose(fit.gm_sigma, mems.gyro_bias_instability_rps, rtol=0.1)
        np.testing.assert_allclose(fit.gm_corr_time_s, mems.gyro_bias_corr_time_s, rtol=0.3)
    for fit in res.accel_fit:
        np.testing.assert_allclose(fit.white, mems.accel_vrw_mps_sqrts, rtol=0.1)
        np.testing.assert_allclose(fit.gm_sigma, mems.accel_bias_instability_mps2, rtol=0.1)
    table = res.errors_table()
    np.testing.assert_allclose(table["gyro_arw_deg_sqrth"], 0.0 + mems.gyro_arw_rad_sqrts
                               / (np.pi / 180 / 60), rtol=0.1)
    assert set(table) == {"gyro_arw_deg_sqrth", "gyro_bias_instability_deg_h",
                          "gyro_bias_corr_time_s", "accel_vrw_mps_sqrth",
                          "accel_bias_instability_mgal", "accel_bias_corr_time_s"}


def test_rate_random_walk_is_fitted():
    rng = np.random.default_rng(3)
    x = _noise(rng, int(8 * 3600 * FS), 0.01, rrw=1e-4)
    fit = fit_noise(allan_deviation(x, 1.0 / FS), terms=("white", "rate-random-walk"))
    np.testing.assert_allclose(fit.white, 0.01, rtol=0.02)
    np.testing.assert_allclose(fit.rate_random_walk, 1e-4, rtol=0.1)


def test_bad_input_is_refused():
    with pytest.raises(InputError, match="at least 16"):
        allan_deviation(np.zeros(5), 0.1)
    ad = allan_deviation(np.random.default_rng(4).normal(size=1000), 0.1)
    with pytest.raises(InputError, match="terms"):
        fit_noise(ad, terms=("flicker",))


def test_simulated_static_mems_run_gives_the_profile_within_10_percent():
    from gino.simulate import simulate_static
    # a day at 2 Hz (the profile's 300 s correlation time ~290 times over); spikes included
    sim = simulate_static(86400.0, imu_rate_hz=2.0, grade="mems", kind="rate", seed=1,
                          temperature_c=(25.0, 25.0, 900.0))
    m = sim.error_model
    res = allan_imu(sim.imu, terms=("white", "gauss-markov"))

    def rms(values):
        return float(np.sqrt(np.mean(np.square(values))))

    for fits, white, gm, tau in ((res.gyro_fit, m.gyro_arw_rad_sqrts, m.gyro_bias_instability_rps,
                                  m.gyro_bias_corr_time_s),
                                 (res.accel_fit, m.accel_vrw_mps_sqrts,
                                  m.accel_bias_instability_mps2, m.accel_bias_corr_time_s)):
        np.testing.assert_allclose([f.white for f in fits], white, rtol=0.1)
        np.testing.assert_allclose(rms([f.gm_sigma for f in fits]), gm, rtol=0.1)
        np.testing.assert_allclose(rms([f.gm_corr_time_s for f in fits]), tau, rtol=0.3)


def test_spikes_would_inflate_the_white_noise_without_despiking():
    rng = np.random.default_rng(6)
    n = 40000
    x = _noise(rng, n, 0.01)
    idx = rng.choice(n, 100, replace=False)
    x[idx] += 60 * 0.01 * np.sqrt(FS) * rng.choice([-1.0, 1.0], idx.size)
    imu = ImuData(np.arange(n) / FS, np.column_stack([x, x, x]), np.column_stack([x, x, x]),
                  kind="rate")
    clean = allan_imu(imu, terms=("white",))
    raw = allan_imu(imu, terms=("white",), remove_spikes=False)
    np.testing.assert_allclose(clean.gyro_fit[0].white, 0.01, rtol=0.05)
    assert raw.gyro_fit[0].white > 1.5 * 0.01


def test_fitted_model_adev_is_the_sum_of_its_terms():
    rng = np.random.default_rng(11)
    ad = allan_deviation(_noise(rng, 40000, 0.02, gm_sigma=0.004, gm_time=20.0), 1.0 / FS)
    fit = fit_noise(ad)
    tau = np.array([0.2, 2.0, 20.0, 200.0])
    expected = np.sqrt(fit.white ** 2 / tau + gauss_markov_avar(tau, fit.gm_sigma,
                                                                fit.gm_corr_time_s)
                       + fit.rate_random_walk ** 2 * tau / 3)
    np.testing.assert_allclose(fit.adev(tau), expected, rtol=1e-12)
    # the model follows the measured curve
    np.testing.assert_allclose(fit.adev(ad.tau_s[:20]), ad.adev[:20, 0], rtol=0.15)
    # without the Gauss-Markov term (sigma 0, T infinite) only N and K remain
    white_only = fit_noise(ad, terms=("white", "rate-random-walk"))
    np.testing.assert_allclose(white_only.adev(tau),
                               np.sqrt(white_only.white ** 2 / tau
                                       + white_only.rate_random_walk ** 2 * tau / 3),
                               rtol=1e-12)
