"""Core data types: frozen dataclasses of float64 numpy arrays.

Conventions (see the package docstring): SI units and radians, time in float64 seconds on
one clock per run, body frame forward-right-down, navigation frame NED, ``C_ab`` maps
frame ``b`` to frame ``a``, quaternions scalar-last ``[x, y, z, w]`` as in
:class:`scipy.spatial.transform.Rotation`.

Every constructor validates shapes, finiteness and monotonic time and raises
:class:`gino.errors.InputError` naming the field; readers catch problems earlier and name
file and line.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Literal

import numpy as np

from .errors import InputError

ImuKind = Literal["rate", "increment"]

#: RTKLIB quality flags, used for GNSS solutions of every format.
Q_FIX, Q_FLOAT, Q_SBAS, Q_DGPS, Q_SINGLE, Q_PPP = 1, 2, 3, 4, 5, 6
Q_UNKNOWN = 0


def _array(name: str, value, shape_tail: tuple[int, ...], n: int | None = None,
           finite: bool = True, dtype=np.float64) -> np.ndarray:
    """Return ``value`` as a read-only C-contiguous array, checking its shape."""
    arr = np.ascontiguousarray(value, dtype=dtype)
    if arr.ndim != 1 + len(shape_tail) or arr.shape[1:] != shape_tail:
        want = "(n" + "".join(f", {d}" for d in shape_tail) + ")"
        raise InputError(f"{name} must have shape {want}, got {arr.shape}")
    if n is not None and arr.shape[0] != n:
        raise InputError(f"{name} has {arr.shape[0]} rows, expected {n} (one per epoch)")
    if finite and dtype == np.float64 and not np.all(np.isfinite(arr)):
        bad = int(np.argwhere(~np.isfinite(arr.reshape(arr.shape[0], -1)))[0, 0])
        raise InputError(f"{name} holds NaN or infinite values (first at row {bad})")
    arr.setflags(write=False)
    return arr


def _read_only(arr: np.ndarray) -> np.ndarray:
    """``arr``, made read-only.  Derived IMU arrays are read-only like the stored ones, so a
    compiled kernel sees the same array types whether the file held rates or increments
    (numba compiles a kernel again for each combination of read-only and writable
    arguments: a whole second set of the engine's kernels on the first real run after the
    sample)."""
    arr.setflags(write=False)
    return arr


def _optional(name, value, shape_tail, n, finite=True):
    return None if value is None else _array(name, value, shape_tail, n, finite)


def _seconds(t: float) -> str:
    """A time for a message: microseconds, or 7 digits when it is beyond any clock."""
    return f"{t:.6f}" if abs(t) < 1e12 else f"{t:.7g}"


def _time(name: str, value, strictly: bool = True) -> np.ndarray:
    t = _array(name, value, ())
    if t.size >= 2:
        d = np.diff(t)
        bad = np.flatnonzero(d <= 0) if strictly else np.flatnonzero(d < 0)
        if bad.size:
            i = int(bad[0]) + 1
            raise InputError(
                f"{name} must increase: row {i} has t={_seconds(t[i])} s after "
                f"t={_seconds(t[i - 1])} s")
    return t


@dataclass(frozen=True, eq=False)
class ImuData:
    """Strapdown IMU samples in the body frame.

    Attributes
    ----------
    time_s : (n,) float64
        Sample times, strictly increasing, seconds on the run's clock.  For increments,
        row ``k`` covers the interval ``(time_s[k-1], time_s[k]]``.
    gyro : (n, 3) float64
        Angular rate of the body w.r.t. inertial space in rad/s (``kind="rate"``) or angle
        increment in rad (``kind="increment"``).
    accel : (n, 3) float64
        Specific force in m/s^2 (``kind="rate"``) or velocity increment in m/s
        (``kind="increment"``).
    kind : {"rate", "increment"}
    temperature_c : (n,) float64 or None
        Sensor temperature in degrees Celsius.
    source : str
        Where the data came from (a file name), used in messages.
    """

    time_s: np.ndarray
    gyro: np.ndarray
    accel: np.ndarray
    kind: ImuKind = "increment"
    temperature_c: np.ndarray | None = None
    source: str = ""

    def __post_init__(self):
        t = _time("ImuData.time_s", self.time_s)
        if t.size < 2:
            raise InputError(f"ImuData needs at least 2 samples, got {t.size}")
        object.__setattr__(self, "time_s", t)
        object.__setattr__(self, "gyro", _array("ImuData.gyro", self.gyro, (3,), t.size))
        object.__setattr__(self, "accel", _array("ImuData.accel", self.accel, (3,), t.size))
        object.__setattr__(self, "temperature_c",
                           _optional("ImuData.temperature_c", self.temperature_c, (), t.size))
        if self.kind not in ("rate", "increment"):
            raise InputError(f"ImuData.kind must be 'rate' or 'increment', got {self.kind!r}")

    def __len__(self) -> int:
        return self.time_s.size

    @property
    def dt_s(self) -> np.ndarray:
        """(n,) interval of each sample; the first gets the median interval."""
        d = np.diff(self.time_s)
        return np.concatenate(([np.median(d)], d))

    @property
    def rate_hz(self) -> float:
        """Nominal sample rate from the median interval."""
        return float(1.0 / np.median(np.diff(self.time_s)))

    def rates(self) -> tuple[np.ndarray, np.ndarray]:
        """Angular rate (rad/s) and specific force (m/s^2), each (n, 3), read-only."""
        if self.kind == "rate":
            return self.gyro, self.accel
        dt = self.dt_s[:, None]
        return _read_only(self.gyro / dt), _read_only(self.accel / dt)

    def increments(self) -> tuple[np.ndarray, np.ndarray]:
        """Angle (rad) and velocity (m/s) increments, each (n, 3), read-only."""
        if self.kind == "increment":
            return self.gyro, self.accel
        dt = self.dt_s[:, None]
        return _read_only(self.gyro * dt), _read_only(self.accel * dt)

    def as_kind(self, kind: ImuKind) -> "ImuData":
        """The same samples as rates or as increments."""
        if kind == self.kind:
            return self
        g, a = self.rates() if kind == "rate" else self.increments()
        return replace(self, gyro=g, accel=a, kind=kind)

    def select(self, mask_or_slice) -> "ImuData":
        """A subset of the samples (boolean mask, index array or slice)."""
        tc = None if self.temperature_c is None else self.temperature_c[mask_or_slice]
        return replace(self, time_s=self.time_s[mask_or_slice], gyro=self.gyro[mask_or_slice],
                       accel=self.accel[mask_or_slice], temperature_c=tc)

    def between(self, t0: float, t1: float) -> "ImuData":
        """Samples with ``t0 <= time_s <= t1``."""
        i0 = np.searchsorted(self.time_s, t0, side="left")
        i1 = np.searchsorted(self.time_s, t1, side="right")
        return self.select(slice(int(i0), int(i1)))


@dataclass(frozen=True, eq=False)
class GnssData:
    """Position solutions of one GNSS antenna.

    Attributes
    ----------
    time_s : (m,) float64
        Epochs, strictly increasing, on the run's clock.
    llh : (m, 3) float64
        Geodetic latitude (rad), longitude (rad), ellipsoidal height (m) of the antenna
        phase centre (WGS84).
    sd_ned_m : (m, 3) float64
        1-sigma position uncertainty north, east, down in metres, all > 0.
    quality : (m,) int64
        RTKLIB quality flag (1 fix, 2 float, 3 sbas, 4 dgps, 5 single, 6 ppp, 0 unknown).
    vel_ned_mps : (m, 3) float64 or None
        Antenna velocity north, east, down (m/s) when the file has it.
    sd_vel_ned_mps : (m, 3) float64 or None
        Its 1-sigma uncertainty (m/s).
    num_sats : (m,) int64 or None
        Number of satellites.
    lever_arm_b : (3,) float64
        Antenna phase centre in the IMU body frame (m), from the run file.
    name : str
        Antenna name (``"ant1"`` ...) used in reports.
    source : str
        File name, used in messages.
    """

    time_s: np.ndarray
    llh: np.ndarray
    sd_ned_m: np.ndarray
    quality: np.ndarray | None = None
    vel_ned_mps: np.ndarray | None = None
    sd_vel_ned_mps: np.ndarray | None = None
    num_sats: np.ndarray | None = None
    lever_arm_b: np.ndarray = field(default_factory=lambda: np.zeros(3))
    name: str = "ant1"
    source: str = ""

    def __post_init__(self):
        t = _time("GnssData.time_s", self.time_s)
        n = t.size
        if n < 1:
            raise InputError("GnssData needs at least one epoch")
        object.__setattr__(self, "time_s", t)
        object.__setattr__(self, "llh", _array("GnssData.llh", self.llh, (3,), n))
        sd = _array("GnssData.sd_ned_m", self.sd_ned_m, (3,), n)
        if np.any(sd <= 0):
            i = int(np.argwhere(sd <= 0)[0, 0])
            raise InputError(f"GnssData.sd_ned_m must be > 0: row {i} has {sd[i].tolist()}")
        object.__setattr__(self, "sd_ned_m", sd)
        q = np.zeros(n, np.int64) if self.quality is None else self.quality
        object.__setattr__(self, "quality", _array("GnssData.quality", q, (), n, dtype=np.int64))
        if self.num_sats is not None:
            object.__setattr__(self, "num_sats",
                               _array("GnssData.num_sats", self.num_sats, (), n, dtype=np.int64))
        object.__setattr__(self, "vel_ned_mps",
                           _optional("GnssData.vel_ned_mps", self.vel_ned_mps, (3,), n))
        svel = _optional("GnssData.sd_vel_ned_mps", self.sd_vel_ned_mps, (3,), n)
        if svel is not None and np.any(svel <= 0):
            raise InputError("GnssData.sd_vel_ned_mps must be > 0")
        object.__setattr__(self, "sd_vel_ned_mps", svel)
        lever = np.array(self.lever_arm_b, dtype=np.float64).reshape(-1)
        if lever.shape != (3,) or not np.all(np.isfinite(lever)):
            raise InputError(f"GnssData.lever_arm_b must be 3 finite numbers, got {lever}")
        lever.setflags(write=False)
        object.__setattr__(self, "lever_arm_b", lever)

    def __len__(self) -> int:
        return self.time_s.size

    def select(self, mask_or_slice) -> "GnssData":
        """A subset of the epochs (boolean mask, index array or slice)."""
        def pick(a):
            return None if a is None else a[mask_or_slice]
        return replace(self, time_s=self.time_s[mask_or_slice], llh=self.llh[mask_or_slice],
                       sd_ned_m=self.sd_ned_m[mask_or_slice], quality=self.quality[mask_or_slice],
                       vel_ned_mps=pick(self.vel_ned_mps),
                       sd_vel_ned_mps=pick(self.sd_vel_ned_mps), num_sats=pick(self.num_sats))

    def pos_e(self) -> np.ndarray:
        """(m, 3) ECEF position of the antenna (m)."""
        from .earth import llh_to_ecef
        return llh_to_ecef(self.llh)


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Position, velocity and attitude of the IMU body frame over time.

    Attributes
    ----------
    time_s : (n,) float64
        Epochs, strictly increasing.
    llh : (n, 3) float64
        Latitude (rad), longitude (rad), ellipsoidal height (m) of the IMU body origin.
    vel_n : (n, 3) float64
        Velocity north, east, down (m/s).
    q_nb : (n, 4) float64
        Attitude of the body frame w.r.t. local NED, scalar-last unit quaternion.
    sd_ned_m : (n, 3) float64 or None
        1-sigma position north, east, down (m).
    sd_vel_ned_mps : (n, 3) float64 or None
        1-sigma velocity (m/s).
    sd_rpy_rad : (n, 3) float64 or None
        1-sigma roll, pitch, heading (rad) (attitude error as small NED rotation angles).
    cov : (n, 9, 9) float64 or None
        Optional full covariance of [pos NED (m), vel NED (m/s), attitude NED (rad)].
    name : str
        Label for plots and reports.
    """

    time_s: np.ndarray
    llh: np.ndarray
    vel_n: np.ndarray
    q_nb: np.ndarray
    sd_ned_m: np.ndarray | None = None
    sd_vel_ned_mps: np.ndarray | None = None
    sd_rpy_rad: np.ndarray | None = None
    cov: np.ndarray | None = None
    name: str = ""

    def __post_init__(self):
        t = _time("Trajectory.time_s", self.time_s)
        n = t.size
        object.__setattr__(self, "time_s", t)
        object.__setattr__(self, "llh", _array("Trajectory.llh", self.llh, (3,), n))
        object.__setattr__(self, "vel_n", _array("Trajectory.vel_n", self.vel_n, (3,), n))
        q = np.array(self.q_nb, dtype=np.float64)
        if q.ndim != 2 or q.shape != (n, 4):
            raise InputError(f"Trajectory.q_nb must have shape ({n}, 4), got {q.shape}")
        norm = np.sqrt(np.einsum("ij,ij->i", q, q))
        if not np.all(np.isfinite(norm)) or np.any(np.abs(norm - 1.0) > 1e-6):
            raise InputError("Trajectory.q_nb must hold unit quaternions")
        q /= norm[:, None]          # q is this trajectory's own copy: no second one
        object.__setattr__(self, "q_nb", _array("Trajectory.q_nb", q, (4,), n))
        for name in ("sd_ned_m", "sd_vel_ned_mps", "sd_rpy_rad"):
            object.__setattr__(self, name,
                               _optional(f"Trajectory.{name}", getattr(self, name), (3,), n))
        if self.cov is not None:
            object.__setattr__(self, "cov", _array("Trajectory.cov", self.cov, (9, 9), n))

    def __len__(self) -> int:
        return self.time_s.size

    @property
    def rpy_rad(self) -> np.ndarray:
        """(n, 3) roll, pitch, heading (rad), heading in [0, 2 pi)."""
        from .rotation import quat_to_rpy
        return quat_to_rpy(self.q_nb)

    def select(self, mask_or_slice) -> "Trajectory":
        """A subset of the epochs (boolean mask, index array or slice)."""
        def pick(a):
            return None if a is None else a[mask_or_slice]
        return replace(self, time_s=self.time_s[mask_or_slice], llh=self.llh[mask_or_slice],
                       vel_n=self.vel_n[mask_or_slice], q_nb=self.q_nb[mask_or_slice],
                       sd_ned_m=pick(self.sd_ned_m), sd_vel_ned_mps=pick(self.sd_vel_ned_mps),
                       sd_rpy_rad=pick(self.sd_rpy_rad), cov=pick(self.cov))


