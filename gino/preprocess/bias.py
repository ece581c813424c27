"""Systematic bias as a polynomial of time or temperature (thesis §5).

In the static windows the sensor output is bias plus noise (plus, for gyros, the Earth
rate and, for accelerometers, gravity: a constant per window that the polynomial absorbs,
so use this on gyros whose bias dwarfs the Earth rate, or on records at one attitude).
Per axis, the samples inside the windows are fitted by least squares with polynomials of
increasing degree; the degree is chosen by a nested F-test (the added coefficient must be
significant at ``alpha``) or by Akaike's criterion, up to ``max_degree``.  The fitted
polynomial is then evaluated over the whole record and subtracted.

The variable is centred and scaled (``u = (x - x0) / x_scale``) for conditioning; the
coefficients refer to ``u``, lowest power first.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from scipy.special import fdtrc

from ..errors import InputError, RunFileError
from ..types import ImuData
from ..units import DEG_H, MGAL
from ._keys import check_keys, get_choice, get_float, get_int, get_sensors
from .static import window_mask

VARIABLES = ("time", "temperature")
TESTS = ("f-test", "aic")


@dataclass(frozen=True)
class Polynomial:
    """One fitted polynomial ``y = sum_k coeffs[k] * u^k`` with ``u = (x - x0) / x_scale``.

    Attributes
    ----------
    coeffs : (d+1,) float64
        Coefficients, lowest power first, in the unit of ``y``.
    cov : (d+1, d+1) float64
        Their covariance (a-posteriori variance factor from the residuals).
    x0, x_scale : float
        Centring and scaling of the variable.
    sigma0 : float
        Standard deviation of the residuals (unit of ``y``).
    n : int
        Number of samples fitted.
    """

    coeffs: np.ndarray
    cov: np.ndarray
    x0: float
    x_scale: float
    sigma0: float = 0.0
    n: int = 0

    @property
    def degree(self) -> int:
        return self.coeffs.size - 1

    def design(self, x) -> np.ndarray:
        u = (np.asarray(x, dtype=np.float64) - self.x0) / self.x_scale
        return np.vander(u, self.coeffs.size, increasing=True)

    def __call__(self, x) -> np.ndarray:
        return self.design(x) @ self.coeffs

    def sigma(self, x) -> np.ndarray:
        """1-sigma of the fitted value at ``x``."""
        a = self.design(x)
        return np.sqrt(np.einsum("ij,jk,ik->i", a, self.cov, a))


def _lsq(a: np.ndarray, y: np.ndarray):
    coeffs, *_ = np.linalg.lstsq(a, y, rcond=None)
    r = y - a @ coeffs
    return coeffs, float(r @ r)


def fit_polynomial(x, y, max_degree: int = 3, test: str = "f-test", alpha: float = 0.01,
                   degree: int | None = None) -> Polynomial:
    """Least-squares polynomial of ``y`` in ``x`` with the degree chosen by a test.

    Parameters
    ----------
    x, y : (n,) arrays
    max_degree : int
        Highest degree tried.
    test : {"f-test", "aic"}
        ``"f-test"``: raise the degree while the new coefficient is significant at
        ``alpha``; ``"aic"``: the degree of lowest AIC.
    degree : int, optional
        Use this degree, no test.
    """
    x = np.asarray(x, dtype=np.float64).ravel()
    y = np.asarray(y, dtype=np.float64).ravel()
    if x.shape != y.shape:
        raise InputError(f"fit_polynomial: x and y differ in length ({x.size}, {y.size})")
    if test not in TESTS:
        raise InputError(f"fit_polynomial: test must be one of {TESTS}, got {test!r}")
    top = max_degree if degree is None else degree
    if top < 0 or x.size < top + 2:
        raise InputError(f"fit_polynomial: {x.size} samples cannot fit a degree-{top} polynomial")
    x0 = float(0.5 * (x.min() + x.max()))
    scale = float(0.5 * (x.max() - x.min())) or 1.0
    u = (x - x0) / scale
    full = np.vander(u, top + 1, increasing=True)
    n = x.size
    fits = [_lsq(full[:, :d + 1], y) for d in range(top + 1)]
    if degree is not None:
        best = degree
    elif test == "aic":
        aic = [n * np.log(max(rss, 1e-300) / n) + 2 * (d + 1) for d, (_, rss) in enumerate(fits)]
        best = int(np.argmin(aic))
    else:
        best = 0
        for d in range(1, top + 1):
            rss0, rss1 = fits[d - 1][1], fits[d][1]
            dof = n - (d + 1)
            if rss1 <= 0 or dof <= 0:
                break
            f = (rss0 - rss1) / (rss1 / dof)
            if fdtrc(1, dof, f) >= alpha:   # F-test p-value
                break
            best = d
    coeffs, rss = fits[best]
    a = full[:, :best + 1]
    dof = max(n - (best + 1), 1)
    s0sq = rss / dof
    cov = s0sq * np.linalg.inv(a.T @ a)
    return Polynomial(coeffs, cov, x0, scale, float(np.sqrt(s0sq)), n)


@dataclass(frozen=True)
class BiasModel:
    """Per-axis bias polynomials of the gyros and/or accelerometers.

    Attributes
    ----------
    variable : {"time", "temperature"}
    gyro, accel : tuple of 3 Polynomial, or None
        In SI rate units (rad/s, m/s^2).
    """

    variable: str
    gyro: tuple | None = None
    accel: tuple | None = None
    notes: tuple = field(default_factory=tuple)

    def evaluate(self, imu: ImuData) -> tuple[np.ndarray | None, np.ndarray | None]:
        """Bias (n, 3) of each sensor over ``imu``'s samples (None when not modelled)."""
        x = _variable(imu, self.variable)
        out = []
        for polys in (self.gyro, self.accel):
            out.append(None if polys is None else np.stack([p(x) for p in polys], axis=1))
        return out[0], out[1]

    def to_table(self) -> dict:
        """The ``[imu.bias]`` table (display units) that :func:`parse_bias` reads back."""
        t: dict = {"variable": self.variable}
        for name, polys, unit in (("gyro", self.gyro, DEG_H), ("accel", self.accel, MGAL)):
            if polys is None:
                continue
            suffix = "deg_h" if name == "gyro" else "mgal"
            t[f"{name}_x0"] = [p.x0 for p in polys]
            t[f"{name}_x_scale"] = [p.x_scale for p in polys]
            t[f"{name}_coeffs_{suffix}"] = [(p.coeffs / unit).tolist() for p in polys]
            t[f"{name}_coeffs_sd_{suffix}"] = [(np.sqrt(np.diag(p.cov)) / unit).tolist()
                                               for p in polys]
        return t


