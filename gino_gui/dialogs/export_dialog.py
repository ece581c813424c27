"""The export form and its dialog: formats beside pages for the output (folder, rate,
decimation, time range), datum and heights, time columns, sensors, events and layouts.

The form edits ``[output]`` of the run through :class:`gino_gui.state.export.ExportState`
(one small widget per page, each bound to the state); the Export tab embeds it, *File >
Export…* shows it in a dialog.
"""

from __future__ import annotations

import copy

from PySide6.QtCore import Qt
from PySide6.QtWidgets import (QCheckBox, QComboBox, QDialog, QDialogButtonBox, QDoubleSpinBox,
                               QFormLayout, QGroupBox, QHBoxLayout, QLabel, QLineEdit,
                               QListWidget, QListWidgetItem, QPushButton, QSpinBox, QTableWidget,
                               QTableWidgetItem, QTabWidget, QVBoxLayout, QWidget)

from gino.io.events import EVENT_FORMATS

from ..state.export import FORMAT_LABELS, TIME_LABELS, ExportState
from . import files
from .user_guide import add_help


class _Page(QWidget):
    """A page of the export form: edits part of ``[output]`` through the state."""

    def __init__(self, state: ExportState, parent=None):
        super().__init__(parent)
        self.state = state
        self._updating = False

    def _set(self, key, value) -> None:
        if not self._updating:
            self.state.set(key, value)

    def refresh(self, out: dict) -> None:
        self._updating = True
        try:
            self.show_output(out)
        finally:
            self._updating = False

    def show_output(self, out: dict) -> None:
        raise NotImplementedError


def _note(text: str) -> QLabel:
    label = QLabel(text)
    label.setWordWrap(True)
    return label


def _line(placeholder: str, on_done) -> QLineEdit:
    w = QLineEdit()
    w.setPlaceholderText(placeholder)
    w.editingFinished.connect(lambda: on_done(w.text().strip() or None))
    return w


def _check_boxes(labels: dict, on_toggled, lay) -> dict[str, QCheckBox]:
    """One check box per ``labels`` item in ``lay``; ``on_toggled(name, on)``."""
    boxes = {}
    for name, label in labels.items():
        cb = QCheckBox(label)
        cb.toggled.connect(lambda on, name=name: on_toggled(name, on))
        lay.addWidget(cb)
        boxes[name] = cb
    return boxes


class FramePage(_Page):
    """Datum, projection, epoch and heights."""

    def __init__(self, state, parent=None):
        super().__init__(state, parent)
        self.source = _line("EPSG:4979 (WGS 84)", lambda v: self._set("source_crs",
                                                                        v or "EPSG:4979"))
        self.datum = _line("the projected CRS's datum, else the solution's",
                           lambda v: self._set("datum", v))
        self.crs = _line("the EPSG code below", lambda v: self._set("crs", v))
        self.epsg = QSpinBox()
        self.epsg.setRange(0, 999999)
        self.epsg.setSpecialValueText("UTM zone of the start")
        self.epsg.valueChanged.connect(lambda v: self._set("epsg", int(v)))
        self.epoch = QDoubleSpinBox()
        self.epoch.setRange(1979.0, 2100.0)
        self.epoch.setDecimals(3)
        self.epoch.setSpecialValueText("none (not time-dependent)")
        self.epoch.valueChanged.connect(
            lambda v: self._set("epoch_year", None if v < 1980.0 else float(v)))
        self.heights = QComboBox()
        self.heights.addItems(["ellipsoidal", "orthometric"])
        self.heights.currentTextChanged.connect(lambda v: self._heights(v))
        self.geoid = _line("EGM96 15' (shipped with GINO)", lambda v: self._set("geoid_grid", v))
        browse = QPushButton("Grid…")
        browse.clicked.connect(lambda *_: self.choose_grid())
        form = QFormLayout(self)
        form.addRow("Solution frame", self.source)
        form.addRow("Datum (geographic 3D)", self.datum)
        form.addRow("Projected CRS", self.crs)
        form.addRow("Projected CRS (EPSG)", self.epsg)
        form.addRow("Coordinate epoch", self.epoch)
        form.addRow("Heights", self.heights)
        g = QHBoxLayout()
        g.addWidget(self.geoid, 1)
        g.addWidget(browse)
        form.addRow("Geoid grid (GTX, GeoTIFF)", g)

    def _heights(self, value: str) -> None:
        self._set("heights", value)
        self.geoid.setEnabled(value == "orthometric")

    def choose_grid(self) -> None:
        path = files.open_file(self, "Geoid grid", self.geoid.text(),
                               "Geoid grids (*.gtx *.tif *.tiff);;All files (*)")
        if path:
            self._set("geoid_grid", path)
            self.geoid.setText(path)

    def show_output(self, out) -> None:
        self.source.setText("" if out.get("source_crs", "EPSG:4979") == "EPSG:4979"
                            else str(out["source_crs"]))
        self.datum.setText(str(out.get("datum") or ""))
        self.crs.setText(str(out.get("crs") or ""))
        self.epsg.setValue(int(out.get("epsg", 0)))
        self.epoch.setValue(float(out.get("epoch_year") or 1979.0))
        self.heights.setCurrentText(out.get("heights", "ellipsoidal"))
        self.geoid.setText(str(out.get("geoid_grid") or ""))
        self.geoid.setEnabled(out.get("heights") == "orthometric")


