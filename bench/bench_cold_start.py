#!/usr/bin/env python3
"""First run after an installation: cold (empty kernel cache) and warm wall time per engine.

For each engine, ``gino process`` of the bundled sample with the kernel cache in an empty
folder (``NUMBA_CACHE_DIR``: what a fresh installation or an upgrade sees), then again with
that folder filled; and the same for the GUI: the window opened on the sample (time until
its data are loaded) and its first run of the engine (time from the click to the result).
With ``--pack DIR`` also the first run of a platform wheel: the empty folder and the
kernel pack ``DIR`` (:mod:`gino.kernel_pack`, made visible through ``GINO_KERNEL_PACK``;
``python -m gino.kernel_pack build DIR`` builds one).  Each measurement is a fresh
process; CPU is user + system time of that process.

Usage: ``python bench/bench_cold_start.py [--engines eskf,seed-batch] [--no-gui]
[--pack DIR] [--cases cold,warm,pack]``
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path

import tomli_w

ROOT = Path(__file__).resolve().parents[1]
SAMPLE = ROOT / "sample_data" / "sample_run.toml"
ENGINES = ("eskf", "seed-kalman", "seed-batch", "free-inertial")

GUI_CHILD = r"""
import json, sys, time
t0 = time.perf_counter()
from PySide6.QtWidgets import QApplication
from gino_gui.app import open_window
from gino_gui.state.integration import IntegrationState
app = QApplication([])
win = open_window(sys.argv[1])
while win.runner.busy:
    app.processEvents(); time.sleep(0.01)
t_loaded = time.perf_counter() - t0
box = {}
t1 = time.perf_counter()
win.run_job("Processing", IntegrationState(win.session).process_job(),
            lambda v: box.update(done=time.perf_counter() - t1), "run failed")
while win.runner.busy or "done" not in box:
    app.processEvents(); time.sleep(0.01)
print(json.dumps({"loaded_s": t_loaded, "run_s": box["done"]}))
"""


def _child(cmd, env) -> tuple[float, float, str]:
    """Wall and CPU seconds of one child process, and its standard output."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    r = subprocess.run(cmd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(map(str, cmd))} failed:\n{r.stderr}")
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return wall, cpu, r.stdout


def _run_file(engine: str, folder: Path) -> Path:
    """The sample run with ``engine``, its data paths pointing at the sample."""
    data = tomllib.loads(SAMPLE.read_text())
    data["processing"]["engine"] = engine
    for table in [data["imu"], data["reference"], *data["gnss"]]:
        table["file"] = str(SAMPLE.parent / table["file"])
    path = folder / f"{engine}.toml"
    path.write_text(tomli_w.dumps(data))
    return path


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--engines", default=",".join(ENGINES))
    p.add_argument("--no-gui", action="store_true", help="only the gino command")
    p.add_argument("--pack", type=Path, help="a kernel pack folder: adds the case 'pack'")
    p.add_argument("--cases", help="of cold (empty cache), warm (filled by the case before),"
                                   " pack (empty cache + the pack); default: all given")
    args = p.parse_args(argv)
    cases = (args.cases.split(",") if args.cases
             else ["cold", "warm"] + (["pack"] if args.pack else []))
    if "pack" in cases and not args.pack:
        p.error("the case 'pack' needs --pack DIR")
    gino = Path(sys.executable).with_name("gino")
    whats = ("cli",) if args.no_gui else ("cli", "gui")
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench-cold-") as tmp:
        tmp = Path(tmp)
        for engine in args.engines.split(","):
            run = _run_file(engine, tmp)
            row = {"engine": engine}
            for what in whats:
                cache = None
                for case in cases:
                    if case != "warm":
                        if cache is not None:
                            shutil.rmtree(cache, ignore_errors=True)
                        cache = tmp / f"cache-{engine}-{what}-{case}"
                    env = {k: v for k, v in os.environ.items() if k != "GINO_KERNEL_PACK"}
                    env.update(NUMBA_CACHE_DIR=str(cache), QT_QPA_PLATFORM="offscreen")
                    if case == "pack":
                        env["GINO_KERNEL_PACK"] = str(args.pack.resolve())
                    if what == "cli":
                        cmd = [gino, "process", run, "--out", tmp / "out", "--quiet"]
                        wall, cpu, _ = _child(cmd, env)
                        row[f"cli_{case}"] = (wall, cpu)
                    else:
                        wall, cpu, out = _child([sys.executable, "-c", GUI_CHILD, run], env)
                        times = json.loads(out.strip().splitlines()[-1])
                        row[f"gui_{case}"] = (times["loaded_s"], times["run_s"], wall)
                shutil.rmtree(cache, ignore_errors=True)
            rows.append(row)
            print(json.dumps(row), file=sys.stderr, flush=True)

    print(f"first run of the bundled sample (15 min, 100 Hz, 3 antennas): cold = empty "
          f"kernel cache, pack = empty cache + kernel pack; load average "
          f"{os.getloadavg()[0]:.1f}")
    head = f"{'engine':14s}"
    for case in cases:
        head += f" {'gino process ' + case:>24s}"
    if not args.no_gui:
        for case in cases:
            head += f" {'GUI loaded/1st run ' + case:>26s}"
    print(head)
    for r in rows:
        line = f"{r['engine']:14s}"
        for case in cases:
            wall, cpu = r[f"cli_{case}"]
            line += f" {wall:11.1f} s (cpu {cpu:5.1f})"
        if not args.no_gui:
            for case in cases:
                loaded, run_s, _ = r[f"gui_{case}"]
                line += f" {loaded:14.1f} s / {run_s:5.1f} s"
        print(line)
    return 0

if __name__ == "__main__":
    sys.exit(main())