def _variable(imu: ImuData, variable: str) -> np.ndarray:
    if variable == "time":
        return imu.time_s
    if imu.temperature_c is None:
        raise InputError(f"the bias is a polynomial of temperature but {imu.source or 'the IMU'} "
                         "has no temperature column")
    return imu.temperature_c


def fit_bias(imu: ImuData, windows, variable: str = "time", sensors=("gyro",),
             max_degree: int = 3, test: str = "f-test", alpha: float = 0.01) -> BiasModel:
    """Fit the bias polynomials in the static ``windows`` of ``imu``."""
    if variable not in VARIABLES:
        raise InputError(f"bias variable must be one of {VARIABLES}, got {variable!r}")
    mask = window_mask(imu.time_s, windows)
    if mask.sum() < max_degree + 2:
        raise InputError(f"the static windows hold {int(mask.sum())} IMU samples: too few to fit "
                         f"a bias polynomial of degree up to {max_degree}")
    x = _variable(imu, variable)[mask]
    gyro, accel = imu.rates()
    models = {}
    for name, data in (("gyro", gyro), ("accel", accel)):
        if name in sensors:
            models[name] = tuple(fit_polynomial(x, data[mask, k], max_degree, test, alpha)
                                 for k in range(3))
    return BiasModel(variable, models.get("gyro"), models.get("accel"))


