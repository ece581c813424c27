import numpy as np
import pytest
from numpy.testing import assert_allclose

from gino import earth
from gino.errors import InputError


def test_somigliana_matches_published_equator_and_pole_values():
    # WGS84 (NIMA TR8350.2): 9.7803253359 at the equator, 9.8321849378 at the poles
    assert_allclose(earth.gravity_n(0.0, 0.0), [0, 0, 9.7803253359], atol=1e-10)
    assert_allclose(earth.gravity_n(np.pi / 2, 0.0)[2], 9.8321849378, atol=1e-9)
    # the 1980 international gravity formula agrees with Somigliana to about 1e-6 m/s^2
    for lat in np.radians([10.0, 45.0, 70.0]):
        series = 9.780327 * (1 + 0.0053024 * np.sin(lat) ** 2 - 0.0000058 * np.sin(2 * lat) ** 2)
        assert_allclose(earth.gravity_n(lat, 0.0)[2], series, atol=2e-6)


def test_gravity_decreases_by_free_air_gradient():
    g0 = earth.gravity_n(np.radians(45.0), 0.0)[2]
    g1 = earth.gravity_n(np.radians(45.0), 1000.0)[2]
    assert_allclose((g0 - g1) / 1000.0, 3.086e-6, rtol=2e-3)


def test_gravity_e_points_down_the_ellipsoid_normal():
    llh = np.array([np.radians(40.1), np.radians(-105.1), 1600.0])
    g_e = earth.gravity_e(earth.llh_to_ecef(llh))
    g_n = earth.C_ne(llh[0], llh[1]) @ g_e
    assert_allclose(g_n, earth.gravity_n(llh[0], llh[2]), atol=1e-12)
    assert g_n[2] > 9.79 and abs(g_n[1]) < 1e-12


def test_llh_to_ecef_reference_point():
    # a point on the equator at the prime meridian and the north pole
    assert_allclose(earth.llh_to_ecef([0.0, 0.0, 0.0]), [earth.A, 0, 0], atol=1e-9)
    assert_allclose(earth.llh_to_ecef([np.pi / 2, 0.3, 100.0]), [0, 0, earth.B + 100.0],
                    atol=1e-8)


@pytest.mark.parametrize("h", [-10e3, -1.0, 0.0, 1e3, 1e5, 1e6, 1e7])
def test_geodetic_round_trip_below_a_tenth_of_a_millimetre(h):
    rng = np.random.default_rng(42)
    lat = np.concatenate([rng.uniform(-np.pi / 2, np.pi / 2, 500),
                          [np.pi / 2, -np.pi / 2, 0.0, np.radians(89.9999999)]])
    lon = rng.uniform(-np.pi, np.pi, lat.size)
    llh = np.column_stack([lat, lon, np.full(lat.size, h)])
    xyz = earth.llh_to_ecef(llh)
    back = earth.llh_to_ecef(earth.ecef_to_llh(xyz))
    assert np.max(np.linalg.norm(back - xyz, axis=1)) < 1e-4
    assert_allclose(earth.ecef_to_llh(xyz)[:, 2], h, atol=1e-4)


def test_c_en_columns_are_north_east_down():
    lat, lon = np.radians(30.0), np.radians(60.0)
    c = earth.C_en(lat, lon)
    assert_allclose(c @ c.T, np.eye(3), atol=1e-15)
    p0 = earth.llh_to_ecef([lat, lon, 0.0])
    north = earth.llh_to_ecef([lat + 1e-7, lon, 0.0]) - p0
    up = earth.llh_to_ecef([lat, lon, 1.0]) - p0
    assert_allclose(c[:, 0], north / np.linalg.norm(north), atol=1e-6)
    assert_allclose(c[:, 2], -up, atol=1e-9)
    assert earth.C_en(np.zeros(4), np.zeros(4)).shape == (4, 3, 3)


def test_ned_error_of_a_known_offset():
    ref = np.array([[np.radians(45.0), np.radians(7.0), 200.0]])
    rn, re = earth.radii(ref[0, 0])
    moved = ref + [[1.0 / (rn + 200.0), 2.0 / ((re + 200.0) * np.cos(ref[0, 0])), -3.0]]
    assert_allclose(earth.ned_error(moved, ref)[0], [1.0, 2.0, 3.0], atol=1e-5)


def test_bad_shapes_and_centre_points_raise_named_errors():
    with pytest.raises(InputError, match="pos_e must have shape"):
        earth.ecef_to_llh(np.zeros((2, 2)))
    with pytest.raises(InputError, match="Earth's centre"):
        earth.ecef_to_llh([1.0, 2.0, 3.0])
