#!/usr/bin/env python3
"""Benchmark of the closed-form ECEF mechanization and the simulator.

Prints three tables:

1. free-inertial navigation time for 10 min, 1 h and 4 h of 200 Hz data (median of
   three runs, compilation excluded; the time does not depend on the motion, so a
   stationary record is used);
2. the algorithmic error of the mechanization on a noise-free 10-minute MMV run
   (same scenario at every rate): the plain closed form (constant rate and force over a
   sample, the thesis' hypothesis) and with two-sample coning/sculling corrections;
3. the simulator's time for one hour of tactical MMV data at 200 Hz with three antennas.

Run: ``python bench/bench_mechanization.py`` (or ``make bench``).
"""

from __future__ import annotations

import statistics
import time

import numpy as np
from scipy.spatial.transform import Rotation

from gino.earth import ned_error
from gino.mechanization import mechanize
from gino.simulate import simulate_mmv, simulate_static
from gino.types import InitialState


def _initial(truth):
    z = np.zeros(3)
    return InitialState(truth.time_s[0], truth.llh[0], truth.vel_n[0], truth.q_nb[0], z, z, z)


def _timed(fn, repeat=3):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def timing_table():
    print("free-inertial navigation, 200 Hz (median of 3, compiled)")
    print(f"{'record':>8} {'epochs':>10} {'time s':>8} {'us/epoch':>9}")
    warm = simulate_static(10.0, imu_rate_hz=200.0, grade=None, antennas=0)
    mechanize(warm.imu, _initial(warm.truth))
    for label, seconds in (("10 min", 600.0), ("1 h", 3600.0), ("4 h", 14400.0)):
        sim = simulate_static(seconds, imu_rate_hz=200.0, grade="tactical", antennas=0)
        init = _initial(sim.truth)
        t = _timed(lambda: mechanize(sim.imu, init))
        n = len(sim.imu)
        print(f"{label:>8} {n:>10d} {t:>8.2f} {1e6 * t / n:>9.2f}")
        del sim


def _errors(traj, truth):
    e = ned_error(traj.llh, truth.llh)
    att = (Rotation.from_quat(traj.q_nb) * Rotation.from_quat(truth.q_nb).inv()).magnitude()
    return np.hypot(e[:, 0], e[:, 1]).max(), np.abs(e[:, 2]).max(), np.degrees(att.max())


def accuracy_table():
    print("\nalgorithmic error, noise-free 10-min MMV run (max over the run)")
    print(f"{'rate Hz':>8} | {'plain: hor m':>12} {'vert m':>8} {'att deg':>9} | "
          f"{'coning/sculling: hor m':>22} {'vert m':>8} {'att deg':>9}")
    for rate in (50.0, 100.0, 200.0, 400.0):
        sim = simulate_mmv(600.0, imu_rate_hz=rate, grade=None, seed=11, static_start_s=60.0,
                           static_end_s=30.0, antennas=0)
        init = _initial(sim.truth)
        p = _errors(mechanize(sim.imu, init, compensate=False), sim.truth)
        c = _errors(mechanize(sim.imu, init, compensate=True), sim.truth)
        print(f"{rate:>8.0f} | {p[0]:>12.4f} {p[1]:>8.4f} {p[2]:>9.2e} | "
              f"{c[0]:>22.4f} {c[1]:>8.4f} {c[2]:>9.2e}")


def simulator_table():
    print("\nsimulator: 1 h tactical MMV, 200 Hz, 3 antennas")
    t = _timed(lambda: simulate_mmv(3600.0, imu_rate_hz=200.0, grade="tactical", seed=1),
               repeat=1)
    print(f"  {t:.2f} s")


if __name__ == "__main__":
    timing_table()
    accuracy_table()
    simulator_table()
