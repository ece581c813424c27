import numpy as np
import pytest
from scipy import signal

from gino.errors import InputError, RunFileError
from gino.preprocess.denoise import (denoise_array, denoise_imu, design_lowpass, moving_average_taps,
                                     parse_denoise, wavelet_bands, wavelet_denoise, zero_phase_fir)

from .helpers import static_imu

FS = 100.0


def _lag_samples(a, b):
    c = signal.correlate(a - a.mean(), b - b.mean(), mode="full")
    return int(np.argmax(c)) - (b.size - 1)


def test_zero_phase_fir_has_no_lag_on_a_chirp_while_one_pass_does():
    t = np.arange(6000) / FS
    x = signal.chirp(t, f0=0.1, t1=t[-1], f1=3.0)
    taps = design_lowpass(10.0, FS)
    y = zero_phase_fir(x, taps)
    one_pass = signal.lfilter(taps, [1.0], x)
    assert _lag_samples(y, x) == 0
    assert _lag_samples(one_pass, x) == (taps.size - 1) // 2
    np.testing.assert_allclose(y[500:-500], x[500:-500], atol=2e-3)


@pytest.mark.parametrize("attenuation_db", [40.0, 60.0])
def test_stop_band_attenuation_is_as_designed(attenuation_db):
    cutoff, width = 10.0, 2.5
    taps = design_lowpass(cutoff, FS, width, attenuation_db)
    delta = 10 ** (-attenuation_db / 20)
    t = np.arange(20000) / FS
    for f in (cutoff + width / 2, 15.0, 25.0, 40.0):
        y = zero_phase_fir(np.sin(2 * np.pi * f * t), taps)
        # one pass attenuates by attenuation_db, forward + backward by twice that
        assert np.abs(y[3000:-3000]).max() <= 1.2 * delta ** 2
    for f in (1.0, cutoff - width / 2):
        x = np.sin(2 * np.pi * f * t)
        y = zero_phase_fir(x, taps)
        np.testing.assert_allclose(y[3000:-3000], x[3000:-3000], atol=3 * delta)


def test_moving_average_removes_its_own_frequency():
    t = np.arange(5000) / FS
    x = np.sin(2 * np.pi * 20.0 * t) + 0.5
    y = zero_phase_fir(x, moving_average_taps(5))
    np.testing.assert_allclose(y[100:-100], 0.5, atol=1e-9)


def test_fir_design_rejects_impossible_cutoffs():
    with pytest.raises(InputError, match="Nyquist"):
        design_lowpass(60.0, FS)
    with pytest.raises(InputError, match="transition"):
        design_lowpass(45.0, FS, transition_hz=20.0)


def test_wavelet_bands_halve_per_level():
    assert wavelet_bands(200.0, 3) == [(1, 50.0, 100.0), (2, 25.0, 50.0), (3, 12.5, 25.0)]


@pytest.mark.parametrize("wavelet", ["haar", "db4"])
@pytest.mark.parametrize("threshold", ["soft", "hard"])
@pytest.mark.parametrize("rule", ["universal", "sure", "zero"])
def test_wavelet_options_reduce_white_noise_on_a_slow_signal(wavelet, threshold, rule):
    rng = np.random.default_rng(5)
    t = np.arange(4096) / FS
    clean = np.column_stack([np.sin(2 * np.pi * 0.2 * t), np.cos(2 * np.pi * 0.1 * t)])
    noisy = clean + rng.normal(0.0, 0.2, clean.shape)
    y = wavelet_denoise(noisy, wavelet, level=4, threshold=threshold, rule=rule)
    assert y.shape == noisy.shape
    err_before = np.sqrt(np.mean((noisy - clean) ** 2))
    err_after = np.sqrt(np.mean((y - clean) ** 2))
    assert err_after < 0.6 * err_before


def test_wavelet_zero_rule_keeps_only_the_approximation_band():
    t = np.arange(8192) / FS
    low = np.sin(2 * np.pi * 0.5 * t)
    high = 0.5 * np.sin(2 * np.pi * 30.0 * t)         # inside the level-1 band 25-50 Hz
    y = wavelet_denoise(low + high, "db8", level=3, rule="zero")
    np.testing.assert_allclose(y[200:-200], low[200:-200], atol=0.02)


def test_run_file_keys_are_validated_with_their_names():
    with pytest.raises(RunFileError, match=r"imu\.denoise\.level: expected a whole number 1 to 10, got 0"):
        parse_denoise({"method": "wavelet", "level": 0})
    with pytest.raises(RunFileError, match=r"imu\.denoise\.method"):
        parse_denoise({"method": "kalman"})
    with pytest.raises(RunFileError, match=r"imu\.denoise\.cutoff_hz"):
        parse_denoise({"method": "fir"})
    with pytest.raises(RunFileError, match=r"imu\.denoise\.wavelet"):
        parse_denoise({"method": "wavelet", "wavelet": "coif3"})
    with pytest.raises(RunFileError, match=r"imu\.denoise\.levle: unknown key"):
        parse_denoise({"method": "wavelet", "levle": 3})
    with pytest.raises(RunFileError, match=r"imu\.denoise\.cutoff_hz: .*Nyquist"):
        parse_denoise({"method": "fir", "cutoff_hz": 80.0}, rate_hz=100.0)


