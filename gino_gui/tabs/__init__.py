"""The tabs of the main window, in workflow order."""

from __future__ import annotations

from PySide6.QtWidgets import QWidget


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
