import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from gino.earth import OMEGA_E
from gino.errors import InputError, RunFileError
from gino.grades import load_grade
from gino.types import ImuData, StaticWindow
from gino.preprocess.calibration import (FACES, assign_faces, local_gravity, parse_calibration,
                                         six_face)
from gino.preprocess.static import window_slices
from gino.units import DEG, DEG_H

LAT = 44.8 * DEG
H = 60.0


def _face_rotation(face: str) -> np.ndarray:
    """C_bn with the face's body axis pointing up (NED down = -up)."""
    k = "xyz".index(face[0])
    sign = 1.0 if face[1] == "+" else -1.0
    axis_b = np.zeros(3)
    axis_b[k] = sign
    rot, _ = Rotation.align_vectors([[0.0, 0.0, -1.0]], [axis_b])   # maps b -> n
    return rot.as_matrix().T


def six_face_session(rng, gyro_sd, accel_sd, hold_s=120.0, rate_hz=100.0, bias_a=(0.02, -0.03, 0.05),
                     scale_a=(300e-6, -200e-6, 500e-6), bias_g=(2e-5, -1e-5, 3e-5),
                     scale_g=(400e-6, -300e-6, 100e-6), pulses_per_si=None):
    g = local_gravity(LAT, H)
    w_n = np.array([OMEGA_E * math.cos(LAT), 0.0, -OMEGA_E * math.sin(LAT)])
    n = int(hold_s * rate_hz)
    ts, gs, as_, windows = [], [], [], []
    for i, face in enumerate(FACES):
        c_bn = _face_rotation(face)
        f_b = c_bn @ np.array([0.0, 0.0, -g])
        w_b = c_bn @ w_n
        t = i * (hold_s + 10.0) + np.arange(n) / rate_hz
        ts.append(t)
        as_.append(np.asarray(bias_a) + (1 + np.asarray(scale_a)) * f_b + rng.normal(0, accel_sd, (n, 3)))
        gs.append(np.asarray(bias_g) + (1 + np.asarray(scale_g)) * w_b + rng.normal(0, gyro_sd, (n, 3)))
        windows.append(StaticWindow(t[0], t[-1]))
    imu = ImuData(np.concatenate(ts), np.concatenate(gs), np.concatenate(as_), kind="rate")
    truth = dict(bias_a=np.array(bias_a), scale_a=np.array(scale_a), bias_g=np.array(bias_g),
                 scale_g=np.array(scale_g))
    return imu, windows, truth


def test_faces_are_assigned_from_the_gravity_direction():
    imu, windows, _ = six_face_session(np.random.default_rng(1), 1e-5, 1e-3, hold_s=5.0)
    assert [w.label for w in assign_faces(imu, windows)] == list(FACES)
    override = [StaticWindow(windows[0].start_s, windows[0].end_s, "y-"), *windows[1:]]
    assert assign_faces(imu, override)[0].label == "y-"


def test_navigation_grade_bias_and_scales_are_recovered_within_sigma():
    # ~0.003 deg/sqrt(h) gyro noise at 100 Hz, 2 min per face: the Earth rate resolves the scale
    gyro_sd = 0.003 * DEG / 60.0 * math.sqrt(100.0)
    imu, windows, truth = six_face_session(np.random.default_rng(2), gyro_sd, 5e-4)
    cal = six_face(imu, windows, LAT, H)
    assert cal.stats["gyro_scale_resolved"] and not cal.messages
    s_a = 1.0 / np.diag(cal.accel_matrix) - 1.0
    s_g = 1.0 / np.diag(cal.gyro_matrix) - 1.0
    z = np.concatenate([(cal.accel_bias - truth["bias_a"]) / cal.accel_bias_sd,
                        (s_a - truth["scale_a"]) / cal.accel_scale_sd,
                        (cal.gyro_bias - truth["bias_g"]) / cal.gyro_bias_sd,
                        (s_g - truth["scale_g"]) / cal.gyro_scale_sd])
    assert np.all(np.abs(z) < 3.0), z
    assert 0.4 < np.sqrt(np.mean(z ** 2)) < 1.8


def test_mems_gyro_scale_is_not_estimated_and_the_message_says_why():
    mems = load_grade("mems")
    gyro_sd = mems.gyro_arw_rad_sqrts * math.sqrt(100.0)
    imu, windows, truth = six_face_session(np.random.default_rng(3), gyro_sd, 5e-3,
                                           bias_g=(0.01, -0.02, 0.005))
    cal = six_face(imu, windows, LAT, H, error_model=mems)
    assert not cal.stats["gyro_scale_resolved"]
    assert len(cal.messages) == 1 and "gyro scale factor not estimated" in cal.messages[0]
    assert "Earth rate" in cal.messages[0]
    np.testing.assert_array_equal(cal.gyro_matrix, np.eye(3))
    assert np.all(np.isnan(cal.gyro_scale_sd))
    assert np.all(np.abs(cal.gyro_bias - truth["bias_g"]) < 3 * cal.gyro_bias_sd)
    assert np.all(np.abs(cal.accel_bias - truth["bias_a"]) < 3 * cal.accel_bias_sd)
    assert "gyro_scale_ppm" in cal.to_table() and cal.to_table()["gyro_scale_ppm"] == [0, 0, 0]


