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

from ..errors import InputError
from ..settings import Options, Strs, declare, setting
from ..settings.check import fail
from ..types import ImuData
from ..units import DEG_H, MGAL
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


_AXES3 = dict(lo=-1.0e12, hi=1.0e12)


def _stored_keys(name: str, unit_name: str, unit: str) -> dict:
    """The declarations of the stored polynomials of one sensor (set by ``gino bias`` and
    the GUI's bias fit, not typed in: ``gui=False``)."""
    return {
        f"{name}_x0": setting(None, kind="vec3", **_AXES3, gui=False,
                              help=f"{name}: centre of the variable per axis"),
        f"{name}_x_scale": setting(None, kind="vec3", **_AXES3, gui=False,
                                   help=f"{name}: scale of the variable per axis (not 0)"),
        f"{name}_coeffs_{unit_name}": setting(None, kind="lists", unit=unit, **_AXES3, gui=False,
                                              help=f"{name}: polynomial coefficients per axis "
                                                   f"(x, y, z), lowest power first"),
        f"{name}_coeffs_sd_{unit_name}": setting(None, kind="lists", unit=unit, lo=0.0,
                                                 hi=1.0e12, gui=False,
                                                 help=f"{name}: their sigmas"),
    }


class _BiasBase(Options):
    variable: str = setting("time", choices=VARIABLES, label="Variable",
                            help="the bias as a polynomial of time or of temperature")
    sensors: Strs = setting(("gyro",), choices=("gyro", "accel"), label="Sensors")
    max_degree: int = setting(3, lo=0, hi=8, label="Highest degree")
    test: str = setting("f-test", choices=TESTS, label="Degree test",
                        help="f-test: nested F-tests at alpha; aic: Akaike's criterion")
    alpha: float = setting(0.01, lo=0.0, hi=0.5, lo_open=True, needs={"test": "f-test"},
                           label="F-test level")


for _name, _unit_name, _unit in (("gyro", "deg_h", "deg/h"), ("accel", "mgal", "mGal")):
    for _k, _f in _stored_keys(_name, _unit_name, _unit).items():
        setattr(_BiasBase, _k, _f)
        _BiasBase.__annotations__[_k] = "tuple | None"
_BiasBase = declare("imu.bias")(_BiasBase)


@declare("imu.bias")
class BiasConfig(_BiasBase):
    """``[imu.bias]``: either the settings of a fit in the run's static windows, or the
    polynomials stored by ``gino bias`` (:attr:`stored`)."""

    def check(self, where: str) -> None:
        for name, suffix in (("gyro", "deg_h"), ("accel", "mgal")):
            key = f"{name}_coeffs_{suffix}"
            coeffs = getattr(self, key)
            parts = (f"{name}_x0", f"{name}_x_scale", f"{name}_coeffs_sd_{suffix}")
            if coeffs is None:
                given = [k for k in parts if getattr(self, k) is not None]
                if given:
                    fail(f"{where}.{given[0]}", f"needs {key}")
                continue
            for k in parts[:2]:
                if getattr(self, k) is None:
                    fail(f"{where}.{k}", f"expected a list of 3 numbers with {key}")
            if any(x == 0 for x in getattr(self, f"{name}_x_scale")):
                fail(f"{where}.{name}_x_scale", "must not be 0")
            sds = getattr(self, parts[2])
            if sds is not None and any(len(a) != len(b) for a, b in zip(sds, coeffs)):
                fail(f"{where}.{parts[2]}", f"each list must match {key} in length")

    def _polys(self, name: str, unit: float):
        suffix = "deg_h" if name == "gyro" else "mgal"
        coeffs = getattr(self, f"{name}_coeffs_{suffix}")
        if coeffs is None:
            return None
        sds = getattr(self, f"{name}_coeffs_sd_{suffix}") or tuple((0.0,) * len(c)
                                                                      for c in coeffs)
        return tuple(Polynomial(np.asarray(c, float) * unit,
                                np.diag((np.asarray(sd, float) * unit) ** 2), float(a), float(x))
                     for c, sd, a, x in zip(coeffs, sds, getattr(self, f"{name}_x0"),
                                            getattr(self, f"{name}_x_scale")))

    @property
    def stored(self) -> BiasModel | None:
        """The stored polynomials, or None when the table asks for a fit."""
        gyro, accel = self._polys("gyro", DEG_H), self._polys("accel", MGAL)
        return None if gyro is None and accel is None else BiasModel(self.variable, gyro, accel)


def parse_bias(table: dict | None) -> BiasConfig | None:
    """Validate ``[imu.bias]``; None when absent or empty (keys: :class:`BiasConfig`)."""
    if not table:
        return None
    return BiasConfig.from_table(table, "imu.bias")
