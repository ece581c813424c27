"""RTKLIB .pos: every layout read from the column header; writer round trip."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gino.earth import C_ne, llh_to_ecef
from gino.errors import FileFormatError
from gino.io import rtklib
from gino.io.checks import LoadReport

from io_testdata import gnss

HEAD_LLH = ("%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)"
            "   sde(m)   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio\n")


def test_datetime_layout_gives_gps_seconds_of_week(tmp_path):
    p = tmp_path / "a.pos"
    p.write_text("% program : RTKLIB\n" + HEAD_LLH +
                 "2025/07/08 19:34:18.499   40.096626800 -105.147448300  1601.4740   1  21   0.0099   0.0099   0.0100   0.0000   0.0000   0.0000   0.00    0.0\n"
                 "2025/07/08 19:34:18.749   40.096626800 -105.147448300  1601.4760   2  20   0.0199   0.0299   0.0400   0.0000   0.0000   0.0000   0.00    0.0\n")
    rep = LoadReport()
    g = rtklib.read_pos(p, rep)
    # Tuesday 19:34:18.499 of GPS week 2374
    assert rep.gps_week == 2374
    assert g.time_s[0] == 2 * 86400 + 19 * 3600 + 34 * 60 + 18.499
    assert g.quality.tolist() == [1, 2] and g.num_sats.tolist() == [21, 20]
    assert_allclose(g.sd_ned_m[1], [0.0199, 0.0299, 0.04])
    assert_allclose(np.degrees(g.llh[0, :2]), [40.0966268, -105.1474483])
    assert g.vel_ned_mps is None


def test_week_tow_ecef_layout_rotates_sigmas(tmp_path):
    llh = np.array([np.radians(45.0), np.radians(9.0), 100.0])
    x = llh_to_ecef(llh)
    p = tmp_path / "b.pos"
    p.write_text("%  GPST          x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns   sdx(m)   sdy(m)   sdz(m)  sdxy(m)  sdyz(m)  sdzx(m) age(s)  ratio\n"
                 f"2200 345600.000 {x[0]:.4f} {x[1]:.4f} {x[2]:.4f} 1 12 0.0300 0.0200 0.0100 0.0100 -0.0050 0.0000 0.00 0.0\n"
                 f"2200 345601.000 {x[0]:.4f} {x[1]:.4f} {x[2]:.4f} 1 12 0.0300 0.0200 0.0100 0.0100 -0.0050 0.0000 0.00 0.0\n")
    g = rtklib.read_pos(p)
    assert g.time_s[0] == 345600.0
    assert_allclose(g.llh[0], llh, atol=1e-4)   # 0.1 mm from the 4 decimals of x y z
    P = np.diag([0.03 ** 2, 0.02 ** 2, 0.01 ** 2])
    P[0, 1] = P[1, 0] = 0.01 ** 2
    P[1, 2] = P[2, 1] = -(0.005 ** 2)
    C = C_ne(llh[0], llh[1])
    assert_allclose(g.sd_ned_m[0], np.sqrt(np.diag(C @ P @ C.T)), rtol=1e-9)


def test_utc_times_get_leap_seconds(tmp_path):
    p = tmp_path / "c.pos"
    p.write_text(HEAD_LLH.replace("GPST", "UTC ") +
                 "2025/07/08 19:34:00.000   40.0 -105.0  1601.0   1  21   0.01   0.01   0.01   0.0   0.0   0.0   0.00    0.0\n")
    g = rtklib.read_pos(p)
    assert g.time_s[0] == 2 * 86400 + 19 * 3600 + 34 * 60 + 18


def test_missing_header_is_explained(tmp_path):
    p = tmp_path / "d.pos"
    p.write_text("2025/07/08 19:34:00.000   40.0 -105.0  1601.0   1  21   0.01\n")
    with pytest.raises(FileFormatError, match="no RTKLIB column header"):
        rtklib.read_pos(p)


def test_bad_field_names_line_and_column(tmp_path):
    p = tmp_path / "e.pos"
    p.write_text(HEAD_LLH +
                 "2025/07/08 19:34:00.000   40.0 -105.0  1601.0   1  21   0.01   0.01   0.01   0.0   0.0   0.0   0.00    0.0\n"
                 "2025/07/08 19:34:00.250   40.0 -105.0  1601.0   1  21   0.01   x.01   0.01   0.0   0.0   0.0   0.00    0.0\n")
    with pytest.raises(FileFormatError, match=r"e\.pos:3:9: expected a number in column 9, found 'x\.01'"):
        rtklib.read_pos(p)


@pytest.mark.parametrize("week", [None, 2374])
def test_write_read_round_trip_with_velocity(tmp_path, week):
    g = gnss(vel=True)
    p = tmp_path / "w.pos"
    rtklib.write_pos(p, g, week=week)
    rep = LoadReport()
    back = rtklib.read_pos(p, rep)
    assert_allclose(back.time_s, g.time_s, atol=1e-9)
    assert_allclose(back.llh[:, :2], g.llh[:, :2], atol=1e-10)
    assert_allclose(back.sd_ned_m, g.sd_ned_m, atol=1e-6)
    assert_allclose(back.vel_ned_mps, g.vel_ned_mps, atol=1e-4)
    assert back.quality.tolist() == g.quality.tolist()
    assert rep.gps_week == (week or 0)


def test_dms_layout_and_negative_zero_degrees(tmp_path):
    p = tmp_path / "dms.pos"
    p.write_text("%  GPST                  latitude(d'\")   longitude(d'\")  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio\n"
                 "2025/07/08 19:34:18.000   40 05 47.85635 -0 08 50.81388  1601.4740   1  21   0.0099   0.0099   0.0100   0.0000   0.0000   0.0000   0.00    0.0\n")
    g = rtklib.read_pos(p)
    assert_allclose(np.degrees(g.llh[0, 0]), 40 + 5 / 60 + 47.85635 / 3600, atol=1e-12)
    assert_allclose(np.degrees(g.llh[0, 1]), -(8 / 60 + 50.81388 / 3600), atol=1e-12)
