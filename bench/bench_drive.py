"""Real drive: GNSS outages on the rtklibexplorer drive_0708 (consumer MEMS IMU, u-blox RTK).

Starts from the recommended run file ``docs/user-guide/examples/drive_0708.toml`` (raw
``imu_1934.csv`` with its ``.tag``, ``gnss_1934_sf.pos``) and takes its improvements away
one by one, back to the set-up of issue #22 (the ticks stretched over the tag, the
``gino sync`` offset against the receiver's velocities, engine defaults, the alignment
on the first straight stretch).  Each set-up is
processed with GNSS removed in five 30 s windows while driving (from 120 s after the
first GNSS epoch, every 90 s: the windows of the issue's table); the tables give the
largest horizontal error of the antenna against the withheld RTK fixes per outage,
forward and smoothed, the GNSS observations the filter rejected and the RMS of the
north/east error over its sigma in the outages.  The KF-GINS row is the issue's
(unconstrained forward filter, same files and offset).

``--scan`` also moves 30 s outages over the whole drive (a start every 15 s from 80 s to
500 s after the first epoch, five per run) for the recommended set-up; ``--estimate-noise``
adds the recommended set-up with ``estimate_noise = true`` (about a minute).  A row without
the car profile's NHC pitch compliance shows what that state gives.

Usage: ``python bench/bench_drive.py [--scan] [--estimate-noise] [--write-run drive.toml]``
"""

from __future__ import annotations

import argparse
import copy
import sys
import tomllib
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _realdata import (EXAMPLES, SHARED_DATA, first_gnss_s, scan, scan_header,  # noqa: E402
                       score, table, windows)

RUN_FILE = EXAMPLES / "drive_0708.toml"
#: The outages of issue #22: 30 s, from 120 s after the first GNSS epoch, every 90 s.
STARTS_S, LENGTH_S = (120.0, 210.0, 300.0, 390.0, 480.0), 30.0
#: KF-GINS forward (no vehicle constraints), issue #22: horizontal maxima per outage (m).
PEER = {"KF-GINS forward (issue #22)": (58, 68, 126, 37, 84)}
#: ``gino sync`` against the receiver's velocities on the stretched tick times (the
#: offset the issue's set-up used).
VELOCITY_OFFSET_S = -0.0764


def _without(data: dict, *paths: str) -> dict:
    out = copy.deepcopy(data)
    for p in paths:
        *head, last = p.split(".")
        table = out
        for h in head:
            table = table[0] if isinstance(table, list) else table
            table = table.get(h, {})
        (table[0] if isinstance(table, list) else table).pop(last, None)
    return out


def setups() -> list[tuple[str, dict]]:
    """``(label, run data)`` from the issue's set-up to the recommended one."""
    rec = tomllib.loads(RUN_FILE.read_text())
    today = _without(rec, "imu.errors", "imu.csv.time_tag_method", "gnss.sd_floor_m",
                     "gnss.sd_vel_floor_mps", "processing.vehicle",
                     "processing.gnss_velocity", "processing.gnss_velocity_latency_s",
                     "alignment.back_to_start")
    today["imu"]["time_offset_s"] = VELOCITY_OFFSET_S
    nhc = copy.deepcopy(today)
    nhc["processing"]["nhc"] = True
    tags = copy.deepcopy(today)
    tags["imu"]["csv"]["time_tag_method"] = "write-times"
    tags["imu"]["time_offset_s"] = rec["imu"]["time_offset_s"]
    car = copy.deepcopy(tags)
    car["processing"]["vehicle"] = "car"
    arw = copy.deepcopy(car)
    arw["imu"]["errors"] = copy.deepcopy(rec["imu"]["errors"])
    vel = _without(rec, "alignment.back_to_start")
    return [("issue #22: ticks stretched, offset vs velocities, eskf defaults", today),
            ("the same + NHC", nhc),
            ("ticks on the tag's write times, offset vs positions", tags),
            ("+ vehicle = car (NHC, boresight, pitch compliance, ZUPT/ZARU)", car),
            ("+ gyro_arw_deg_sqrth = 15", arw),
            ("+ GNSS velocity with its latency, sigma floors", vel),
            ("+ alignment back_to_start = recommended", rec)]


def main(argv=None) -> int:
    from gino.runfile import parse_run, write_run
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scan", action="store_true", help="outages moved over the whole drive")
    ap.add_argument("--estimate-noise", action="store_true",
                    help="also the recommended set-up with estimate_noise = true")
    ap.add_argument("--write-run", metavar="TOML", help="write the recommended run file")
    args = ap.parse_args(argv)
    if not SHARED_DATA.is_dir():
        print(f"bench_drive: {SHARED_DATA} not found; nothing to do")
        return 0
    runs = [(label, parse_run(data, RUN_FILE)) for label, data in setups()]
    rec = runs[-1][1]
    runs.append(("recommended without the pitch compliance", rec.updated(
        {"processing": {"nhc_pitch_compliance": False}})))
    if args.estimate_noise:
        runs.append(("recommended + estimate_noise", rec.updated(
            {"processing": {"estimate_noise": True}})))
    if args.write_run:
        write_run(rec, args.write_run)
    t0 = first_gnss_s(runs[-1][1])
    outages = windows(t0, STARTS_S, LENGTH_S)
    scores = [score(run, outages, label) for label, run in runs]
    print("drive_0708, engine eskf with smoother, kinematic alignment\n")
    print(table(scores, t0, PEER))
    for s in scores:
        est = s.summary.get("noise_estimate")
        if est:
            changed = ", ".join(f"{k} {v['before']:.3g} -> {v['after']:.3g}"
                                for k, v in est["parameters"].items())
            print(f"\n{s.label}: {changed}")
    n_rec = len(setups()) - 1
    print(f"\nprocess wall time of the recommended set-up {scores[n_rec].wall_s:.1f} s")
    if args.scan:
        print("\n30 s outages moved over the drive (a start every 15 s from 80 s to 500 s)\n")
        print(scan_header(1.0))
        print(scan(runs[n_rec][1], t0, 80.0, 500.0, 15.0, LENGTH_S, 90.0, runs[n_rec][0],
                   threshold_m=1.0))
    return 0


if __name__ == "__main__":
    sys.exit(main())
