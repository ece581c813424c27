"""The simulator: kinematics, sensor statistics, GNSS, scenario, bad inputs."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation

from gino.earth import C_en, OMEGA_E, gravity_n, llh_to_ecef, ned_error
from gino.errors import GinoError
from gino.preprocess.allan import allan_deviation
from gino.simulate import (DEFAULT_LEVER_ARMS_M, GnssOptions, simulate_mmv, simulate_six_face,
                           simulate_static)
from gino.simulate.motion import build_mmv_scenario
from gino.simulate.sensors import apply_errors
from gino.types import Q_FIX, Q_FLOAT, ImuErrorModel
from gino.units import DEG, DEG_SQRTH, KMH, MPS_SQRTH


def test_static_ideal_imu_senses_gravity_and_earth_rate():
    rpy = np.array([3.0, -2.0, 120.0]) * DEG
    sim = simulate_static(60.0, imu_rate_hz=100.0, grade=None, lat_deg=45.0, h_m=300.0,
                          rpy_deg=rpy / DEG, antennas=0)
    rot = Rotation.from_euler("ZYX", rpy[::-1])
    lat = 45.0 * DEG
    dth, dv = sim.imu.increments()
    w_ie_b = rot.apply([OMEGA_E * math.cos(lat), 0.0, -OMEGA_E * math.sin(lat)], inverse=True)
    f_b = rot.apply(-gravity_n(lat, 300.0), inverse=True)
    assert_allclose(dth, np.tile(w_ie_b * 0.01, (len(dth), 1)), rtol=1e-13, atol=1e-20)
    assert_allclose(dv, np.tile(f_b * 0.01, (len(dv), 1)), rtol=1e-13, atol=1e-18)
    assert_allclose(sim.truth.llh, np.tile([lat, 9.0 * DEG, 300.0], (len(dth), 1)), atol=1e-12)


def test_mmv_scenario_is_a_realistic_drive(ideal_mmv):
    sc = ideal_mmv.info["scenario"]
    speed = np.linalg.norm(ideal_mmv.truth.vel_n, axis=1)
    assert speed.max() <= 55.0 * KMH + 0.1
    assert np.median(speed[speed > 1.0]) > 30.0 * KMH
    assert sc["turns"] + sc["u_turns"] + sc["stops"] + sc["speed_bumps"] >= 3
    windows = ideal_mmv.static_windows
    assert windows[0].label == "start" and windows[0].duration_s == pytest.approx(60.0)
    assert windows[-1].label == "end" and windows[-1].duration_s >= 30.0
    t = ideal_mmv.truth.time_s
    for w in windows:
        inside = (t >= w.start_s) & (t <= w.end_s)
        assert np.abs(ideal_mmv.truth.vel_n[inside]).max() == 0.0
    # outside the windows the vehicle moves (a sin^4 ramp ends as (1 - u)^5: within a few
    # ms of a stop the speed rounds to zero)
    still = np.zeros(t.size, bool)
    for w in windows:
        still |= (t >= w.start_s - 0.02) & (t <= w.end_s + 0.02)
    assert speed[~still].min() > 0.0


def test_speed_bumps_turns_and_u_turns_appear_in_long_runs():
    sim = simulate_mmv(2400.0, imu_rate_hz=50.0, grade=None, seed=3, antennas=0)
    sc = sim.info["scenario"]
    assert sc["turns"] > 0 and sc["u_turns"] > 0 and sc["speed_bumps"] > 0 and sc["stops"] > 0
    heading = np.unwrap(sim.truth.rpy_rad[:, 2])
    assert np.ptp(heading) > math.pi


def test_seed_makes_runs_reproducible_and_streams_independent():
    a = simulate_mmv(300.0, imu_rate_hz=50.0, seed=4, static_start_s=30, static_end_s=30)
    b = simulate_mmv(300.0, imu_rate_hz=50.0, seed=4, static_start_s=30, static_end_s=30)
    c = simulate_mmv(300.0, imu_rate_hz=50.0, seed=4, static_start_s=30, static_end_s=30,
                     gnss=GnssOptions(sd_fix_ned_m=(0.02, 0.02, 0.04)))
    d = simulate_mmv(300.0, imu_rate_hz=50.0, seed=5, static_start_s=30, static_end_s=30)
    assert np.array_equal(a.imu.gyro, b.imu.gyro) and np.array_equal(a.gnss[0].llh, b.gnss[0].llh)
    assert np.array_equal(a.imu.accel, c.imu.accel)
    assert not np.array_equal(a.imu.gyro, d.imu.gyro)


def _model(**kw):
    return ImuErrorModel(name="test", **kw)


def test_measured_increments_follow_matrix_bias_and_noise_model(tactical_mmv):
    sim = tactical_mmv
    e = sim.imu_errors
    dt = 1.0 / 100.0
    for sensor, bias in (("gyro", "gyro_bias_rps"), ("accel", "accel_bias_mps2")):
        ideal = getattr(sim.imu_ideal, sensor)
        meas = getattr(sim.imu, sensor)
        resid = meas - ideal @ e[f"{sensor}_matrix"].T - e[bias] * dt
        spikes = e["spikes"]["index"][e["spikes"]["sensor"] == sensor]
        resid = np.delete(resid, spikes, axis=0)
        density = (sim.error_model.gyro_arw_rad_sqrts if sensor == "gyro"
                   else sim.error_model.accel_vrw_mps_sqrts)
        q = (sim.error_model.gyro_quantization_rad if sensor == "gyro"
             else sim.error_model.accel_quantization_mps)
        expected = math.sqrt(density ** 2 * dt + 2 * q ** 2 / 12)
        assert_allclose(resid.std(axis=0), expected, rtol=0.03)
    m = e["gyro_matrix"]
    assert_allclose(np.diag(m) - 1.0, e["gyro_scale"])
    assert_allclose(m - np.diag(np.diag(m)), e["gyro_misalignment"])


def test_turn_on_errors_have_the_grade_sigma():
    model = _model(gyro_bias_rps=1e-5, accel_bias_mps2=1e-3, gyro_scale=1e-4, accel_scale=3e-4,
                   gyro_misalignment_rad=2e-4)
    rng = np.random.default_rng(0)
    draws = {"gyro_bias_turn_on_rps": [], "accel_bias_turn_on_mps2": [], "gyro_scale": [],
             "accel_scale": [], "gyro_misalignment": []}
    z = np.zeros((4, 3))
    for _ in range(400):
        _, _, e, _ = apply_errors(rng, z, z, 0.01, model, np.full(4, 20.0))
        for k in draws:
            v = e[k]
            draws[k].append(v[~np.eye(3, dtype=bool)] if v.shape == (3, 3) else v)
    for k, sd in (("gyro_bias_turn_on_rps", 1e-5), ("accel_bias_turn_on_mps2", 1e-3),
                  ("gyro_scale", 1e-4), ("accel_scale", 3e-4), ("gyro_misalignment", 2e-4)):
        assert_allclose(np.std(draws[k]), sd, rtol=0.1, err_msg=k)


def test_bias_instability_is_gauss_markov_with_the_grade_sigma_and_time():
    model = _model(gyro_bias_instability_rps=1e-5, gyro_bias_corr_time_s=20.0)
    n, dt = 200_000, 0.01
    z = np.zeros((n, 3))
    _, _, e, _ = apply_errors(np.random.default_rng(1), z, z, dt, model, np.full(n, 20.0))
    b = e["gyro_bias_rps"]
    assert_allclose(b.std(axis=0), 1e-5, rtol=0.25)
    lag = int(20.0 / dt)
    corr = np.mean([np.corrcoef(b[:-lag, i], b[lag:, i])[0, 1] for i in range(3)])
    assert_allclose(corr, math.exp(-1.0), atol=0.15)


def test_temperature_bias_follows_the_profile():
    model = _model(gyro_temp_coeff_rps_per_c=1e-6, accel_temp_coeff_mps2_per_c=1e-4)
    sim = simulate_static(1800.0, imu_rate_hz=20.0, grade=model, antennas=0,
                          temperature_c=(10.0, 40.0, 600.0), seed=3)
    e = sim.imu_errors
    dT = sim.imu.temperature_c - sim.imu.temperature_c[0]
    assert 28.0 < dT[-1] < 31.0
    assert_allclose(e["gyro_bias_rps"], np.outer(dT, e["gyro_temp_coeff_rps_per_c"]), atol=1e-18)
    assert_allclose(e["accel_bias_mps2"], np.outer(dT, e["accel_temp_coeff_mps2_per_c"]),
                    atol=1e-16)


def test_arw_and_vrw_allan_deviation_has_slope_minus_half_and_the_grade_level():
    model = _model(gyro_arw_rad_sqrts=0.125 * DEG_SQRTH, accel_vrw_mps_sqrts=0.02 * MPS_SQRTH)
    sim = simulate_static(1200.0, imu_rate_hz=100.0, grade=model, antennas=0, seed=8)
    w, f = sim.imu.rates()
    w0, f0 = sim.imu_ideal.rates()
    for x, density in ((w - w0, model.gyro_arw_rad_sqrts), (f - f0, model.accel_vrw_mps_sqrts)):
        ad = allan_deviation(x, 0.01)
        sel = (ad.tau_s >= 0.1) & (ad.tau_s <= 10.0)
        tau, adev = ad.tau_s[sel], ad.adev[sel]
        for i in range(3):
            slope = np.polyfit(np.log(tau), np.log(adev[:, i]), 1)[0]
            assert_allclose(slope, -0.5, atol=0.05)
        at_1s = ad.adev[np.argmin(np.abs(ad.tau_s - 1.0))]
        assert_allclose(at_1s, density, rtol=0.10)


def test_quantisation_carries_the_remainder_and_pulses_count_quanta():
    model = _model(gyro_quantization_rad=1e-5, accel_quantization_mps=1e-3)
    sim = simulate_static(100.0, imu_rate_hz=100.0, grade=model, antennas=0)
    p = sim.pulses
    assert_allclose(sim.imu.gyro, p["gyro_counts"] * 1e-5, rtol=0, atol=1e-18)
    assert_allclose(sim.imu.accel, p["accel_counts"] * 1e-3, rtol=0, atol=1e-15)
    drift = np.cumsum(sim.imu.accel - sim.imu_ideal.accel, axis=0)
    assert np.abs(drift).max() <= 0.5e-3 + 1e-12


def test_spikes_are_recorded_where_they_are():
    model = _model(gyro_arw_rad_sqrts=1e-5, accel_vrw_mps_sqrts=1e-4, outlier_rate_hz=0.5)
    sim = simulate_static(200.0, imu_rate_hz=100.0, grade=model, antennas=0, seed=2)
    sp = sim.imu_errors["spikes"]
    assert 50 < sp["index"].size < 160
    w, f = sim.imu.rates()
    w0, f0 = sim.imu_ideal.rates()
    for k, s, ax, v in zip(sp["index"], sp["sensor"], sp["axis"], sp["value"]):
        d = (w - w0) if s == "gyro" else (f - f0)
        assert abs(d[k, ax] - v) < 6 * (1e-5 if s == "gyro" else 1e-4) / math.sqrt(0.01)


def test_antennas_have_their_lever_arms_own_epochs_and_consistent_sigma(tactical_mmv):
    sim = tactical_mmv
    assert [g.name for g in sim.gnss] == ["ant1", "ant2", "ant3"]
    frac = [np.round(np.mod(g.time_s, 1.0), 6) for g in sim.gnss]
    assert [set(f.tolist()) for f in frac] == [{0.0}, {0.2}, {0.45}]
    for g, lever in zip(sim.gnss, DEFAULT_LEVER_ARMS_M[3]):
        assert_allclose(g.lever_arm_b, lever)
        truth = sim.gnss_truth[g.name]
        err = ned_error(g.llh, truth)
        good = np.ones(len(g), bool)
        good[sim.gnss_outliers[g.name]] = False
        fix = good & (g.quality == Q_FIX)
        z = err[fix] / g.sd_ned_m[fix]
        rms = np.sqrt(np.mean(z ** 2, axis=0))
        assert np.all((rms > 0.6) & (rms < 1.5)), rms
        assert (g.quality == Q_FLOAT).any()
        bad = sim.gnss_outliers[g.name]
        assert bad.size > 0
        big = np.linalg.norm(err[bad] / g.sd_ned_m[bad], axis=1)
        assert np.median(big) > 5.0
        assert np.abs(err[bad, 2]).max() < 2.0 + 5.0
    # antenna geometry: the baseline between antennas is the lever-arm difference
    t_idx = np.searchsorted(sim.truth.time_s, sim.gnss[0].time_s)
    x = llh_to_ecef(sim.gnss_truth["ant1"])
    i0 = llh_to_ecef(sim.truth.llh[t_idx])
    c = C_en(sim.truth.llh[t_idx, 0], sim.truth.llh[t_idx, 1])
    lever_n = np.einsum("nji,nj->ni", c, x - i0)
    expect = Rotation.from_quat(sim.truth.q_nb[t_idx]).apply(DEFAULT_LEVER_ARMS_M[3][0])
    assert_allclose(lever_n, expect, atol=1e-6)


def test_no_dropouts_or_faults_during_the_initial_static_window(tactical_mmv):
    w = tactical_mmv.static_windows[0]
    for g in tactical_mmv.gnss:
        inside = (g.time_s >= w.start_s) & (g.time_s < w.end_s)
        assert inside.sum() == 180
        assert np.all(g.time_s[tactical_mmv.gnss_outliers[g.name]] >= w.end_s)


def test_six_face_session_turns_each_axis_up_and_down():
    sim = simulate_six_face(hold_s=20.0, turn_s=10.0, lead_s=5.0, grade=None, imu_rate_hz=50.0)
    _, f = sim.imu.rates()
    assert [w.label for w in sim.static_windows] == ["z-", "z+", "x+", "x-", "y+", "y-"]
    for w in sim.static_windows:
        inside = (sim.imu.time_s > w.start_s) & (sim.imu.time_s <= w.end_s)
        m = f[inside].mean(axis=0)
        axis = "xyz".index(w.label[0])
        sign = 1.0 if w.label[1] == "+" else -1.0
        assert m[axis] * sign > 9.7
        assert np.abs(np.delete(m, axis)).max() < 1e-6
    assert sim.gnss[0].lever_arm_b.tolist() == [0.0, 0.0, 0.0]


@pytest.mark.parametrize("kwargs, match", [
    (dict(antennas=4), "antennas must be 0 to 3"),
    (dict(kind="pulses"), "kind must be 'increment' or 'rate'"),
    (dict(duration_s=100.0), "duration_s .* must exceed"),
    (dict(imu_rate_hz=0.0), "imu_rate_hz must be > 0"),
    (dict(start_llh_deg=(95.0, 0.0, 0.0)), "latitude must be within"),
    (dict(antennas=2, lever_arms_m=[(0, 0, 0)]), "lever_arms_m must hold 2 triples"),
    (dict(cruise_speed_kmh=(50.0, 40.0)), "cruise_speed_kmh"),
    (dict(grade="consumer"), "unknown grade 'consumer'"),
])
def test_bad_simulation_arguments_are_refused(kwargs, match):
    args = dict(duration_s=400.0, imu_rate_hz=20.0, static_start_s=60.0, static_end_s=30.0)
    args.update(kwargs)
    with pytest.raises(GinoError, match=match):
        simulate_mmv(**args)


def test_ideal_increments_are_converged_integrals():
    """More quadrature nodes change neither the increments nor the positions."""
    from gino.simulate.motion import (BumpTrain, PulseTrain, SpeedRamps, VehicleMotion,
                                      build_mmv_scenario, vibration_spec)
    from gino.simulate.truth import integrate

    rng = np.random.default_rng(7)
    acc, yaw, grade, _ = build_mmv_scenario(rng, 300.0, 20.0, 20.0, (12.0, 15.0))
    vib_rpy, vib_down = vibration_spec(rng)
    motion = VehicleMotion(SpeedRamps.of(acc), PulseTrain.of(yaw), BumpTrain.of(grade), 1.0,
                           (0.01, -0.01, 0.02), vib_rpy=vib_rpy, vib_down=vib_down)
    llh0 = np.array([45.0 * DEG, 9.0 * DEG, 150.0])
    a = integrate(motion, 30000, 0.01, llh0, nodes=4)
    b = integrate(motion, 30000, 0.01, llh0, nodes=8)
    assert np.abs(a.dtheta_b - b.dtheta_b).max() < 1e-13          # rad per sample
    assert np.abs(a.dvel_b - b.dvel_b).max() < 1e-12              # m/s per sample
    assert np.abs(ned_error(a.llh, b.llh)).max() < 1e-8           # m


def test_imu_clock_offset_shifts_only_the_imu_time_tags():
    a = simulate_mmv(300.0, imu_rate_hz=20.0, seed=1, static_start_s=60.0, static_end_s=30.0)
    b = simulate_mmv(300.0, imu_rate_hz=20.0, seed=1, static_start_s=60.0, static_end_s=30.0,
                     imu_clock_offset_s=0.035)
    assert_allclose(b.imu.time_s - b.truth.time_s, 0.035, atol=1e-9)
    assert np.array_equal(a.imu.gyro, b.imu.gyro)
    assert np.array_equal(a.truth.time_s, b.truth.time_s)
    assert np.array_equal(a.gnss[0].time_s, b.gnss[0].time_s)
    assert b.info["imu_clock_offset_s"] == 0.035


@pytest.mark.parametrize("duration_s, static_start_s, static_end_s",
                         [(120.0, 30.0, 20.0), (110.0, 30.0, 20.0), (200.0, 60.0, 40.0)])
def test_short_runs_drive_between_their_static_parts(duration_s, static_start_s, static_end_s):
    sim = simulate_mmv(duration_s, imu_rate_hz=20.0, grade=None, antennas=0, seed=1,
                       static_start_s=static_start_s, static_end_s=static_end_s)
    sc = sim.info["scenario"]
    t = sim.truth.time_s - sim.truth.time_s[0]
    speed = np.linalg.norm(sim.truth.vel_n, axis=1)
    assert sc["motion_start_s"] == pytest.approx(static_start_s)
    assert sc["motion_end_s"] <= duration_s - static_end_s
    assert speed.max() > 5.0 and sc["distance_m"] > 200.0
    assert speed[(t <= static_start_s) | (t >= sc["motion_end_s"])].max() == 0.0
    assert sim.static_windows[-1].label == "end"


def test_a_scenario_without_room_for_a_drive_is_refused():
    with pytest.raises(GinoError, match="no drive fits between the static start"):
        build_mmv_scenario(np.random.default_rng(0), 80.0, 30.0, 20.0, (12.0, 15.0))