def test_denoise_imu_filters_only_the_named_sensors():
    imu = static_imu(np.random.default_rng(6), n=1000)
    out = denoise_imu(imu, {"method": "moving-average", "window_samples": 9, "sensors": ["gyro"]})
    assert out.kind == imu.kind
    np.testing.assert_array_equal(out.accel, imu.accel)
    assert out.gyro.std(axis=0).max() < 0.5 * imu.gyro.std(axis=0).min()
    assert denoise_imu(imu, {}) is imu


def _static_angle_walk(gyro, t, lag_s):
    from gino.preprocess.drift import random_walk_coefficient
    ang = np.cumsum(gyro, axis=0) * (t[1] - t[0])
    return np.mean([random_walk_coefficient(t, ang[:, k], lag_s) for k in range(3)])


def test_on_a_simulated_static_run_denoising_cuts_short_term_attitude_noise_only():
    from gino.simulate import simulate_static
    sim = simulate_static(120.0, imu_rate_hz=100.0, grade="mems", kind="rate", seed=7)
    gyro = sim.imu.gyro - sim.imu_errors["gyro_bias_rps"].mean(axis=0)
    t = sim.imu.time_s
    base_short = _static_angle_walk(gyro, t, 0.1)
    base_long = _static_angle_walk(gyro, t, 10.0)
    for table, cut in (({"method": "fir", "cutoff_hz": 2.0}, 0.7),
                       ({"method": "wavelet", "wavelet": "db4", "level": 6, "threshold": "hard",
                         "rule": "sure"}, 0.6)):
        y = denoise_array(gyro, FS, parse_denoise(table, FS))
        assert _static_angle_walk(y, t, 0.1) < cut * base_short
        # white noise below the cut-off is untouched: the long-term random walk stays
        np.testing.assert_allclose(_static_angle_walk(y, t, 10.0), base_long, rtol=0.05)


def test_a_speed_bump_is_bent_by_coarse_filters_and_kept_by_fine_ones():
    t = np.arange(0.0, 20.0, 1.0 / FS)
    bump = (t > 10) & (t < 10.4)
    pitch_rate = np.where(bump, 0.2 * np.sin(2 * np.pi * (t - 10) / 0.4), 0.0)
    x = np.column_stack([pitch_rate, np.zeros_like(t)])

    def worst(table):
        return np.abs(denoise_array(x, FS, parse_denoise(table, FS)) - x).max() / 0.2

    assert worst({"method": "fir", "cutoff_hz": 10.0}) < 0.25
    assert worst({"method": "fir", "cutoff_hz": 2.0}) > 0.5
    assert worst({"method": "wavelet", "wavelet": "haar", "level": 4, "rule": "zero"}) > 0.5


def test_despike_replaces_isolated_spikes_only():
    from gino.preprocess.denoise import despike
    rng = np.random.default_rng(8)
    x = rng.normal(0.0, 1.0, (5000, 2))
    x[[100, 2000, 4000], [0, 1, 0]] += [40.0, -35.0, 50.0]
    y, bad = despike(x)
    assert sorted(zip(*np.nonzero(bad))) == [(100, 0), (2000, 1), (4000, 0)]
    assert np.abs(y).max() < 6.0
    np.testing.assert_array_equal(y[~bad], x[~bad])
    out = denoise_imu(static_imu(np.random.default_rng(9), n=500), {"despike": True})
    assert out.gyro.shape == (500, 3)
    with pytest.raises(RunFileError, match=r"imu\.denoise\.despike"):
        parse_denoise({"despike": "yes"})


def test_spectrum_of_white_noise_and_a_tone():
    from gino.preprocess.denoise import spectrum
    rng = np.random.default_rng(7)
    t = np.arange(60000) / FS
    sd = 0.3
    x = np.column_stack((rng.standard_normal(t.size) * sd, np.sin(2 * np.pi * 12.5 * t)))
    f, psd = spectrum(x, FS)
    # 4 s segments: 0.25 Hz bins up to Nyquist; white noise is flat at 2 sd^2 / fs
    np.testing.assert_allclose(f[1] - f[0], 0.25)
    assert f[-1] == pytest.approx(FS / 2) and psd.shape == (f.size, 2)
    np.testing.assert_allclose(np.median(psd[1:-1, 0]), 2 * sd ** 2 / FS, rtol=0.05)
    assert f[np.argmax(psd[:, 1])] == pytest.approx(12.5)
    # a record shorter than a segment is one segment
    f_short, _ = spectrum(x[:100, 0], FS)
    assert f_short.size == 51
    with pytest.raises(InputError, match="rate_hz must be > 0"):
        spectrum(x, 0.0)
