"""Integration tab: engine and its options, IMU error model, quality-control thresholds,
GNSS outage windows, Run / Cancel.

The options of each engine are a form generated from its declaration
(:class:`gino_gui.forms.SettingsForm`), one page per engine; so are the thresholds of the
quality control (``[qc]``, :class:`gino.qc.options.QcOptions`), folded under the error model.
"""

from __future__ import annotations

import pyqtgraph as pg
from PySide6.QtCore import Qt
from PySide6.QtGui import QFontDatabase
from PySide6.QtWidgets import (QCheckBox, QComboBox, QDoubleSpinBox, QFormLayout, QGroupBox,
                               QHBoxLayout, QHeaderView, QLabel, QPlainTextEdit, QPushButton,
                               QSplitter, QStackedWidget, QTableWidget, QTableWidgetItem,
                               QVBoxLayout, QWidget)
from superqt import QCollapsible

from gino.engines import ENGINES
from gino.engines.options import ATTITUDE_ANTENNAS
from gino.grades import grade_names
from gino.qc.options import QcOptions

from .. import plots
from ..dialogs import message
from ..forms import SettingsForm
from ..state.integration import ERROR_KEYS, IntegrationState
from . import Tab, scrolled
from .engine_fit import EngineFitBanner

GRADES = grade_names()


