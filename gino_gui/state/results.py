"""Results tab state: the series the plots show, in display units, from a :class:`Result`.

Only unit conversion and selection happen here; positions go through
:func:`gino.earth.ned_offset`, attitudes through :attr:`gino.types.Trajectory.rpy_rad`, the
comparison with a reference through :func:`gino.compare.compare`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gino.units import DEG

@dataclass(frozen=True)
class Series:
    """One plotted quantity: time (n,), values (n, k), optional σ (n, k), k labels (k is
    1 to 3), unit."""

    time_s: np.ndarray
    values: np.ndarray
    sd: np.ndarray | None
    labels: tuple[str, ...]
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


#: display unit of an engine series by the suffix of its name: (suffix, factor, unit); the
#: longest suffix that fits wins (``_rad_mps2`` before ``_mps2``)
SERIES_UNITS = (("_rps", 3600.0 / DEG, "deg/h"), ("_mps2", 1.0e5, "mGal"), ("_m", 1.0, "m"),
                ("_mps", 1.0, "m/s"), ("_rad", 1.0 / DEG, "deg"), ("_scale", 1.0e6, "ppm"),
                ("_rad_mps2", 1.0 / DEG, "deg per m/s²"), ("_s", 1.0, "s"))
#: what the engines' series are, in words
SERIES_LABELS = {
    "separation_ned_m": "forward filter minus smoothed position",
    "gyro_bias_rps": "gyro bias",
    "accel_bias_mps2": "accelerometer bias",
    "gyro_scale": "gyro scale error",
    "accel_scale": "accelerometer scale error",
    "omega_ib_b_rps": "angular rate (body axes)",
    "accel_error_e_mps2": "specific-force error (Earth-fixed axes)",
    "gnss_time_delay_s": "GNSS time delay",
    "nhc_boresight_rad": "IMU mounting in the vehicle (NHC boresight)",
    "nhc_pitch_compliance_rad_mps2": "pitch compliance (body pitch per forward acceleration)",
}
#: the column names of series that are not x, y, z
SERIES_COLUMNS = {"separation_ned_m": ("north", "east", "down"),
                  "gnss_time_delay_s": ("delay",), "nhc_boresight_rad": ("pitch", "yaw"),
                  "nhc_pitch_compliance_rad_mps2": ("compliance",)}
#: series whose state is the opposite of what the run report gives (the IMU's mounting
#: in the vehicle where the state rotates the body into the vehicle frame): shown as the
#: report gives them
SERIES_SIGN = {"nhc_boresight_rad": -1.0, "nhc_pitch_compliance_rad_mps2": -1.0}
#: measurement types of the innovations, in words
INNOVATION_LABELS = {"gnss_pos": "GNSS positions", "gnss_vel": "GNSS velocities",
                     "attitude": "antenna attitude", "zupt": "zero-velocity updates",
                     "zaru": "zero angular-rate updates", "nhc": "non-holonomic constraint"}
#: innovation components, in words (attitude errors are small rotations about the axes)
COMPONENT_LABELS = {"N": "north", "E": "east", "D": "down", "vN": "north", "vE": "east",
                    "vD": "down", "wx": "x", "wy": "y", "wz": "z", "vy": "lateral",
                    "vz": "vertical"}
ATTITUDE_COMPONENTS = {"N": "about north", "E": "about east", "D": "about down (heading)",
                       "x": "about x (roll)", "y": "about y (pitch)", "z": "about z (yaw)"}


def _unit(name: str) -> tuple[float, str]:
    """Display factor and unit of an engine series, by the longest suffix of its name."""
    fits = [(len(suffix), f, u) for suffix, f, u in SERIES_UNITS if name.endswith(suffix)]
    return max(fits)[1:] if fits else (1.0, "")


def series_label(name: str) -> str:
    """An engine series in words with its display unit."""
    unit = _unit(name)[1]
    words = SERIES_LABELS.get(name, name.replace("_", " "))
    return f"{words} ({unit})" if unit else words


def innovation_title(name: str) -> str:
    return INNOVATION_LABELS.get(name, f"{name} positions" if name.startswith("ant")
                                 else name.replace("_", " "))


def component_labels(name: str, components) -> list[str]:
    table = ATTITUDE_COMPONENTS if name == "attitude" else COMPONENT_LABELS
    return [table.get(c, c) for c in components]


def engine_series(result, name: str) -> Series:
    """One of ``result.series`` (per epoch, 1 to 3 columns) in display units, with its
    1-sigma ``sd_<name>`` when the engine gives one."""
    factor, unit = _unit(name)
    values = np.asarray(result.series[name], dtype=float)
    sd = result.series.get("sd_" + name)
    sd = None if sd is None else np.asarray(sd, dtype=float) * factor
    cols = SERIES_COLUMNS.get(name, ("x", "y", "z")[:values.shape[1]])
    return Series(result.series_epochs(name), values * factor * SERIES_SIGN.get(name, 1.0),
                  sd, cols, unit)


def plottable_series(result) -> list[str]:
    """Names of the engine series with one to three values per epoch of their own (every
    solution epoch, or e.g. one a second: ``Result.series_time_s``), not their ``sd_``
    companions, drawn as the series' sigma band."""
    return [k for k, v in sorted(result.series.items())
            if np.ndim(v) == 2 and np.shape(v)[0] == len(result.series_epochs(k))
            and 1 <= np.shape(v)[1] <= 3
            and not (k.startswith("sd_") and k[3:] in result.series)]


