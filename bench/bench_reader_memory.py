"""Peak memory and time of every reader per MB of input, on ordinary and degenerate files.

Each reader runs in a fresh process (``python bench/bench_reader_memory.py --one ...``),
which reads a tiny file first (numba kernels loaded, imports done), resets the kernel's
peak-RSS mark (``/proc/self/clear_refs``, Linux), reads the measured file and reports the
peak's growth over the resident memory before.  Memory-mapped file
pages count as resident once touched, so a reader that scans a file once shows about 1 x
its size from the mapping alone.

Files (in a temporary folder): a KF-GINS IMU file, KF-GINS GNSS and .nav files, an RTKLIB
.pos file, the same IMU as a comma-separated description (``[imu.csv]``), a GNSS csv, a
NovAtel IMR, an SBET, a GINO trajectory.csv and a project; then degenerate ones: a file of
NUL bytes and a file of blank lines read as KF-GINS IMU (text), as csv and as RTKLIB.  A
degenerate file must be refused quickly with a named error, using little memory.

Run: ``.venv/bin/python bench/bench_reader_memory.py [--mb 50] [--degenerate-mb 1024]``.
Prints one table: reader, file MB, seconds, peak growth MB and MB per input MB, outcome.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

CSV_IMU = {"columns": ["time", "gx", "gy", "gz", "ax", "ay", "az"], "delimiter": ","}
CSV_GNSS = {"columns": ["time", "lat", "lon", "h", "sd_n", "sd_e", "sd_d"], "delimiter": ","}
RUN = '[imu]\nfile = "imu.txt"\n[[gnss]]\nfile = "a.pos"\n'


def _reader(name: str):
    from gino.io import export, imr, kfgins, rtklib, sbet, text
    from gino.project import load_project
    return {
        "kfgins-imu": kfgins.read_imu,
        "kfgins-gnss": kfgins.read_gnss,
        "kfgins-nav": kfgins.read_nav,
        "rtklib-pos": rtklib.read_pos,
        "csv-imu": lambda p: text.read_imu_csv(p, CSV_IMU, kind="rate"),
        "csv-gnss": lambda p: text.read_gnss_csv(p, CSV_GNSS),
        "imr": imr.read_imr,
        "sbet": sbet.read_sbet,
        "trajectory-csv": export.read_trajectory_csv,
        "project": load_project,
    }[name]


def _peak_mb() -> float:
    """Peak resident memory (MB) since the last :func:`_reset_peak`."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024.0
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _reset_peak() -> float:
    """Reset the kernel's peak-RSS mark to the current RSS (Linux >= 4.0); returns it."""
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")
    return _peak_mb()


def one(reader: str, path: str, warm: str) -> None:
    """Child process: warm up on ``warm``, then read ``path``; print a JSON line."""
    from gino.errors import GinoError
    fn = _reader(reader)
    try:
        fn(warm)
    except GinoError:
        pass
    base = _reset_peak()
    t0 = time.perf_counter()
    try:
        fn(path)
        outcome = "read"
    except GinoError as exc:
        outcome = "refused: " + str(exc).split(": ", 1)[-1][:60]
    print(json.dumps({"seconds": time.perf_counter() - t0, "growth_mb": _peak_mb() - base,
                      "outcome": outcome}))


def _imu(n: int):
    from gino.types import ImuData
    rng = np.random.default_rng(1)
    dt = 0.005
    t = 456300.0 + np.arange(n) * dt
    return ImuData(time_s=t, gyro=rng.normal(0, 2e-3, (n, 3)) * dt,
                   accel=(rng.normal(0, 0.05, (n, 3)) + [0, 0, -9.8]) * dt, kind="increment")


def _trajectory(n: int):
    from gino.rotation import rpy_to_quat
    from gino.types import Trajectory
    rng = np.random.default_rng(2)
    t = 456300.0 + np.arange(n) * 0.005
    llh = np.column_stack((np.radians(45.0) + np.arange(n) * 1e-9, np.full(n, 0.16),
                           100.0 + rng.normal(0, 0.01, n)))
    return Trajectory(time_s=t, llh=llh, vel_n=rng.normal(0, 1, (n, 3)),
                      q_nb=rpy_to_quat(rng.normal(0, 0.1, (n, 3))),
                      sd_ned_m=np.full((n, 3), 0.02), sd_vel_ned_mps=np.full((n, 3), 0.002),
                      sd_rpy_rad=np.full((n, 3), 1e-4))


