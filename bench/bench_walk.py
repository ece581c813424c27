"""Real walk: GNSS outages on the rtklibexplorer walk_0827 (consumer MEMS IMU, u-blox RTK,
carried by hand in tight turns; RTK float from 88 s on).

Starts from the recommended run file ``docs/user-guide/examples/walk_0827.toml`` and takes
its choices away one by one, back to the engine's defaults (with the recommended
alignment: the default one finds no straight stretch on a walk).  Each set-up is
processed with GNSS removed in five 10 s windows while walking on RTK fixes (20, 33, 46,
59 and 72 s after the first GNSS epoch); the table gives the largest horizontal error of
the antenna against the withheld fixes per outage, forward and smoothed, the GNSS
observations the filter rejected and the RMS of the north/east error over its sigma in
the outages.  ``--scan`` moves the 10 s outages over the fix part of the walk (a start
every 4 s from 20 s to 76 s, 13 s apart in a run).

Usage: ``python bench/bench_walk.py [--scan]``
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

RUN_FILE = EXAMPLES / "walk_0827.toml"
STARTS_S, LENGTH_S = (20.0, 33.0, 46.0, 59.0, 72.0), 10.0


def setups() -> list[tuple[str, dict]]:
    """``(label, run data)`` from the engine's defaults to the recommended set-up."""
    rec = tomllib.loads(RUN_FILE.read_text())
    # each choice of the recommended set-up, the last one first, and what taking it away
    # leaves
    steps = [("+ back_to_start (the standing start processed too) = recommended",
              ("alignment", "back_to_start")),
             ("+ estimate_noise", ("processing", "estimate_noise")),
             ("+ estimate_time_offset", ("processing", "estimate_time_offset",
                                         "time_offset_sd_s")),
             ("+ float sigma floor 0.15 m", ("gnss", "sd_floor_m")),
             ("+ vehicle = pedestrian (ZUPT at standstill)", ("processing", "vehicle"))]
    out, data = [], copy.deepcopy(rec)
    for label, (table, *keys) in steps:
        out.append((label, copy.deepcopy(data)))
        target = data[table][0] if table == "gnss" else data[table]
        for key in keys:
            target.pop(key)
    out.append(("eskf defaults (recommended alignment)", data))
    return out[::-1]


def main(argv=None) -> int:
    from gino.runfile import parse_run
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scan", action="store_true", help="outages moved over the walk")
    args = ap.parse_args(argv)
    if not SHARED_DATA.is_dir():
        print(f"bench_walk: {SHARED_DATA} not found; nothing to do")
        return 0
    runs = [(label, parse_run(data, RUN_FILE)) for label, data in setups()]
    t0 = first_gnss_s(runs[-1][1])
    outages = windows(t0, STARTS_S, LENGTH_S)
    scores = [score(run, outages, label) for label, run in runs]
    print("walk_0827, engine eskf with smoother, kinematic alignment (min 0.8 m/s, course "
          "rate up to 60 deg/s)\n")
    print(table(scores, t0))
    rec = scores[-1].summary
    print(f"\ntime offset estimated: {rec['gnss_time_delay_s']:+.4f} s "
          f"(+- {rec['gnss_time_delay_sd_s']:.4f} s)")
    est = rec["noise_estimate"]["parameters"]
    print("noise estimate: " + ", ".join(f"{k} {v['before']:.3g} -> {v['after']:.3g}"
                                         for k, v in est.items()))
    if args.scan:
        print("\n10 s outages moved over the fixed part of the walk (a start every 4 s from "
              "20 s to 76 s)\n")
        print(scan_header(0.5))
        print(scan(runs[-1][1], t0, 20.0, 76.0, 4.0, LENGTH_S, 13.0, runs[-1][0],
                   threshold_m=0.5))
    return 0


if __name__ == "__main__":
    sys.exit(main())
