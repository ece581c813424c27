"""The worker runs jobs off the GUI thread, reports progress and stops on Cancel."""

import threading
import time

import pytest

from gino.errors import InputError
from gino.progress import check_stop
from gino_gui.workers import JobRunner


def _slow_job(progress, should_stop):
    for i in range(2000):
        check_stop(should_stop)
        progress(i / 2000, f"step {i}")
        time.sleep(0.002)
    return "finished"


def test_job_runs_off_the_gui_thread_and_returns_its_value(qtbot):
    runner = JobRunner()
    seen = {}

    def job(progress, should_stop):
        seen["thread"] = threading.current_thread()
        progress(0.5, "half")
        return 42

    got = []
    with qtbot.waitSignal(runner.finished, timeout=10000) as blocker:
        assert runner.start("test", job, got.append)
    assert blocker.args == ["done"]
    assert got == [42]
    assert seen["thread"] is not threading.main_thread()
    assert not runner.busy


def test_cancel_stops_a_running_job(qtbot):
    runner = JobRunner()
    fractions = []
    runner.progress.connect(lambda f, m: fractions.append(f))
    done = []
    runner.start("slow", _slow_job, done.append)
    qtbot.waitUntil(lambda: len(fractions) > 2, timeout=10000)
    with qtbot.waitSignal(runner.finished, timeout=10000) as blocker:
        runner.cancel()
    assert blocker.args == ["cancelled"]
    assert done == []
    assert 0 < max(fractions) < 1


def test_progress_is_throttled(qtbot):
    runner = JobRunner()
    count = []
    runner.progress.connect(lambda f, m: count.append(f))

    def chatty(progress, should_stop):
        for i in range(100000):
            progress(i / 100000, "")
        return None

    with qtbot.waitSignal(runner.finished, timeout=20000):
        runner.start("chatty", chatty, lambda v: None)
    assert 1 <= len(count) <= 200


def test_a_failing_job_reports_its_exception(qtbot):
    runner = JobRunner()
    errors = []

    def bad(progress, should_stop):
        raise InputError("imu.txt:3: expected 7 columns")

    with qtbot.waitSignal(runner.finished, timeout=10000) as blocker:
        runner.start("bad", bad, lambda v: None, lambda exc, tb: errors.append(exc))
    assert blocker.args == ["failed"]
    assert isinstance(errors[0], InputError)
    assert "expected 7 columns" in str(errors[0])


def test_only_one_job_at_a_time(qtbot):
    runner = JobRunner()
    assert runner.start("slow", _slow_job, lambda v: None)
    assert not runner.start("second", _slow_job, lambda v: None)
    with qtbot.waitSignal(runner.finished, timeout=10000):
        runner.cancel()
    with pytest.raises(AssertionError):
        assert runner.busy


def test_jobs_run_on_one_python_thread_that_keeps_its_state(qtbot):
    # pyproj keeps a PROJ context per thread; a thread Python did not create (Qt's pool:
    # threading sees a dummy thread) loses it between jobs and the next CRS crashes
    runner = JobRunner()
    threads = []

    def job(progress, should_stop):
        from pyproj import CRS
        threads.append(threading.current_thread())
        return CRS.from_user_input("EPSG:4979").name

    for _ in range(2):
        with qtbot.waitSignal(runner.finished, timeout=10000) as blocker:
            assert runner.start("crs", job, lambda v: None)
        assert blocker.args == ["done"]
    assert threads[0] is threads[1]
    assert not isinstance(threads[0], threading._DummyThread)
    assert runner.wait(1000)


class _Recorded:
    """A job, and a value, that note the thread they are let go on."""

    def __init__(self, name, released):
        self.name, self.released = name, released

    def __call__(self, progress, should_stop):
        return _Recorded(self.name + " value", self.released)

    def __del__(self):
        self.released[self.name] = threading.current_thread()


def test_jobs_their_values_and_signals_are_let_go_on_the_gui_thread(qtbot):
    # a QObject whose last reference the worker drops is destroyed on the worker thread,
    # which can deadlock against the GUI thread's own deletions
    runner = JobRunner()
    released = {}
    for name in ("first", "second", "third"):
        with qtbot.waitSignal(runner.finished, timeout=10000):
            runner.start(name, _Recorded(name, released), lambda v: None)
        time.sleep(0.05)          # the worker has returned and let go of what it held
    assert {"first", "first value", "second", "second value"} <= set(released)
    assert all(t is threading.main_thread() for t in released.values()), released
