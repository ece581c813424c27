"""The tabs of the main window, in workflow order."""

from __future__ import annotations

from PySide6.QtWidgets import QDoubleSpinBox, QWidget


def spin_box(lo: float = -1e10, hi: float = 1e10, decimals: int = 6,
             suffix: str = "") -> QDoubleSpinBox:
    """A number field that commits on Enter/focus-out, not on every keystroke."""
    s = QDoubleSpinBox()
    s.setRange(lo, hi)
    s.setDecimals(decimals)
    s.setSuffix(suffix)
    s.setKeyboardTracking(False)
    return s


class Tab(QWidget):
    """Base of every tab: access to the window's session and job runner.

    Subclasses set ``TITLE`` and implement ``refresh(topic)``, called after every session
    change (topics: see :meth:`gino_gui.state.session.Session.subscribe`).
    """

    TITLE = ""

    def __init__(self, window):
        super().__init__()
        self.window_ = window

    @property
    def session(self):
        return self.window_.session

    def run_job(self, title: str, job, on_done, sentence: str, on_failed=None) -> bool:
        """Run ``job`` on a worker; ``on_done(value)`` on success; on failure
        ``on_failed()`` and an error box."""
        return self.window_.run_job(title, job, on_done, sentence, on_failed)

    def refresh(self, topic: str) -> None:
        raise NotImplementedError
