"""Long runs: wall time and peak memory of every engine on a survey day's runs.

Simulates (``gino.simulate.simulate_mmv``, tactical IMU, three antennas) an eight-hour run
at 100 Hz and a two-hour run at 200 Hz, and runs each engine (smoother on) in a fresh
process on the inputs as loaded (no text parsing: the engines' own cost).  Per engine and
run: the engine's wall time, the process' peak resident memory, the growth over the
memory held before the engine started (the inputs), and that growth per hour of 200 Hz
data (the issue's budget: eskf with smoother <= 250 MB/h; seed-batch 8 h at 100 Hz < 8 GB
in all).

The machine is shared: run it once, ``nice``d.  Usage:
``nice python bench/bench_long.py [--runs 8h@100 2h@200] [--engines ...] [--work DIR]``
(``--runs 0.25h@200`` for a quick look).
"""

from __future__ import annotations

import argparse
import pickle
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ENGINES = ("eskf", "seed-kalman", "seed-batch", "free-inertial")

CHILD = r"""
import pickle, resource, sys, time
import numpy as np
from gino.engines import ENGINES, get_engine
from gino.memory import keep_freed_memory, use_small_pages
from gino.pipeline import RunInputs

def rss_mb():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * resource.getpagesize() / 2**20

use_small_pages()
keep_freed_memory()                      # as the gino command does
with open(sys.argv[1], "rb") as f:
    imu, gnss, model, init = pickle.load(f)
inputs = RunInputs(imu=imu, gnss=gnss, error_model=model)
name = sys.argv[2]
options = ENGINES.get(name).options.from_table({}, "processing")
run = get_engine(name)
before = rss_mb()
# compile (or load) the kernels on a short piece, so the figures are the run's own
short = RunInputs(imu=imu.select(np.arange(len(imu)) < 6000),
                  gnss=tuple(g.select(g.time_s <= imu.time_s[5999]) for g in gnss),
                  error_model=model)
run(short, init, options)
t = time.perf_counter()
res = run(inputs, init, options)
dt = time.perf_counter() - t
# the high-water mark of this process' own memory: ru_maxrss keeps the parent's resident
# size at the fork across the exec (the parent has just simulated the run)
with open("/proc/self/status") as f:
    peak = next(int(line.split()[1]) for line in f if line.startswith("VmHWM:")) / 1024.0
print(dt, peak, before, len(imu))
"""


def parse_run(text: str) -> tuple[float, float]:
    """``"8h@100"`` -> (28800 s, 100 Hz)."""
    hours, rate = text.lower().split("h@")
    return float(hours) * 3600.0, float(rate)


def simulate(duration_s: float, rate_hz: float, path: Path) -> None:
    """Simulate and pickle the inputs and the true initial state (survey-grade sigmas)."""
    import numpy as np

    from gino.simulate import simulate_mmv
    from gino.types import InitialState
    sim = simulate_mmv(duration_s, imu_rate_hz=rate_hz, seed=7, static_start_s=180.0,
                       static_end_s=120.0)
    tr = sim.truth
    init = InitialState(time_s=tr.time_s[0], llh=tr.llh[0], vel_n=tr.vel_n[0],
                        q_nb=tr.q_nb[0], sd_ned_m=np.array([0.02, 0.02, 0.04]),
                        sd_vel_ned_mps=np.full(3, 0.01), sd_rpy_rad=np.radians([0.05, 0.05, 0.3]))
    with open(path, "wb") as f:
        pickle.dump((sim.imu, sim.gnss, sim.error_model, init), f,
                    protocol=pickle.HIGHEST_PROTOCOL)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", nargs="+", default=["8h@100", "2h@200"])
    ap.add_argument("--engines", nargs="+", default=list(ENGINES))
    ap.add_argument("--work", default="/tmp/gino_bench_long")
    args = ap.parse_args(argv)
    work = Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    print(f"{'run':>10} {'epochs':>9} {'engine':>13} {'wall s':>8} {'peak MB':>8} "
          f"{'inputs MB':>9} {'growth MB':>9} {'MB per h@200Hz':>14}")
    for spec in args.runs:
        duration, rate = parse_run(spec)
        path = work / f"inputs_{spec.replace('@', '_')}.pkl"
        t = time.perf_counter()
        simulate(duration, rate, path)
        print(f"(simulated {spec} in {time.perf_counter() - t:.0f} s)", flush=True)
        hours_200 = duration / 3600.0 * rate / 200.0
        for engine in args.engines:
            out = subprocess.run([sys.executable, "-c", CHILD, str(path), engine],
                                 capture_output=True, text=True, cwd=ROOT)
            if out.returncode != 0:
                tail = (out.stderr.strip().splitlines() or ["killed"])[-1]
                print(f"{spec:>10} {'':>9} {engine:>13} failed: {tail}", flush=True)
                continue
            dt, peak, before, n = map(float, out.stdout.split())
            growth = peak - before
            print(f"{spec:>10} {int(n):>9} {engine:>13} {dt:>8.1f} {peak:>8.0f} "
                  f"{before:>9.0f} {growth:>9.0f} {growth / hours_200:>14.0f}", flush=True)
        path.unlink()
    return 0


if __name__ == "__main__":
    sys.exit(main())
