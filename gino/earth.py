"""WGS84 Earth model: constants, geodetic <-> ECEF, local frames, radii, normal gravity.

All angles in radians, lengths in metres.  Functions accept a single point ``(3,)`` or
``(n, 3)`` arrays and return the same rank.  The scalar kernels (``*_kernel``) are numba
functions that the compiled engines call inside their per-epoch loops, so every part of
GINO uses one Earth model.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .errors import InputError

A = 6378137.0                       #: semi-major axis (m)
F = 1.0 / 298.257223563             #: flattening
B = A * (1.0 - F)                   #: semi-minor axis (m)
E2 = F * (2.0 - F)                  #: first eccentricity squared
EP2 = E2 / (1.0 - E2)               #: second eccentricity squared
GM = 3.986004418e14                 #: geocentric gravitational constant (m^3/s^2)
OMEGA_E = 7.292115e-5               #: Earth rotation rate (rad/s)
GAMMA_E = 9.7803253359              #: normal gravity at the equator (m/s^2)
GAMMA_P = 9.8321849378              #: normal gravity at the poles (m/s^2)
K_SOMIGLIANA = B * GAMMA_P / (A * GAMMA_E) - 1.0
M_GRAV = OMEGA_E ** 2 * A ** 2 * B / GM

OMEGA_IE_E = np.array([0.0, 0.0, OMEGA_E])   #: Earth rate in ECEF (rad/s)
OMEGA_IE_E.setflags(write=False)


def _rank(x, name: str) -> tuple[np.ndarray, bool]:
    arr = np.asarray(x, dtype=np.float64)
    if arr.shape == (3,):
        return arr[None, :], True
    if arr.ndim == 2 and arr.shape[1] == 3:
        return arr, False
    raise InputError(f"{name} must have shape (3,) or (n, 3), got {arr.shape}")


@numba.njit(cache=True)
def llh_to_ecef_kernel(lat, lon, h):
    """ECEF (x, y, z) of a geodetic point."""
    s = math.sin(lat)
    c = math.cos(lat)
    rn = A / math.sqrt(1.0 - E2 * s * s)
    return ((rn + h) * c * math.cos(lon), (rn + h) * c * math.sin(lon),
            (rn * (1.0 - E2) + h) * s)


@numba.njit(cache=True)
def ecef_to_llh_kernel(x, y, z):
    """Geodetic (lat, lon, h) of an ECEF point, closed form (Vermeille 2004).

    Exact (no iteration) for every point outside the small evolute region around the
    Earth's centre, i.e. for heights above about -6300 km, poles included.
    """
    e4 = E2 * E2
    w2 = x * x + y * y
    p = w2 / (A * A)
    q = (1.0 - E2) / (A * A) * z * z
    r = (p + q - e4) / 6.0
    s = e4 * p * q / (4.0 * r * r * r)
    t = (1.0 + s + math.sqrt(s * (2.0 + s))) ** (1.0 / 3.0)
    u = r * (1.0 + t + 1.0 / t)
    v = math.sqrt(u * u + e4 * q)
    w = E2 * (u + v - q) / (2.0 * v)
    k = math.sqrt(u + v + w * w) - w
    wxy = math.sqrt(w2)
    d = k * wxy / (k + E2)
    rho = math.sqrt(d * d + z * z)
    lat = 2.0 * math.atan2(z, d + rho)
    lon = math.atan2(y, x)
    h = (k + E2 - 1.0) / k * rho
    return lat, lon, h


@numba.njit(cache=True)
def gravity_ned_kernel(lat, h):
    """Normal gravity (north, down) in m/s^2 at geodetic latitude and height.

    Somigliana's closed formula on the ellipsoid, continued upward with the second-order
    expansion in height (Heiskanen & Moritz 2-124) and the small northward component of
    the plumb-line curvature.  Gravity includes the centrifugal acceleration.
    """
    s2 = math.sin(lat) ** 2
    g0 = GAMMA_E * (1.0 + K_SOMIGLIANA * s2) / math.sqrt(1.0 - E2 * s2)
    gd = g0 * (1.0 - 2.0 / A * (1.0 + F + M_GRAV - 2.0 * F * s2) * h + 3.0 * h * h / (A * A))
    gn = -8.08e-9 * h * math.sin(2.0 * lat)
    return gn, gd


@numba.njit(cache=True)
def gravity_ecef_kernel(x, y, z):
    """Normal gravity vector (gx, gy, gz) in ECEF at an ECEF point (m/s^2)."""
    lat, lon, h = ecef_to_llh_kernel(x, y, z)
    gn, gd = gravity_ned_kernel(lat, h)
    sl, cl = math.sin(lat), math.cos(lat)
    so, co = math.sin(lon), math.cos(lon)
    # columns of C_en: north = (-sl co, -sl so, cl), down = (-cl co, -cl so, -sl)
    return (-sl * co * gn - cl * co * gd, -sl * so * gn - cl * so * gd, cl * gn - sl * gd)


@numba.njit(cache=True)
def C_ne_into(lat, lon, c):
    """DCM from ECEF to local NED at geodetic latitude and longitude into ``c`` (3, 3)."""
    sl, cl = math.sin(lat), math.cos(lat)
    so, co = math.sin(lon), math.cos(lon)
    c[0, 0], c[0, 1], c[0, 2] = -sl * co, -sl * so, cl
    c[1, 0], c[1, 1], c[1, 2] = -so, co, 0.0
    c[2, 0], c[2, 1], c[2, 2] = -cl * co, -cl * so, -sl


@numba.njit(cache=True)
def C_ne_kernel(lat, lon):
    """DCM (3, 3) from ECEF to local NED at geodetic latitude and longitude."""
    c = np.empty((3, 3))
    C_ne_into(lat, lon, c)
    return c


@numba.njit(cache=True)
def _llh_to_ecef_n(llh):
    out = np.empty_like(llh)
    for i in range(llh.shape[0]):
        out[i, 0], out[i, 1], out[i, 2] = llh_to_ecef_kernel(llh[i, 0], llh[i, 1], llh[i, 2])
    return out


@numba.njit(cache=True)
def _ecef_to_llh_n(xyz):
    out = np.empty_like(xyz)
    for i in range(xyz.shape[0]):
        out[i, 0], out[i, 1], out[i, 2] = ecef_to_llh_kernel(xyz[i, 0], xyz[i, 1], xyz[i, 2])
    return out


@numba.njit(cache=True)
def _gravity_ecef_n(xyz):
    out = np.empty_like(xyz)
    for i in range(xyz.shape[0]):
        out[i, 0], out[i, 1], out[i, 2] = gravity_ecef_kernel(xyz[i, 0], xyz[i, 1], xyz[i, 2])
    return out


def llh_to_ecef(llh) -> np.ndarray:
    """ECEF position (m) from latitude, longitude (rad) and ellipsoidal height (m)."""
    arr, single = _rank(llh, "llh")
    out = _llh_to_ecef_n(np.ascontiguousarray(arr))
    return out[0] if single else out


def ecef_to_llh(pos_e) -> np.ndarray:
    """Latitude, longitude (rad) and ellipsoidal height (m) from ECEF position (m)."""
    arr, single = _rank(pos_e, "pos_e")
    if np.any(np.sum(arr * arr, axis=1) < (1.0e5) ** 2):
        raise InputError("pos_e is within 100 km of the Earth's centre: not an ECEF position")
    out = _ecef_to_llh_n(np.ascontiguousarray(arr))
    return out[0] if single else out


@numba.njit(cache=True)
def _gravity_ned_n(lat, h):
    out = np.zeros((lat.size, 3))
    for i in range(lat.size):
        out[i, 0], out[i, 2] = gravity_ned_kernel(lat[i], h[i])
    return out


def gravity_n(lat, h) -> np.ndarray:
    """Normal gravity in NED (m/s^2): ``(3,)`` for scalars, ``(n, 3)`` for arrays."""
    lat_a = np.asarray(lat, dtype=np.float64)
    h_a = np.asarray(h, dtype=np.float64)
    lat_b, h_b = np.broadcast_arrays(np.atleast_1d(lat_a), np.atleast_1d(h_a))
    out = _gravity_ned_n(np.ascontiguousarray(lat_b.ravel()), np.ascontiguousarray(h_b.ravel()))
    out = out.reshape(lat_b.shape + (3,))
    return out[0] if lat_a.ndim == 0 and h_a.ndim == 0 else out


def gravity_e(pos_e) -> np.ndarray:
    """Normal gravity vector in ECEF (m/s^2) at ECEF positions, centrifugal included."""
    arr, single = _rank(pos_e, "pos_e")
    out = _gravity_ecef_n(np.ascontiguousarray(arr))
    return out[0] if single else out


def C_en(lat, lon) -> np.ndarray:
    """DCM from local NED to ECEF: ``(3, 3)`` for scalars, ``(n, 3, 3)`` for arrays."""
    lat_a = np.asarray(lat, dtype=np.float64)
    lon_a = np.asarray(lon, dtype=np.float64)
    sl, cl, so, co = np.sin(lat_a), np.cos(lat_a), np.sin(lon_a), np.cos(lon_a)
    z = np.zeros_like(sl * so)
    m = np.array([[-sl * co, -so + z, -cl * co],
                  [-sl * so, co + z, -cl * so],
                  [cl + z, z, -sl + z]])
    return np.moveaxis(m, (0, 1), (-2, -1))


def C_ne(lat, lon) -> np.ndarray:
    """DCM from ECEF to local NED (transpose of :func:`C_en`)."""
    return np.swapaxes(C_en(lat, lon), -1, -2)


def radii(lat) -> tuple[np.ndarray, np.ndarray]:
    """Meridian radius R_N and prime-vertical radius R_E (m) at geodetic latitude."""
    s2 = np.sin(np.asarray(lat, dtype=np.float64)) ** 2
    d = 1.0 - E2 * s2
    return A * (1.0 - E2) / d ** 1.5, A / np.sqrt(d)


def ned_offset(llh_ref, llh) -> np.ndarray:
    """NED coordinates (m) of points ``llh`` in the local frame at ``llh_ref`` (3,).

    Exact in the sense of ECEF differences rotated to the reference frame; use it for
    position errors and E/N plots.
    """
    ref = np.asarray(llh_ref, dtype=np.float64).reshape(3)
    d = llh_to_ecef(llh) - llh_to_ecef(ref)
    return d @ C_en(ref[0], ref[1])


def ned_error(llh_est, llh_true) -> np.ndarray:
    """Per-epoch NED error (m) of ``llh_est`` against ``llh_true``, both (n, 3)."""
    est, single = _rank(llh_est, "llh_est")
    tru, _ = _rank(llh_true, "llh_true")
    d = llh_to_ecef(est) - llh_to_ecef(tru)
    c = C_en(tru[:, 0], tru[:, 1])
    out = np.einsum("nij,ni->nj", c, d)
    return out[0] if single else out
