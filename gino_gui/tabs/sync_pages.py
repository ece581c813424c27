"""Calibration › Time sync and Calibration › Lever arms and boresight: estimate on a worker,
see the curves and the σ, apply to the run with one click."""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6.QtWidgets import (QComboBox, QDoubleSpinBox, QFormLayout, QHBoxLayout,
                               QHeaderView, QLabel, QPlainTextEdit, QPushButton, QSpinBox,
                               QTableWidget,
                               QTableWidgetItem, QVBoxLayout, QWidget)

from .. import plots
from ..dialogs import message
from ..state.sync import LeverState, SyncState


def _text_panel(text: str) -> QPlainTextEdit:
    panel = QPlainTextEdit(text)
    panel.setReadOnly(True)
    panel.setMaximumHeight(140)
    return panel


def _column(form, *widgets) -> QWidget:
    """A form with widgets below it (labels that wrap get their full height), then space."""
    w = QWidget()
    v = QVBoxLayout(w)
    v.setContentsMargins(0, 0, 0, 0)
    v.addLayout(form)
    for x in widgets:
        v.addWidget(x)
    v.addStretch(1)
    return w


class _Page(QWidget):
    """A calibration page: its form on the left, two plots stacked on the right."""

    def __init__(self, tab):
        super().__init__()
        self.tab = tab

    def lay_out(self, left: QWidget, top, bottom) -> None:
        h = QHBoxLayout(self)
        h.addWidget(left)
        v = QVBoxLayout()
        v.addWidget(top, 1)
        v.addWidget(bottom, 1)
        h.addLayout(v, 1)

    def applied(self, text: str) -> None:
        """Say what went into the run, and read the files again with it."""
        self.result.appendPlainText(text)
        self.tab.window_.tab_pages["data"].load()


