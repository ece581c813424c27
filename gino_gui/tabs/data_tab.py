"""Data tab: IMU and GNSS files, formats, lever arms, mounting and time offset, the
reference, overview plots and the inspection report."""

from __future__ import annotations

import math
from pathlib import Path

from PySide6.QtCore import Qt, QTimer
from PySide6.QtGui import QFontDatabase
from PySide6.QtWidgets import (QComboBox, QFormLayout, QGroupBox, QHBoxLayout, QHeaderView,
                               QLabel, QLineEdit, QPlainTextEdit, QPushButton, QSplitter,
                               QTableWidget, QTableWidgetItem, QVBoxLayout, QWidget)

from gino.grades import grade_names
from gino.units import DEG

from .. import plots
from ..dialogs import files, message
from ..state.data import (BY_QUALITY_KEYS, GNSS_FORMATS, IMU_FORMATS, QUALITY_PRESETS,
                          REFERENCE_FORMATS, by_quality_text, detect, inspection_text,
                          mounting_for_display, quality_label, sd_text)
from . import Tab, spin_box

GRADES = grade_names()
FRAMES = ("frd", "flu", "rfu")
GNSS_COLUMNS = ("name", "file", "format", "lever x (m)", "lever y (m)", "lever z (m)",
                "qualities", "σ N, E, D (m)", "σ scale", "σ floor (m)", "velocity σ floor (m/s)")
QUALITY_COL, SD_COL = 6, 7
#: the columns of the per-quality keys, with what their tooltips and messages call them
BY_QUALITY_COLS = dict(zip(range(8, 11), BY_QUALITY_KEYS))
BY_QUALITY_WORDS = {
    "sd_scale": "σ scale by quality (factor on the file's σ)",
    "sd_floor_m": "σ floor by quality (m; the smallest position σ, every axis)",
    "sd_vel_floor_mps": "velocity σ floor by quality (m/s; the smallest velocity σ)"}