def test_pulse_output_gives_si_per_pulse():
    rng = np.random.default_rng(4)
    imu, windows, _ = six_face_session(rng, 1e-6, 1e-4)
    k = np.array([1000.0, 1200.0, 800.0])         # pulses per m/s^2
    b = np.array([5.0, -3.0, 2.0])                # pulses
    pulses = ImuData(imu.time_s, imu.gyro, imu.accel * k + b, kind="rate")
    cal = six_face(pulses, windows, LAT, H, pulses=True)
    expected = 1.0 / (k * (1 + np.array([300e-6, -200e-6, 500e-6])))
    np.testing.assert_allclose(np.diag(cal.accel_matrix), expected, rtol=1e-5)
    np.testing.assert_allclose(cal.accel_bias, b + k * np.array([0.02, -0.03, 0.05]), atol=0.05)
    raw = parse_calibration(cal.to_table())
    np.testing.assert_allclose(raw.accel_matrix, cal.accel_matrix)


def test_applied_calibration_returns_the_true_specific_force():
    imu, windows, truth = six_face_session(np.random.default_rng(5), 1e-6, 1e-5, hold_s=10.0)
    cal = six_face(imu, windows, LAT, H)
    again = parse_calibration(cal.to_table())
    out = again.apply(imu)
    g = local_gravity(LAT, H)
    for w in windows:
        np.testing.assert_allclose(np.linalg.norm(out.between(w.start_s, w.end_s).accel.mean(axis=0)),
                                   g, rtol=2e-6)
    inc = again.apply(imu.as_kind("increment"))
    assert inc.kind == "increment"


def test_missing_face_and_bad_tables_are_reported():
    imu, windows, _ = six_face_session(np.random.default_rng(6), 1e-6, 1e-4, hold_s=5.0)
    with pytest.raises(InputError, match="missing z-"):
        six_face(imu, windows[:5], LAT)
    with pytest.raises(RunFileError, match=r"imu\.calibration\.accel_bias_mgal: expected 3 numbers"):
        parse_calibration({"accel_bias_mgal": [1.0, 2.0]})
    with pytest.raises(RunFileError, match=r"not both"):
        parse_calibration({"accel_bias_mgal": [1.0, 2.0, 3.0], "accel_matrix": np.eye(3).tolist()})
    with pytest.raises(RunFileError, match=r"imu\.calibration\.gyro_matrix: expected a 3x3"):
        parse_calibration({"gyro_matrix": [[1, 0], [0, 1]]})
    assert parse_calibration(None) is None


def _window_mean(sim, key, face, k):
    sl = {w.label: s for w, s in zip(sim.static_windows,
                                     window_slices(sim.imu.time_s, sim.static_windows))}[face]
    return sim.imu_errors[key][sl, k].mean()


@pytest.mark.parametrize("grade", ["navigation", "mems"])
def test_simulated_six_face_session_is_recovered_within_sigma(grade):
    from gino.simulate import simulate_six_face
    sim = simulate_six_face(grade=grade, seed=3, hold_s=60.0, lead_s=10.0)
    cal = six_face(sim.imu, sim.static_windows, 45.0 * DEG, 100.0, error_model=sim.error_model)
    e = sim.imu_errors
    # the bias wanders: the truth of a mean of two faces is the mean of the true bias there
    acc_b = [0.5 * (_window_mean(sim, "accel_bias_mps2", a + "+", k)
                    + _window_mean(sim, "accel_bias_mps2", a + "-", k)) for k, a in enumerate("xyz")]
    gyr_b = [0.5 * (_window_mean(sim, "gyro_bias_rps", a + "+", k)
                    + _window_mean(sim, "gyro_bias_rps", a + "-", k)) for k, a in enumerate("xyz")]
    z = [(cal.accel_bias - acc_b) / cal.accel_bias_sd,
         (1.0 / np.diag(cal.accel_matrix) - 1.0 - e["accel_scale"]) / cal.accel_scale_sd,
         (cal.gyro_bias - gyr_b) / cal.gyro_bias_sd]
    if grade == "navigation":
        assert cal.stats["gyro_scale_resolved"]
        z.append((1.0 / np.diag(cal.gyro_matrix) - 1.0 - e["gyro_scale"]) / cal.gyro_scale_sd)
    else:
        assert not cal.stats["gyro_scale_resolved"]
        assert "hidden in the gyro noise" in cal.messages[0]
    assert np.all(np.abs(np.concatenate(z)) < 3.0)
