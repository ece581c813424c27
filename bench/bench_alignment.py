"""Timing of the alignment maths on long records (prints a table; not a test)."""

import time

import numpy as np

from gino.alignment import coarse_attitude, three_antenna_attitude
from gino.grades import load_grade
from gino.simulate import simulate_mmv, simulate_static


def _time(fn, repeat=3):
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def main():
    rows = []
    sim = simulate_static(3600.0, imu_rate_hz=200.0, grade="navigation", seed=1)
    w, f = sim.imu.rates()
    llh = sim.truth.llh[0]
    model = load_grade("navigation")
    rows.append(("static-coarse, 1 h at 200 Hz (720k samples)",
                 _time(lambda: coarse_attitude(f, w, llh, 3600.0, model))))
    sim = simulate_mmv(3600.0, imu_rate_hz=100.0, grade="tactical", antennas=3, seed=2)
    rows.append((f"three-antenna attitude, 1 h at 1 Hz ({len(sim.gnss[0])} epochs)",
                 _time(lambda: three_antenna_attitude(sim.gnss))))
    t = sim.imu.time_s[::10]
    rows.append((f"three-antenna attitude at 10 Hz IMU epochs ({t.size} epochs)",
                 _time(lambda: three_antenna_attitude(sim.gnss, t))))
    print(f"{'case':60s} {'seconds':>8s}")
    for name, sec in rows:
        print(f"{name:60s} {sec:8.3f}")


if __name__ == "__main__":
    main()