@dataclass(frozen=True)
class StaticWindow:
    """A stationary interval of the record.

    Attributes
    ----------
    start_s, end_s : float
        Interval on the run's clock, ``start_s < end_s``.
    label : str
        Free label; for six-face calibration the face (``"x+"``, ``"x-"``, ... meaning the
        body axis that points up).
    """

    start_s: float
    end_s: float
    label: str = ""

    def __post_init__(self):
        if not (np.isfinite(self.start_s) and np.isfinite(self.end_s)):
            raise InputError("StaticWindow bounds must be finite")
        if not self.start_s < self.end_s:
            raise InputError(
                f"StaticWindow start_s ({self.start_s}) must be before end_s ({self.end_s})")

    @property
    def duration_s(self) -> float:
        return float(self.end_s - self.start_s)


@dataclass(frozen=True)
class ImuErrorModel:
    """1-sigma error model of an IMU, SI units, per axis as (3,) arrays or scalars.

    Attributes
    ----------
    gyro_bias_rps : float
        Turn-on gyro bias (rad/s).
    gyro_arw_rad_sqrts : float
        Angle random walk, white rate noise density (rad/s/sqrt(Hz) = rad/sqrt(s)).
    gyro_bias_instability_rps : float
        Std of the first-order Gauss-Markov in-run bias (rad/s).
    gyro_bias_corr_time_s : float
        Its correlation time (s); ``inf`` means random walk of the same steady std is not
        defined, so a random walk is used with the density ``instability/sqrt(T)``.
    gyro_scale : float
        Turn-on scale-factor error (dimensionless).
    accel_bias_mps2, accel_vrw_mps_sqrts, accel_bias_instability_mps2,
    accel_bias_corr_time_s, accel_scale :
        The same for the accelerometers (m/s^2, m/s/sqrt(s), m/s^2, s, -).
    gyro_misalignment_rad, accel_misalignment_rad : float
        1-sigma axis non-orthogonality/misalignment (rad): drawn by the simulator, and an
        error the estimators do not estimate but account for (the eskf's consider
        covariance, the thesis engines' turn noise, the alignments' sigmas).
    gyro_quantization_rad, accel_quantization_mps : float
        Increment quantum (rad, m/s); 0 = none.
    gyro_temp_coeff_rps_per_c, accel_temp_coeff_mps2_per_c : float
        Temperature sensitivity of the bias (per degree Celsius).
    outlier_rate_hz : float
        Mean rate of spikes in the simulated output; 0 = none.
    gyro_range_rps, accel_range_mps2 : float
        Measurement range of the sensors (largest rate a gyro or accelerometer axis can
        output, rad/s and m/s^2); ``inf`` = unknown.  A sample beyond it is a spike.
    name : str
        Grade name (``"tactical"`` ...).
    """

    gyro_bias_rps: float = 0.0
    gyro_arw_rad_sqrts: float = 0.0
    gyro_bias_instability_rps: float = 0.0
    gyro_bias_corr_time_s: float = 3600.0
    gyro_scale: float = 0.0
    accel_bias_mps2: float = 0.0
    accel_vrw_mps_sqrts: float = 0.0
    accel_bias_instability_mps2: float = 0.0
    accel_bias_corr_time_s: float = 3600.0
    accel_scale: float = 0.0
    gyro_misalignment_rad: float = 0.0
    accel_misalignment_rad: float = 0.0
    gyro_quantization_rad: float = 0.0
    accel_quantization_mps: float = 0.0
    gyro_temp_coeff_rps_per_c: float = 0.0
    accel_temp_coeff_mps2_per_c: float = 0.0
    outlier_rate_hz: float = 0.0
    gyro_range_rps: float = math.inf
    accel_range_mps2: float = math.inf
    name: str = ""

    def __post_init__(self):
        for f in fields(self):
            if f.name == "name":
                continue
            v = getattr(self, f.name)
            if not isinstance(v, (int, float, np.floating, np.integer)) or v < 0 or np.isnan(v):
                raise InputError(f"ImuErrorModel.{f.name} must be a number >= 0, got {v!r}")
        for f in ("gyro_bias_corr_time_s", "accel_bias_corr_time_s"):
            if getattr(self, f) <= 0:
                raise InputError(f"ImuErrorModel.{f} must be > 0")

    def replace(self, **changes) -> "ImuErrorModel":
        return replace(self, **changes)


