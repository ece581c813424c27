"""Redraw time of the GUI's main plots on a 1-hour 200 Hz record, and region dragging.

Builds a synthetic 720,000-sample IMU record (rates, static - moving - static), puts it in
the main window as if it had been loaded, and measures with the offscreen platform:

- the time to build the plots of the Data and Static tabs (``refresh("data")``);
- a full repaint of the Static tab's record plots at full view and zoomed to 60 s;
- dragging a static-window region: 20 moves, each followed by a repaint.

Run: ``QT_QPA_PLATFORM=offscreen .venv/bin/python bench/bench_gui.py``.
"""

from __future__ import annotations

import os
import statistics
import sys
import tempfile
import time

import numpy as np

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")


def record(rate_hz=200.0, hours=1.0, seed=3):
    from gino.types import ImuData
    rng = np.random.default_rng(seed)
    n = int(rate_hz * 3600 * hours)
    t = 400000.0 + np.arange(n) / rate_hz
    moving = (t - t[0] > 300) & (t[-1] - t > 300)
    gyro = rng.normal(0, 2e-4, (n, 3))
    accel = rng.normal(0, 5e-3, (n, 3)) + [0, 0, -9.80665]
    s = np.sin(2 * np.pi * 0.05 * t)[:, None] * np.array([0.05, 0.03, 0.2])
    gyro[moving] += s[moving]
    accel[moving] += 3 * s[moving]
    return ImuData(t, gyro, accel, kind="rate", source="bench")


def timed(fn, repeat=1):
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return out


def main() -> int:
    from PySide6.QtWidgets import QApplication

    from gino.types import StaticWindow
    from gino_gui.main_window import MainWindow

    app = QApplication.instance() or QApplication(sys.argv[:1])
    win = MainWindow()
    win.resize(1600, 1000)
    win.show()
    app.processEvents()
    imu = record()
    win.session.imu = imu
    static = win.tab_pages["static"]
    win.tabs.setCurrentWidget(static)

    def load():
        win.session.changed("data", dirty=False)
        app.processEvents()
    t_load = timed(load)[0]

    win.session.static_windows = [StaticWindow(imu.time_s[0] + 10, imu.time_s[0] + 200, "auto"),
                                  StaticWindow(imu.time_s[-1] - 250, imu.time_s[-1] - 10, "auto")]
    win.session.changed("static", dirty=False)
    app.processEvents()

    def repaint():
        # grab() renders the widget now, as a screen repaint would
        static.record.grab()
        static.record_accel.grab()

    vb = static.record.getPlotItem().getViewBox()
    vb.autoRange()
    app.processEvents()
    full = timed(repaint, 10)
    x0 = float(imu.time_s[0]) + 1500
    static.record.getPlotItem().setXRange(x0, x0 + 60, padding=0)
    app.processEvents()
    zoom = timed(repaint, 10)
    vb.autoRange()
    app.processEvents()

    moves, drops = [], []
    for k in range(20):
        region = static.regions[0]
        a = float(imu.time_s[0]) + 10 + 5 * k
        t0 = time.perf_counter()
        region.setRegion((a, a + 190))          # what a mouse move does while dragging
        repaint()
        moves.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        region.sigRegionChangeFinished.emit(region)   # the mouse button is released
        app.processEvents()
        repaint()
        drops.append(time.perf_counter() - t0)
    ms = 1000.0
    print(f"GUI redraw, {len(imu):,} IMU samples (1 h at 200 Hz), 6 curves, offscreen")
    print(f"{'operation':42s} {'median ms':>10s} {'max ms':>10s}")
    rows = [("build Data + Static plots (refresh)", [t_load]),
            ("repaint record plots, full hour", full),
            ("repaint record plots, 60 s zoom", zoom),
            ("drag a static window: one move + repaint", moves),
            ("drop it: store window, redraw regions", drops)]
    for name, v in rows:
        print(f"{name:42s} {statistics.median(v) * ms:10.1f} {max(v) * ms:10.1f}")
    win.session.dirty = False
    win.close()
    return 0


if __name__ == "__main__":
    with tempfile.TemporaryDirectory(prefix="gino-bench-") as cfg:
        # settings of the benchmark window go to a throw-away folder
        os.environ.setdefault("GINO_CONFIG_DIR", cfg)
        sys.exit(main())
