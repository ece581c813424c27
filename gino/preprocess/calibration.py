"""Six-face calibration (thesis §6.2) and the calibration applied before processing.

The IMU is levelled on each of its six faces.  With body axis ``k`` pointing up an
accelerometer that measures specific force reads ``A_up = b + (1+s) g`` and, pointing down,
``A_down = b - (1+s) g`` (the thesis writes the signs for a sensor that reports gravity;
bias and scale come out the same), so

    b = (A_up + A_down) / 2,        1 + s = (A_up - A_down) / (2 g)

with ``g`` the local normal gravity.  The gyros see the vertical Earth rate:
``Omega_up = b + (1+s) w_e sin(phi)``, ``Omega_down = b - (1+s) w_e sin(phi)``.  The gyro
scale is only reported when its standard deviation is small enough: for a MEMS unit such
as the IMU400CC the Earth rate is hidden in the noise and only the bias is estimated.
For pulse outputs the same means give ``A = (A_pulses - b) * s`` with ``s`` in SI units per
pulse.

Every estimate carries a 1-sigma from the window statistics: the standard error of a
window mean comes from batch means (the window cut in blocks), which stays honest for
coloured noise, combined with the grade's bias instability when an error model is given.

A calibration is applied as ``calibrated = M @ (raw - b)`` per sensor
(:class:`Calibration`); ``[imu.calibration]`` stores it either in display units
(``accel_bias_mgal``, ``accel_scale_ppm``, ``gyro_bias_deg_h``, ``gyro_scale_ppm``: the
model ``raw = b + (1 + s) true``) or as a raw bias and matrix (``accel_bias_raw``,
``accel_matrix``, ``gyro_bias_raw``, ``gyro_matrix``) for pulse/count outputs and the
multi-position calibration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..earth import OMEGA_E, gravity_n
from ..errors import InputError
from ..types import ImuData, ImuErrorModel, StaticWindow
from ..units import DEG_H, MGAL, PPM
from ..settings import Options, Vec3, declare, setting
from ..settings.check import fail
from .static import window_slices

FACES = ("x+", "x-", "y+", "y-", "z+", "z-")


def mean_and_sigma(x: np.ndarray, blocks: int = 10) -> tuple[np.ndarray, np.ndarray]:
    """Mean of ``x`` (n, k) and its standard error from ``blocks`` batch means."""
    x = np.asarray(x, dtype=np.float64)
    n = x.shape[0]
    m = x.mean(axis=0)
    nb = min(blocks, n // 2)
    if nb < 2:
        return m, np.full(m.shape, np.inf)
    size = n // nb
    bm = x[:nb * size].reshape(nb, size, *x.shape[1:]).mean(axis=1)
    return m, bm.std(axis=0, ddof=1) / math.sqrt(nb)


def assign_faces(imu: ImuData, windows) -> list[StaticWindow]:
    """Label each window with the body axis that points up (``"x+"`` ... ``"z-"``).

    The axis is the one with the largest mean specific force; its sign gives up (+) or
    down (-).  Windows whose label is already a face are kept as the user set them.
    """
    _, accel = imu.rates()
    out = []
    for w, sl in zip(windows, window_slices(imu.time_s, windows)):
        if w.label in FACES:
            out.append(w)
            continue
        if sl.stop - sl.start < 2:
            raise InputError(f"static window {w.start_s:.3f}-{w.end_s:.3f} s holds no IMU samples")
        m = accel[sl].mean(axis=0)
        k = int(np.argmax(np.abs(m)))
        out.append(replace(w, label="xyz"[k] + ("+" if m[k] > 0 else "-")))
    return out


@dataclass(frozen=True)
class Calibration:
    """Per-sensor affine calibration ``calibrated = matrix @ (raw - bias)``.

    Attributes
    ----------
    accel_bias, gyro_bias : (3,) float64
        In the raw rate units of the data as read.
    accel_matrix, gyro_matrix : (3, 3) float64
        Raw rate units to SI (m/s^2, rad/s).
    accel_bias_sd, gyro_bias_sd, accel_scale_sd, gyro_scale_sd : (3,) float64 or None
        1-sigma of the estimates (``nan`` where not estimated).
    method : str
        Where it came from (``"six-face"``, ``"multi-position"``, ``"given"``).
    messages : tuple of str
        What the surveyor should know (e.g. "gyro scale not resolved").
    stats : dict
        Extra numbers of the estimation (RMS before/after ...).
    """

    accel_bias: np.ndarray = field(default_factory=lambda: np.zeros(3))
    accel_matrix: np.ndarray = field(default_factory=lambda: np.eye(3))
    gyro_bias: np.ndarray = field(default_factory=lambda: np.zeros(3))
    gyro_matrix: np.ndarray = field(default_factory=lambda: np.eye(3))
    accel_bias_sd: np.ndarray | None = None
    accel_scale_sd: np.ndarray | None = None
    gyro_bias_sd: np.ndarray | None = None
    gyro_scale_sd: np.ndarray | None = None
    method: str = "given"
    pulses: bool = False
    messages: tuple = ()
    stats: dict = field(default_factory=dict)

    def apply(self, imu: ImuData) -> ImuData:
        """``imu`` calibrated (same kind as the input)."""
        gyro, accel = imu.rates()
        g = (gyro - self.gyro_bias) @ self.gyro_matrix.T
        a = (accel - self.accel_bias) @ self.accel_matrix.T
        return replace(imu, gyro=g, accel=a, kind="rate").as_kind(imu.kind)

    def _diagonal(self, m: np.ndarray) -> bool:
        return bool(np.allclose(m, np.diag(np.diag(m)), rtol=0, atol=0))

    def to_table(self) -> dict:
        """The ``[imu.calibration]`` table (what :func:`parse_calibration` reads back)."""
        t: dict = {"method": self.method}
        si = (not self.pulses and self._diagonal(self.accel_matrix)
              and self._diagonal(self.gyro_matrix))
        if si:
            t["accel_bias_mgal"] = (self.accel_bias / MGAL).tolist()
            t["accel_scale_ppm"] = ((1.0 / np.diag(self.accel_matrix) - 1.0) / PPM).tolist()
            t["gyro_bias_deg_h"] = (self.gyro_bias / DEG_H).tolist()
            t["gyro_scale_ppm"] = ((1.0 / np.diag(self.gyro_matrix) - 1.0) / PPM).tolist()
        else:
            t["accel_bias_raw"] = self.accel_bias.tolist()
            t["accel_matrix"] = self.accel_matrix.tolist()
            t["gyro_bias_raw"] = self.gyro_bias.tolist()
            t["gyro_matrix"] = self.gyro_matrix.tolist()
        sds = {}
        for name, v, unit in (("accel_bias_sd", self.accel_bias_sd, 1.0 if self.pulses else MGAL),
                              ("accel_scale_sd", self.accel_scale_sd, PPM),
                              ("gyro_bias_sd", self.gyro_bias_sd, 1.0 if self.pulses else DEG_H),
                              ("gyro_scale_sd", self.gyro_scale_sd, PPM)):
            if v is not None and si:
                suffix = {"accel_bias_sd": "mgal", "gyro_bias_sd": "deg_h"}.get(name, "ppm")
                sds[f"{name}_{suffix}"] = [None if not np.isfinite(e) else float(e / unit) for e in v]
        # TOML has no null: leave out what was not estimated
        for k, v in sds.items():
            if all(e is not None for e in v):
                t[k] = v
        return t


_VALUE = dict(lo=-1.0e12, hi=1.0e12)
_SD = dict(lo=0.0, hi=1.0e12)


@declare("imu.calibration")
class CalibrationTable(Options):
    """``[imu.calibration]``: the result of a calibration (``gino calibrate``, the GUI's
    Calibration tab) applied before processing.  Per sensor either the display-unit form
    (``*_bias_*`` and ``*_scale_ppm``, model ``raw = b + (1 + s) true``) or the raw form
    (``*_bias_raw`` and ``*_matrix``, ``true = M (raw - b)``), not both."""

    method: str = setting("given", gui=False, help="how it was obtained (six-face, "
                                                   "multi-position, given)")
    accel_bias_mgal: Vec3 | None = setting(None, unit="mGal", **_VALUE,
                                           label="Accelerometer bias")
    accel_scale_ppm: Vec3 | None = setting(None, unit="ppm", **_VALUE,
                                           label="Accelerometer scale error")
    gyro_bias_deg_h: Vec3 | None = setting(None, unit="deg/h", **_VALUE, label="Gyro bias")
    gyro_scale_ppm: Vec3 | None = setting(None, unit="ppm", **_VALUE,
                                          label="Gyro scale error")
    accel_bias_raw: Vec3 | None = setting(None, **_VALUE, gui=False,
                                          help="accelerometer bias in the file's unit")
    accel_matrix: tuple | None = setting(None, kind="matrix3", gui=False,
                                         help="accelerometer scale and misalignment matrix")
    gyro_bias_raw: Vec3 | None = setting(None, **_VALUE, gui=False,
                                         help="gyro bias in the file's unit")
    gyro_matrix: tuple | None = setting(None, kind="matrix3", gui=False,
                                        help="gyro scale and misalignment matrix")
    accel_bias_sd_mgal: Vec3 | None = setting(None, unit="mGal", **_SD, gui=False,
                                              help="1-sigma of the accelerometer bias")
    accel_scale_sd_ppm: Vec3 | None = setting(None, unit="ppm", **_SD, gui=False,
                                              help="1-sigma of the accelerometer scale error")
    gyro_bias_sd_deg_h: Vec3 | None = setting(None, unit="deg/h", **_SD, gui=False,
                                              help="1-sigma of the gyro bias")
    gyro_scale_sd_ppm: Vec3 | None = setting(None, unit="ppm", **_SD, gui=False,
                                             help="1-sigma of the gyro scale error")

    def check(self, where: str) -> None:
        for name, bias_key in (("accel", "accel_bias_mgal"), ("gyro", "gyro_bias_deg_h")):
            si = [k for k in (bias_key, f"{name}_scale_ppm") if getattr(self, k) is not None]
            raw = [k for k in (f"{name}_bias_raw", f"{name}_matrix")
                   if getattr(self, k) is not None]
            if si and raw:
                fail(f"{where}.{raw[0]}", f"give either {', '.join(si)} or the raw form "
                                          f"({name}_bias_raw, {name}_matrix), not both")
            scale = getattr(self, f"{name}_scale_ppm")
            if scale is not None and any(1.0 + x * PPM <= 0 for x in scale):
                fail(f"{where}.{name}_scale_ppm", "a scale error of -1e6 ppm or less is not "
                                                  "a scale")

    def to_calibration(self) -> Calibration:
        out = {}
        for name, bias_key, unit in (("accel", "accel_bias_mgal", MGAL),
                                     ("gyro", "gyro_bias_deg_h", DEG_H)):
            raw_bias, matrix = getattr(self, f"{name}_bias_raw"), getattr(self, f"{name}_matrix")
            if raw_bias is not None or matrix is not None:
                out[f"{name}_bias"] = np.zeros(3) if raw_bias is None else np.array(raw_bias)
                out[f"{name}_matrix"] = np.eye(3) if matrix is None else np.array(matrix)
            else:
                bias, scale = getattr(self, bias_key), getattr(self, f"{name}_scale_ppm")
                out[f"{name}_bias"] = (np.zeros(3) if bias is None else np.array(bias)) * unit
                s = (np.zeros(3) if scale is None else np.array(scale)) * PPM
                out[f"{name}_matrix"] = np.diag(1.0 / (1.0 + s))
        return Calibration(method=self.method, **out)


def parse_calibration(table: dict | None) -> Calibration | None:
    """Validate ``[imu.calibration]``; None when absent or empty (keys:
    :class:`CalibrationTable`)."""
    if not table:
        return None
    return CalibrationTable.from_table(table, "imu.calibration").to_calibration()


def local_gravity(lat_rad: float, h_m: float = 0.0) -> float:
    """Magnitude of normal gravity (m/s^2) at a latitude and height."""
    return float(np.linalg.norm(gravity_n(lat_rad, h_m)))


def six_face(imu: ImuData, windows, lat_rad: float, h_m: float = 0.0,
             error_model: ImuErrorModel | None = None, pulses: bool = False,
             max_gyro_scale_sd: float = 0.01) -> Calibration:
    """Bias and scale of each axis from six static windows, one per face.

    Parameters
    ----------
    imu : ImuData
        The calibration session (rates as read: SI, or pulses with ``pulses=True``).
    windows : sequence of StaticWindow
        The static windows; their faces are assigned by :func:`assign_faces` unless the
        label is already a face.  Several windows on one face are pooled.
    lat_rad, h_m : float
        Where the session took place (for local gravity and the vertical Earth rate).
    error_model : ImuErrorModel, optional
        The grade; its bias instabilities enter the sigma of the window means.
    pulses : bool
        Output in pulses: the result is ``A = (A_pulses - b) * s``.
    max_gyro_scale_sd : float
        The gyro scale is only estimated when its 1-sigma is below this (dimensionless).
    """
    labelled = assign_faces(imu, windows)
    missing = [f for f in FACES if f not in {w.label for w in labelled}]
    if missing:
        raise InputError(f"six-face calibration needs a static window on every face; missing "
                         f"{', '.join(missing)} (labels give the body axis pointing up)")
    gyro, accel = imu.rates()
    g = local_gravity(lat_rad, h_m)
    w_up = OMEGA_E * math.sin(lat_rad)
    # the in-run bias wanders between faces: its std enters every window mean
    g_instab = 0.0 if error_model is None else error_model.gyro_bias_instability_rps
    a_instab = 0.0 if error_model is None else error_model.accel_bias_instability_mps2
    means = {}
    for face in FACES:
        sls = [sl for w, sl in zip(labelled, window_slices(imu.time_s, labelled)) if w.label == face]
        idx = np.concatenate([np.arange(sl.start, sl.stop) for sl in sls])
        ma, sa = mean_and_sigma(accel[idx])
        mg, sg = mean_and_sigma(gyro[idx])
        means[face] = (ma, np.sqrt(sa ** 2 + a_instab ** 2), mg, np.sqrt(sg ** 2 + g_instab ** 2))
    ab, asd, ak, aksd = (np.zeros(3) for _ in range(4))
    gb, gbsd, gk, gksd = (np.zeros(3) for _ in range(4))
    for k, axis in enumerate("xyz"):
        ua, usa, ug, usg = means[axis + "+"]
        da, dsa, dg, dsg = means[axis + "-"]
        ab[k] = 0.5 * (ua[k] + da[k])
        asd[k] = 0.5 * math.hypot(usa[k], dsa[k])
        ak[k] = (ua[k] - da[k]) / (2.0 * g)          # (1 + s), or pulses per m/s^2
        aksd[k] = math.hypot(usa[k], dsa[k]) / (2.0 * g)
        gb[k] = 0.5 * (ug[k] + dg[k])
        gbsd[k] = 0.5 * math.hypot(usg[k], dsg[k])
        gk[k] = (ug[k] - dg[k]) / (2.0 * w_up) if w_up != 0 else np.nan
        gksd[k] = math.hypot(usg[k], dsg[k]) / (2.0 * abs(w_up)) if w_up != 0 else np.inf
    messages = []
    # the scale's sigma relative to the nominal scale: dimensionless for SI output
    rel_gyro_sd = gksd / np.abs(gk) if pulses else gksd
    gyro_resolved = bool(np.all(rel_gyro_sd <= max_gyro_scale_sd))
    if not gyro_resolved:
        messages.append(
            f"gyro scale factor not estimated: the vertical Earth rate w_e sin(phi) = "
            f"{w_up / DEG_H:.2f} deg/h is hidden in the gyro noise (the scale would have a "
            f"1-sigma of {np.max(rel_gyro_sd) * 100:.3g} %); only the gyro bias is calibrated")
    # SI output: sigma of s (dimensionless); pulses: sigma of s = 1/k in SI per pulse
    accel_scale_sd = aksd / ak ** 2 if pulses else aksd
    gyro_matrix = np.diag(1.0 / gk) if gyro_resolved else np.eye(3)
    if gyro_resolved:
        gyro_scale_sd = gksd / gk ** 2 if pulses else gksd
    else:
        gyro_scale_sd = np.full(3, np.nan)
    accel_matrix = np.diag(1.0 / ak)
    return Calibration(accel_bias=ab, accel_matrix=accel_matrix, gyro_bias=gb,
                       gyro_matrix=gyro_matrix, accel_bias_sd=asd, accel_scale_sd=accel_scale_sd,
                       gyro_bias_sd=gbsd, gyro_scale_sd=gyro_scale_sd, method="six-face",
                       pulses=pulses, messages=tuple(messages),
                       stats={"gravity_mps2": g, "earth_rate_up_rps": w_up,
                              "gyro_scale_resolved": gyro_resolved,
                              "faces": {w.label: [w.start_s, w.end_s] for w in labelled}})
