"""Column and unit mapping of a generic text file, with a live preview read by the core."""

from __future__ import annotations

from PySide6.QtCore import QTimer
from PySide6.QtGui import QFontDatabase
from PySide6.QtWidgets import (QComboBox, QDialog, QDialogButtonBox, QFormLayout, QLabel,
                               QLineEdit, QPlainTextEdit, QSpinBox, QTableWidget,
                               QTableWidgetItem, QVBoxLayout)

from ..state.columns import CHOICES, SKIP, ColumnMap, fields_of, head_lines, preview, split_rows


class ColumnMappingDialog(QDialog):
    """Say which column holds what and in which unit; the preview reads the first lines."""

    def __init__(self, path, kind: str, table: dict | None = None, parent=None):
        super().__init__(parent)
        self.setWindowTitle(f"Columns and units — {path}")
        self.resize(1000, 640)
        self.path = str(path)
        self.kind = kind
        self.lines = head_lines(path)
        rows = split_rows(self.lines, ColumnMap.from_table(kind, table, 0))
        ncols = max((len(r) for r in rows), default=len(fields_of(kind)))
        self.cmap = ColumnMap.from_table(kind, table, ncols)
        self._timer = QTimer(self)
        self._timer.setSingleShot(True)
        self._timer.setInterval(150)
        self._timer.timeout.connect(self.update_preview)

        self.raw = QPlainTextEdit("\n".join(self.lines[:30]))
        self.raw.setReadOnly(True)
        self.raw.setFont(QFontDatabase.systemFont(QFontDatabase.SystemFont.FixedFont))
        self.raw.setMaximumHeight(150)
        form = QFormLayout()
        self.combos = {}
        keys = ["delimiter", "time_format"] + (["accel_unit", "gyro_unit"] if kind == "imu"
                                               else ["angle_unit"])
        for key in keys:
            c = QComboBox()
            c.addItems(CHOICES[key])
            c.setCurrentText(getattr(self.cmap, key))
            c.currentTextChanged.connect(lambda v, key=key: self._set(key, v))
            self.combos[key] = c
            form.addRow(key.replace("_", " "), c)
        self.skip = QSpinBox()
        self.skip.setRange(0, 10000)
        self.skip.setValue(self.cmap.skip_header)
        self.skip.valueChanged.connect(lambda v: self._set("skip_header", int(v)))
        form.addRow("lines to skip", self.skip)
        self.comment = QLineEdit(self.cmap.comment)
        self.comment.textChanged.connect(lambda v: self._set("comment", v))
        form.addRow("comment prefix", self.comment)
        self.grid = QTableWidget()
        self.grid.verticalHeader().setVisible(False)
        self.result = QLabel("")
        self.result.setWordWrap(True)
        self.warnings = QPlainTextEdit()
        self.warnings.setReadOnly(True)
        self.warnings.setMaximumHeight(90)
        buttons = QDialogButtonBox(QDialogButtonBox.StandardButton.Ok
                                   | QDialogButtonBox.StandardButton.Cancel)
        buttons.accepted.connect(self.accept)
        buttons.rejected.connect(self.reject)
        self.ok_button = buttons.button(QDialogButtonBox.StandardButton.Ok)
        lay = QVBoxLayout(self)
        lay.addWidget(QLabel("The first lines of the file"))
        lay.addWidget(self.raw)
        lay.addLayout(form)
        lay.addWidget(QLabel("Choose what each column holds (first row of the table)"))
        lay.addWidget(self.grid, 1)
        lay.addWidget(self.result)
        lay.addWidget(self.warnings)
        lay.addWidget(buttons)
        self._fill_grid()
        self.update_preview()

    def table(self) -> dict:
        """The ``[imu.csv]`` / ``[gnss.csv]`` table chosen."""
        return self.cmap.table()

    def set_column(self, index: int, field: str) -> None:
        while len(self.cmap.columns) <= index:
            self.cmap.columns.append(SKIP)
        self.cmap.columns[index] = field
        self._timer.start()

    def _set(self, key, value) -> None:
        setattr(self.cmap, key, value)
        if key in ("delimiter", "skip_header", "comment"):
            self._fill_grid()
        self._timer.start()

    def _fill_grid(self) -> None:
        rows = split_rows(self.lines, self.cmap)
        ncols = max((len(r) for r in rows), default=0)
        while len(self.cmap.columns) < ncols:
            self.cmap.columns.append(SKIP)
        self.grid.clear()
        self.grid.setColumnCount(ncols)
        self.grid.setRowCount(len(rows) + 1)
        self.grid.setHorizontalHeaderLabels([f"column {i + 1}" for i in range(ncols)])
        choices = (SKIP,) + fields_of(self.kind)
        for j in range(ncols):
            c = QComboBox()
            c.addItems(choices)
            c.setCurrentText(self.cmap.columns[j] if self.cmap.columns[j] in choices else SKIP)
            c.currentTextChanged.connect(lambda v, j=j: self.set_column(j, v))
            self.grid.setCellWidget(0, j, c)
        for i, r in enumerate(rows):
            for j, v in enumerate(r):
                self.grid.setItem(i + 1, j, QTableWidgetItem(v))

    def update_preview(self) -> None:
        p = preview(self.path, self.cmap, self.lines)
        self.result.setText(("Read: " if p.ok else "Cannot read it this way: ") + p.summary)
        self.result.setStyleSheet("" if p.ok else "color: #b00020")
        self.warnings.setPlainText("\n".join(p.warnings))
        self.ok_button.setEnabled(p.ok)