class TimePage(_Page):
    """The time columns of the text outputs and the GPS week."""

    def __init__(self, state, parent=None):
        super().__init__(state, parent)
        lay = QVBoxLayout(self)
        self.boxes = _check_boxes(TIME_LABELS, self._time, lay)
        self.week = QSpinBox()
        self.week.setRange(0, 9999)
        self.week.setSpecialValueText("not set")
        self.week.valueChanged.connect(lambda v: self._set("gps_week", int(v) if v else None))
        row = QFormLayout()
        row.addRow("GPS week of the run clock", self.week)
        lay.addLayout(row)
        lay.addWidget(_note("trajectory.csv keeps its contract column time_s; every other "
                             "text output gets these columns. UTC and week need the GPS "
                             "week."))
        lay.addStretch(1)

    def _time(self, name, on) -> None:
        if not self._updating:
            self.state.set_time(name, on)
            self.refresh(self.state.output)

    def show_output(self, out) -> None:
        chosen = out.get("time", ["gps-sow"])
        for name, cb in self.boxes.items():
            cb.setChecked(name in chosen)
        self.week.setValue(int(out.get("gps_week") or 0))


class SensorsPage(_Page):
    """``[[output.sensors]]``: name, lever arm and boresight of each camera or scanner."""

    COLUMNS = ("Name", "Lever x (m)", "Lever y (m)", "Lever z (m)", "Roll (deg)",
               "Pitch (deg)", "Yaw (deg)")

    def __init__(self, state, parent=None):
        super().__init__(state, parent)
        self.table = QTableWidget(0, len(self.COLUMNS))
        self.table.setHorizontalHeaderLabels(list(self.COLUMNS))
        self.table.horizontalHeader().setStretchLastSection(True)
        self.table.itemChanged.connect(self._edited)
        add, remove = QPushButton("Add sensor"), QPushButton("Remove")
        add.clicked.connect(lambda *_: self._add())
        remove.clicked.connect(lambda *_: self._remove())
        b = QHBoxLayout()
        b.addWidget(add)
        b.addWidget(remove)
        b.addStretch(1)
        lay = QVBoxLayout(self)
        lay.addWidget(_note("Lever arm: sensor origin from the IMU origin, body frame "
                             "(forward, right, down). Boresight: roll, pitch, yaw of the "
                             "sensor axes in the body frame; a camera looks along its z axis."))
        lay.addWidget(self.table, 1)
        lay.addLayout(b)

    def _add(self) -> None:
        self.state.add_sensor()
        self.refresh(self.state.output)

    def _remove(self) -> None:
        row = self.table.currentRow()
        if 0 <= row < len(self.state.sensors):
            self.state.remove_sensor(row)
            self.refresh(self.state.output)

    def _edited(self, item) -> None:
        if self._updating:
            return
        row, col = item.row(), item.column()
        text = item.text().strip()
        if col == 0:
            self.state.set_sensor(row, "name", text)
            return
        try:
            value = float(text)
        except ValueError:
            self.refresh(self.state.output)
            return
        key = "lever_arm_m" if col <= 3 else "boresight_rpy_deg"
        self.state.set_sensor(row, (key, (col - 1) % 3), value)

    def show_output(self, out) -> None:
        sensors = out.get("sensors", [])
        self.table.setRowCount(len(sensors))
        for r, s in enumerate(sensors):
            values = [s.get("name", ""), *s.get("lever_arm_m", [0.0] * 3),
                      *s.get("boresight_rpy_deg", [0.0] * 3)]
            for c, v in enumerate(values):
                self.table.setItem(r, c, QTableWidgetItem(v if c == 0 else f"{float(v):g}"))


