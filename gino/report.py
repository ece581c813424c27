"""The plain-text run report printed by ``gino process`` and stored in the project."""

from __future__ import annotations

import numpy as np

from .result import Result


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
    for name, sd, unit, scale in (("position sd", traj.sd_ned_m, "m", 1.0),
                                  ("velocity sd", traj.sd_vel_ned_mps, "m/s", 1.0),
                                  ("attitude sd", traj.sd_rpy_rad, "deg", np.degrees(1.0))):
        if sd is not None:
            med = np.median(sd, axis=0) * scale
            mx = np.max(sd, axis=0) * scale
            lines.append(f"{name:13s} median {med[0]:.4g} {med[1]:.4g} {med[2]:.4g}  "
                         f"max {mx[0]:.4g} {mx[1]:.4g} {mx[2]:.4g} {unit}")
    lines.append(f"outliers      {len(result.outliers)}")
    by_source: dict[str, int] = {}
    for o in result.outliers:
        by_source[f"{o.source}/{o.test}"] = by_source.get(f"{o.source}/{o.test}", 0) + 1
    for k, v in sorted(by_source.items()):
        lines.append(f"  {k}: {v}")
    skip = {"engine", "alignment"}
    for key, value in result.summary.items():
        if key not in skip and isinstance(value, (int, float, str, bool)):
            lines.append(f"{key:13s} {value}")
    return "\n".join(lines)
