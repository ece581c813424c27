"""static-coarse: the quaternion eigenvalue self-alignment of thesis §3 and its accuracy."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation

from gino.alignment import align, coarse_attitude
from gino.alignment.coarse import MAX_HEADING_SD_RAD, _gm_average_factor
from gino.earth import OMEGA_E
from gino.errors import AlignmentError
from gino.grades import load_grade
from gino.pipeline import RunInputs
from gino.rotation import quat_to_rpy, wrap_pi
from gino.types import ImuData, ImuErrorModel, StaticWindow
from gino.units import DEG, DEG_H, MGAL

from ._synthetic import fake_run, LLH_45N, sensor_errors, static_gnss, static_truth

RPY = np.array([1.0, -2.0, 30.0]) * DEG


def _monte_carlo(model, runs, duration_s=300.0, rate_hz=10.0, seed=7):
    """Static windows of ``runs`` IMUs drawn from ``model`` (turn-on and in-run bias lumped:
    the 300 s window is short against the correlation time)."""
    rng = np.random.default_rng(seed)
    f0, w0 = static_truth(RPY)
    n = int(duration_s * rate_hz)
    k_a = _gm_average_factor(duration_s, model.accel_bias_corr_time_s)
    k_g = _gm_average_factor(duration_s, model.gyro_bias_corr_time_s)
    bias_a = math.hypot(model.accel_bias_mps2, model.accel_bias_instability_mps2 * math.sqrt(k_a))
    bias_g = math.hypot(model.gyro_bias_rps, model.gyro_bias_instability_rps * math.sqrt(k_g))
    f = sensor_errors(rng, runs, n, rate_hz, f0, bias_a,
                      model.accel_scale, model.accel_misalignment_rad, model.accel_vrw_mps_sqrts)
    w = sensor_errors(rng, runs, n, rate_hz, w0, bias_g,
                      model.gyro_scale, model.gyro_misalignment_rad, model.gyro_arw_rad_sqrts)
    return coarse_attitude(f, w, LLH_45N, duration_s, model)


def test_monte_carlo_error_over_sigma_is_one_for_each_angle_navigation_grade():
    res = _monte_carlo(load_grade("navigation"), runs=300)
    err = wrap_pi(res.rpy_rad - RPY)
    ratio = np.sqrt(np.mean((err / res.sd_rpy_rad) ** 2, axis=0))
    assert np.all((ratio > 0.7) & (ratio < 1.3)), ratio
    assert np.all(res.heading_determined)
    # navigation grade, 5 min at 45 N: a few thousandths of a degree of tilt, < 0.1 deg heading
    sd = np.degrees(np.median(res.sd_rpy_rad, axis=0))
    assert np.all(sd[:2] < 0.01) and 0.03 < sd[2] < 0.15


def test_davenport_tilt_beats_the_orthonormalised_analytic_solution():
    res = _monte_carlo(load_grade("navigation"), runs=200, seed=3)
    e_dav = wrap_pi(res.rpy_rad - RPY)
    e_an = wrap_pi(quat_to_rpy(res.q_nb_analytic) - RPY)
    rms_dav = np.sqrt(np.mean(e_dav ** 2, axis=0))
    rms_an = np.sqrt(np.mean(e_an ** 2, axis=0))
    # the analytic inverse lets the noisy gyro vector tilt the frame; heading is the same
    assert np.all(rms_dav[:2] < 0.5 * rms_an[:2])
    assert_allclose(rms_dav[2], rms_an[2], rtol=0.1)


def test_heading_error_follows_gyro_bias_over_horizontal_earth_rate():
    # noise-free sensors with a known bias: the error is the textbook one
    model = load_grade("navigation")
    f0, w0 = static_truth(np.array([0.0, 0.0, 0.0]))
    b_g = np.array([0.0, 0.02, 0.0]) * DEG_H           # east gyro bias (IMU level, north)
    b_a = np.array([40.0, -70.0, 0.0]) * MGAL
    n = 600
    res = coarse_attitude(np.tile(f0 + b_a, (n, 1)), np.tile(w0 + b_g, (n, 1)), LLH_45N,
                          300.0, model)
    err = wrap_pi(res.rpy_rad - 0.0)
    g = np.linalg.norm(f0)
    assert_allclose(err[2], -b_g[1] / (OMEGA_E * math.cos(LLH_45N[0])), rtol=0.05)
    assert_allclose(err[0], -b_a[1] / g, rtol=0.01)
    assert_allclose(err[1], b_a[0] / g, rtol=0.01)


def test_mems_heading_is_refused_but_roll_and_pitch_are_kept():
    res = _monte_carlo(load_grade("mems"), runs=20)
    assert not np.any(res.heading_determined)
    assert np.all(np.isinf(res.sd_rpy_rad[:, 2]))
    assert np.all(res.heading_sd_estimate_rad > MAX_HEADING_SD_RAD)
    err = wrap_pi(res.rpy_rad[:, :2] - RPY[:2])
    assert np.all(np.abs(err) < 4 * res.sd_rpy_rad[:, :2])
    # IMU400CC-like accelerometer bias (8.5 mm/s^2): about half a degree of tilt
    assert np.all(res.sd_rpy_rad[:, :2] < 1.0 * DEG)


def _static_inputs(model, grade_seed=1, duration_s=120.0, rate_hz=100.0, lever=(0.5, 0.2, -1.5)):
    rng = np.random.default_rng(grade_seed)
    f0, w0 = static_truth(RPY)
    n = int(duration_s * rate_hz)
    t = 1000.0 + np.arange(n) / rate_hz
    f = sensor_errors(rng, 1, n, rate_hz, f0, model.accel_bias_mps2, 0, 0,
                      model.accel_vrw_mps_sqrts)[0]
    w = sensor_errors(rng, 1, n, rate_hz, w0, model.gyro_bias_rps, 0, 0,
                      model.gyro_arw_rad_sqrts)[0]
    imu = ImuData(time_s=t, gyro=w, accel=f, kind="rate")
    gnss = static_gnss(LLH_45N, RPY, np.array(lever), t[0], t[-1], rng=rng)
    return RunInputs(imu=imu, gnss=(gnss,), error_model=model)


def _run(**alignment):
    return fake_run({"method": "static-coarse", **alignment})


def test_align_static_coarse_gives_state_at_window_start_with_imu_position():
    model = load_grade("navigation")
    inputs = _static_inputs(model)
    rep = align(inputs, _run())
    s = rep.initial
    assert rep.method == "static-coarse" and rep.window[0] == inputs.imu.time_s[0]
    assert_allclose(wrap_pi(s.rpy_rad - RPY), 0.0, atol=4 * s.sd_rpy_rad.max())
    # the lever arm (1.6 m) is removed: the GNSS noise is 2 cm, averaged over 2 minutes
    from gino.earth import ned_error
    assert_allclose(ned_error(s.llh, LLH_45N), 0.0, atol=0.02)
    assert_allclose(s.vel_n, 0.0)
    d = rep.to_dict()
    assert d["details"]["n_samples"] == len(inputs.imu)
    assert "analytic_heading_deg" in d["details"]


def test_align_static_coarse_refuses_mems_heading_with_a_reason():
    inputs = _static_inputs(load_grade("mems"))
    with pytest.raises(AlignmentError, match=r"hides the horizontal Earth rate.*antennas.*"
                                             r"kinematic.*roll .* pitch"):
        align(inputs, _run())


def test_short_and_moving_windows_are_reported():
    model = load_grade("navigation")
    inputs = _static_inputs(model, duration_s=30.0)
    f = np.array(inputs.imu.accel)
    f[1500:] = Rotation.from_rotvec([0.0, 0.2 * DEG, 0.0]).apply(f[1500:])   # a nudge
    w = np.array(inputs.imu.gyro)
    w[1500:1510] += 0.01                                                     # while moving
    imu = ImuData(time_s=inputs.imu.time_s, gyro=w, accel=f, kind="rate")
    rep = align(RunInputs(imu=imu, gnss=inputs.gnss, error_model=model),
                _run(start_s=imu.time_s[0], end_s=imu.time_s[-1]))
    text = " | ".join(rep.warnings)
    assert "only 30.0 s" in text and "moved or vibrated" in text and "tilted" in text
    assert rep.initial.warnings == rep.warnings


def test_given_window_and_static_windows_are_used():
    model = load_grade("navigation")
    inputs = _static_inputs(model)
    rep = align(inputs, _run(start_s=1010.0, end_s=1070.0))
    assert_allclose(rep.window, (1010.0, 1070.0), atol=0.011)
    assert rep.details["window_source"] == "alignment.start_s/end_s"
    from dataclasses import replace
    inputs2 = replace(inputs, static_windows=(StaticWindow(1020.0, 1050.0, "given"),))
    rep2 = align(inputs2, _run())
    assert rep2.details["window_source"] == "[static] windows"
    assert_allclose(rep2.window, (1020.0, 1050.0), atol=0.011)


def test_zero_noise_model_uses_the_sample_scatter():
    inputs = _static_inputs(load_grade("navigation"))
    from dataclasses import replace
    ideal = replace(inputs, error_model=ImuErrorModel())
    rep = align(ideal, _run())
    assert np.all(np.isfinite(rep.initial.sd_rpy_rad)) and np.all(rep.initial.sd_rpy_rad > 0)