def comparison(traj, reference):
    """The :class:`gino.compare.Comparison` of the solution with the reference at the
    solution's epochs (a GNSS reference: at its own epochs and antenna), or None when they
    share no time span."""
    from gino.compare import compare
    found = compare(traj, reference)
    return found if found.n else None


def errors(comparison) -> tuple[Series, Series]:
    """Position (m, NED) and attitude (deg) differences solution − reference, with the
    solution's σ."""
    sd_a = None if comparison.sd_rpy_rad is None else comparison.sd_rpy_rad / DEG
    return (Series(comparison.time_s, comparison.d_ned_m, comparison.sd_ned_m,
                   ("north", "east", "down"), "m"),
            Series(comparison.time_s, comparison.d_rpy_rad / DEG, sd_a,
                   ("roll", "pitch", "heading"), "deg"))


def outage_curves(comparison, outages) -> list[dict]:
    """Per outage: time since its start (s), horizontal error (m) and heading error (deg)
    inside it, to overlay the drift of every outage on one plot."""
    out = []
    for t0, t1 in outages:
        w = comparison.window(t0, t1)
        if w.n:
            out.append({"start_s": float(t0), "dt_s": w.time_s - t0,
                        "horizontal_m": w.horizontal_m,
                        "heading_deg": np.abs(w.d_rpy_rad[:, 2]) / DEG})
    return out


def horizontal_sd(traj) -> np.ndarray | None:
    """(n,) horizontal 1σ radius (m) used to colour the track."""
    if traj.sd_ned_m is None:
        return None
    return np.hypot(traj.sd_ned_m[:, 0], traj.sd_ned_m[:, 1])


def thin(n: int, max_points: int) -> slice:
    """A stride that keeps at most ``max_points`` of ``n`` (for scatter plots)."""
    return slice(None, None, max(1, int(np.ceil(n / max_points))))


#: Banner colour (background) of each verdict, and bar colour of each quality class 1-6.
VERDICT_COLOURS = {"pass": "#c7e9c0", "warn": "#fdd49e", "fail": "#fcbba1"}
QUALITY_COLOURS = ("#1a9850", "#91cf60", "#d9ef8b", "#fee08b", "#fc8d59", "#d73027")


def qc_banner(result) -> tuple[str, str] | None:
    """``(verdict, text)`` of the result's QC: the verdict and its first warning or failure
    (with how many more), or None without a QC."""
    qc = result.summary.get("qc")
    if not qc:
        return None
    verdict = qc["verdict"]
    serious = [r for r in qc["reasons"] if r.get("severity") in ("warn", "fail")]
    text = f"Quality: {verdict.upper()}"
    if serious:
        text += f" — {serious[0]['message']}"
        if len(serious) > 1:
            text += f" (+{len(serious) - 1} more: see the run report)"
    else:
        text += " — every check passed"
    return verdict, text


def quality_bar(result, max_bins: int = 2000) -> tuple[np.ndarray, np.ndarray] | None:
    """``(edges (m+1,), classes (m,))``: runs of one quality class along the time axis, at
    most ``max_bins`` of them (a bin shows the worst class of its epochs); None without
    classes."""
    quality = getattr(result, "quality", None)
    if quality is None or len(quality) == 0:
        return None
    t = result.trajectory.time_s
    q = np.asarray(quality)
    bins = min(max_bins, q.size)
    idx = np.linspace(0, q.size, bins + 1).astype(np.int64)
    worst = np.maximum.reduceat(q, idx[:-1])
    change = np.flatnonzero(np.diff(worst)) + 1
    starts = np.concatenate(([0], change))
    edges = np.append(t[idx[:-1][starts]], t[-1])
    return edges, worst[starts]


def reference_words(reference, table: dict) -> str:
    """What the reference is, for the note above the error plots."""
    from pathlib import Path

    from gino.types import GnssData
    name = Path(table.get("file", "") or getattr(reference, "name", "")).name or "reference"
    if isinstance(reference, GnssData):
        qualities = table.get("qualities")
        which = ("RTK fixes" if qualities == ["fix"] else "solutions") if qualities else \
            "solutions"
        return (f"the GNSS {which} of {name} (at its antenna, lever arm "
                f"{', '.join(f'{v:.3f}' for v in reference.lever_arm_b)} m)")
    return f"the reference {name}"
