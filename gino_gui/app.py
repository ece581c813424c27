"""``gino-gui [RUN.toml | PROJECT.h5]``: open the GINO window."""

from __future__ import annotations

import argparse
import sys

from gino.memory import use_small_pages


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="gino-gui", description="GINO desktop application")
    p.add_argument("file", nargs="?", help="a run file (.toml) or a project (.h5) to open")
    return p


def open_window(path=None):
    """The main window, shown, with ``path`` being opened (its data load on a worker)."""
    from .main_window import MainWindow
    win = MainWindow()
    win.show()
    if path:
        win.open_path(path)
    return win


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    use_small_pages()
    from PySide6.QtWidgets import QApplication

    app = QApplication.instance() or QApplication(sys.argv[:1])
    app.setApplicationName("GINO")
    app.setOrganizationName("GINO")
    win = open_window(args.file)
    code = app.exec()
    win.deleteLater()
    return code


if __name__ == "__main__":
    sys.exit(main())
