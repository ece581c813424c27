"""Reader and writer benchmark: GINO against numpy on the same files.

- a 1-hour 200 Hz KF-GINS IMU text file (720,000 lines) read by ``gino.io.kfgins.read_imu``
  (all checks included, an ImuData out) and by ``numpy.loadtxt``;
- a 1-hour 4 Hz RTKLIB ``.pos`` file (14,400 epochs, with velocity columns) in its
  ``week tow`` layout, where ``numpy.loadtxt(comments="%")`` can read it too, and in its
  date-time layout (``numpy.loadtxt`` needs a converter for that one: not timed);
- writing ``trajectory.csv`` for 720,000 epochs against ``numpy.savetxt`` of the same table
  (savetxt timed on a tenth of the rows and scaled, it takes too long otherwise).

Run: ``.venv/bin/python bench/bench_readers.py [--repeat N]``; files go to a temporary
folder.  Prints one table; the ratio is GINO time / numpy time (below 1: GINO is faster).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from gino.io import export, kfgins, rtklib
from gino.rotation import rpy_to_quat
from gino.types import GnssData, ImuData, Trajectory


def _best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def _pair(fa, fb, repeat: int) -> tuple[float, float]:
    """Best times of two functions run alternately (so a busy machine hits both alike)."""
    ta, tb = [], []
    for _ in range(repeat):
        ta.append(_best(fa, 1))
        tb.append(_best(fb, 1))
    return min(ta), min(tb)


def make_imu(folder: Path, hours: float = 1.0, rate_hz: float = 200.0) -> Path:
    rng = np.random.default_rng(1)
    n = int(hours * 3600 * rate_hz)
    dt = 1.0 / rate_hz
    t = 456300.0 + np.arange(n) * dt
    imu = ImuData(time_s=t, gyro=rng.normal(0, 2e-3, (n, 3)) * dt,
                  accel=(rng.normal(0, 0.05, (n, 3)) + [0, 0, -9.8]) * dt, kind="increment")
    path = folder / "imu_1h_200hz.txt"
    kfgins.write_imu(path, imu)
    return path


def make_pos(folder: Path, hours: float = 1.0, rate_hz: float = 4.0) -> tuple[Path, Path]:
    rng = np.random.default_rng(2)
    n = int(hours * 3600 * rate_hz)
    t = 243258.0 + np.arange(n) / rate_hz
    llh = np.column_stack((np.radians(40.1) + 1e-7 * np.cumsum(rng.normal(size=n)),
                           np.radians(-105.1) + 1e-7 * np.cumsum(rng.normal(size=n)),
                           1600 + np.cumsum(rng.normal(0, .01, n))))
    g = GnssData(time_s=t, llh=llh, sd_ned_m=np.full((n, 3), 0.01),
                 quality=np.ones(n, np.int64), num_sats=np.full(n, 21, np.int64),
                 vel_ned_mps=rng.normal(0, 5, (n, 3)), sd_vel_ned_mps=np.full((n, 3), 0.05))
    week_tow, dated = folder / "gnss_1h_week_tow.pos", folder / "gnss_1h_date.pos"
    rtklib.write_pos(week_tow, g)
    rtklib.write_pos(dated, g, week=2374)
    return week_tow, dated


def make_trajectory(n: int) -> Trajectory:
    s = np.arange(n) / 200.0
    rpy = np.column_stack((0.01 * np.sin(s), 0.02 * np.cos(s), (0.01 * s) % (2 * np.pi)))
    return Trajectory(time_s=456300.0 + s,
                      llh=np.column_stack((0.7 + 1e-7 * s, 0.2 + 2e-7 * s, 100 + 0.01 * s)),
                      vel_n=np.column_stack((np.cos(s), np.sin(s), 0 * s)), q_nb=rpy_to_quat(rpy),
                      sd_ned_m=np.full((n, 3), 0.02), sd_vel_ned_mps=np.full((n, 3), 0.005),
                      sd_rpy_rad=np.full((n, 3), 1e-4))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="runs per timing (best is kept)")
    args = ap.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory(prefix="gino_bench_") as tmp:
        folder = Path(tmp)
        imu_path = make_imu(folder)
        kfgins.read_imu(imu_path)      # compile and warm the page cache
        t_gino, t_np = _pair(lambda: kfgins.read_imu(imu_path), lambda: np.loadtxt(imu_path),
                             args.repeat)
        rows.append(("KF-GINS IMU 1 h 200 Hz (720,000 lines)", t_gino, "numpy.loadtxt", t_np))

        week_tow, dated = make_pos(folder)
        rtklib.read_pos(week_tow)
        t_gino, t_np = _pair(lambda: rtklib.read_pos(week_tow),
                             lambda: np.loadtxt(week_tow, comments="%"), args.repeat)
        rows.append(("RTKLIB .pos 1 h 4 Hz, week tow", t_gino, "numpy.loadtxt", t_np))
        t_gino = _best(lambda: rtklib.read_pos(dated), args.repeat)
        rows.append(("RTKLIB .pos 1 h 4 Hz, date time", t_gino, "-", float("nan")))

        traj = make_trajectory(720_000)
        out = folder / "trajectory.csv"
        export.write_trajectory_csv(out, traj)
        t_gino = _best(lambda: export.write_trajectory_csv(out, traj), args.repeat)
        table = export.trajectory_table(traj)
        tenth = table[: len(table) // 10]
        t_np = _best(lambda: np.savetxt(folder / "np.csv", tenth, delimiter=",", fmt="%.10g"),
                     1) * 10
        rows.append(("trajectory.csv 720,000 epochs (write)", t_gino, "numpy.savetxt", t_np))

    print(f"{'task':42s} {'GINO s':>8s}   {'numpy':14s} {'numpy s':>8s} {'ratio':>7s}")
    for task, tg, ref, tn in rows:
        ratio = tg / tn if np.isfinite(tn) else float("nan")
        print(f"{task:42s} {tg:8.3f}   {ref:14s} {tn:8.3f} {ratio:7.2f}")


if __name__ == "__main__":
    main()
