"""Generic delimited text reader: column maps, units, time formats, temperature, GNSS."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gino.errors import FileFormatError, RunFileError
from gino.io.checks import LoadReport
from gino.io.text import read_gnss_csv, read_imu_csv
from gino.units import DEG, G0

from io_testdata import static_imu

COLS = ["time", "ax", "ay", "az", "gx", "gy", "gz"]


def _write_imu(tmp_path, accel_f=1.0, gyro_f=1.0, kind="rate", sep=",", extra=None, times=None):
    imu = static_imu(n=50).as_kind(kind)
    t = imu.time_s if times is None else times
    cols = [t, imu.accel / accel_f, imu.gyro / gyro_f]
    if extra is not None:
        cols.append(extra[:, None])
    v = np.column_stack(cols)
    p = tmp_path / "imu.csv"
    np.savetxt(p, v, delimiter=sep, fmt="%.17g")
    return p, imu


@pytest.mark.parametrize("accel_unit, gyro_unit, af, gf, kind", [
    ("m/s^2", "rad/s", 1.0, 1.0, "rate"),
    ("g", "deg/s", G0, DEG, "rate"),
    ("m/s", "rad", 1.0, 1.0, "increment"),
    ("m/s", "deg", 1.0, DEG, "increment"),
])
def test_units(tmp_path, accel_unit, gyro_unit, af, gf, kind):
    p, imu = _write_imu(tmp_path, af, gf, kind)
    back = read_imu_csv(p, {"columns": COLS, "accel_unit": accel_unit, "gyro_unit": gyro_unit})
    assert back.kind == kind
    assert_allclose(back.accel, imu.accel, rtol=1e-14)
    assert_allclose(back.gyro, imu.gyro, rtol=1e-14)


def test_counts_with_scale_and_offset_and_temperature_in_kelvin(tmp_path):
    imu = static_imu(n=50).as_kind("rate")
    scale = np.array([0.0025, 0.0026, 0.0024])
    counts = np.rint(imu.accel / scale + 32768)
    gcounts = np.rint(imu.gyro * 6258 + 32768)
    v = np.column_stack((imu.time_s, counts, gcounts, np.full(50, 300.15)))
    p = tmp_path / "raw.txt"
    np.savetxt(p, v, fmt="%.6f")
    cfg = {"columns": COLS + ["temperature"], "accel_unit": "counts", "gyro_unit": "counts",
           "accel_scale": scale.tolist(), "accel_offset": 32768, "gyro_scale": 1 / 6258,
           "gyro_offset": 32768, "temperature_unit": "K"}
    back = read_imu_csv(p, cfg)
    assert_allclose(back.accel, (counts - 32768) * scale)
    assert_allclose(back.temperature_c, 27.0, atol=1e-9)
    assert read_imu_csv(p, cfg, kind="increment").kind == "increment"


def test_header_names_and_datetime_utc_column(tmp_path):
    p = tmp_path / "imu.csv"
    rows = ["when;gz;gy;gx;az;ay;ax;note"]
    for k in range(20):
        rows.append(f"2017-01-01T00:00:{k * 0.01:05.2f};0;0;0;-9.8;0;0;ok")
    p.write_text("\n".join(rows) + "\n")
    spec = {"time": "when", "ax": "ax", "ay": "ay", "az": "az", "gx": "gx", "gy": "gy", "gz": "gz"}
    rep = LoadReport()
    imu = read_imu_csv(p, {"columns": spec, "time_format": "datetime-utc"}, report=rep)
    # 2017-01-01 is a Sunday: second 0 of the week in UTC, 18 s in GPS time
    assert rep.gps_week == 1930
    assert_allclose(imu.time_s[:2], [18.0, 18.01], atol=1e-9)
    assert_allclose(imu.accel[0], [0, 0, -9.8])


def test_date_and_time_columns(tmp_path):
    p = tmp_path / "imu.txt"
    p.write_text("".join(f"2025/07/08 19:34:{18 + 0.01 * k:06.3f} 0 0 0 0 0 -9.8\n"
                         for k in range(20)))
    imu = read_imu_csv(p, {"columns": ["date"] + COLS, "time_format": "datetime"})
    assert_allclose(imu.time_s[0], 2 * 86400 + 19 * 3600 + 34 * 60 + 18, atol=1e-9)


def test_unix_utc_gets_leap_seconds(tmp_path):
    t = 1752003261.85 + np.arange(50) * 0.01
    p, _ = _write_imu(tmp_path, times=t)
    a = read_imu_csv(p, {"columns": COLS, "time_format": "unix-gpst"})
    b = read_imu_csv(p, {"columns": COLS, "time_format": "unix-utc"})
    assert_allclose(b.time_s - a.time_s, 18.0, atol=1e-6)


def test_mixed_kinds_and_kind_disagreement(tmp_path):
    p, _ = _write_imu(tmp_path)
    with pytest.raises(RunFileError, match="accel_unit and gyro_unit disagree"):
        read_imu_csv(p, {"columns": COLS, "accel_unit": "m/s", "gyro_unit": "rad/s"})
    with pytest.raises(RunFileError, match=r"imu\.kind: 'increment' disagrees"):
        read_imu_csv(p, {"columns": COLS}, kind="increment")


def test_bad_header_name_and_short_lines(tmp_path):
    p, _ = _write_imu(tmp_path)
    with pytest.raises(FileFormatError, match=r"no column named 'time' in the header line \(no header line\)"):
        read_imu_csv(p, {"columns": {**{c: c for c in COLS}}})
    with pytest.raises(FileFormatError, match="names 8 columns but the first data line has 7"):
        read_imu_csv(p, {"columns": COLS + ["temperature"]})


def test_gnss_csv_radians_ecef_velocity_up(tmp_path):
    p = tmp_path / "g.csv"
    rows = ["t,lat,lon,h,sn,se,su,vn,ve,vu,q"]
    for k in range(10):
        rows.append(f"{100 + k},0.7,0.2,50.0,0.01,0.02,0.03,1.0,2.0,0.5,{1 + k % 2}")
    p.write_text("\n".join(rows) + "\n")
    cfg = {"columns": ["time", "lat", "lon", "h", "sd_n", "sd_e", "sd_d", "vn", "ve", "vd",
                       "quality"], "angle_unit": "rad", "velocity_up": True}
    g = read_gnss_csv(p, cfg, name="rover", lever_arm_b=[0, 0, -1])
    assert_allclose(g.llh[0], [0.7, 0.2, 50.0])
    assert_allclose(g.vel_ned_mps[0], [1.0, 2.0, -0.5])
    assert g.quality.tolist()[:3] == [1, 2, 1] and g.name == "rover"
    bad = p.read_text().replace("0.01,0.02", "0.01,0.0", 1)
    p.write_text(bad)
    with pytest.raises(FileFormatError, match=r"g\.csv:2:6: sd_e must be > 0"):
        read_gnss_csv(p, cfg)


def test_resting_gyro_level_names_a_deg_s_mistake(tmp_path):
    from gino.io.checks import check_imu_units
    imu = static_imu(n=500)
    g, a = imu.rates()
    dt = float(np.median(np.diff(imu.time_s)))
    tactical = np.radians(1.0) / 3600
    rep = LoadReport()
    check_imu_units(g, a, dt, "imu.csv", rep, gyro_bias_rps=tactical)
    assert rep.warnings == []
    # a tactical gyro at rest (Earth rate + bias) logged in deg/s and read as rad/s
    check_imu_units(np.degrees(g), a, dt, "imu.csv", rep, gyro_bias_rps=tactical)
    assert len(rep.warnings) == 1
    assert "more than the grade's bias allows" in rep.warnings[0]
    assert "deg/s read as rad/s?" in rep.warnings[0]
    # far off the grade in either unit: the grade or the calibration is wrong
    rep = LoadReport()
    check_imu_units(g * 2000, a, dt, "imu.csv", rep, gyro_bias_rps=tactical)
    assert len(rep.warnings) == 1 and "deg/s read as rad/s?" not in rep.warnings[0]
    # no survey IMU reads more than 20 deg/s at rest: an error whatever the grade
    with pytest.raises(FileFormatError, match=r"imu.csv: at rest .* deg/s read as rad/s"):
        check_imu_units(np.degrees(g + np.radians(0.5)), a, dt, "imu.csv")
