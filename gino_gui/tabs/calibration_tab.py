"""Calibration tab: the IMU's own calibration (a six-face or multi-position session, windows
assigned to faces, the bias/scale table with σ, residuals, "apply to this run"), the IMU–GNSS
time sync and the lever-arm/boresight calibration of the run (:mod:`.sync_pages`)."""

from __future__ import annotations

import math

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt
from PySide6.QtWidgets import (QComboBox, QDoubleSpinBox, QFormLayout, QHBoxLayout,
                               QHeaderView, QLabel, QLineEdit, QPlainTextEdit, QPushButton,
                               QSplitter, QTableWidget, QTableWidgetItem, QTabWidget,
                               QVBoxLayout, QWidget)

from .. import plots
from ..dialogs import files, message
from ..state.calibration import FACES, METHODS, CalibrationState, result_rows
from . import Tab
from .sync_pages import LeverPage, SyncPage

FACE_BRUSH = (30, 120, 220, 50)
PAGES = ("imu", "sync", "boresight")


class CalibrationTab(Tab):
    KEY = "calibration"
    TITLE = "Calibration"

    def __init__(self, window):
        super().__init__(window)
        self.state = CalibrationState(self.session)
        self._updating = False
        self.regions = []
        self.path = QLineEdit()
        self.path.setReadOnly(True)
        self.path.setPlaceholderText("no calibration session")
        open_b = QPushButton("Open session…")
        open_b.setToolTip("A run file or an IMU file recorded on the six faces (or many poses)")
        open_b.clicked.connect(lambda *_: self.open_session())
        self.method = QComboBox()
        self.method.addItems(METHODS)
        self.method.currentTextChanged.connect(lambda t: self._method(t))
        self.lat = QDoubleSpinBox()
        self.lat.setRange(-90, 90)
        self.lat.setDecimals(6)
        self.lat.setSuffix(" °")
        self.h = QDoubleSpinBox()
        self.h.setRange(-1000, 10000)
        self.h.setSuffix(" m")
        for s in (self.lat, self.h):
            s.setKeyboardTracking(False)
            s.valueChanged.connect(lambda *_: self._site())
        detect = QPushButton("Detect static windows")
        detect.clicked.connect(lambda *_: self.detect())
        calib = QPushButton("Calibrate")
        calib.clicked.connect(lambda *_: self.calibrate())
        self.apply_b = QPushButton("Apply to this run")
        self.apply_b.clicked.connect(lambda *_: self.apply_to_run())
        f = QFormLayout()
        p = QHBoxLayout()
        p.addWidget(self.path, 1)
        p.addWidget(open_b)
        f.addRow("Session", p)
        f.addRow("Method", self.method)
        site = QHBoxLayout()
        site.addWidget(self.lat)
        site.addWidget(self.h)
        f.addRow("Latitude, height", site)
        self.site_note = QLabel("")
        f.addRow("", self.site_note)
        b = QHBoxLayout()
        for w in (detect, calib, self.apply_b):
            b.addWidget(w)
        f.addRow(b)
        self.win_table = QTableWidget(0, 3)
        self.win_table.setHorizontalHeaderLabels(["start (s)", "end (s)", "face (axis up)"])
        self.win_table.horizontalHeader().setSectionResizeMode(QHeaderView.ResizeMode.Stretch)
        self.win_table.verticalHeader().setVisible(False)
        self.res_table = QTableWidget(0, 5)
        self.res_table.setHorizontalHeaderLabels(["sensor", "axis", "quantity", "value", "1σ"])
        # the short columns take what they need, so that the numbers are never cut off
        header = self.res_table.horizontalHeader()
        header.setSectionResizeMode(QHeaderView.ResizeMode.Stretch)
        for column in (0, 1):
            header.setSectionResizeMode(column, QHeaderView.ResizeMode.ResizeToContents)
        self.res_table.verticalHeader().setVisible(False)
        self.messages = QPlainTextEdit()
        self.messages.setReadOnly(True)
        self.messages.setMaximumHeight(90)
        self.messages.setPlaceholderText("What the calibration says about itself appears here.")
        left = QWidget()
        lv = QVBoxLayout(left)
        lv.setContentsMargins(0, 0, 0, 0)
        lv.addLayout(f)
        lv.addWidget(QLabel("Static windows"))
        lv.addWidget(self.win_table, 1)
        lv.addWidget(QLabel("Estimate"))
        lv.addWidget(self.res_table, 2)
        lv.addWidget(self.messages)
        self.plot = plots.plot_widget("Session accelerometers and the windows (faces)", "m/s²")
        self.resid = plots.plot_widget("|f| − g before (grey) and after (blue) calibration",
                                       "mGal")
        plots.link_x([self.plot, self.resid])
        right = QSplitter(Qt.Orientation.Vertical)
        right.addWidget(self.plot)
        right.addWidget(self.resid)
        split = QSplitter()
        split.addWidget(left)
        split.addWidget(right)
        split.setSizes([500, 900])
        self.sync_page = SyncPage(self)
        self.boresight_page = LeverPage(self)
        self.pages = QTabWidget()
        self.pages.addTab(split, "IMU six-face / multi-position")
        self.pages.addTab(self.sync_page, "Time sync (IMU–GNSS)")
        self.pages.addTab(self.boresight_page, "Lever arms and boresight")
        QVBoxLayout(self).addWidget(self.pages)
        ev = self.session.events
        self.listen(self.sync_page.refresh, ev.data, ev.sync)
        self.listen(self.boresight_page.refresh, ev.data, ev.result, ev.lever_arms)
        self.listen(self._show_site, ev.calibration, ev.calibration_site, ev.saved)
        self.listen(self._show_session, ev.calibration, ev.saved)
        self.show_all()

    def show_page(self, name: str) -> None:
        """Show page ``name`` of :data:`PAGES`."""
        self.pages.setCurrentIndex(PAGES.index(name))

    # -- actions ---------------------------------------------------------------------------
    @message.guarded("Could not open the calibration session.")
    def open_session(self) -> None:
        path = files.open_file(self, "Calibration session (run file or IMU file)",
                               self.window_.settings.last_dir,
                               "Run or IMU files (*.toml *.txt *.imr *.csv);;All files (*)")
        if path:
            self.run_job("Reading the calibration session", self.state.load_job(path),
                         self.state.apply_loaded, "Could not read the calibration session.")

    @message.guarded("Could not detect the windows.")
    def detect(self) -> None:
        self.run_job("Detecting static windows", self.state.detect_job(),
                     self.state.apply_windows, "Could not detect the static windows.")

    @message.guarded("Could not calibrate.")
    def calibrate(self) -> None:
        self.run_job("Calibrating", self.state.calibrate_job(), self.state.apply_result,
                     "The calibration failed.")

    @message.guarded("Could not apply the calibration.")
    def apply_to_run(self) -> None:
        self.state.apply_to_run()
        self.messages.appendPlainText("Applied: the IMU data of the run are corrected with "
                                      "this calibration when processing.")

    def _method(self, m: str) -> None:
        if not self._updating:
            self.state.set_method(m)

    def _site(self) -> None:
        if not self._updating:
            self.state.set_site(self.lat.value(), self.h.value())

    def _face(self, row: int, face: str) -> None:
        if not self._updating:
            self.state.set_face(row, face)

    def _dragged(self, i: int) -> None:
        t0, t1 = self.regions[i].getRegion()
        try:
            self.state.move_window(i, float(t0), float(t1))
        except Exception as exc:  # noqa: BLE001 - shown, the old window stays
            message.show_error(self, "That window is not valid.", exc)
            self._show_session()

    # -- view ------------------------------------------------------------------------------
    def _show_site(self) -> None:
        cal = self.state.cal
        self._updating = True
        try:
            self.path.setText(cal.path)
            self.method.setCurrentText(cal.method)
            self.lat.setValue(cal.lat_deg)
            self.h.setValue(cal.h_m)
            self.site_note.setText(cal.site_note or "type the latitude and height of the "
                                                    "calibration site")
        finally:
            self._updating = False

    def _show_session(self) -> None:
        cal = self.state.cal
        for p in (self.plot, self.resid):
            plots.set_time_origin(p, None if cal.imu is None else float(cal.imu.time_s[0]))
        self._plot(cal)
        self._windows(cal)
        self._result(cal)

    def _plot(self, cal) -> None:
        plots.clear(self.plot)
        plots.clear(self.resid)
        self.regions = []
        if cal.imu is None:
            return
        _, accel = cal.imu.rates()
        for k in range(3):
            plots.fast_curve(self.plot, cal.imu.time_s, accel[:, k], plots.AXIS_COLOURS[k],
                             "xyz"[k])
        for i, w in enumerate(cal.windows):
            r = pg.LinearRegionItem(values=(w.start_s, w.end_s), brush=pg.mkBrush(FACE_BRUSH))
            r.setZValue(-5)
            r.sigRegionChangeFinished.connect(lambda *_, i=i: self._dragged(i))
            self.plot.getPlotItem().addItem(r, ignoreBounds=True)
            label = pg.TextItem(w.label, color="k", anchor=(0.5, 1.0))
            label.setPos(0.5 * (w.start_s + w.end_s), float(np.max(accel)) * 1.05)
            self.plot.getPlotItem().addItem(label)
            self.regions.append(r)

    def _windows(self, cal) -> None:
        self._updating = True
        try:
            self.win_table.setRowCount(len(cal.windows))
            for i, w in enumerate(cal.windows):
                for j, v in enumerate((w.start_s, w.end_s)):
                    it = QTableWidgetItem(f"{v:.2f}")
                    it.setFlags(it.flags() & ~Qt.ItemFlag.ItemIsEditable)
                    self.win_table.setItem(i, j, it)
                combo = QComboBox()
                combo.addItems(FACES)
                combo.setCurrentText(w.label if w.label in FACES else FACES[0])
                combo.currentTextChanged.connect(lambda t, i=i: self._face(i, t))
                self.win_table.setCellWidget(i, 2, combo)
        finally:
            self._updating = False

    def _result(self, cal) -> None:
        res = cal.result
        if res is None:
            self.res_table.setRowCount(0)
            self.messages.setPlainText("")
            return
        rows = result_rows(res)
        self.res_table.setRowCount(len(rows))
        for i, (sensor, axis, what, value, sd) in enumerate(rows):
            for j, v in enumerate((sensor, axis, what, f"{value:.4g}",
                                   "not estimated" if sd is None else f"{sd:.3g}")):
                self.res_table.setItem(i, j, QTableWidgetItem(v))
        self.messages.setPlainText("\n".join(res.messages))
        after = self.session.calibration_applied
        if after is not None and cal.imu is not None:
            from gino.preprocess.calibration import local_gravity
            g = local_gravity(math.radians(cal.lat_deg), cal.h_m)
            _, a0 = cal.imu.rates()
            _, a1 = after.rates()
            raw = (np.linalg.norm(a0, axis=1) - g) * 1e5
            fixed = (np.linalg.norm(a1, axis=1) - g) * 1e5
            plots.fast_curve(self.resid, cal.imu.time_s, raw, (150, 150, 150), "before")
            plots.fast_curve(self.resid, after.time_s, fixed, plots.AXIS_COLOURS[2], "after")
            for w in cal.windows:
                plots.spans(self.resid, [(w.start_s, w.end_s)], colour=FACE_BRUSH)
            # the turns between the faces swing by thousands of mGal: scale to the faces
            from gino.preprocess.static import window_mask
            on_faces = np.concatenate([raw[window_mask(cal.imu.time_s, cal.windows)],
                                       fixed[window_mask(after.time_s, cal.windows)]])
            if on_faces.size:
                self.resid.getPlotItem().setYRange(*robust_range(on_faces), padding=0.1)


def robust_range(values: np.ndarray, lo: float = 1.0, hi: float = 99.0) -> tuple[float, float]:
    """The ``lo``–``hi`` percentile span of ``values`` (a plot range that ignores spikes)."""
    a, b = np.percentile(values[np.isfinite(values)], [lo, hi])
    return (float(a), float(b)) if b > a else (float(a) - 1.0, float(b) + 1.0)