class EventsPage(_Page):
    """The exposure events: file, format and trigger delay."""

    def __init__(self, state, parent=None):
        super().__init__(state, parent)
        self.file = _line("no events", lambda v: self._file(v))
        browse = QPushButton("Event file…")
        browse.clicked.connect(lambda *_: self.choose_file())
        self.format = QComboBox()
        self.format.addItems(list(EVENT_FORMATS))
        self.format.currentTextChanged.connect(lambda v: self._set("events_format", v))
        self.offset = QDoubleSpinBox()
        self.offset.setRange(-10.0, 10.0)
        self.offset.setDecimals(4)
        self.offset.setSuffix(" s")
        self.offset.valueChanged.connect(lambda v: self._set("events_offset_s", float(v)))
        form = QFormLayout(self)
        f = QHBoxLayout()
        f.addWidget(self.file, 1)
        f.addWidget(browse)
        form.addRow("Event file", f)
        form.addRow("Format", self.format)
        form.addRow("Trigger delay", self.offset)
        form.addRow(_note("Writes events.csv (Metashape reference import) and "
                           "events_pix4d.csv for the IMU and every sensor: position in the "
                           "projected CRS, omega-phi-kappa, roll-pitch-heading, sigmas, a "
                           "flag (ok, gap, outside) and the quality class."))

    def _file(self, value) -> None:
        if not self._updating:
            self.state.set_events_file(value)

    def choose_file(self) -> None:
        path = files.open_file(self, "Event file", self.file.text(),
                               "Event lists and RINEX (*.csv *.txt *.obs *.*o *.pos);;"
                               "All files (*)")
        if path:
            self.state.set_events_file(path)
            self.refresh(self.state.output)

    def show_output(self, out) -> None:
        self.file.setText(str(out.get("events_file") or ""))
        self.format.setCurrentText(out.get("events_format", "auto"))
        self.offset.setValue(float(out.get("events_offset_s", 0.0)))


class LayoutsPage(_Page):
    """The saved custom layouts: tick to write, New / Edit / Delete."""

    def __init__(self, state, parent=None):
        super().__init__(state, parent)
        self.list = QListWidget()
        self.list.itemChanged.connect(self._ticked)
        new, edit, delete = QPushButton("New…"), QPushButton("Edit…"), QPushButton("Delete")
        new.clicked.connect(lambda *_: self.edit(None))
        edit.clicked.connect(lambda *_: self.edit(self.current()))
        delete.clicked.connect(lambda *_: self._delete())
        b = QHBoxLayout()
        for w in (new, edit, delete):
            b.addWidget(w)
        b.addStretch(1)
        self.folder = QLabel("")
        lay = QVBoxLayout(self)
        lay.addWidget(self.list, 1)
        lay.addLayout(b)
        lay.addWidget(self.folder)

    def current(self) -> str | None:
        item = self.list.currentItem()
        return None if item is None else item.text()

    def _ticked(self, item) -> None:
        if not self._updating:
            self.state.use_layout(item.text(), item.checkState() == Qt.CheckState.Checked)

    def edit(self, name: str | None) -> None:
        from .layout_dialog import LayoutDialog
        dlg = LayoutDialog(None if name is None else self.state.layouts.load(name), self)
        if files.exec_dialog(dlg):
            layout = dlg.result_layout()
            self.state.save_layout(layout)
            if name is None:
                self.state.use_layout(layout.name, True)
            self.refresh(self.state.output)

    def _delete(self) -> None:
        name = self.current()
        if name is not None:
            self.state.delete_layout(name)
            self.refresh(self.state.output)

    def show_output(self, out) -> None:
        used = set(out.get("layouts", []))
        self.list.clear()
        for name in self.state.layout_names():
            item = QListWidgetItem(name)
            item.setFlags(item.flags() | Qt.ItemFlag.ItemIsUserCheckable)
            item.setCheckState(Qt.CheckState.Checked if name in used
                               else Qt.CheckState.Unchecked)
            self.list.addItem(item)
        self.folder.setText(f"Saved in {self.state.layouts.folder}")


