#!/usr/bin/env python3
"""Rebuild the bundled sample data byte for byte (``make sample-data``).

* ``sample_run.toml`` + ``imu.txt``, ``ant1.pos`` .. ``ant3.pos``, ``truth.nav``,
  ``simulation.json``: a 15-minute mobile-mapping run near Milan - tactical-grade IMU
  (HG1700-like) at 100 Hz as increments, three roof antennas at 1 Hz (RTKLIB .pos, RTK
  fix/float, dropouts, a few GNSS faults listed in simulation.json), truth at 10 Hz;
  the run file uses the ESKF engine with the given (true) initial state.
* ``six_face/``: a six-face calibration session of a MEMS IMU (IMU400CC-like), 100 Hz,
  60 s per face, one antenna on a surveyed pillar.

Usage: ``python sample_data/make_sample_data.py [OUT_DIR]`` (default: this folder).
"""

from __future__ import annotations

import sys
from pathlib import Path

from gino.simulate import GnssOptions, simulate_mmv, simulate_six_face
from gino.simulate.writers import write_run_files

SEED = 20260614  # a drive with turns, a U-turn, speed humps and stops
MMV = dict(duration_s=900.0, imu_rate_hz=100.0, grade="tactical", kind="increment",
           antennas=3, seed=SEED, heading_deg=62.0,
           gnss=GnssOptions(height_jumps_per_h=2.0, outlier_prob=0.002))
SIX_FACE = dict(hold_s=60.0, turn_s=15.0, lead_s=30.0, imu_rate_hz=100.0, grade="mems",
                seed=SEED + 1)


def build(out: Path) -> list[Path]:
    """Write the sample run and the six-face session into ``out``; returns the run files."""
    out = Path(out)
    mmv = simulate_mmv(**MMV)
    run = write_run_files(mmv, out, engine="eskf", alignment="given", truth_rate_hz=10.0,
                          run_name="sample_run.toml",
                          name="GINO sample: simulated MMV run near Milan (15 min)")
    six = simulate_six_face(**SIX_FACE)
    cal = write_run_files(six, out / "six_face", engine="free-inertial", alignment="given",
                          truth_rate_hz=10.0,
                          name="GINO sample: six-face calibration session (MEMS)")
    return [run, cal]


if __name__ == "__main__":
    target = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parent
    for path in build(target):
        print(path)
