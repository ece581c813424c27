"""Alignment tab: method, window and the method's options (a form generated from its
declaration); the result with σ and warnings."""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtWidgets import (QCheckBox, QComboBox, QFormLayout, QGroupBox,
                               QHBoxLayout, QHeaderView, QLabel, QPlainTextEdit, QPushButton,
                               QStackedWidget, QTableWidget, QTableWidgetItem, QVBoxLayout)

from gino.alignment import METHODS

from ..dialogs import message
from ..forms import SettingsForm
from ..state.alignment import AlignmentState
from . import Tab, scrolled, spin_box

#: keys the tab edits with its own window widgets
_WINDOW_KEYS = ("start_s", "end_s")


class AlignmentTab(Tab):
    KEY = "alignment"
    TITLE = "Alignment"

    def __init__(self, window):
        super().__init__(window)
        self.state = AlignmentState(self.session)
        self._updating = False
        self.method = QComboBox()
        for c in METHODS:
            self.method.addItem(c.label, c.name)
            self.method.setItemData(self.method.count() - 1, c.help, Qt.ItemDataRole.ToolTipRole)
        self.method.currentIndexChanged.connect(lambda *_: self._method())
        self.use_window = QCheckBox("Use the window")
        self.use_window.toggled.connect(lambda *_: self._window())
        self.start = spin_box(decimals=3, suffix=" s")
        self.end = spin_box(decimals=3, suffix=" s")
        for s in (self.start, self.end):
            s.valueChanged.connect(lambda *_: self._window())
        #: one generated form per method, shown for the selected one
        self.forms: dict[str, SettingsForm] = {}
        self.method_pages = QStackedWidget()
        for c in METHODS:
            form = SettingsForm(c.options, exclude=_WINDOW_KEYS)
            form.edited.connect(self._edited)
            self.forms[c.name] = form
            self.method_pages.addWidget(form)
        given_box = QGroupBox("Options of the method")
        QVBoxLayout(given_box).addWidget(scrolled(self.method_pages))
        self.given_box = given_box
        box = QGroupBox("Method")
        f = QFormLayout(box)
        f.addRow("Method", self.method)
        w = QHBoxLayout()
        w.addWidget(self.use_window)
        w.addWidget(self.start)
        w.addWidget(QLabel("to"))
        w.addWidget(self.end)
        f.addRow("Window (empty: found automatically)", w)
        self.align_button = QPushButton("Align")
        self.align_button.clicked.connect(lambda *_: self.align())
        self.freeze_button = QPushButton("Use the result as the given state")
        self.freeze_button.clicked.connect(lambda *_: self.state.use_as_given())
        self.table = QTableWidget(0, 3)
        self.table.setHorizontalHeaderLabels(["quantity", "value", "1σ"])
        self.table.horizontalHeader().setSectionResizeMode(QHeaderView.ResizeMode.Stretch)
        self.table.verticalHeader().setVisible(False)
        self.warnings = QPlainTextEdit()
        self.warnings.setReadOnly(True)
        self.warnings.setMaximumHeight(120)
        self.warnings.setPlaceholderText("Warnings of the alignment appear here.")
        lay = QVBoxLayout(self)
        top = QHBoxLayout()
        left = QVBoxLayout()
        left.addWidget(box)
        left.addWidget(given_box, 1)
        b = QHBoxLayout()
        b.addWidget(self.align_button)
        b.addWidget(self.freeze_button)
        left.addLayout(b)
        top.addLayout(left, 1)
        right = QVBoxLayout()
        self.result_label = QLabel("No alignment yet.")
        right.addWidget(self.result_label)
        right.addWidget(self.table, 1)
        right.addWidget(QLabel("Warnings"))
        right.addWidget(self.warnings)
        top.addLayout(right, 1)
        lay.addLayout(top)
        ev = self.session.events
        self.listen(self._show_settings, ev.settings, ev.saved, ev.data)
        self.listen(self._show_result, ev.alignment, ev.data)
        self.show_all()

    @message.guarded("Could not start the alignment.")
    def align(self) -> None:
        self.run_job("Aligning", self.state.align_job(), self.state.apply_report,
                     "The alignment failed.")

    def _method(self) -> None:
        if not self._updating:
            self.state.set_method(self.method.currentData())

    def _window(self) -> None:
        if self._updating:
            return
        if self.use_window.isChecked() and self.end.value() > self.start.value():
            self.state.set_window(self.start.value(), self.end.value())
        elif not self.use_window.isChecked():
            self.state.set_window(None, None)

    def _edited(self, key, value) -> None:
        if not self._updating:
            self.state.set_value(key, value)

    def _show_settings(self) -> None:
        self._updating = True
        try:
            t = self.session.run.get("alignment", {})
            method = self.state.method
            self.method.setCurrentIndex(max(0, self.method.findData(method)))
            has = "start_s" in t and "end_s" in t
            self.use_window.setChecked(has)
            self.use_window.setEnabled(method != "given")
            imu = self.session.imu
            if has:
                self.start.setValue(float(t["start_s"]))
                self.end.setValue(float(t["end_s"]))
            elif imu is not None:
                self.start.setValue(float(imu.time_s[0]))
                self.end.setValue(float(min(imu.time_s[-1], imu.time_s[0] + 60.0)))
            form = self.forms[method]
            self.method_pages.setCurrentWidget(form)
            form.show_values(t)
        finally:
            self._updating = False

    def _show_result(self) -> None:
        rep = self.session.alignment
        if rep is None:
            self.table.setRowCount(0)
            self.warnings.setPlainText("")
            self.result_label.setText("No alignment yet: press Align.")
            return
        d = rep.to_dict()
        rows = [("latitude (°)", d["lat_deg"], None), ("longitude (°)", d["lon_deg"], None),
                ("height (m)", d["h_m"], d["sd_d_m"]), ("roll (°)", d["roll_deg"],
                                                        d["sd_roll_deg"]),
                ("pitch (°)", d["pitch_deg"], d["sd_pitch_deg"]),
                ("heading (°)", d["heading_deg"], d["sd_heading_deg"]),
                ("north σ (m)", d["sd_n_m"], None), ("east σ (m)", d["sd_e_m"], None)]
        self.table.setRowCount(len(rows))
        for i, (name, value, sd) in enumerate(rows):
            self.table.setItem(i, 0, QTableWidgetItem(name))
            self.table.setItem(i, 1, QTableWidgetItem("" if value is None else
                                                      f"{value:.{_DECIMALS[name]}f}"))
            self.table.setItem(i, 2, QTableWidgetItem("not determined" if sd is None and
                                                      name.endswith("(°)") and "itude" not in name
                                                      else ("" if sd is None else f"{sd:.4g}")))
        win = ("" if d["window_start_s"] is None
               else f", window {d['window_start_s']:.2f}–{d['window_end_s']:.2f} s")
        self.result_label.setText(f"Method {d['method']} at t = {d['time_s']:.3f} s{win}")
        from ..state.wording import gui_terms
        self.warnings.setPlainText("\n".join(gui_terms(w) for w in d["warnings"])
                                   or "No warnings.")


#: Decimals of each value: 1 mm in position (1e-8 deg is 1 mm), 0.001 deg in attitude, far
#: below the σ of any alignment (no false precision such as roll -1.91773707 ± 3.37).
_DECIMALS = {"latitude (°)": 8, "longitude (°)": 8, "height (m)": 3, "roll (°)": 3,
             "pitch (°)": 3, "heading (°)": 3, "north σ (m)": 3, "east σ (m)": 3}
