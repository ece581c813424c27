"""Results tab state: the series the plots show, in display units, from a :class:`Result`.

Only unit conversion and selection happen here; positions go through
:func:`gino.earth.ned_offset` / :func:`gino.earth.ned_error`, attitudes through
:attr:`gino.types.Trajectory.rpy_rad` and :func:`gino.rotation.wrap_pi`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gino.units import DEG

#: Reference epochs farther than this from a solution epoch are not compared (s).
MATCH_TOLERANCE_S = 1e-3


@dataclass(frozen=True)
class Series:
    """One plotted quantity: time (n,), values (n, 3), optional σ (n, 3), labels, unit."""

    time_s: np.ndarray
    values: np.ndarray
    sd: np.ndarray | None
    labels: tuple[str, str, str]
    unit: str


def attitude(traj) -> Series:
    sd = None if traj.sd_rpy_rad is None else traj.sd_rpy_rad / DEG
    return Series(traj.time_s, traj.rpy_rad / DEG, sd, ("roll", "pitch", "heading"), "deg")


def position(traj, origin_llh=None) -> Series:
    """North, east, down of the IMU from ``origin_llh`` (default: the first epoch)."""
    from gino.earth import ned_offset
    origin = traj.llh[0] if origin_llh is None else origin_llh
    return Series(traj.time_s, ned_offset(origin, traj.llh), traj.sd_ned_m,
                  ("north", "east", "down"), "m")


def velocity(traj) -> Series:
    return Series(traj.time_s, traj.vel_n, traj.sd_vel_ned_mps, ("vn", "ve", "vd"), "m/s")


#: display unit of an engine series by the suffix of its name: (suffix, factor, unit)
SERIES_UNITS = (("_rps", 3600.0 / DEG, "deg/h"), ("_mps2", 1.0e5, "mGal"), ("_m", 1.0, "m"),
                ("_mps", 1.0, "m/s"), ("_rad", 1.0 / DEG, "deg"))


def engine_series(result, name: str) -> Series:
    """One of ``result.series`` (per epoch, 3 columns) in display units."""
    values = np.asarray(result.series[name], dtype=float)
    factor, unit = 1.0, ""
    for suffix, f, u in SERIES_UNITS:
        if name.endswith(suffix):
            factor, unit = f, u
            break
    cols = ("x", "y", "z") if not name.endswith("ned_m") else ("north", "east", "down")
    return Series(result.trajectory.time_s, values * factor, None, cols, unit)


def plottable_series(result) -> list[str]:
    """Names of the engine series that have one 3-vector per solution epoch."""
    n = len(result.trajectory)
    return [k for k, v in sorted(result.series.items())
            if np.ndim(v) == 2 and np.shape(v) == (n, 3)]


def matched(traj, reference) -> tuple[np.ndarray, np.ndarray]:
    """Indices (into traj, into reference) of epochs both have (within 1 ms)."""
    j = np.searchsorted(reference.time_s, traj.time_s)
    j = np.clip(j, 1, len(reference) - 1) if len(reference) > 1 else np.zeros_like(j)
    left = reference.time_s[np.maximum(j - 1, 0)]
    right = reference.time_s[j]
    use_left = np.abs(traj.time_s - left) <= np.abs(right - traj.time_s)
    jj = np.where(use_left, np.maximum(j - 1, 0), j)
    ok = np.abs(reference.time_s[jj] - traj.time_s) <= MATCH_TOLERANCE_S
    return np.flatnonzero(ok), jj[ok]


def errors(traj, reference) -> tuple[Series, Series] | None:
    """Position (m, NED) and attitude (deg) differences solution − reference, or None when
    the reference shares no epoch with the solution."""
    from gino.earth import ned_error
    from gino.rotation import wrap_pi
    i, j = matched(traj, reference)
    if i.size == 0:
        return None
    t = traj.time_s[i]
    d_ned = ned_error(traj.llh[i], reference.llh[j])
    d_rpy = wrap_pi(traj.rpy_rad[i] - reference.rpy_rad[j]) / DEG
    sd_p = None if traj.sd_ned_m is None else traj.sd_ned_m[i]
    sd_a = None if traj.sd_rpy_rad is None else traj.sd_rpy_rad[i] / DEG
    return (Series(t, d_ned, sd_p, ("north", "east", "down"), "m"),
            Series(t, d_rpy, sd_a, ("roll", "pitch", "heading"), "deg"))


def outage_drift(pos_err: Series, att_err: Series, outages) -> list[dict]:
    """For each outage window: the largest horizontal, vertical and heading error inside it."""
    rows = []
    for t0, t1 in outages:
        m = (pos_err.time_s >= t0) & (pos_err.time_s <= t1)
        if not m.any():
            continue
        horiz = np.hypot(pos_err.values[m, 0], pos_err.values[m, 1])
        rows.append({"start_s": float(t0), "end_s": float(t1),
                     "max_horizontal_m": float(horiz.max()),
                     "max_vertical_m": float(np.abs(pos_err.values[m, 2]).max()),
                     "max_roll_deg": float(np.abs(att_err.values[m, 0]).max()),
                     "max_pitch_deg": float(np.abs(att_err.values[m, 1]).max()),
                     "max_heading_deg": float(np.abs(att_err.values[m, 2]).max())})
    return rows


def outage_curves(pos_err: Series, att_err: Series, outages) -> list[dict]:
    """Per outage: time since its start (s), horizontal error (m) and heading error (deg)
    inside it, to overlay the drift of every outage on one plot."""
    out = []
    for t0, t1 in outages:
        m = (pos_err.time_s >= t0) & (pos_err.time_s <= t1)
        if m.any():
            out.append({"start_s": float(t0), "dt_s": pos_err.time_s[m] - t0,
                        "horizontal_m": np.hypot(pos_err.values[m, 0], pos_err.values[m, 1]),
                        "heading_deg": np.abs(att_err.values[m, 2])})
    return out


def horizontal_sd(traj) -> np.ndarray | None:
    """(n,) horizontal 1σ radius (m) used to colour the track."""
    if traj.sd_ned_m is None:
        return None
    return np.hypot(traj.sd_ned_m[:, 0], traj.sd_ned_m[:, 1])


def thin(n: int, max_points: int) -> slice:
    """A stride that keeps at most ``max_points`` of ``n`` (for scatter plots)."""
    return slice(None, None, max(1, int(np.ceil(n / max_points))))