def remove_bias(imu: ImuData, model: BiasModel) -> ImuData:
    """``imu`` minus the modelled bias over the whole record (kind unchanged)."""
    bg, ba = model.evaluate(imu)
    gyro, accel = imu.rates()
    out = replace(imu, gyro=gyro if bg is None else gyro - bg,
                  accel=accel if ba is None else accel - ba, kind="rate")
    return out.as_kind(imu.kind)


def _stored(table: dict, prefix: str, name: str, unit: float):
    suffix = "deg_h" if name == "gyro" else "mgal"
    key = f"{name}_coeffs_{suffix}"
    if key not in table:
        return None
    coeffs = table[key]
    x0 = table.get(f"{name}_x0")
    xs = table.get(f"{name}_x_scale")
    ok = (isinstance(coeffs, list) and len(coeffs) == 3
          and all(isinstance(c, list) and c and all(isinstance(v, (int, float)) for v in c)
                  for c in coeffs))
    if not ok:
        raise RunFileError(f"{prefix}.{key}: expected 3 lists of coefficients (x, y, z axes)")
    for k, v in ((f"{name}_x0", x0), (f"{name}_x_scale", xs)):
        if not (isinstance(v, list) and len(v) == 3 and all(isinstance(e, (int, float)) for e in v)):
            raise RunFileError(f"{prefix}.{k}: expected a list of 3 numbers with {key}")
    if any(s == 0 for s in xs):
        raise RunFileError(f"{prefix}.{name}_x_scale: must not be 0")
    sd_key = f"{name}_coeffs_sd_{suffix}"
    sds = table.get(sd_key, [[0.0] * len(c) for c in coeffs])
    polys = []
    for c, sd, a, s in zip(coeffs, sds, x0, xs):
        c = np.asarray(c, float) * unit
        sd = np.asarray(sd, float) * unit
        if sd.shape != c.shape:
            raise RunFileError(f"{prefix}.{sd_key}: each list must match {key} in length")
        polys.append(Polynomial(c, np.diag(sd ** 2), float(a), float(s)))
    return tuple(polys)


@dataclass(frozen=True)
class BiasConfig:
    """Validated ``[imu.bias]`` table: either stored polynomials or fit settings."""

    variable: str = "time"
    sensors: tuple = ("gyro",)
    max_degree: int = 3
    test: str = "f-test"
    alpha: float = 0.01
    stored: BiasModel | None = None


BIAS_KEYS = ("variable", "sensors", "max_degree", "test", "alpha",
             "gyro_x0", "gyro_x_scale", "gyro_coeffs_deg_h", "gyro_coeffs_sd_deg_h",
             "accel_x0", "accel_x_scale", "accel_coeffs_mgal", "accel_coeffs_sd_mgal")


def parse_bias(table: dict | None) -> BiasConfig | None:
    """Validate ``[imu.bias]``; None when absent or empty.

    Keys: ``variable`` ("time" | "temperature"), ``sensors`` (default ["gyro"]),
    ``max_degree`` (0..8, default 3), ``test`` ("f-test" | "aic"), ``alpha`` (F-test level)
    to fit in the run's static windows; or the stored result of ``gino bias``:
    ``gyro_coeffs_deg_h`` / ``accel_coeffs_mgal`` (3 lists, lowest power first) with
    ``*_x0``, ``*_x_scale`` (3 numbers each) and optional ``*_coeffs_sd_*``.
    """
    if not table:
        return None
    p = "imu.bias"
    check_keys(table, p, BIAS_KEYS)
    variable = get_choice(table, p, "variable", VARIABLES, "time")
    gyro = _stored(table, p, "gyro", DEG_H)
    accel = _stored(table, p, "accel", MGAL)
    stored = None if gyro is None and accel is None else BiasModel(variable, gyro, accel)
    return BiasConfig(variable=variable, sensors=get_sensors(table, p, ("gyro",)),
                      max_degree=get_int(table, p, "max_degree", 3, 0, 8),
                      test=get_choice(table, p, "test", TESTS, "f-test"),
                      alpha=get_float(table, p, "alpha", 0.01, 0.0, 0.5, open_lo=True),
                      stored=stored)