class DataTab(Tab):
    KEY = "data"
    TITLE = "Data"

    def __init__(self, window):
        super().__init__(window)
        self.state = window.data_state
        self._updating = False
        # a setting the readers apply (mounting, time offset, lever arm, qualities) reads the
        # files again once the edits pause and no other computation runs
        self._reload_timer = QTimer(self)
        self._reload_timer.setSingleShot(True)
        self._reload_timer.setInterval(400)
        self._reload_timer.timeout.connect(self._reload_when_idle)

        # IMU
        self.imu_file = QLineEdit()
        self.imu_file.setReadOnly(True)
        self.imu_file.setPlaceholderText("no IMU file")
        self.imu_browse = QPushButton("IMU file…")
        self.imu_browse.clicked.connect(lambda *_: self.choose_imu())
        self.imu_format = QComboBox()
        self.imu_format.addItems(IMU_FORMATS)
        self.imu_format.currentTextChanged.connect(lambda t: self._imu_option("format", t))
        self.imu_columns = QPushButton("Columns and units…")
        self.imu_columns.clicked.connect(lambda *_: self.edit_imu_columns())
        self.imu_grade = QComboBox()
        self.imu_grade.addItems(GRADES)
        self.imu_grade.currentTextChanged.connect(lambda t: self._imu_option("grade", t))
        self.imu_frame = QComboBox()
        self.imu_frame.addItems(FRAMES)
        self.imu_frame.currentTextChanged.connect(lambda t: self._imu_option("frame", t))
        # ±360: a mounting of yaw 185.4° stays 185.4° (an equivalent -174.6° would be as
        # right, a clamp to 180° is 5.4° of wrong mounting)
        self.mount = [spin_box(-360, 360, 4, " °") for _ in range(3)]
        for k, s in enumerate(self.mount):
            s.setToolTip("roll, pitch, yaw (ZYX) of the rotation from the sensor axes to the "
                         "vehicle body (forward-right-down)")
            s.valueChanged.connect(lambda v, k=k: self._mount_changed(k, v))
        self.time_offset = spin_box(-1000, 1000, 4, " s")
        self.time_offset.setToolTip("added to the IMU time tags to put them on GNSS time")
        self.time_offset.valueChanged.connect(lambda v: self._imu_value("time_offset_s", v))
        self.sync_button = QPushButton("Estimate (time sync)…")
        self.sync_button.setToolTip("Cross-correlate the gyro heading rate with the GNSS "
                                    "course rate (Calibration › Time sync)")
        self.sync_button.clicked.connect(lambda *_: self.estimate_offset())
        row = QHBoxLayout()
        row.addWidget(self.imu_file, 1)
        row.addWidget(self.imu_browse)
        mount_row = QHBoxLayout()
        for label, s in zip(("roll", "pitch", "yaw"), self.mount):
            mount_row.addWidget(QLabel(label))
            mount_row.addWidget(s)
        fmt_row = QHBoxLayout()
        fmt_row.addWidget(self.imu_format)
        fmt_row.addWidget(self.imu_columns)
        offset_row = QHBoxLayout()
        offset_row.addWidget(self.time_offset)
        offset_row.addWidget(self.sync_button)
        offset_row.addStretch(1)
        imu_box = QGroupBox("IMU")
        f = QFormLayout(imu_box)
        f.addRow("File", row)
        f.addRow("Format", fmt_row)
        f.addRow("Grade", self.imu_grade)
        f.addRow("Sensor axes", self.imu_frame)
        f.addRow("Mounting (sensor → body)", mount_row)
        f.addRow("Time offset", offset_row)

        # GNSS
        self.gnss_table = QTableWidget(0, len(GNSS_COLUMNS))
        self.gnss_table.setHorizontalHeaderLabels(GNSS_COLUMNS)
        header = self.gnss_table.horizontalHeader()
        header.setSectionResizeMode(QHeaderView.ResizeMode.ResizeToContents)
        header.setSectionResizeMode(1, QHeaderView.ResizeMode.Stretch)
        # the combo boxes' widest item must not push the σ column out of sight
        for col, width in ((2, 96), (QUALITY_COL, 96)):
            header.setSectionResizeMode(col, QHeaderView.ResizeMode.Interactive)
            header.resizeSection(col, width)
        self.gnss_table.verticalHeader().setVisible(False)
        self.gnss_table.setMinimumHeight(110)
        self.gnss_table.setMaximumHeight(140)
        self.gnss_table.itemChanged.connect(self._gnss_item_changed)
        self.gnss_add = QPushButton("Add antenna file…")
        self.gnss_add.clicked.connect(lambda *_: self.add_antenna())
        self.gnss_remove = QPushButton("Remove antenna")
        self.gnss_remove.clicked.connect(lambda *_: self.remove_antenna())
        self.lever_button = QPushButton("Calibrate lever arms…")
        self.lever_button.setToolTip("Estimate the lever arms from a trajectory "
                                     "(Calibration › Lever arms and boresight)")
        self.lever_button.clicked.connect(lambda *_: self.calibrate_levers())
        self.ref_file = QLineEdit()
        self.ref_file.setReadOnly(True)
        self.ref_file.setPlaceholderText("no reference trajectory")
        self.ref_format = QComboBox()
        self.ref_format.addItems(REFERENCE_FORMATS)
        self.ref_format.setToolTip("format of the reference trajectory")
        self.ref_format.currentTextChanged.connect(self._ref_format_changed)
        self.ref_quality = QComboBox()
        for name in QUALITY_PRESETS:
            self.ref_quality.addItem(quality_label(QUALITY_PRESETS[name]), name)
        self.ref_quality.setToolTip("a GNSS reference (RTKLIB .pos): the solutions compared")
        self.ref_quality.currentIndexChanged.connect(lambda *_: self._ref_quality_changed())
        self.ref_browse = QPushButton("Reference…")
        self.ref_browse.clicked.connect(lambda *_: self.choose_reference())
        self.ref_clear = QPushButton("No reference")
        self.ref_clear.clicked.connect(lambda *_: self.state.set_reference(None))
        self.reload = QPushButton("Read the files")
        self.reload.setToolTip("Read every file of the run and check it")
        self.reload.clicked.connect(lambda *_: self.load())
        gnss_box = QGroupBox("GNSS antennas (1 to 3) and reference")
        g = QVBoxLayout(gnss_box)
        g.addWidget(self.gnss_table)
        b = QHBoxLayout()
        for w in (self.gnss_add, self.gnss_remove, self.lever_button):
            b.addWidget(w)
        b.addStretch(1)
        b.addWidget(self.reload)
        g.addLayout(b)
        r = QHBoxLayout()
        for w, stretch in ((self.ref_file, 1), (self.ref_format, 0), (self.ref_quality, 0),
                           (self.ref_browse, 0), (self.ref_clear, 0)):
            r.addWidget(w, stretch)
        g.addLayout(r)

        self.report = QPlainTextEdit()
        self.report.setReadOnly(True)
        self.report.setFont(QFontDatabase.systemFont(QFontDatabase.SystemFont.FixedFont))
        self.report.setLineWrapMode(QPlainTextEdit.LineWrapMode.NoWrap)
        self.report.setPlaceholderText("What GINO understood of each file (format, rate, span, "
                                       "gaps, problems) appears here once the files are read.")
        left = QWidget()
        lv = QVBoxLayout(left)
        lv.setContentsMargins(0, 0, 0, 0)
        lv.addWidget(imu_box)
        lv.addWidget(gnss_box)
        lv.addWidget(QLabel("Inspection report"))
        lv.addWidget(self.report, 1)

        self.gyro_plot = plots.plot_widget("Gyroscopes (body axes, as read)", "°/s")
        self.accel_plot = plots.plot_widget("Accelerometers (body axes, as read)", "m/s²")
        self.track_plot = plots.plot_widget("Antenna tracks", "north (m)", "east (m)")
        self.track_plot.getPlotItem().setAspectLocked(True)
        plots.link_x([self.gyro_plot, self.accel_plot])
        right = QSplitter(Qt.Orientation.Vertical)
        for p in (self.gyro_plot, self.accel_plot, self.track_plot):
            right.addWidget(p)
        split = QSplitter()
        split.addWidget(left)
        split.addWidget(right)
        split.setStretchFactor(1, 2)
        lay = QVBoxLayout(self)
        lay.addWidget(split)
        ev = self.session.events
        self.listen(self._show_settings, ev.data, ev.data_settings, ev.settings, ev.saved)
        self.listen(self._show_data, ev.data)
        self.show_all()

    # -- user actions ----------------------------------------------------------------------
    @message.guarded("Could not use that IMU file.")
    def choose_imu(self) -> None:
        path = files.open_file(self, "IMU file", self.window_.settings.last_dir)
        if not path:
            return
        self.window_.settings.last_dir = files.folder_of(path)
        fmt = detect(path, "imu")
        csv = None
        if fmt == "csv":
            csv = self._map_columns(path, "imu", None)
            if csv is None:
                return
        back = self.state.snapshot()
        self.state.set_imu_file(path, fmt, csv)
        self.load(back)

    @message.guarded("Could not add that antenna file.")
    def add_antenna(self) -> None:
        path = files.open_file(self, "GNSS antenna file", self.window_.settings.last_dir)
        if not path:
            return
        self.window_.settings.last_dir = files.folder_of(path)
        fmt = detect(path, "gnss")
        csv = None
        if fmt == "csv":
            csv = self._map_columns(path, "gnss", None)
            if csv is None:
                return
        back = self.state.snapshot()
        self.state.add_antenna(path, fmt, csv=csv)
        self.load(back)

    def remove_antenna(self) -> None:
        row = self.gnss_table.currentRow()
        if row < 0:
            row = self.gnss_table.rowCount() - 1
        if row >= 0:
            self.state.remove_antenna(row)

    @message.guarded("Could not use that reference file.")
    def choose_reference(self) -> None:
        path = files.open_file(self, "Reference trajectory", self.window_.settings.last_dir)
        if not path:
            return
        back = self.state.snapshot()
        self.state.set_reference(path, detect(path, "reference"))
        self.load(back)

    @message.guarded("Could not edit the columns and units.")
    def edit_imu_columns(self) -> None:
        path = self.state.imu.get("file")
        if not path:
            message.show_info(self, "Choose the IMU file first.")
            return
        csv = self._map_columns(path, "imu", self.state.imu.get("csv"))
        if csv is not None:
            back = self.state.snapshot()
            self.state.set_imu_file(path, "csv", csv)
            self.load(back)

    def estimate_offset(self) -> None:
        """Calibration › Time sync, started on the run as it is."""
        cal = self.window_.tab_pages["calibration"]
        self.window_.tabs.setCurrentWidget(cal)
        cal.show_page("sync")
        cal.sync_page.estimate()

    def calibrate_levers(self) -> None:
        cal = self.window_.tab_pages["calibration"]
        self.window_.tabs.setCurrentWidget(cal)
        cal.show_page("boresight")

    def _map_columns(self, path, kind: str, table) -> dict | None:
        """The text description the user confirms in the mapping dialog, or None."""
        from ..dialogs.column_mapping import ColumnMappingDialog
        dlg = ColumnMappingDialog(path, kind, table, self)
        return dlg.table() if files.exec_dialog(dlg) else None

    @message.guarded("Could not read the files of the run.")
    def load(self, back: dict | None = None) -> None:
        """Read every file when the run names an IMU and an antenna.  When reading fails,
        the file tables go back to ``back`` (what they were before the change) so that the
        table and the plots show the same files."""
        if not self.state.complete:
            self.window_.statusBar().showMessage(
                "Add the IMU file and at least one GNSS antenna file to read the run.", 6000)
            return
        if back is None:
            back = self.state.last_read or None
        self.window_.statusBar().clearMessage()
        self._reload_timer.stop()       # this read covers the edits waiting for one
        self.run_job("Reading data", self.state.load_all_job(), self.state.apply_loaded,
                     "Could not read the files of the run.",
                     None if back is None else (lambda: self.state.restore(back)))

    def reload_soon(self) -> None:
        """Read the files again shortly (edits in a row read them once)."""
        if self.state.last_read:
            self._reload_timer.start()

    def _reload_when_idle(self) -> None:
        if self.window_.runner.busy:
            self._reload_timer.start()
        else:
            self.load()

    def _imu_option(self, key: str, value: str) -> None:
        if not self._updating and self.state.imu.get(key) != value:
            self.state.set_imu_option(key, value)

    def _imu_value(self, key: str, value: float) -> None:
        if not self._updating and self.state.imu.get(key, 0.0) != value:
            self.state.set_imu_option(key, float(value))
            self.reload_soon()

    def _mount_changed(self, k: int, value: float) -> None:
        if not self._updating:
            self.state.set_mounting(k, value)
            self.reload_soon()

    def _gnss_item_changed(self, item: QTableWidgetItem) -> None:
        if self._updating:
            return
        row, col = item.row(), item.column()
        try:
            if col == 0:
                self.state.set_antenna(row, "name", item.text().strip())
            elif 3 <= col <= 5:
                lever = list(self.state.antennas[row].get("lever_arm_m", [0.0, 0.0, 0.0]))
                lever[col - 3] = _metres(item.text(), f"the lever {'xyz'[col - 3]} of antenna "
                                                      f"{row + 1}")
                self.state.set_antenna(row, "lever_arm_m", lever)
            elif col == SD_COL:
                self.state.set_antenna_sd(row, item.text())
            elif col in BY_QUALITY_COLS:
                key = BY_QUALITY_COLS[col]
                self.state.set_antenna_by_quality(row, key, item.text(),
                                                  BY_QUALITY_WORDS[key])
            if col != 0:
                self.reload_soon()
        except ValueError as exc:
            message.show_info(self, f"{item.text()!r} is not usable here.",
                              "Lever arms are in metres, e.g. -1.25; σ N, E, D are three "
                              "numbers in metres (empty: the file's)." if not str(exc) else
                              str(exc))
            self._show_settings()

    def _gnss_format_changed(self, row: int, fmt: str) -> None:
        if not self._updating:
            self.state.set_antenna(row, "format", fmt)

    def _gnss_quality_changed(self, row: int, preset: str) -> None:
        if not self._updating and preset in QUALITY_PRESETS:
            self.state.set_antenna(row, "qualities", list(QUALITY_PRESETS[preset]))
            self.reload_soon()

    def _ref_format_changed(self, fmt: str) -> None:
        if not self._updating:
            self.state.set_reference_format(fmt)

    def _ref_quality_changed(self) -> None:
        preset = self.ref_quality.currentData()
        if not self._updating and preset in QUALITY_PRESETS:
            self.state.set_reference_option("qualities", list(QUALITY_PRESETS[preset]))

    # -- view ------------------------------------------------------------------------------
    def _show_data(self) -> None:
        self._show_plots()
        self.report.setPlainText(inspection_text(self.session))

    def _show_settings(self) -> None:
        self._updating = True
        try:
            imu = self.session.run.get("imu", {})
            self.imu_file.setText(imu.get("file", ""))
            self.imu_format.setCurrentText(imu.get("format", "auto"))
            self.imu_grade.setCurrentText(imu.get("grade", "tactical"))
            self.imu_frame.setCurrentText(imu.get("frame", "frd"))
            for s, v in zip(self.mount, mounting_for_display(
                    imu.get("sensor_to_body_rpy_deg", [0.0, 0.0, 0.0]))):
                s.setValue(v)
            self.time_offset.setValue(float(imu.get("time_offset_s", 0.0)))
            self._show_antennas(self.session.run.get("gnss", []))
            ref = self.session.run.get("reference")
            self.ref_file.setText("" if not ref else ref.get("file", ""))
            self.ref_format.setCurrentText("auto" if not ref else ref.get("format", "auto"))
            self._set_quality_combo(self.ref_quality, (ref or {}).get("qualities"))
            for w in (self.ref_format, self.ref_clear):
                w.setEnabled(bool(ref))
            self.ref_quality.setEnabled(bool(ref) and self.state.reference_is_gnss())
        finally:
            self._updating = False

    def _show_antennas(self, ants: list) -> None:
        table = self.gnss_table
        table.setRowCount(len(ants))
        for i, a in enumerate(ants):
            table.setItem(i, 0, QTableWidgetItem(a.get("name", f"ant{i + 1}")))
            fi = QTableWidgetItem(Path(a.get("file", "")).name)
            fi.setToolTip(a.get("file", ""))
            fi.setFlags(fi.flags() & ~Qt.ItemFlag.ItemIsEditable)
            table.setItem(i, 1, fi)
            combo = table.cellWidget(i, 2)
            if not isinstance(combo, QComboBox):
                combo = QComboBox()
                combo.addItems(GNSS_FORMATS)
                combo.currentTextChanged.connect(lambda t, i=i: self._gnss_format_changed(i, t))
                table.setCellWidget(i, 2, combo)
            combo.setCurrentText(a.get("format", "auto"))
            for k, v in enumerate(a.get("lever_arm_m", [0.0, 0.0, 0.0])):
                table.setItem(i, 3 + k, QTableWidgetItem(f"{float(v):.3f}"))
            quality = table.cellWidget(i, QUALITY_COL)
            if not isinstance(quality, QComboBox):
                quality = QComboBox()
                quality.currentIndexChanged.connect(
                    lambda *_, i=i, c=quality: self._gnss_quality_changed(i, c.currentData()))
                table.setCellWidget(i, QUALITY_COL, quality)
            self._set_quality_combo(quality, a.get("qualities"))
            sd = QTableWidgetItem(sd_text(a.get("sd_m")))
            sd.setToolTip("σ north, east, down (m) used instead of the file's; empty: the "
                          "file's σ")
            table.setItem(i, SD_COL, sd)
            for col, key in BY_QUALITY_COLS.items():
                cell = QTableWidgetItem(by_quality_text(a.get(key)))
                cell.setToolTip(f"{BY_QUALITY_WORDS[key]}: pairs of a solution quality and "
                                f"a number, e.g. 'float 0.15' or 'fix 0.02, float 0.2'; "
                                f"empty: none (run file key: {key})")
                table.setItem(i, col, cell)
        self.gnss_add.setEnabled(len(ants) < 3)
        self.gnss_remove.setEnabled(bool(ants))

    @staticmethod
    def _set_quality_combo(combo: QComboBox, qualities) -> None:
        """The presets, plus the run's own list when it is none of them (kept as it is)."""
        was = combo.blockSignals(True)
        try:
            combo.clear()
            for name, values in QUALITY_PRESETS.items():
                combo.addItem(quality_label(values), name)
            current = list(QUALITY_PRESETS["all"]) if qualities is None else list(qualities)
            match = [n for n, v in QUALITY_PRESETS.items() if sorted(v) == sorted(current)]
            if match:
                combo.setCurrentIndex(combo.findData(match[0]))
            else:
                combo.addItem(quality_label(current), None)
                combo.setCurrentIndex(combo.count() - 1)
        finally:
            combo.blockSignals(was)

    def _show_plots(self) -> None:
        for p in (self.gyro_plot, self.accel_plot, self.track_plot):
            plots.clear(p)
        origin = self.session.time_origin()
        for p in (self.gyro_plot, self.accel_plot):
            plots.set_time_origin(p, origin)
        imu = self.session.imu
        if imu is not None:
            gyro, accel = imu.rates()
            for k, axis in enumerate("xyz"):
                plots.fast_curve(self.gyro_plot, imu.time_s, gyro[:, k] / DEG,
                                 plots.AXIS_COLOURS[k], axis)
                plots.fast_curve(self.accel_plot, imu.time_s, accel[:, k],
                                 plots.AXIS_COLOURS[k], axis)
        gnss = self.session.gnss
        if gnss:
            from gino.earth import ned_offset
            origin_llh = gnss[0].llh[0]
            for k, g in enumerate(gnss):
                ned = ned_offset(origin_llh, g.llh)
                plots.xy_curve(self.track_plot, ned[:, 1], ned[:, 0],
                               plots.ANTENNA_COLOURS[k % 3], g.name, symbol="o",
                               symbolSize=3, symbolPen=None,
                               symbolBrush=plots.ANTENNA_COLOURS[k % 3])


def _metres(text: str, what: str) -> float:
    """A length typed into a cell; a ValueError in the surveyor's words otherwise (not
    Python's "could not convert string to float"), and never a NaN or an infinity."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise ValueError(f"{what} is a number in metres (forward, right, down from the IMU), "
                         f"e.g. -1.25")
    return value