class IntegrationTab(Tab):
    KEY = "integration"
    TITLE = "Integration"

    def __init__(self, window):
        super().__init__(window)
        self.state = IntegrationState(self.session)
        self._updating = False

        self.engine = QComboBox()
        for c in ENGINES:
            self.engine.addItem(f"{c.name} — {c.label}", c.name)
            self.engine.setItemData(self.engine.count() - 1, c.help, Qt.ItemDataRole.ToolTipRole)
        self.engine.currentIndexChanged.connect(
            lambda *_: self._set("engine", self.engine.currentData()))
        #: one generated form per engine, shown for the selected one
        self.forms: dict[str, SettingsForm] = {}
        self.engine_pages = QStackedWidget()
        for c in ENGINES:
            form = SettingsForm(c.options)
            form.edited.connect(self._set)
            self.forms[c.name] = form
            self.engine_pages.addWidget(form)
        self.use_window = QCheckBox("Only from")
        self.use_window.toggled.connect(lambda *_: self._window())
        self.win_start = QDoubleSpinBox()
        self.win_end = QDoubleSpinBox()
        for w in (self.win_start, self.win_end):
            w.setRange(-1e10, 1e10)
            w.setDecimals(2)
            w.setSuffix(" s")
            w.setKeyboardTracking(False)
            w.valueChanged.connect(lambda *_: self._window())
        eng_box = QGroupBox("Engine")
        ef = QFormLayout(eng_box)
        ef.addRow("Engine", self.engine)
        win_row = QHBoxLayout()
        win_row.addWidget(self.use_window)
        win_row.addWidget(self.win_start)
        win_row.addWidget(self.win_end)
        ef.addRow("Processing window", win_row)
        ef.addRow(self.engine_pages)

        self.grade = QComboBox()
        self.grade.addItems(GRADES)
        self.grade.currentTextChanged.connect(lambda t: self._grade(t))
        self.errors = QTableWidget(len(ERROR_KEYS), 3)
        self.errors.setHorizontalHeaderLabels(["error term", "grade", "this run"])
        self.errors.verticalHeader().setVisible(False)
        self.errors.horizontalHeader().setSectionResizeMode(0, QHeaderView.ResizeMode.Stretch)
        self.errors.itemChanged.connect(self._error_edited)
        err_box = QGroupBox("IMU error model (1σ; empty = the grade's value)")
        ev = QVBoxLayout(err_box)
        gr = QHBoxLayout()
        gr.addWidget(QLabel("Grade"))
        gr.addWidget(self.grade, 1)
        ev.addLayout(gr)
        ev.addWidget(self.errors)
        self.qc_form = SettingsForm(QcOptions)
        self.qc_form.edited.connect(self._set_qc)
        self.qc_box = QCollapsible("Quality control thresholds")
        self.qc_box.addWidget(self.qc_form)

        self.outage_start = QDoubleSpinBox()
        self.outage_start.setRange(-1e9, 1e9)
        self.outage_start.setDecimals(1)
        self.outage_start.setSuffix(" s")
        self.outage_len = QDoubleSpinBox()
        self.outage_len.setRange(1, 1e5)
        self.outage_len.setValue(30)
        self.outage_len.setSuffix(" s")
        add = QPushButton("Add outage")
        add.clicked.connect(lambda *_: self.add_outage())
        remove = QPushButton("Remove all")
        remove.clicked.connect(lambda *_: self.state.set_outages([]))
        out_box = QGroupBox("GNSS outage simulation (drag the orange windows)")
        ol = QHBoxLayout(out_box)
        for w in (QLabel("start"), self.outage_start, QLabel("length"), self.outage_len, add,
                  remove):
            ol.addWidget(w)

        self.run_button = QPushButton("Run")
        self.run_button.setDefault(True)
        self.run_button.clicked.connect(lambda *_: self.run())
        self.cancel_button = QPushButton("Cancel")
        self.cancel_button.clicked.connect(lambda *_: self.window_.runner.cancel())
        self.cancel_button.setEnabled(False)
        window.runner.started.connect(lambda *_: self._busy(True))
        window.runner.finished.connect(lambda *_: self._busy(False))
        rb = QHBoxLayout()
        rb.addStretch(1)
        rb.addWidget(self.run_button)
        rb.addWidget(self.cancel_button)

        self.summary = QPlainTextEdit()
        self.summary.setReadOnly(True)
        self.summary.setFont(QFontDatabase.systemFont(QFontDatabase.SystemFont.FixedFont))
        self.summary.setPlaceholderText("The run report appears here after Run.")

        left = QWidget()
        lv = QVBoxLayout(left)
        lv.setContentsMargins(0, 0, 0, 0)
        self.fit_banner = EngineFitBanner()
        lv.addWidget(self.fit_banner)
        lv.addWidget(eng_box)
        lv.addWidget(err_box, 1)
        lv.addWidget(self.qc_box)
        lv.addLayout(rb)

        self.timeline = plots.plot_widget("GNSS antenna heights and outage windows",
                                          "height (m)")
        self.outage_items: list[pg.LinearRegionItem] = []
        right = QWidget()
        rv = QVBoxLayout(right)
        rv.setContentsMargins(0, 0, 0, 0)
        rv.addWidget(out_box)
        rv.addWidget(self.timeline, 2)
        rv.addWidget(QLabel("Run report"))
        rv.addWidget(self.summary, 1)
        split = QSplitter()
        split.addWidget(scrolled(left))
        split.addWidget(right)
        split.setStretchFactor(1, 2)
        QVBoxLayout(self).addWidget(split)
        ev = self.session.events
        self.listen(lambda: self.fit_banner.show_for(self.session), ev.settings, ev.saved,
                    ev.data_settings, ev.data)
        self.listen(self._show_settings, ev.settings, ev.saved, ev.data_settings, ev.data)
        self.listen(self._show_timeline, ev.data, ev.settings)
        self.listen(self._show_summary, ev.result)
        self.show_all()

    # -- actions ---------------------------------------------------------------------------
    @message.guarded("Could not start processing.")
    def run(self) -> None:
        self.fit_banner.show_for(self.session)
        if self.fit_banner.refuses:
            message.show_info(self, "This engine does not fit the data.",
                              self.fit_banner.fit.reason)
            return
        self.run_job("Processing", self.state.process_job(), self.state.apply_result,
                     "Processing failed.")

    def add_outage(self) -> None:
        self.state.add_outage(self.outage_start.value(), self.outage_len.value())

    def _busy(self, busy: bool) -> None:
        self.run_button.setEnabled(not busy)
        self.cancel_button.setEnabled(busy)

    def _set(self, key, value) -> None:
        if not self._updating:
            self.state.set(key, value)

    def _set_qc(self, key, value) -> None:
        if not self._updating:
            self.state.set_qc(key, value)

    def _window(self) -> None:
        if self._updating:
            return
        on = self.use_window.isChecked()
        self.win_start.setEnabled(on)
        self.win_end.setEnabled(on)
        if on and self.win_end.value() > self.win_start.value():
            self.state.set_window(self.win_start.value(), self.win_end.value())
        elif not on:
            self.state.set_window(None, None)

    def _grade(self, grade: str) -> None:
        if not self._updating:
            self.state.set_grade(grade)

    def _error_edited(self, item: QTableWidgetItem) -> None:
        if self._updating or item.column() != 2:
            return
        key = ERROR_KEYS[item.row()][0]
        text = item.text().strip()
        try:
            self.state.set_error(key, float(text) if text else None)
        except ValueError:
            message.show_info(self, f"{text!r} is not a number.")
            self._show_settings()

    def _outage_dragged(self) -> None:
        self.state.set_outages([list(r.getRegion()) for r in self.outage_items])

    # -- view ------------------------------------------------------------------------------
    def _antenna_attitude_applies(self, form) -> None:
        """The joint attitude needs its antennas: the box is off on a run with fewer (the
        engines ignore the key then)."""
        field = form.fields.get("use_antenna_attitude")
        if field is not None and len(self.session.run.get("gnss", [])) < ATTITUDE_ANTENNAS:
            field.widget.setEnabled(False)

    def _show_settings(self) -> None:
        self._updating = True
        try:
            proc = self.session.run.get("processing", {})
            engine = self.state.engine
            self.engine.setCurrentIndex(max(self.engine.findData(engine), 0))
            form = self.forms.get(engine)
            if form is not None:
                self.engine_pages.setCurrentWidget(form)
                form.show_values(self.state.effective())
                self._antenna_attitude_applies(form)
            has = "start_s" in proc and "end_s" in proc
            self.use_window.setChecked(has)
            imu = self.session.imu
            if has:
                self.win_start.setValue(float(proc["start_s"]))
                self.win_end.setValue(float(proc["end_s"]))
            elif imu is not None:
                self.win_start.setValue(float(imu.time_s[0]))
                self.win_end.setValue(float(imu.time_s[-1]))
            self.win_start.setEnabled(has)
            self.win_end.setEnabled(has)
            self.qc_form.show_values(self.session.run.get("qc", {}))
            self.grade.setCurrentText(self.state.grade)
            try:
                base = self.state.grade_values()
            except Exception:  # noqa: BLE001 - the grade table is optional in the view
                base = {}
            over = self.state.error_overrides
            for r, (key, label) in enumerate(ERROR_KEYS):
                name = QTableWidgetItem(label)
                name.setFlags(name.flags() & ~Qt.ItemFlag.ItemIsEditable)
                name.setToolTip(key)
                self.errors.setItem(r, 0, name)
                g = QTableWidgetItem("" if key not in base else f"{base[key]:.6g}")
                g.setFlags(g.flags() & ~Qt.ItemFlag.ItemIsEditable)
                self.errors.setItem(r, 1, g)
                self.errors.setItem(r, 2, QTableWidgetItem(
                    "" if key not in over else f"{over[key]:.6g}"))
            imu = self.session.imu
            if imu is not None and self.outage_start.value() == 0.0:
                self.outage_start.setValue(float(imu.time_s[0] + 0.5 * (imu.time_s[-1]
                                                                        - imu.time_s[0])))
        finally:
            self._updating = False

    def _show_timeline(self) -> None:
        plots.clear(self.timeline)
        plots.set_time_origin(self.timeline, self.session.time_origin())
        for k, g in enumerate(self.session.gnss):
            plots.fast_curve(self.timeline, g.time_s, g.llh[:, 2],
                             plots.ANTENNA_COLOURS[k % 3], g.name)
        self.outage_items = plots.spans(self.timeline, self.state.outages, movable=True)
        for r in self.outage_items:
            r.sigRegionChangeFinished.connect(lambda *_: self._outage_dragged())

    def _show_summary(self) -> None:
        result = self.session.result
        if result is None:
            self.summary.setPlainText("")
            return
        from gino.report import format_summary

        from ..state.wording import gui_terms
        self.summary.setPlainText(gui_terms(format_summary(result)))
