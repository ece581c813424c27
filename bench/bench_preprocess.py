"""Preprocessing benchmark: denoising effect on a simulated static run and on a manoeuvre,
and the speed of each step on a one-hour 200 Hz record.

Run: ``.venv/bin/python bench/bench_preprocess.py``; prints tables (numbers quoted in
the README, "Inertial data treatment").
"""

from __future__ import annotations

import time

import numpy as np

from gino.preprocess.allan import allan_imu
from gino.preprocess.denoise import denoise_array, parse_denoise
from gino.preprocess.drift import drift_analysis, random_walk_coefficient
from gino.preprocess.static import detect_static_windows
from gino.simulate import simulate_static
from gino.types import ImuData, InitialState
from gino.units import DEG

METHODS = {
    "none": {"method": "none"},
    "moving-average 10": {"method": "moving-average", "window_samples": 10},
    "FIR 10 Hz": {"method": "fir", "cutoff_hz": 10.0},
    "FIR 2 Hz": {"method": "fir", "cutoff_hz": 2.0},
    "wavelet haar L4 zero": {"method": "wavelet", "wavelet": "haar", "level": 4, "rule": "zero"},
    "wavelet db4 L4 soft universal": {"method": "wavelet", "wavelet": "db4", "level": 4},
    "wavelet db4 L6 hard sure": {"method": "wavelet", "wavelet": "db4", "level": 6,
                                 "threshold": "hard", "rule": "sure"},
}


def static_table(grade="mems", duration_s=600.0, rate_hz=100.0):
    sim = simulate_static(duration_s, imu_rate_hz=rate_hz, grade=grade, kind="rate", seed=7,
                          rpy_deg=(1.0, -2.0, 40.0))
    tr = sim.truth
    init = InitialState(tr.time_s[0], tr.llh[0], tr.vel_n[0], tr.q_nb[0], np.ones(3),
                        np.ones(3), np.ones(3))
    # as after the bias step: the record's mean true gyro bias removed
    gyro = sim.imu.gyro - sim.imu_errors["gyro_bias_rps"].mean(axis=0)
    rows = []
    base = None
    for name, table in METHODS.items():
        cfg = parse_denoise(table, rate_hz)
        imu = ImuData(sim.imu.time_s, denoise_array(gyro, rate_hz, cfg), sim.imu.accel,
                      kind="rate")
        res = drift_analysis(imu, init)
        rw01 = np.mean([random_walk_coefficient(res.time_s, res.angle_error_deg[:, k], 0.1)
                        for k in range(3)]) * 60.0
        rw1 = float(np.mean(res.random_walk_deg_sqrth))
        rw10 = np.mean([random_walk_coefficient(res.time_s, res.angle_error_deg[:, k], 10.0)
                        for k in range(3)]) * 60.0
        row = (name, rw01, rw1, rw10, float(np.mean(np.abs(res.rate_deg_min))))
        base = base or row
        rows.append(row)
    print(f"\nStatic {grade} run, {duration_s:.0f} s at {rate_hz:.0f} Hz: attitude random walk "
          "(deg/sqrt(h), mean of the 3 axes) measured over 0.1 s / 1 s / 10 s lags")
    print(f"{'method':32s} {'RW 0.1s':>9s} {'RW 1s':>9s} {'RW 10s':>9s} {'ratio 0.1s':>10s} "
          f"{'ratio 1s':>9s} {'drift deg/min':>13s}")
    for name, a, b, c, d in rows:
        print(f"{name:32s} {a:9.4f} {b:9.4f} {c:9.4f} {a / base[1]:10.3f} {b / base[2]:9.3f} "
              f"{d:13.4f}")


def manoeuvre_table(rate_hz=100.0, grade="mems"):
    """A 90 deg turn in 4 s and a 0.4 s speed bump (pitch +-2 deg) with the grade's white gyro
    noise: the largest error of the denoised rate and of its integral against the clean signal
    ("none" shows the noise alone)."""
    from gino.grades import load_grade
    t = np.arange(0.0, 60.0, 1.0 / rate_hz)
    yaw_rate = np.where((t > 20) & (t < 24), np.pi / 2 / 4 * (1 - np.cos(2 * np.pi * (t - 20) / 4)),
                        0.0)
    bump = (t > 40) & (t < 40.4)
    pitch_rate = np.where(bump, 2 * DEG * 2 * np.pi / 0.4 * np.sin(2 * np.pi * (t - 40) / 0.4), 0.0)
    gyro = np.column_stack([np.zeros_like(t), pitch_rate, yaw_rate])
    noise_sd = load_grade(grade).gyro_arw_rad_sqrts * np.sqrt(rate_hz)
    noisy = gyro + np.random.default_rng(3).normal(0.0, noise_sd, gyro.shape)
    print(f"\nManoeuvre at {rate_hz:.0f} Hz with {grade} gyro noise: largest error of the "
          "denoised rate and of its integral against the clean signal")
    print(f"{'method':32s} {'turn rate deg/s':>15s} {'heading deg':>12s} {'bump rate deg/s':>15s} "
          f"{'pitch deg':>10s} {'end heading deg':>15s}")
    for name, table in METHODS.items():
        y = denoise_array(noisy, rate_hz, parse_denoise(table, rate_hz))
        err = y - gyro
        ang = np.cumsum(err, axis=0) / rate_hz
        turn = (t > 15) & (t < 30)
        bmp = (t > 38) & (t < 43)
        print(f"{name:32s} {np.abs(err[turn, 2]).max() / DEG:15.4f} "
              f"{np.abs(ang[turn, 2]).max() / DEG:12.4f} {np.abs(err[bmp, 1]).max() / DEG:15.4f} "
              f"{np.abs(ang[bmp, 1]).max() / DEG:10.4f} {abs(ang[-1, 2]) / DEG:15.5f}")


def speed_table():
    rate_hz, n = 200.0, 200 * 3600
    rng = np.random.default_rng(1)
    t = np.arange(n) / rate_hz
    imu = ImuData(t, rng.normal(0, 1e-3, (n, 3)), rng.normal(0, 1e-2, (n, 3)) + [0, 0, -9.8],
                  kind="rate")
    print("\nSpeed on a one-hour 200 Hz record (720,000 samples)")
    jobs = [("static detection", lambda: detect_static_windows(imu))]
    for name in ("moving-average 10", "FIR 10 Hz", "wavelet db4 L4 soft universal",
                 "wavelet db4 L6 hard sure"):
        cfg = parse_denoise(METHODS[name], rate_hz)
        jobs.append((f"denoise {name}", lambda cfg=cfg: denoise_array(imu.gyro, rate_hz, cfg)))
    jobs.append(("Allan deviation + fit (6 axes)", lambda: allan_imu(imu)))
    for name, job in jobs:
        t0 = time.perf_counter()
        job()
        print(f"  {name:40s} {time.perf_counter() - t0:7.2f} s")


if __name__ == "__main__":
    static_table()
    manoeuvre_table()
    speed_table()
