"""The tabs of the main window, in workflow order."""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QDoubleSpinBox, QFrame, QScrollArea, QWidget


def spin_box(lo: float = -1e10, hi: float = 1e10, decimals: int = 6,
             suffix: str = "") -> QDoubleSpinBox:
    """A number field that commits on Enter/focus-out, not on every keystroke."""
    s = QDoubleSpinBox()
    s.setRange(lo, hi)
    s.setDecimals(decimals)
    s.setSuffix(suffix)
    s.setKeyboardTracking(False)
    return s


def scrolled(widget: QWidget) -> QScrollArea:
    """``widget`` in a vertical scroll area: a long form must not set the window's minimum
    height above a laptop screen's (1366 x 768); it keeps its width."""
    area = QScrollArea()
    area.setWidget(widget)
    area.setWidgetResizable(True)
    area.setFrameShape(QFrame.Shape.NoFrame)
    area.setHorizontalScrollBarPolicy(Qt.ScrollBarPolicy.ScrollBarAlwaysOff)
    area.setMinimumWidth(widget.minimumSizeHint().width()
                         + area.verticalScrollBar().sizeHint().width())
    return area


class Tab(QWidget):
    """Base of every tab: access to the window's session and job runner.

    Subclasses set ``KEY`` and ``TITLE`` and connect what they show to the session's events
    with :meth:`listen` (:class:`gino_gui.state.events.SessionEvents`), then call
    :meth:`show_all`.
    """

    KEY = ""
    TITLE = ""

    def __init__(self, window):
        super().__init__()
        self.window_ = window
        self._shows: list = []

    def listen(self, show, *events) -> None:
        """Call ``show()`` after each of ``events`` and after ``reset`` (a new run or a
        project: everything is shown anew).  A failing view tells the user and leaves the
        other views to update."""
        def guarded():
            try:
                show()
            except Exception as exc:  # noqa: BLE001 - one view failing must not stop the others
                import traceback

                from ..dialogs import message
                message.show_error(self.window_, f"Could not update the "
                                                 f"{self.TITLE.replace('&&', '&')} tab.", exc,
                                   traceback.format_exc())
        self._shows.append(show)
        for event in (self.session.events.reset, *events):
            event.connect(guarded)

    def show_all(self) -> None:
        """Show the whole session (once built: the views connected with :meth:`listen`)."""
        for show in self._shows:
            show()

    @property
    def session(self):
        return self.window_.session

    def run_job(self, title: str, job, on_done, sentence: str, on_failed=None) -> bool:
        """Run ``job`` on a worker; ``on_done(value)`` on success; on failure
        ``on_failed()`` and an error box."""
        return self.window_.run_job(title, job, on_done, sentence, on_failed)
