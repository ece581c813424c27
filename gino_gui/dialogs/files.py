"""File dialogs in one place, so tests can replace them (monkeypatch these functions)."""

from __future__ import annotations

from pathlib import Path

from PySide6.QtWidgets import QFileDialog, QWidget

RUN_FILTER = "Run files and projects (*.toml *.h5);;Run files (*.toml);;Projects (*.h5);;All files (*)"
DATA_FILTER = "Data files (*.txt *.pos *.csv *.imr *.dat *.nav *.out);;All files (*)"


def open_file(parent: QWidget | None, caption: str, start: str = "",
              filter: str = DATA_FILTER) -> str | None:
    """A file to open, or None when the user cancelled."""
    path, _ = QFileDialog.getOpenFileName(parent, caption, start, filter)
    return path or None


def save_file(parent: QWidget | None, caption: str, start: str = "",
              filter: str = "All files (*)") -> str | None:
    path, _ = QFileDialog.getSaveFileName(parent, caption, start, filter)
    return path or None


def choose_dir(parent: QWidget | None, caption: str, start: str = "") -> str | None:
    path = QFileDialog.getExistingDirectory(parent, caption, start)
    return path or None


def folder_of(path) -> str:
    return str(Path(path).resolve().parent) if path else ""


def exec_dialog(dlg) -> bool:
    """Run a modal dialog; True when accepted (tests replace this to accept unseen)."""
    return bool(dlg.exec())
