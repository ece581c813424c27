"""Free-inertial navigation: the closed-form ECEF mechanization, no aiding.

It shows what the IMU alone does from the aligned start (drift, Schuler oscillation,
vertical-channel divergence) and validates data and alignment.  GNSS is ignored.

``[processing]`` keys used: ``coning_sculling`` (default true) - the two-sample coning and
sculling corrections of :mod:`gino.mechanization`.  The trajectory carries no σ: an honest
free-inertial σ needs the full error-state propagation, which is what the ``eskf`` engine
does (run it with every GNSS epoch in ``gnss_outages`` for a propagated-only σ).
"""

from __future__ import annotations

import numpy as np

from ..earth import ned_offset
from ..mechanization import mechanize
from ..result import Result


def run(inputs, initial, processing: dict, progress=None, should_stop=None) -> Result:
    """Mechanize ``inputs.imu`` from ``initial``; see the module docstring."""
    compensate = bool(processing.get("coning_sculling", True))
    traj = mechanize(inputs.imu, initial, compensate=compensate, progress=progress,
                     should_stop=should_stop)
    d = ned_offset(traj.llh[0], traj.llh[-1])
    summary = {
        "mechanization": "closed-form ECEF" + (", coning/sculling" if compensate else ""),
        "duration_s": float(traj.time_s[-1] - traj.time_s[0]),
        "end_offset_ned_m": [float(v) for v in d],
        "end_speed_mps": float(np.linalg.norm(traj.vel_n[-1])),
    }
    return Result(engine="free-inertial", trajectory=traj, initial=initial, summary=summary)