def _gnss(n: int):
    from gino.types import GnssData
    rng = np.random.default_rng(3)
    t = 456300.0 + np.arange(n) * 0.2
    llh = np.column_stack((np.radians(45.0) + rng.normal(0, 1e-7, n),
                           np.radians(9.0) + rng.normal(0, 1e-7, n), 100 + rng.normal(0, 1, n)))
    return GnssData(time_s=t, llh=llh, sd_ned_m=np.full((n, 3), 0.02),
                    vel_ned_mps=rng.normal(0, 1, (n, 3)), sd_vel_ned_mps=np.full((n, 3), 0.01),
                    quality=np.ones(n, np.int64), num_sats=np.full(n, 12, np.int64))


def make_files(folder: Path, mb: float, degenerate_mb: float) -> list[tuple[str, Path]]:
    """(reader, file) pairs, each ordinary file about ``mb`` MB."""
    from gino.io import export, imr, kfgins, rtklib, sbet
    from gino.project import save_project
    from gino.runfile import parse_run
    n_imu = int(mb * 1e6 / 85)          # bytes per KF-GINS IMU line
    n_gnss = int(mb * 1e6 / 90)
    n_traj = int(mb * 1e6 / 190)
    imu = _imu(n_imu)
    files = []
    kfgins.write_imu(folder / "imu.txt", imu)
    files.append(("kfgins-imu", folder / "imu.txt"))
    g = _gnss(n_gnss)
    kfgins.write_gnss(folder / "gnss.txt", g)
    files.append(("kfgins-gnss", folder / "gnss.txt"))
    tr = _trajectory(n_traj)
    kfgins.write_nav(folder / "traj.nav", tr)
    files.append(("kfgins-nav", folder / "traj.nav"))
    rtklib.write_pos(folder / "gnss.pos", _gnss(int(mb * 1e6 / 200)), week=2300)
    files.append(("rtklib-pos", folder / "gnss.pos"))
    g_r, a_r = imu.rates()
    np.savetxt(folder / "imu.csv", np.column_stack((imu.time_s, g_r, a_r)), delimiter=",",
               fmt="%.9g")
    files.append(("csv-imu", folder / "imu.csv"))
    np.savetxt(folder / "gnss.csv", np.column_stack((g.time_s, np.degrees(g.llh[:, :2]),
                                                     g.llh[:, 2], g.sd_ned_m)),
               delimiter=",", fmt="%.10g")
    files.append(("csv-gnss", folder / "gnss.csv"))
    imr.write_imr(folder / "imu.imr", _imu(int(mb * 1e6 / 32)))
    files.append(("imr", folder / "imu.imr"))
    sbet.write_sbet(folder / "sbet.out", _trajectory(int(mb * 1e6 / 136)))
    files.append(("sbet", folder / "sbet.out"))
    export.write_trajectory_csv(folder / "trajectory.csv", tr)
    files.append(("trajectory-csv", folder / "trajectory.csv"))
    save_project(folder / "p.h5", parse_run(RUN, folder / "run.toml"),
                 imu=_imu(int(mb * 1e6 / 56)))
    files.append(("project", folder / "p.h5"))
    size = int(degenerate_mb * 1e6)
    with open(folder / "nul.txt", "wb") as f:
        f.truncate(size)                  # sparse: reads as NUL bytes
    with open(folder / "blank.txt", "wb") as f:
        block = b"\n" * (1 << 20)
        for _ in range(size >> 20):
            f.write(block)
    files += [("kfgins-imu", folder / "nul.txt"), ("csv-imu", folder / "nul.txt"),
              ("kfgins-imu", folder / "blank.txt"), ("csv-imu", folder / "blank.txt"),
              ("rtklib-pos", folder / "blank.txt")]
    return files


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mb", type=float, default=50.0, help="size of the ordinary files")
    parser.add_argument("--degenerate-mb", type=float, default=1024.0,
                        help="size of the NUL and blank-line files")
    parser.add_argument("--one", nargs=3, metavar=("READER", "FILE", "WARM"),
                        help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one:
        one(*args.one)
        return
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        small = folder / "small"
        small.mkdir()
        warm = {r: p for r, p in make_files(small, 0.05, 0.01)}
        files = make_files(folder, args.mb, args.degenerate_mb)
        print(f"{'reader':<15} {'file':<15} {'MB':>8} {'s':>7} {'peak MB':>9} {'per MB':>7}"
              f"  outcome")
        for reader, path in files:
            r = subprocess.run([sys.executable, __file__, "--one", reader, str(path),
                                str(warm[reader])], capture_output=True, text=True,
                               timeout=3600)
            if r.returncode:
                print(f"{reader:<15} {path.name:<15} failed: {r.stderr.strip()[-200:]}")
                continue
            m = json.loads(r.stdout.strip().splitlines()[-1])
            size = path.stat().st_size / 1e6
            print(f"{reader:<15} {path.name:<15} {size:8.1f} {m['seconds']:7.2f} "
                  f"{m['growth_mb']:9.1f} {m['growth_mb'] / size:7.2f}  {m['outcome']}")


if __name__ == "__main__":
    main()
