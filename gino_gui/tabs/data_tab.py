"""Data tab: IMU and GNSS files, formats, lever arms and mounting, overview plots, inspect report."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PySide6.QtWidgets import (QComboBox, QFormLayout, QGroupBox, QHBoxLayout,
                               QHeaderView, QLabel, QLineEdit, QPlainTextEdit, QPushButton,
                               QSplitter, QTableWidget, QTableWidgetItem, QVBoxLayout, QWidget)
from PySide6.QtCore import Qt
from PySide6.QtGui import QFontDatabase

from gino.grades import grade_names

from .. import plots
from ..dialogs import files, message
from ..state.data import GNSS_FORMATS, IMU_FORMATS, REFERENCE_FORMATS
from . import Tab, spin_box

GRADES = grade_names()
FRAMES = ("frd", "flu", "rfu", "fru", "rdf")
GNSS_COLUMNS = ("name", "file", "format", "lever x (m)", "lever y (m)", "lever z (m)")


class DataTab(Tab):
    KEY = "data"
    TITLE = "Data"

    def __init__(self, window):
        super().__init__(window)
        self.state = window.data_state
        self._updating = False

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
        self.mount = [spin_box(-180, 180, 3, " °") for _ in range(3)]
        for s in self.mount:
            s.valueChanged.connect(lambda *_: self._mount_changed())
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
        imu_box = QGroupBox("IMU")
        f = QFormLayout(imu_box)
        f.addRow("File", row)
        f.addRow("Format", fmt_row)
        f.addRow("Grade", self.imu_grade)
        f.addRow("Sensor axes", self.imu_frame)
        f.addRow("Mounting (sensor → body)", mount_row)

        # GNSS
        self.gnss_table = QTableWidget(0, len(GNSS_COLUMNS))
        self.gnss_table.setHorizontalHeaderLabels(GNSS_COLUMNS)
        header = self.gnss_table.horizontalHeader()
        header.setSectionResizeMode(QHeaderView.ResizeMode.ResizeToContents)
        header.setSectionResizeMode(1, QHeaderView.ResizeMode.Stretch)
        self.gnss_table.verticalHeader().setVisible(False)
        self.gnss_table.setMinimumHeight(110)
        self.gnss_table.itemChanged.connect(self._gnss_item_changed)
        self.gnss_add = QPushButton("Add antenna file…")
        self.gnss_add.clicked.connect(lambda *_: self.add_antenna())
        self.gnss_remove = QPushButton("Remove antenna")
        self.gnss_remove.clicked.connect(lambda *_: self.remove_antenna())
        self.ref_file = QLineEdit()
        self.ref_file.setReadOnly(True)
        self.ref_file.setPlaceholderText("no reference trajectory")
        self.ref_format = QComboBox()
        self.ref_format.addItems(REFERENCE_FORMATS)
        self.ref_format.setToolTip("format of the reference trajectory")
        self.ref_format.currentTextChanged.connect(self._ref_format_changed)
        self.ref_browse = QPushButton("Reference…")
        self.ref_browse.clicked.connect(lambda *_: self.choose_reference())
        self.reload = QPushButton("Read the files")
        self.reload.setToolTip("Read every file of the run and check it")
        self.reload.clicked.connect(lambda *_: self.load())
        gnss_box = QGroupBox("GNSS antennas (1 to 3) and reference")
        g = QVBoxLayout(gnss_box)
        g.addWidget(self.gnss_table)
        b = QHBoxLayout()
        b.addWidget(self.gnss_add)
        b.addWidget(self.gnss_remove)
        b.addStretch(1)
        b.addWidget(self.reload)
        g.addLayout(b)
        r = QHBoxLayout()
        r.addWidget(self.ref_file, 1)
        r.addWidget(self.ref_format)
        r.addWidget(self.ref_browse)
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

        self.gyro_plot = plots.plot_widget("Gyroscopes (raw)", "rad/s or rad")
        self.accel_plot = plots.plot_widget("Accelerometers (raw)", "m/s² or m/s")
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
        self.refresh("all")

    # -- user actions ----------------------------------------------------------------------
    @message.guarded("Could not use that IMU file.")
    def choose_imu(self) -> None:
        path = files.open_file(self, "IMU file", self.window_.settings.last_dir)
        if not path:
            return
        self.window_.settings.last_dir = files.folder_of(path)
        fmt = self._detected(path, "imu")
        csv = None
        if fmt == "csv":
            csv = self._map_columns(path, "imu", None)
            if csv is None:
                return
        self.state.set_imu_file(path, fmt, csv)
        self.load()

    @message.guarded("Could not add that antenna file.")
    def add_antenna(self) -> None:
        path = files.open_file(self, "GNSS antenna file", self.window_.settings.last_dir)
        if not path:
            return
        self.window_.settings.last_dir = files.folder_of(path)
        fmt = self._detected(path, "gnss")
        csv = None
        if fmt == "csv":
            csv = self._map_columns(path, "gnss", None)
            if csv is None:
                return
        self.state.add_antenna(path, fmt, csv=csv)
        self.load()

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
        self.state.set_reference(path, self._detected(path, "reference"))
        self.load()

    @message.guarded("Could not edit the column map.")
    def edit_imu_columns(self) -> None:
        path = self.state.imu.get("file")
        if not path:
            message.show_info(self, "Choose the IMU file first.")
            return
        csv = self._map_columns(path, "imu", self.state.imu.get("csv"))
        if csv is not None:
            self.state.set_imu_file(path, "csv", csv)
            self.load()

    def _map_columns(self, path, kind: str, table) -> dict | None:
        """The text description the user confirms in the mapping dialog, or None."""
        from ..dialogs.column_mapping import ColumnMappingDialog
        dlg = ColumnMappingDialog(path, kind, table, self)
        return dlg.table() if files.exec_dialog(dlg) else None

    @message.guarded("Could not read the files of the run.")
    def load(self) -> None:
        """Read every file when the run names an IMU and an antenna."""
        if not self.state.complete:
            self.window_.statusBar().showMessage(
                "Add the IMU file and at least one GNSS antenna file to read the run.", 6000)
            return
        # a file that cannot be read must not replace one that could: undo the change
        back = self.state.last_read or None
        self.run_job("Reading data", self.state.load_all_job(), self.state.apply_loaded,
                     "Could not read the files of the run.",
                     None if back is None else (lambda: self.state.restore(back)))

    def _detected(self, path, kind: str) -> str:
        from ..state.data import detect
        return detect(path, kind)

    def _imu_option(self, key: str, value: str) -> None:
        if not self._updating and self.state.imu.get(key) != value:
            self.state.set_imu_option(key, value)

    def _mount_changed(self) -> None:
        if not self._updating:
            self.state.set_imu_option("sensor_to_body_rpy_deg", [s.value() for s in self.mount])

    def _gnss_item_changed(self, item: QTableWidgetItem) -> None:
        if self._updating:
            return
        row, col = item.row(), item.column()
        try:
            if col == 0:
                self.state.set_antenna(row, "name", item.text().strip())
            elif col >= 3:
                lever = list(self.state.antennas[row].get("lever_arm_m", [0.0, 0.0, 0.0]))
                lever[col - 3] = float(item.text())
                self.state.set_antenna(row, "lever_arm_m", lever)
        except ValueError:
            message.show_info(self, f"{item.text()!r} is not a number; the lever arm is in "
                                    "metres, e.g. -1.25.")
            self.refresh("data-settings")

    def _gnss_format_changed(self, row: int, fmt: str) -> None:
        if not self._updating:
            self.state.set_antenna(row, "format", fmt)

    def _ref_format_changed(self, fmt: str) -> None:
        if not self._updating:
            self.state.set_reference_format(fmt)

    # -- view ------------------------------------------------------------------------------
    def refresh(self, topic: str) -> None:
        if topic in ("all", "data", "data-settings", "settings", "saved"):
            self._show_settings()
        if topic in ("all", "data"):
            self._show_plots()
            self._show_report()

    def _show_settings(self) -> None:
        self._updating = True
        try:
            imu = self.session.run.get("imu", {})
            self.imu_file.setText(imu.get("file", ""))
            self.imu_format.setCurrentText(imu.get("format", "auto"))
            self.imu_grade.setCurrentText(imu.get("grade", "tactical"))
            self.imu_frame.setCurrentText(imu.get("frame", "frd"))
            for s, v in zip(self.mount, imu.get("sensor_to_body_rpy_deg", [0.0, 0.0, 0.0])):
                s.setValue(float(v))
            ants = self.session.run.get("gnss", [])
            self.gnss_table.setRowCount(len(ants))
            for i, a in enumerate(ants):
                self.gnss_table.setItem(i, 0, QTableWidgetItem(a.get("name", f"ant{i + 1}")))
                fi = QTableWidgetItem(Path(a.get("file", "")).name)
                fi.setToolTip(a.get("file", ""))
                fi.setFlags(fi.flags() & ~Qt.ItemFlag.ItemIsEditable)
                self.gnss_table.setItem(i, 1, fi)
                combo = QComboBox()
                combo.addItems(GNSS_FORMATS)
                combo.setCurrentText(a.get("format", "auto"))
                combo.currentTextChanged.connect(lambda t, i=i: self._gnss_format_changed(i, t))
                self.gnss_table.setCellWidget(i, 2, combo)
                for k, v in enumerate(a.get("lever_arm_m", [0.0, 0.0, 0.0])):
                    self.gnss_table.setItem(i, 3 + k, QTableWidgetItem(f"{float(v):.3f}"))
            self.gnss_add.setEnabled(len(ants) < 3)
            ref = self.session.run.get("reference")
            self.ref_file.setText("" if not ref else ref.get("file", ""))
            self.ref_format.setCurrentText("auto" if not ref else ref.get("format", "auto"))
            self.ref_format.setEnabled(bool(ref))
        finally:
            self._updating = False

    def _show_plots(self) -> None:
        for p in (self.gyro_plot, self.accel_plot, self.track_plot):
            plots.clear(p)
        imu = self.session.imu
        if imu is not None:
            for k, axis in enumerate("xyz"):
                plots.fast_curve(self.gyro_plot, imu.time_s, imu.gyro[:, k],
                                 plots.AXIS_COLOURS[k], axis)
                plots.fast_curve(self.accel_plot, imu.time_s, imu.accel[:, k],
                                 plots.AXIS_COLOURS[k], axis)
            unit_g, unit_a = (("rad/s", "m/s²") if imu.kind == "rate" else ("rad", "m/s"))
            self.gyro_plot.getPlotItem().setLabel("left", unit_g)
            self.accel_plot.getPlotItem().setLabel("left", unit_a)
        gnss = self.session.gnss
        if gnss:
            from gino.earth import ned_offset
            origin = gnss[0].llh[0]
            for k, g in enumerate(gnss):
                ned = ned_offset(origin, g.llh)
                plots.fast_curve(self.track_plot, ned[:, 1], ned[:, 0],
                                 plots.ANTENNA_COLOURS[k % 3], g.name, symbol="o",
                                 symbolSize=3, symbolPen=None,
                                 symbolBrush=plots.ANTENNA_COLOURS[k % 3])

    def _show_report(self) -> None:
        lines = []
        for path, rep in self.session.inspect.items():
            lines.append(path)
            for key in ("format", "columns", "units", "n", "t0_s", "t1_s", "rate_hz",
                        "dropped", "gps_week"):
                value = rep.get(key)
                if value in (None, [], {}, ""):
                    continue
                if isinstance(value, float):
                    value = f"{value:.6g}" if key == "rate_hz" else f"{value:.3f}"
                lines.append(f"  {key:9s} {value}")
            gaps = rep.get("gaps", [])
            if "n" in rep:
                lines.append(f"  gaps      {len(gaps)}")
            for t0, length in gaps[:10]:
                lines.append(f"    at {t0:.3f} s, {length:.3f} s long")
            if len(gaps) > 10:
                lines.append(f"    ... and {len(gaps) - 10} more")
            for p in rep.get("problems", []):
                lines.append(f"  problem: {p}")
            lines.append("")
        imu = self.session.imu
        if imu is not None and not lines:
            lines.append(f"IMU: {len(imu)} samples at {imu.rate_hz:.1f} Hz, "
                         f"{imu.time_s[0]:.3f} to {imu.time_s[-1]:.3f} s")
        for g in self.session.gnss:
            if not self.session.inspect:
                lines.append(f"{g.name}: {len(g)} epochs, {g.time_s[0]:.3f} to "
                             f"{g.time_s[-1]:.3f} s, fix {np.mean(g.quality == 1):.0%}")
        self.report.setPlainText("\n".join(lines))

