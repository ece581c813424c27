"""KF-GINS IMU, GNSS and .nav readers and writers."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gino.errors import FileFormatError
from gino.io import kfgins
from gino.io.checks import LoadReport

from io_testdata import gnss, static_imu, trajectory


def test_imu_round_trip(tmp_path):
    imu = static_imu()
    p = tmp_path / "imu.txt"
    kfgins.write_imu(p, imu)
    back = kfgins.read_imu(p)
    assert back.kind == "increment"
    assert_allclose(back.time_s, imu.time_s, atol=1e-9)
    assert_allclose(back.gyro, imu.gyro, atol=1e-12)
    assert_allclose(back.accel, imu.accel, atol=1e-12)


def test_imu_values_equal_loadtxt(tmp_path):
    rng = np.random.default_rng(3)
    v = np.column_stack((1000 + np.arange(200) * 0.005, rng.normal(0, 1e-5, (200, 6))))
    p = tmp_path / "imu.txt"
    np.savetxt(p, v, fmt=["%.6f"] + ["%.17e"] * 6)   # 18 digits: outside the fast path
    imu = kfgins.read_imu(p)
    ref = np.loadtxt(p)
    assert np.array_equal(imu.gyro, ref[:, 1:4]) and np.array_equal(imu.accel, ref[:, 4:7])


def _write(tmp_path, text, name="f.txt"):
    p = tmp_path / name
    p.write_text(text)
    return p


GOOD = "".join(f"{100 + 0.01 * k:.2f} 1e-6 2e-6 3e-6 0.001 0.002 -0.098\n" for k in range(20))


@pytest.mark.parametrize("edit, message", [
    (lambda s: s.replace("0.002", "0.0o2", 1), r"f\.txt:1:6: expected a number in column 6, found '0\.0o2'"),
    (lambda s: s.replace("2e-6", "nan", 1), r"f\.txt:1:3: found 'nan': NaN and infinite values"),
    (lambda s: s.replace(" -0.098\n", "\n", 1), r"f\.txt:1: expected 7 fields .*, found 6"),
    (lambda s: s.replace("100.05", "100.01", 1), r"f\.txt:6: time goes backwards: t = 100\.010000 s after t = 100\.040000 s on line 5"),
])
def test_imu_errors_name_line_and_column(tmp_path, edit, message):
    with pytest.raises(FileFormatError, match=message):
        kfgins.read_imu(_write(tmp_path, edit(GOOD)))


def test_duplicated_epochs_are_dropped_and_reported(tmp_path):
    lines = GOOD.splitlines(keepends=True)
    text = "".join(lines[:5] + [lines[4]] + lines[5:])
    rep = LoadReport()
    imu = kfgins.read_imu(_write(tmp_path, text), rep)
    assert len(imu) == 20
    assert rep.dropped == 1
    assert any("1 duplicated IMU epochs dropped (first on line 6" in w for w in rep.warnings)


def test_gap_is_reported(tmp_path):
    lines = GOOD.splitlines(keepends=True)
    rep = LoadReport()
    kfgins.read_imu(_write(tmp_path, "".join(lines[:8] + lines[13:])), rep)
    assert rep.gaps == [(pytest.approx(100.07), pytest.approx(0.06))]
    assert rep.rate_hz == pytest.approx(100.0)


@pytest.mark.parametrize("vel", [False, True])
def test_gnss_round_trip(tmp_path, vel):
    g = gnss(vel=vel)
    p = tmp_path / "gnss.txt"
    kfgins.write_gnss(p, g)
    back = kfgins.read_gnss(p, lever_arm_b=[0, 0, -1], name="roof")
    assert_allclose(back.llh[:, :2], g.llh[:, :2], atol=1e-11)
    assert_allclose(back.llh[:, 2], g.llh[:, 2], atol=1e-4)
    assert_allclose(back.sd_ned_m, g.sd_ned_m)
    assert back.name == "roof" and back.lever_arm_b.tolist() == [0, 0, -1]
    assert (back.vel_ned_mps is not None) == vel
    if vel:
        assert_allclose(back.vel_ned_mps, g.vel_ned_mps, atol=1e-4)


def test_gnss_zero_sigma_is_an_error(tmp_path):
    p = _write(tmp_path, "1 45.0 9.0 100 0.01 0.01 0.02\n2 45.0 9.0 100 0.01 0 0.02\n")
    with pytest.raises(FileFormatError, match=r"f\.txt:2:6: sd_e_m must be > 0, found 0\.0"):
        kfgins.read_gnss(p)


def test_gnss_in_radians_is_caught(tmp_path):
    p = _write(tmp_path, "1 0.7853 0.1570 100 0.01 0.01 0.02\n2 0.7853 0.1570 100 0.01 0.01 0.02\n")
    with pytest.raises(FileFormatError, match="look like radians"):
        kfgins.read_gnss(p)


def test_nav_round_trip(tmp_path):
    tr = trajectory()
    p = tmp_path / "x.nav"
    kfgins.write_nav(p, tr, week=2200)
    rep = LoadReport()
    back = kfgins.read_nav(p, rep)
    assert rep.gps_week == 2200
    assert_allclose(back.llh[:, :2], tr.llh[:, :2], atol=1e-11)
    assert_allclose(back.rpy_rad, tr.rpy_rad, atol=1e-7)
