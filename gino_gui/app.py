"""``gino-gui [RUN.toml | PROJECT.h5]``: open the GINO window."""

from __future__ import annotations

import argparse
import sys


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="gino-gui", description="GINO desktop application")
    p.add_argument("file", nargs="?", help="a run file (.toml) or a project (.h5) to open")
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    from PySide6.QtWidgets import QApplication

    from .main_window import MainWindow

    app = QApplication.instance() or QApplication(sys.argv[:1])
    app.setApplicationName("GINO")
    app.setOrganizationName("GINO")
    win = MainWindow()
    win.show()
    if args.file:
        win.open_path(args.file)
    return app.exec()


if __name__ == "__main__":
    sys.exit(main())
