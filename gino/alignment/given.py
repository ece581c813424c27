"""``method = "given"``: the initial state typed into the run file.

The keys are those of DESIGN §3 (``lat_deg, lon_deg, h_m, vel_ned_mps, roll_deg, pitch_deg,
heading_deg`` and the ``sd_*`` keys).  A sigma that is not given takes the value of
:data:`DEFAULT_SD`: loose enough for a state read off another system's display or a map,
tight enough for a filter to start from (see the README, "Initial alignment").
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..rotation import rpy_to_quat
from ..units import DEG
from .report import AlignmentReport, make_report

#: Sigma used for a ``given`` value whose ``sd_*`` key is absent (run-file units).
DEFAULT_SD = {
    "sd_n_m": 1.0, "sd_e_m": 1.0, "sd_d_m": 1.0,
    "sd_vn_mps": 0.1, "sd_ve_mps": 0.1, "sd_vd_mps": 0.1,
    "sd_roll_deg": 1.0, "sd_pitch_deg": 1.0, "sd_heading_deg": 5.0,
}


def start_epoch(imu_time_s: np.ndarray, processing: dict) -> float:
    """The first IMU epoch at or after ``[processing] start_s`` (the first epoch without it)."""
    t = imu_time_s
    start = processing.get("start_s")
    if start is None:
        return float(t[0])
    i = int(np.searchsorted(t, float(start), side="left"))
    if i >= t.size:
        raise InputError(f"processing.start_s = {start} is after the last IMU epoch "
                         f"({t[-1]:.3f} s)")
    return float(t[i])


def given_alignment(alignment: dict, processing: dict, imu_time_s: np.ndarray) -> AlignmentReport:
    """The initial state written in ``[alignment]`` (``method = "given"``).

    Parameters
    ----------
    alignment : dict
        The validated ``[alignment]`` table.
    processing : dict
        The validated ``[processing]`` table (for ``start_s``).
    imu_time_s : (n,) float64
        IMU epochs, to place the state when ``[alignment] time_s`` is absent.
    """
    missing = [k for k in ("lat_deg", "lon_deg", "h_m", "roll_deg", "pitch_deg", "heading_deg")
               if k not in alignment]
    if missing:
        raise InputError(f"alignment: method 'given' needs {', '.join(missing)}")
    if "time_s" in alignment:
        t = float(alignment["time_s"])
        if not imu_time_s[0] <= t <= imu_time_s[-1]:
            raise InputError(f"alignment.time_s = {t} is outside the IMU record "
                             f"({imu_time_s[0]:.3f} to {imu_time_s[-1]:.3f} s)")
    else:
        t = start_epoch(imu_time_s, processing)
    sd = {k: float(alignment.get(k, v)) for k, v in DEFAULT_SD.items()}
    lat = float(alignment["lat_deg"])
    if not -90.0 <= lat <= 90.0:
        raise InputError(f"alignment.lat_deg must be in [-90, 90], got {lat}")
    llh = np.array([lat * DEG, float(alignment["lon_deg"]) * DEG, float(alignment["h_m"])])
    vel = np.array(alignment.get("vel_ned_mps", [0.0, 0.0, 0.0]), dtype=np.float64)
    rpy = np.array([alignment["roll_deg"], alignment["pitch_deg"], alignment["heading_deg"]],
                   dtype=np.float64) * DEG
    defaulted = sorted(k for k in DEFAULT_SD if k not in alignment)
    return make_report(
        time_s=t, llh=llh, vel_n=vel, q_nb=rpy_to_quat(rpy),
        sd_ned_m=[sd["sd_n_m"], sd["sd_e_m"], sd["sd_d_m"]],
        sd_vel_ned_mps=[sd["sd_vn_mps"], sd["sd_ve_mps"], sd["sd_vd_mps"]],
        sd_rpy_rad=np.array([sd["sd_roll_deg"], sd["sd_pitch_deg"], sd["sd_heading_deg"]]) * DEG,
        method="given", details={"default_sd": defaulted})