class ExportForm(QWidget):
    """Every export option; changes go straight into the run's ``[output]`` table."""

    def __init__(self, state: ExportState, parent=None):
        super().__init__(parent)
        self.state = state
        self._updating = False
        fmt_box = QGroupBox("Formats")
        fl = QVBoxLayout(fmt_box)
        self.format_boxes = _check_boxes(FORMAT_LABELS, self._format, fl)
        fl.addStretch(1)
        self.format_boxes["csv"].setEnabled(False)
        self.dir = QLineEdit()
        self.dir.editingFinished.connect(lambda: self._set("dir", self.dir.text().strip() or "out"))
        browse = QPushButton("Folder…")
        browse.clicked.connect(lambda *_: self.choose_dir())
        self.rate = QDoubleSpinBox()
        self.rate.setRange(0, 10000)
        self.rate.setDecimals(3)
        self.rate.setSuffix(" Hz")
        self.rate.setSpecialValueText("every epoch")
        self.rate.valueChanged.connect(lambda v: self._set("rate_hz", float(v)))
        self.decimate = QDoubleSpinBox()
        self.decimate.setRange(0, 1e4)
        self.decimate.setSuffix(" m")
        self.decimate.setSpecialValueText("off")
        self.decimate.valueChanged.connect(lambda v: self._set("decimate_m", float(v)))
        self.use_range = QCheckBox("Only from")
        self.use_range.toggled.connect(lambda *_: self._range())
        self.start = QDoubleSpinBox()
        self.end = QDoubleSpinBox()
        for s in (self.start, self.end):
            s.setRange(-1e10, 1e10)
            s.setDecimals(3)
            s.setSuffix(" s")
            s.setKeyboardTracking(False)
            s.valueChanged.connect(lambda *_: self._range())
        opt_page = QWidget()
        of = QFormLayout(opt_page)
        d = QHBoxLayout()
        d.addWidget(self.dir, 1)
        d.addWidget(browse)
        of.addRow("Output folder", d)
        of.addRow("Rate", self.rate)
        of.addRow("Distance decimation", self.decimate)
        r = QHBoxLayout()
        r.addWidget(self.use_range)
        r.addWidget(self.start)
        r.addWidget(self.end)
        of.addRow("Time range", r)
        self.frame_page = FramePage(state)
        self.epsg = self.frame_page.epsg
        self.time_page = TimePage(state)
        self.sensors_page = SensorsPage(state)
        self.events_page = EventsPage(state)
        self.layouts_page = LayoutsPage(state)
        self.pages = QTabWidget()
        self.pages.addTab(opt_page, "Output")
        for page, title in ((self.frame_page, "Datum && heights"), (self.time_page, "Time"),
                            (self.sensors_page, "Sensors"), (self.events_page, "Events"),
                            (self.layouts_page, "Layouts")):
            self.pages.addTab(page, title)
        lay = QHBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        lay.addWidget(fmt_box)
        lay.addWidget(self.pages, 1)
        self.refresh()

    def choose_dir(self) -> None:
        start = self.state.out_dir()
        while not start.is_dir() and start.parent != start:
            start = start.parent        # the folder is created when written
        path = files.choose_dir(self, "Output folder", str(start))
        if path:
            self._set("dir", path)
            self.refresh()

    def _format(self, name, on) -> None:
        if not self._updating:
            self.state.set_format(name, on)

    def _set(self, key, value) -> None:
        if not self._updating:
            self.state.set(key, value)

    def _range(self) -> None:
        if self._updating:
            return
        on = self.use_range.isChecked()
        self.start.setEnabled(on)
        self.end.setEnabled(on)
        if on and self.end.value() > self.start.value():
            self.state.set("start_s", self.start.value())
            self.state.set("end_s", self.end.value())
        elif not on:
            self.state.set("start_s", None)
            self.state.set("end_s", None)

    def refresh(self) -> None:
        """Show the run's ``[output]`` table."""
        self._updating = True
        try:
            out = self.state.session.run.get("output", {})
            formats = set(out.get("formats", ["csv"])) | {"csv"}
            for name, cb in self.format_boxes.items():
                cb.setChecked(name in formats)
            self.dir.setText(str(out.get("dir", "out")))
            self.dir.setToolTip(f"written to {self.state.out_dir()}")
            self.rate.setValue(float(out.get("rate_hz", 0.0)))
            self.decimate.setValue(float(out.get("decimate_m", 0.0)))
            has_range = "start_s" in out and "end_s" in out
            self.use_range.setChecked(has_range)
            result = self.state.session.result
            if has_range:
                self.start.setValue(float(out["start_s"]))
                self.end.setValue(float(out["end_s"]))
            elif result is not None:
                self.start.setValue(float(result.trajectory.time_s[0]))
                self.end.setValue(float(result.trajectory.time_s[-1]))
            self.start.setEnabled(has_range)
            self.end.setEnabled(has_range)
            for page in (self.frame_page, self.time_page, self.sensors_page,
                         self.events_page, self.layouts_page):
                page.refresh(out)
        finally:
            self._updating = False


class ExportDialog(QDialog):
    """*File > Export…*: the export form with Export / Cancel."""

    def __init__(self, state: ExportState, parent=None):
        super().__init__(parent)
        self.setWindowTitle("Export the trajectory")
        self.state = state
        self._before = copy.deepcopy(state.output)
        self._was_dirty = state.session.dirty
        self.form = ExportForm(state, self)
        buttons = QDialogButtonBox(QDialogButtonBox.StandardButton.Cancel)
        self.export_button = buttons.addButton("Export", QDialogButtonBox.ButtonRole.AcceptRole)
        buttons.accepted.connect(self.accept)
        buttons.rejected.connect(self.reject)
        add_help(buttons, self, "export.md", "Formats and output")
        lay = QVBoxLayout(self)
        lay.addWidget(self.form)
        lay.addWidget(buttons)

    def reject(self) -> None:
        """Cancel: the ``[output]`` table goes back to what it was, and so does the
        unsaved-changes mark."""
        session = self.state.session
        session.run["output"] = self._before
        session.dirty = self._was_dirty
        session.events.settings.emit(dirty=False)
        super().reject()
