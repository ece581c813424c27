"""The plain-text run report printed by ``gino process`` and stored in the project, and the
comparison of a result with a reference trajectory (``[reference]`` of the run file)."""

from __future__ import annotations

import numpy as np

from .result import Result
from .types import Trajectory


def compare_with_reference(traj: Trajectory, reference) -> dict:
    """Differences solution − reference at the reference epochs inside the solution's span
    (the solution interpolated to them): :meth:`gino.compare.Comparison.summary`."""
    from .compare import compare

    return compare(traj, reference, at="reference").summary()


def _num(value) -> str:
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def _triple(values) -> str:
    """Three numbers; one that is not finite (a quantity the run did not determine) is
    written as such, never as ``nan``."""
    return " ".join(f"{v:.4g}" if np.isfinite(v) else "undetermined" for v in values)


def _column_stat(fn, sd: np.ndarray) -> np.ndarray:
    """``fn`` (median, max) of each column over its finite values (NaN when it has none)."""
    out = np.full(sd.shape[1], np.nan)
    for k in range(sd.shape[1]):
        col = sd[:, k][np.isfinite(sd[:, k])]
        if col.size:
            out[k] = fn(col)
    return out


def format_qc(qc: dict | None) -> list[str]:
    """Lines of the QC verdict and its reasons (none without a QC)."""
    if not qc:
        return []
    counts = qc.get("epochs_per_class")
    lines = [f"quality       {qc['verdict'].upper()}"
             + (f"  (epochs per class 1-6: {' '.join(str(c) for c in counts)})" if counts
                else "")]
    for r in qc["reasons"]:
        lines.append(f"  {r.get('severity', ''):4s} {r['code']}: {r['message']}")
    return lines


def format_summary(result: Result) -> str:
    """A short human-readable report of a processing result."""
    traj = result.trajectory
    rpy = np.degrees(result.initial.rpy_rad)
    lines = [
        f"engine        {result.engine}",
        f"epochs        {len(traj)}  ({traj.time_s[0]:.3f} .. {traj.time_s[-1]:.3f} s, "
        f"{traj.time_s[-1] - traj.time_s[0]:.1f} s)",
        f"initial state {result.initial.method}: roll {rpy[0]:.3f} pitch {rpy[1]:.3f} "
        f"heading {rpy[2]:.3f} deg",
    ]
    for w in result.initial.warnings:
        lines.append(f"  warning: {w}")
    for w in result.summary.get("warnings", ()):
        lines.append(f"warning       {w}")
    for name, sd, unit, scale in (("position sd", traj.sd_ned_m, "m (N E D)", 1.0),
                                  ("velocity sd", traj.sd_vel_ned_mps, "m/s (N E D)", 1.0),
                                  ("attitude sd", traj.sd_rpy_rad, "deg (roll pitch heading)",
                                   np.degrees(1.0))):
        if sd is not None:
            lines.append(f"{name:13s} median {_triple(_column_stat(np.median, sd) * scale)}  "
                         f"max {_triple(_column_stat(np.max, sd) * scale)} {unit}")
    lines.append(f"outliers      {len(result.outliers)}")
    by_source: dict[str, int] = {}
    for o in result.outliers:
        by_source[f"{o.source}/{o.test}"] = by_source.get(f"{o.source}/{o.test}", 0) + 1
    for k, v in sorted(by_source.items()):
        lines.append(f"  {k}: {v}")
    ref = result.summary.get("reference")
    if ref:
        if ref["n"] == 0:
            lines.append("reference     no epoch inside the solution's time span")
        else:
            lines.append(
                f"vs reference  {ref['n']} epochs: horizontal RMS {ref['rms_horizontal_m']:.4g} "
                f"max {ref['max_horizontal_m']:.4g} m, vertical RMS {ref['rms_vertical_m']:.4g} "
                f"max {ref['max_vertical_m']:.4g} m")
            more = []
            if "rms_rpy_deg" in ref:
                more.append(f"roll/pitch/heading RMS {_triple(ref['rms_rpy_deg'])} deg")
            if "rms_vel_ned_mps" in ref:
                more.append(f"velocity RMS {_triple(ref['rms_vel_ned_mps'])} m/s")
            if more:
                lines.append("              " + ", ".join(more))
            if "rms_error_over_sd_ned" in ref:
                lines.append(f"              RMS error/sigma N E D {_triple(ref['rms_error_over_sd_ned'])}"
                             + (f", r p h {_triple(ref['rms_error_over_sd_rpy'])}"
                                if "rms_error_over_sd_rpy" in ref else ""))
    lines += format_qc(result.summary.get("qc"))
    for key, value in result.summary.items():
        if key in _SAID:
            continue
        if isinstance(value, (list, tuple)) and value and all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            text = " ".join(_num(v) for v in value)
        elif isinstance(value, (int, float, str, bool)):
            text = _num(value)
        else:
            continue
        lines.append(f"{FIGURES.get(key, key):13s} {text}")
    return "\n".join(lines)


#: The engines' own figures in the report, in words with their units, by their key in
#: summary.json (a key not listed is shown as it is).
FIGURES = {
    "n_gnss": "GNSS epochs per antenna",
    "vehicle": "vehicle profile", "states": "filter states", "smoother": "backward smoother",
    "n_nodes": "smoother nodes", "n_antenna_attitudes": "three-antenna attitudes",
    "gnss_time_delay_s": "GNSS time delay estimated (s)",
    "gnss_time_delay_sd_s": "GNSS time delay sigma (s)",
    "nhc_boresight_deg": "NHC boresight pitch, yaw (deg)",
    "nhc_boresight_sd_deg": "NHC boresight sigma (deg)",
    "nhc_pitch_compliance_deg_mps2": "pitch compliance (deg per m/s^2)",
    "nhc_pitch_compliance_sd_deg_mps2": "pitch compliance sigma (deg per m/s^2)",
    "attitude_iterations": "attitude iterations", "position_iterations": "position iterations",
    "median_position_correlation_next": "median correlation of successive positions",
    "median_sd_horizontal_m": "median horizontal sigma (m)",
    "median_sd_heading_deg": "median heading sigma (deg)",
    "mechanization": "mechanization", "duration_s": "duration (s)",
    "end_offset_ned_m": "end minus start N E D (m)", "end_sd_ned_m": "end sigma N E D (m)",
    "end_speed_mps": "speed at the end (m/s)",
    "forward_time_s": "forward filter time (s)", "smoother_time_s": "smoother time (s)",
    "engine_time_s": "engine time (s)", "qc_time_s": "quality control time (s)",
    "process_time_s": "processing time (s)",
}
#: summary.json keys the report has said above (the epochs, the outliers) or shows elsewhere
_SAID = {"engine", "alignment", "n_imu", "n_epochs", "n_outliers", "n_rejected"}
