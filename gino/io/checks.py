"""Checks for the usual mistakes in input files, and the report a load produces.

Each check either raises a :mod:`gino.errors` exception that names the file (and line) and
says what to do, or adds a warning to a :class:`LoadReport`.  All checks are vectorised;
they run on every load.

Mistakes caught: time not increasing (first offending line), duplicated epochs (dropped,
reported), gaps (times and lengths), NaN or non-numeric fields (in the text scanner),
zero or negative sigma, a sample rate that disagrees with the run file, accelerometer values
in g rather than m/s^2 (or the reverse), gyro values in deg/s rather than rad/s (or the
reverse), increments given as rates (or the reverse), and IMU/GNSS spans that do not
overlap.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numba
import numpy as np

from ..earth import OMEGA_E
from ..errors import FileFormatError, InputError
from ..units import G0


@dataclass
class LoadReport:
    """What a reader understood of a file, and what it found wrong with it.

    Attributes
    ----------
    path : str
    format : str
        Format name (``kfgins-imu``, ``rtklib-pos`` ...).
    columns : list of str
        Column names in file order.
    units : dict
        Unit of each quantity as read (``{"accel": "m/s", "gyro": "rad", "time": "sow"}``).
    n : int
        Epochs kept.
    t0_s, t1_s : float or None
        First and last epoch (run clock, GPS seconds of week unless said otherwise).
    rate_hz : float or None
        Nominal rate from the median interval.
    gaps : list of (float, float)
        Start time and length (s) of each gap (interval over 2.5 x the median).
    warnings : list of str
        Things that were fixed or look suspicious.
    dropped : int
        Epochs dropped (duplicates, unused qualities).
    gps_week : int or None
        GPS week of the first epoch when the file tells it.
    """

    path: str = ""
    format: str = ""
    columns: list[str] = field(default_factory=list)
    units: dict = field(default_factory=dict)
    n: int = 0
    t0_s: float | None = None
    t1_s: float | None = None
    rate_hz: float | None = None
    gaps: list[tuple[float, float]] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    dropped: int = 0
    gps_week: int | None = None

    def warn(self, message: str) -> None:
        self.warnings.append(message)

    def to_dict(self) -> dict:
        """JSON-ready dict; ``problems`` repeats ``warnings`` (docs/design.md §3 inspect keys)."""
        d = asdict(self)
        d["gaps"] = [[float(a), float(b)] for a, b in self.gaps]
        d["problems"] = list(self.warnings)
        return d


def _line(line_no, row) -> int | None:
    return None if line_no is None else int(line_no[row])


def check_time(time_s: np.ndarray, path: str, line_no=None, report: LoadReport | None = None,
               what: str = "epochs", gap_factor: float = 2.5) -> np.ndarray:
    """Check that time increases; return the mask of rows to keep (duplicates dropped).

    Raises
    ------
    FileFormatError
        At the first line whose time is before the previous line's.
    """
    t = np.asarray(time_s, dtype=np.float64)
    keep = np.ones(t.size, bool)
    wild = np.flatnonzero(~(np.abs(t) <= MAX_TIME_S))
    if wild.size:
        i = int(wild[0])
        raise FileFormatError(
            f"time {t[i]:.6g} s is outside any GPS clock (|t| <= {MAX_TIME_S:g} s): the line "
            f"is damaged or the time column is not the one described", path, _line(line_no, i))
    if t.size < 2:
        _summarise(t, report, None)
        return keep
    dt = np.diff(t)
    back = np.flatnonzero(dt < 0)
    if back.size:
        i = int(back[0]) + 1
        prev = "" if line_no is None else f" on line {int(line_no[i - 1])}"
        raise FileFormatError(
            f"time goes backwards: t = {t[i]:.6f} s after t = {t[i - 1]:.6f} s{prev}; "
            f"the {what} must be sorted by time (if the clock restarted, e.g. at a GPS "
            f"week rollover, split the file)", path, _line(line_no, i))
    dup = np.flatnonzero(dt == 0) + 1
    if dup.size:
        keep[dup] = False
        where = f" (first on line {int(line_no[dup[0]])})" if line_no is not None else ""
        if report is not None:
            report.warn(f"{dup.size} duplicated {what} dropped{where}, t = {t[dup[0]]:.6f} s")
            report.dropped += int(dup.size)
        dt = np.diff(t[keep])
    kept = t[keep]
    med = float(np.median(dt)) if dt.size and report is not None else None
    if med is not None:
        gap = np.flatnonzero(dt > gap_factor * med)
        report.gaps = [(float(kept[i]), float(dt[i])) for i in gap]
        if gap.size:
            longest = int(gap[np.argmax(dt[gap])])
            report.warn(f"{gap.size} gap(s) in the {what} (interval > {gap_factor:g} x the "
                        f"median {med:.6g} s); longest {dt[longest]:.3f} s at "
                        f"t = {kept[longest]:.3f} s")
    _summarise(kept, report, med)
    return keep


#: largest |time| of any clock GINO reads (GPS seconds of week, or GPS time since 1980)
MAX_TIME_S = 1.0e10
#: A rate or specific force this large is no measurement at all, not even a glitch of one
#: sample (the navigation's arithmetic would overflow on it): the line is damaged beyond
#: use, or the unit or kind is wrong.  A sample beyond the grade's sensor range but below
#: this is a spike, bridged and reported by the preprocessing (gino.preprocess.spikes).
MAX_GYRO_RPS = 1.0e9
MAX_ACCEL_MPS2 = 1.0e9


def check_imu_range(time_s, gyro, accel, kind: str, path: str, line_no=None,
                    sensors=("gyro", "accel")) -> None:
    """Raise at the first sample whose rate or specific force (after unit conversion) is
    beyond any IMU: a damaged line, or a unit or kind that is not the file's.  Only the
    ``sensors`` named are checked (raw counts are not physical values)."""
    if kind == "increment":
        dt = np.diff(time_s)
        dt = np.concatenate(([np.median(dt)], dt))[:, None] if dt.size else 1.0
    else:
        dt = 1.0
    for values, limit, what, unit in ((gyro, MAX_GYRO_RPS, "gyro", "rad/s"),
                                      (accel, MAX_ACCEL_MPS2, "accelerometer", "m/s^2")):
        if (what if what == "gyro" else "accel") not in sensors:
            continue
        with np.errstate(over="ignore", invalid="ignore"):
            rate = np.abs(values / dt)
        bad = np.argwhere(~(rate <= limit))
        if bad.size:
            r, c = (int(x) for x in bad[0])
            raise FileFormatError(
                f"{what} axis {'xyz'[c]} reads {rate[r, c]:.6g} {unit} (as "
                f"{'increments over the sample interval' if kind == 'increment' else 'rates'}),"
                f" beyond any IMU ({limit:g} {unit}): the line is damaged, or the unit or kind "
                f"of the file is not the one given", path, _line(line_no, r))


def _summarise(t, report, median_dt):
    if report is None:
        return
    report.n = int(t.size)
    if t.size:
        report.t0_s, report.t1_s = float(t[0]), float(t[-1])
    if median_dt:
        report.rate_hz = float(1.0 / median_dt)


def check_rate(rate_hz: float, expected_hz: float, path: str, tolerance: float = 0.1) -> None:
    """Raise when the measured rate is more than ``tolerance`` (relative) off ``expected_hz``
    (0 = not checked)."""
    if expected_hz and abs(rate_hz - expected_hz) > tolerance * expected_hz:
        raise FileFormatError(
            f"the sample rate is {rate_hz:.4g} Hz (median interval) but the run file says "
            f"[imu] rate_hz = {expected_hz:g}; fix rate_hz (0 skips the check) or the time "
            f"column", path)


def check_positive(values: np.ndarray, path: str, line_no=None, names=(), columns=()) -> None:
    """Raise at the first zero, negative or missing sigma (``values`` (n, k))."""
    v = np.asarray(values)
    bad = np.argwhere(~(v > 0))
    if bad.size:
        r, c = (int(x) for x in bad[0])
        name = names[c] if c < len(names) else f"column {c + 1}"
        col = columns[c] if c < len(columns) else None
        raise FileFormatError(
            f"{name} must be > 0, found {float(v[r, c])!r} ({int((~(v > 0)).any(axis=1).sum())} "
            f"rows have a zero or negative sigma); a sigma of 0 would make the filter trust "
            f"the epoch completely", path, _line(line_no, r), col)


@numba.njit(cache=True, nogil=True)
def _repeats(values, first_col):
    n, k = values.shape
    count = 0
    first = -1
    for r in range(1, n):
        same = True
        for c in range(first_col, k):
            if values[r, c] != values[r - 1, c]:
                same = False
                break
        if same:
            count += 1
            if first < 0:
                first = r
    return count, first


def repeated_samples(values: np.ndarray, first_col: int = 0) -> tuple[int, int]:
    """Number of rows identical to the previous row in columns ``first_col:`` and the
    index of the first (-1 when none)."""
    v = np.ascontiguousarray(values, dtype=np.float64)
    if v.ndim != 2 or v.shape[0] < 2:
        return 0, -1
    return _repeats(v, first_col)


# ----------------------------------------------------------------------------- IMU units

def _ratio_hint(r: float, dt: float) -> str | None:
    """The mistake that explains median |f| = r * g, if one does."""
    cands = {
        "the accelerometer values look like g, not m/s^2 (set the accel unit to g)": 1 / G0,
        "the accelerometer values look like m/s^2, not g (set the accel unit to m/s^2)": G0,
        "the values look like velocity increments (m/s per sample), not specific force "
        "(m/s^2): set the kind/units to increments": dt,
        "the values look like specific force (m/s^2), not velocity increments (m/s per "
        "sample): set the kind/units to rates": 1 / dt,
        "the values look like velocity increments in g*s, not m/s^2": dt / G0,
        "the values look like specific force in g, given as increments": 1 / (dt * G0),
    }
    best, err = None, np.inf
    for text, want in cands.items():
        e = abs(np.log(r / want))
        if e < err:
            best, err = text, e
    return best if err < np.log(1.5) else None


def resting_gyro_level(gyro_rps: np.ndarray, accel_mps2: np.ndarray, dt_s: float) -> float | None:
    """Median gyro magnitude (rad/s) over the 1-s blocks where the IMU is at rest.

    A block is at rest when the standard deviation of |f| inside it is below 0.05 m/s^2
    (engine vibration alone exceeds that on a moving vehicle).  None when no block is at rest.
    """
    n = max(int(round(1.0 / dt_s)), 5)
    m = gyro_rps.shape[0] // n
    if m == 0:
        return None
    f = np.linalg.norm(accel_mps2[:m * n], axis=1).reshape(m, n)
    rest = f.std(axis=1) < 0.05
    if not rest.any():
        return None
    w = np.linalg.norm(gyro_rps[:m * n].reshape(m, n, 3).mean(axis=1), axis=1)
    return float(np.median(w[rest]))


#: at rest a gyro shows the Earth rate plus its bias; above this no survey IMU goes (20 deg/s)
RESTING_GYRO_IMPOSSIBLE_RPS = np.radians(20.0)


def check_imu_units(gyro_rps: np.ndarray, accel_mps2: np.ndarray, dt_s: float, path: str,
                    report: LoadReport | None = None,
                    gyro_bias_rps: float | None = None) -> None:
    """Check magnitudes of rates converted to SI (rad/s, m/s^2) against what an IMU on the
    Earth must show.

    The median specific-force magnitude of any land or air survey is within a factor 1.5 of
    g; a ratio near 1/g, g, dt or 1/dt names the unit or kind mistake.  Gyro magnitudes above
    20 rad/s (1150 deg/s) throughout say deg/s read as rad/s; so does a gyro that reads more
    than 20 deg/s while the accelerometers say the IMU is at rest.  A resting level above
    what the grade allows (Earth rate + 5 sigma of the turn-on bias ``gyro_bias_rps`` on three
    axes) is a warning: the grade is wrong or, when the level in deg/s would fit the grade,
    deg/s were read as rad/s.  A record that never reaches the Earth rate says rad/s read
    as deg/s.

    Raises
    ------
    FileFormatError
        For an accelerometer mistake (the result would be silently wrong).
    """
    if accel_mps2.shape[0] < 10:
        return
    f = float(np.median(np.linalg.norm(accel_mps2, axis=1)))
    r = f / G0
    if not 1 / 1.5 < r < 1.5:
        hint = _ratio_hint(r, dt_s) if r > 0 else None
        what = hint or "check the accelerometer unit and the kind (rates or increments)"
        raise FileFormatError(
            f"median specific force |f| = {f:.6g} m/s^2 after unit conversion, expected about "
            f"{G0:.2f} m/s^2 (gravity): {what}", path)
    w = np.linalg.norm(gyro_rps, axis=1)
    p = float(np.percentile(w, 99.9))
    if float(np.median(w)) > 20.0:
        raise FileFormatError(
            f"median gyro magnitude {np.median(w):.4g} rad/s ({np.degrees(np.median(w)):.0f} "
            f"deg/s) is impossible for a survey: the values look like deg/s read as rad/s "
            f"(set the gyro unit to deg/s)", path)
    rest = resting_gyro_level(gyro_rps, accel_mps2, dt_s)
    if rest is not None:
        seen = (f"at rest (accelerometers steady) the gyros read {rest:.4g} rad/s "
                f"({np.degrees(rest):.3g} deg/s)")
        allowed = (None if gyro_bias_rps is None else
                   OMEGA_E + 5.0 * np.sqrt(3.0) * gyro_bias_rps)
        if rest > RESTING_GYRO_IMPOSSIBLE_RPS:
            raise FileFormatError(
                f"{seen}: the values look like deg/s read as rad/s "
                f"(set the gyro unit to deg/s)", path)
        if report is not None and allowed is not None and rest > allowed:
            # a cheaper IMU than the grade says, or deg/s read as rad/s: only the surveyor
            # knows which, so say both - unless the file was read as degrees already
            read_as_deg = report.units.get("gyro") in ("deg/s", "deg")
            hint = (" - in deg/s it would fit the grade: are the values deg/s read as rad/s?"
                    if np.radians(rest) <= allowed and not read_as_deg else "")
            report.warn(f"{seen}, more than the grade's bias allows ({allowed:.3g} rad/s): "
                        f"check [imu] grade, the calibration and the gyro unit{hint}")
    if report is not None and p < 2.0e-5:
        report.warn(f"the gyro magnitude never exceeds {p:.3g} rad/s, below the Earth rate "
                    f"(7.3e-5 rad/s): are the values rad/s read as deg/s, or increments read "
                    f"as rates?")


def check_overlap(imu_span: tuple[float, float], gnss_spans: dict) -> list[str]:
    """Raise when no GNSS file overlaps the IMU record; return warnings for partial overlap.

    ``gnss_spans`` maps antenna name -> (t0, t1).
    """
    t0, t1 = imu_span
    warnings = []
    for name, (g0, g1) in gnss_spans.items():
        common = min(t1, g1) - max(t0, g0)
        if common <= 0:
            raise InputError(
                f"IMU spans {t0:.3f} to {t1:.3f} s but GNSS {name} spans {g0:.3f} to "
                f"{g1:.3f} s: they do not overlap. Both must be on one clock (GPS seconds of "
                f"week): check the time format of each file and [imu] time_offset_s")
        if common < 0.5 * (t1 - t0):
            warnings.append(f"GNSS {name} covers only {common:.1f} s of the {t1 - t0:.1f} s "
                            f"IMU record")
    return warnings
