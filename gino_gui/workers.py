"""Thread workers: long core calls run on a worker thread with progress and cancel.

A *job* is a callable ``job(progress, should_stop) -> value`` (the core's callback
convention, :mod:`gino.progress`).  :class:`JobRunner` runs one job at a time on its worker
thread; the job's progress reaches the GUI thread through queued signals, throttled so a
per-epoch callback cannot flood the event loop.  ``cancel()`` makes ``should_stop()``
return True; the core then raises :class:`gino.errors.Cancelled`.

The worker is a Python thread (``concurrent.futures``), not one of Qt's pool: pyproj 3.7
keeps a PROJ context per thread, and in a thread Python did not create that context is
lost between two jobs, so the next CRS crashes the program (pyproj issue #1509; seen with
an export followed by a lever-arm calibration of the real drive).
"""

from __future__ import annotations

import threading
import time
import traceback
from concurrent.futures import ThreadPoolExecutor
from concurrent.futures import wait as wait_futures
from dataclasses import dataclass
from typing import Any, Callable

from PySide6.QtCore import QObject, Signal, Slot

from gino.errors import Cancelled

#: Minimum spacing of progress signals (s) unless the fraction moved by 1 %.
PROGRESS_INTERVAL_S = 0.05


class _Signals(QObject):
    progress = Signal(float, str)
    done = Signal(object)
    failed = Signal(object, str)
    cancelled = Signal()


class _Task:
    def __init__(self, job, signals: _Signals, stop: threading.Event):
        self._job = job
        self.value = None
        self._signals = signals
        self._stop = stop
        self._last = (-1.0, 0.0)

    def _progress(self, fraction: float, message: str = "") -> None:
        now = time.monotonic()
        last_f, last_t = self._last
        if fraction >= 1.0 or abs(fraction - last_f) >= 0.01 or now - last_t >= PROGRESS_INTERVAL_S:
            self._last = (fraction, now)
            self._signals.progress.emit(float(fraction), str(message))

    def release(self) -> None:
        """Let the job and its value go (on the GUI thread, once the worker is done)."""
        self._job = self.value = None

    def run(self) -> None:
        # the value stays on the task, not in a local the worker thread lets go last: what
        # the job made and holds is released on the GUI thread (JobRunner.start)
        try:
            self.value = self._job(self._progress, self._stop.is_set)
        except Cancelled:
            self._signals.cancelled.emit()
        except BaseException as exc:  # noqa: BLE001 - reported to the GUI thread
            self.value = exc
            self._signals.failed.emit(exc, traceback.format_exc())
        else:
            if self._stop.is_set():
                self._signals.cancelled.emit()
            else:
                self._signals.done.emit(self.value)


@dataclass
class _Pending:
    title: str
    on_done: Callable[[Any], None]
    on_error: Callable[[BaseException, str], None] | None


class JobRunner(QObject):
    """Runs one job at a time and reports it.

    Signals
    -------
    started(str) : title of the job
    progress(float, str) : fraction in [0, 1], message
    finished(str) : ``"done"``, ``"failed"`` or ``"cancelled"``
    """

    started = Signal(str)
    progress = Signal(float, str)
    finished = Signal(str)

    def __init__(self, parent=None):
        super().__init__(parent)
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="gino-job")
        self._future = None
        self._task: _Task | None = None
        self._retired: _Task | None = None
        self._pending: _Pending | None = None
        self._stop = threading.Event()
        self._signals: _Signals | None = None
        self.last_error: BaseException | None = None

    @property
    def busy(self) -> bool:
        return self._pending is not None

    def start(self, title: str, job, on_done: Callable[[Any], None],
              on_error: Callable[[BaseException, str], None] | None = None) -> bool:
        """Start ``job``; ``on_done(value)`` runs on the GUI thread.  False when busy."""
        if self.busy:
            return False
        self._pending = _Pending(title, on_done, on_error)
        self._stop = threading.Event()
        self._signals = _Signals()
        self._signals.progress.connect(self._on_progress)
        self._signals.done.connect(self._on_done)
        self._signals.failed.connect(self._on_failed)
        self._signals.cancelled.connect(self._on_cancelled)
        self.last_error = None
        self.started.emit(title)
        # A QObject (the task's signals, a widget the job holds) whose last reference the
        # worker thread drops is destroyed there and can deadlock against the GUI thread's
        # own deletions (seen in the screenshot test).  The worker lets a task go just after
        # it returns, so the GUI thread keeps each task until the next one has started: by
        # then the worker has let go of it, and this thread releases it (the job and its
        # value at once, so that a run's result is not held beside the next one's).
        if self._task is not None:
            self._task.release()
        self._retired, self._task = self._task, _Task(job, self._signals, self._stop)
        self._future = self._pool.submit(self._task.run)
        return True

    def cancel(self) -> None:
        """Ask the running job to stop (it stops at its next ``should_stop()`` check)."""
        self._stop.set()

    def wait(self, msecs: int = 30000) -> bool:
        """Block until the worker is idle (used when closing the window)."""
        if self._future is None:
            return True
        return not wait_futures([self._future], timeout=msecs / 1000.0).not_done

    def _finish(self) -> _Pending:
        pending, self._pending = self._pending, None
        self._signals = None
        return pending

    @Slot(float, str)
    def _on_progress(self, fraction: float, message: str) -> None:
        if self._pending is not None:
            self.progress.emit(fraction, message)

    @Slot(object)
    def _on_done(self, value) -> None:
        pending = self._finish()
        try:
            pending.on_done(value)
        finally:
            self.finished.emit("done")

    @Slot(object, str)
    def _on_failed(self, exc, details: str) -> None:
        pending = self._finish()
        self.last_error = exc
        try:
            if pending.on_error is not None:
                pending.on_error(exc, details)
        finally:
            self.finished.emit("failed")

    @Slot()
    def _on_cancelled(self) -> None:
        self._finish()
        self.finished.emit("cancelled")