@dataclass(frozen=True, eq=False)
class InitialState:
    """Navigation state at the start of processing, with its uncertainty.

    Attributes
    ----------
    time_s : float
        Epoch of the state.
    llh : (3,) float64
        Latitude, longitude (rad), height (m) of the IMU body origin.
    vel_n : (3,) float64
        Velocity NED (m/s).
    q_nb : (4,) float64
        Attitude, scalar-last quaternion of C_nb.
    sd_ned_m : (3,) float64
        1-sigma position NED (m).
    sd_vel_ned_mps : (3,) float64
        1-sigma velocity NED (m/s).
    sd_rpy_rad : (3,) float64
        1-sigma roll, pitch, heading (rad); ``inf`` heading means "not determined".
    method : str
        Alignment method that produced it.
    warnings : tuple of str
        Anything the surveyor should know about its quality.
    """

    time_s: float
    llh: np.ndarray
    vel_n: np.ndarray
    q_nb: np.ndarray
    sd_ned_m: np.ndarray
    sd_vel_ned_mps: np.ndarray
    sd_rpy_rad: np.ndarray
    method: str = "given"
    warnings: tuple[str, ...] = ()

    def __post_init__(self):
        for name, size in (("llh", 3), ("vel_n", 3), ("q_nb", 4), ("sd_ned_m", 3),
                           ("sd_vel_ned_mps", 3), ("sd_rpy_rad", 3)):
            a = np.array(getattr(self, name), dtype=np.float64).reshape(-1)
            if a.shape != (size,):
                raise InputError(f"InitialState.{name} must have {size} elements, got {a.shape}")
            if name.startswith("sd_"):
                if np.any(np.isnan(a)) or np.any(a < 0):
                    raise InputError(f"InitialState.{name} must be >= 0, got {a.tolist()}")
            elif not np.all(np.isfinite(a)):
                raise InputError(f"InitialState.{name} must be finite, got {a.tolist()}")
            if name == "q_nb":
                a = a / np.linalg.norm(a)
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        object.__setattr__(self, "time_s", float(self.time_s))
        object.__setattr__(self, "warnings", tuple(self.warnings))

    @property
    def rpy_rad(self) -> np.ndarray:
        from .rotation import quat_to_rpy
        return quat_to_rpy(self.q_nb)