class SyncPage(_Page):
    """The IMU–GNSS time offset from the gyro heading rate against the GNSS course rate."""

    def __init__(self, tab):
        super().__init__(tab)
        self.state = SyncState(tab.session)
        self.signal = QComboBox()
        self.signal.addItem("course of one antenna (speed above the limit)", "course")
        self.signal.addItem("heading of three antennas", "antennas")
        self.antenna = QSpinBox()
        self.antenna.setRange(1, 3)
        self.max_lag = QDoubleSpinBox()
        self.max_lag.setRange(0.05, 30.0)
        self.max_lag.setValue(1.0)
        self.max_lag.setSuffix(" s")
        self.min_speed = QDoubleSpinBox()
        self.min_speed.setRange(0.1, 100.0)
        self.min_speed.setValue(3.0)
        self.min_speed.setSuffix(" m/s")
        self.estimate_button = QPushButton("Estimate")
        self.estimate_button.clicked.connect(lambda *_: self.estimate())
        self.apply_button = QPushButton("Apply to the run")
        self.apply_button.setToolTip("Write the offset as the IMU time offset (Data tab), and "
                                     "the velocity latency when it was estimated "
                                     "(Integration tab), and read the files again")
        self.apply_button.clicked.connect(lambda *_: self.apply())
        self.result = _text_panel("No estimate yet: press Estimate.")
        f = QFormLayout()
        f.addRow("Signal", self.signal)
        f.addRow("Antenna", self.antenna)
        f.addRow("Largest offset searched", self.max_lag)
        f.addRow("Course only above", self.min_speed)
        b = QHBoxLayout()
        b.addWidget(self.estimate_button)
        b.addWidget(self.apply_button)
        f.addRow(b)
        left = _column(f, self.result)
        left.setMaximumWidth(460)
        self.corr = plots.plot_widget("Correlation against the trial offset", "correlation",
                                      "offset added to the IMU time tags (s)", legend_on=False)
        self.rates = plots.plot_widget("Heading rate: GNSS course and gyros with the offset",
                                       "°/s")
        self.lay_out(left, self.corr, self.rates)
        self.refresh()

    @message.guarded("Could not start the time sync.")
    def estimate(self) -> None:
        job = self.state.job(self.signal.currentData(), self.antenna.value(),
                             self.max_lag.value(), self.min_speed.value())
        self.tab.run_job("Time sync", job, self.state.apply_report,
                         "The time sync failed.")

    @message.guarded("Could not apply the time offset.")
    def apply(self) -> None:
        value = self.state.apply_to_run()
        latency = self.state.session.run.get("processing", {}).get("gnss_velocity_latency_s")
        extra = "" if self.state.report.result.velocities is None else \
            f", GNSS velocity latency {latency:.4f} s"
        self.applied(f"Applied: IMU time offset {value:+.4f} s{extra}.")

    def refresh(self) -> None:
        plots.clear(self.corr)
        plots.clear(self.rates)
        rep = self.state.report
        self.apply_button.setEnabled(rep is not None)
        plots.set_time_origin(self.rates, self.tab.session.time_origin())
        if rep is None:
            self.result.setPlainText("No estimate yet: press Estimate.")
            return
        r = rep.result
        text = (f"Add {r.offset_s:+.4f} s ± {r.sd_offset_s:.4f} s (1σ) to the IMU time tags "
                f"as read now (correlation {r.correlation:.4f} over {r.n} epochs; "
                f"{r.signal}).\nIMU time offset for the run: {rep.total_s:+.4f} s "
                f"(now {rep.applied_s:+.4f} s).")
        if r.velocities is not None:
            # the filter uses the GNSS velocity too: "Apply" writes its latency as well
            text += (f"\nThe receiver's velocities lag its positions by "
                     f"{r.velocity_latency_s:.4f} s ± {r.sd_velocity_latency_s:.4f} s "
                     f"(the GNSS velocity latency of the Integration tab).")
        self.result.setPlainText(text)
        plots.fast_curve(self.corr, r.lags_s, r.correlations, plots.AXIS_COLOURS[2],
                         "correlation")
        line = pg.InfiniteLine(r.offset_s, angle=90, pen=pg.mkPen(plots.AXIS_COLOURS[0]),
                               label=f"{r.offset_s:+.4f} s", labelOpts={"position": 0.1})
        self.corr.getPlotItem().addItem(line)
        plots.fast_curve(self.rates, rep.time_s, rep.course_dps, (120, 120, 120),
                         "GNSS course rate", connect="finite")
        plots.fast_curve(self.rates, rep.time_s, rep.gyro_dps, plots.AXIS_COLOURS[0],
                         "gyro heading rate (offset applied)", connect="finite")


