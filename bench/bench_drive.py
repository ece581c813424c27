"""Real drive: GNSS outages on the rtklibexplorer drive_0708 (consumer MEMS IMU, u-blox RTK).

The run (one antenna, 100 Hz MEMS IMU, RTK fix at 4 Hz) is processed with the kinematic
alignment and engine ``eskf`` (the default 21 states, ZUPT, NHC, smoother) with simulated GNSS outages of
15 s and 30 s, one every 90 s from 120 s after the first GNSS epoch.  For each outage the
horizontal error of the antenna position (IMU position plus the rotated lever arm) against
the withheld RTK-fix positions is reported, forward and smoothed, with the largest ratio
of that error to its horizontal sigma.

Inputs: ``../shared/data/rtklibexplorer_gnss_imu/drive_0708`` (``DERIVED_imu_1934_gpst_si.csv``
and ``gnss_1934_sf.pos``); mounting, lever arm and IMU time offset from its PROVENANCE.

Usage: ``python bench/bench_drive.py [--time-offset -0.125 -0.076] [--no-zupt] [--no-nhc]
[--write-run drive.toml]``
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

ROOT = Path(__file__).resolve().parents[1]
FOLDER = ROOT.parent / "shared" / "data" / "rtklibexplorer_gnss_imu" / "drive_0708"

#: PROVENANCE: misalignment rpy [180, 0, 180] + [0, -6.79, 5.35] deg maps body to sensor; the
#: run file wants C_bs, its transpose, as roll, pitch, yaw.
SENSOR_TO_BODY_RPY_DEG = [-179.364, 6.760, 185.388]
#: PROVENANCE: GNSS offset [0, -0.05, -0.65] m minus IMU offset [0, 0, -0.65] m (FRD).
LEVER_ARM_M = [0.0, -0.05, 0.0]
#: IMU time offsets tried: the author's configuration (PROVENANCE) sets -0.125 s; ``gino
#: sync`` on this run (gyro heading rate against the GNSS course rate) gives -0.076 s.
TIME_OFFSETS_S = (-0.125, -0.076)
#: Consumer MEMS in a car: the "mems" grade with the turn-on errors PROVENANCE reports (gyro
#: biases of 0.1-0.2 deg/s, a 2 % accelerometer scale/bias error) and an effective white
#: rate noise of 10 deg/sqrt(h).  The datasheet-like value of the author's configuration
#: (0.0038 deg/s/sqrt(Hz) = 0.23 deg/sqrt(h)) is the chip at rest on a bench; in this car
#: the gyro scatter in the static windows with the engine running is already 0.5-4
#: deg/sqrt(h) per axis, and driving adds road vibration and the rate errors the filter does
#: not model (axis misalignment times the turn rate, g-sensitivity).  With the author's
#: noise values the filter rejects two thirds of the GNSS fixes.
IMU_ERRORS = {"gyro_bias_deg_h": 1000.0, "accel_bias_mgal": 20000.0,
              "accel_scale_ppm": 30000.0, "gyro_scale_ppm": 10000.0,
              "gyro_arw_deg_sqrth": 10.0}
#: GNSS sigma (m, N/E/D) in place of the receiver's fix sigma of about 1 cm, which is
#: optimistic for a car roof (multipath, the antenna's phase centre, the 4 Hz solution's
#: latency): 3 cm horizontal, 6 cm vertical.
FIX_SD_M = [0.03, 0.03, 0.06]
OUTAGE_FIRST_S, OUTAGE_EVERY_S, OUTAGE_LENGTHS_S = 120.0, 90.0, (15.0, 30.0)


def run_dict(time_offset_s: float, zupt: bool, nhc: bool, outages) -> dict:
    return {
        "imu": {"file": str(FOLDER / "DERIVED_imu_1934_gpst_si.csv"), "format": "csv",
                "kind": "rate", "grade": "mems", "sensor_to_body_rpy_deg": SENSOR_TO_BODY_RPY_DEG,
                "time_offset_s": time_offset_s,
                "csv": {"columns": ["time", "ax", "ay", "az", "gx", "gy", "gz"],
                        "delimiter": ",", "time_format": "unix-gpst"},
                "errors": IMU_ERRORS},
        "gnss": [{"file": str(FOLDER / "gnss_1934_sf.pos"), "format": "rtklib-pos",
                  "lever_arm_m": LEVER_ARM_M, "sd_m": FIX_SD_M}],
        "alignment": {"method": "kinematic"},
        "processing": {"engine": "eskf", "smoother": True, "zupt": zupt, "nhc": nhc,
                       "gnss_outages": outages},
    }


def outage_windows(t_first: float, t_last: float) -> list[list[float]]:
    out = []
    for i, start in enumerate(np.arange(t_first + OUTAGE_FIRST_S, t_last, OUTAGE_EVERY_S)):
        length = OUTAGE_LENGTHS_S[i % len(OUTAGE_LENGTHS_S)]
        if start + length < t_last - 5.0:
            out.append([float(start), float(start + length)])
    return out


def antenna_errors(traj, gnss, t0: float, t1: float):
    """Horizontal error (m) and its sigma at the RTK-fix epochs inside ``(t0, t1)``."""
    from gino.earth import C_en, ecef_to_llh, ned_error, llh_to_ecef
    from gino.types import Q_FIX
    m = (gnss.time_s > t0) & (gnss.time_s < t1) & (gnss.quality == Q_FIX)
    t = gnss.time_s[m]
    k = np.clip(np.searchsorted(traj.time_s, t), 1, len(traj) - 1)
    # the IMU epochs bracket the GNSS epoch: interpolate the antenna position in ECEF
    w = ((t - traj.time_s[k - 1]) / (traj.time_s[k] - traj.time_s[k - 1]))[:, None]
    ant = []
    for j in (k - 1, k):
        lever_n = Rotation.from_quat(traj.q_nb[j]).apply(np.array(gnss.lever_arm_b))
        ant.append(llh_to_ecef(traj.llh[j]) + np.einsum(
            "nij,nj->ni", C_en(traj.llh[j, 0], traj.llh[j, 1]), lever_n))
    e = ned_error(ecef_to_llh((1.0 - w) * ant[0] + w * ant[1]), gnss.llh[m])
    return np.hypot(e[:, 0], e[:, 1]), np.hypot(traj.sd_ned_m[k, 0], traj.sd_ned_m[k, 1])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--time-offset", type=float, nargs="+", default=list(TIME_OFFSETS_S),
                    help="IMU time offsets (s) added to the IMU time tags, one run each")
    ap.add_argument("--no-zupt", action="store_true")
    ap.add_argument("--no-nhc", action="store_true", help="without the non-holonomic constraint")
    ap.add_argument("--write-run", metavar="TOML",
                    help="write the run file (first offset, no outages) for gino process")
    args = ap.parse_args(argv)
    if not FOLDER.is_dir():
        print(f"bench_drive: {FOLDER} not found; nothing to do")
        return 0
    if args.write_run:
        from gino.runfile import parse_run, write_run
        write_run(parse_run(run_dict(args.time_offset[0], not args.no_zupt, not args.no_nhc,
                                     [])), args.write_run)
    for offset in args.time_offset:
        report_run(offset, not args.no_zupt, not args.no_nhc)
    return 0


def report_run(offset: float, zupt: bool, nhc: bool) -> None:
    from gino.pipeline import load_inputs, process
    from gino.runfile import parse_run

    base = parse_run(run_dict(offset, zupt, nhc, []))
    gnss = load_inputs(base).gnss_all[0]
    outages = outage_windows(gnss.time_s[0], gnss.time_s[-1])
    run = parse_run(run_dict(offset, zupt, nhc, outages))
    tic = time.perf_counter()
    result, _ = process(run)
    wall = time.perf_counter() - tic
    inn = result.innovations["gnss_pos"]
    print(f"drive_0708, eskf 21 states, kinematic alignment, ZUPT {'on' if zupt else 'off'}, "
          f"NHC {'on' if nhc else 'off'}, IMU time offset {offset:+.3f} s")
    print(f"GNSS position: {len(inn.time_s)} used, {int((~inn.accepted).sum())} rejected; "
          f"RMS normalised innovation N/E/D "
          + " / ".join(f"{x:.2f}" for x in np.sqrt(np.mean(inn.normalised[inn.accepted] ** 2, 0))))
    print()
    print("| outage | start [s] | length [s] | forward max H [m] | max H/sigma | "
          "smoothed max H [m] | max H/sigma |")
    print("|---|---|---|---|---|---|---|")
    for i, (a, b) in enumerate(outages, 1):
        cells = []
        for traj in (result.forward, result.trajectory):
            h, sd = antenna_errors(traj, gnss, a, b)
            cells.append(f"{h.max():.2f} | {np.max(h / sd):.1f}")
        print(f"| {i} | {a - gnss.time_s[0]:.0f} | {b - a:.0f} | {cells[0]} | {cells[1]} |")
    print()
    print(f"process wall time {wall:.1f} s ({len(result.trajectory)} IMU epochs)")
    print()


if __name__ == "__main__":
    sys.exit(main())