class LeverPage(_Page):
    """Lever arms (and, with three antennas, the boresight) fitted to a trajectory."""

    def __init__(self, tab):
        super().__init__(tab)
        self.state = LeverState(tab.session)
        self.source = QComboBox()
        self.calibrate_button = QPushButton("Calibrate")
        self.calibrate_button.clicked.connect(lambda *_: self.calibrate())
        self.apply_button = QPushButton("Apply to the run")
        self.apply_button.setToolTip("Write the lever arms into the antenna table (Data tab) "
                                     "and read the files again")
        self.apply_button.clicked.connect(lambda *_: self.apply())
        self.note = QLabel("A lever arm comes out of the difference between an antenna's "
                           "positions and a trajectory of the IMU with attitude: run the "
                           "integration first (then calibrate, apply, and run again), or "
                           "load a reference with attitude. Three antennas need no "
                           "trajectory for the boresight.")
        self.note.setWordWrap(True)
        self.table = QTableWidget(0, 4)
        self.table.setHorizontalHeaderLabels(["antenna / angle", "x (m) or roll (°)",
                                              "y (m) or pitch (°)", "z (m) or yaw (°)"])
        # each column as wide as its values ("+1.004 ± 0.006" on one line, never cut)
        self.table.horizontalHeader().setSectionResizeMode(
            QHeaderView.ResizeMode.ResizeToContents)
        self.table.setWordWrap(False)
        self.table.verticalHeader().setVisible(False)
        self.result = _text_panel("")
        self.table.setMaximumHeight(180)       # three antennas and the boresight, unscrolled
        f = QFormLayout()
        f.addRow(self.note)
        f.addRow("Trajectory", self.source)
        b = QHBoxLayout()
        b.addWidget(self.calibrate_button)
        b.addWidget(self.apply_button)
        f.addRow(b)
        left = _column(f, self.table, self.result)
        left.setMaximumWidth(560)
        self.resid = plots.plot_widget("Antenna minus trajectory at the lever arm: run's "
                                       "(grey), calibrated (colour)", "horizontal (m)")
        self.resid_v = plots.plot_widget("", "vertical (m)")
        plots.link_x([self.resid, self.resid_v])
        self.lay_out(left, self.resid, self.resid_v)
        self.refresh()

    @message.guarded("Could not start the lever-arm calibration.")
    def calibrate(self) -> None:
        self.tab.run_job("Lever-arm calibration", self.state.job(self.source.currentData()),
                         self.state.apply_report, "The lever-arm calibration failed.")

    @message.guarded("Could not apply the lever arms.")
    def apply(self) -> None:
        levers = self.state.apply_to_run()
        self.applied("Applied: lever arms " + "; ".join(
            ", ".join(f"{v:.4f}" for v in lever) for lever in levers) + " m.")

    def refresh(self) -> None:
        current = self.source.currentData()
        self.source.clear()
        for label in self.state.trajectories():
            self.source.addItem(label, label)
        if len(self.tab.session.gnss) >= 3:
            self.source.addItem("none: the IMU's specific force (three antennas)", None)
        if current is not None and self.source.findData(current) >= 0:
            self.source.setCurrentIndex(self.source.findData(current))
        for p in (self.resid, self.resid_v):
            plots.clear(p)
            plots.set_time_origin(p, self.tab.session.time_origin())
        rep = self.state.report
        self.apply_button.setEnabled(rep is not None)
        if rep is None:
            self.table.setRowCount(0)
            self.result.setPlainText("")
            return
        cal = rep.calibration
        rows = []
        for name, lever, sd in zip(cal.names, cal.lever_arm_b, cal.sd_lever_arm_m):
            rows.append((f"{name} lever arm", lever, sd, "m"))
        if cal.C_bv is not None:
            rows.append(("boresight (vehicle → body)", np.degrees(cal.boresight_rpy_rad),
                         np.degrees(cal.sd_boresight_rpy_rad), "°"))
        self.table.setRowCount(len(rows))
        for i, (name, value, sd, unit) in enumerate(rows):
            self.table.setItem(i, 0, QTableWidgetItem(name))
            for k in range(3):
                digits = 3                      # 1 mm, 0.001 deg: below any σ here
                self.table.setItem(i, 1 + k, QTableWidgetItem(
                    f"{value[k]:+.{digits}f} ± {sd[k]:.{digits}f}"))
        # the form is as wide as the table needs, so no column is scrolled out of view
        header = self.table.horizontalHeader()
        self.table.setMinimumWidth(2 * self.table.frameWidth() + sum(
            max(self.table.sizeHintForColumn(c), header.sectionSizeHint(c))
            for c in range(self.table.columnCount())))
        rms = ", ".join(f"{n} {r:.3f} m" for n, r in zip(cal.names, cal.rms_residual_m)
                        if np.isfinite(r))
        where = (f"fitted to {rep.trajectory_name}" if rep.source == "trajectory"
                 else "from the IMU's specific force and three antennas (no trajectory)")
        self.result.setPlainText(f"Lever arms {where}, ±1σ." + (f" RMS residual: {rms}." if rms
                                                            else ""))
        for k, (before, after) in enumerate(zip(rep.before_m, rep.after_m)):
            colour = plots.ANTENNA_COLOURS[k % 3]
            for plot, j in ((self.resid, 1), (self.resid_v, 2)):
                plots.fast_curve(plot, before[0], before[j], (170, 170, 170))
                plots.fast_curve(plot, after[0], after[j], colour, cal.names[k])
