"""Calibration tab: a six-face session, windows assigned to faces, estimate, apply to the run."""

import numpy as np
import pytest

from gino_gui.state.calibration import FACES, result_rows

from .conftest import wait_job
from .data import six_face_session


@pytest.fixture
def tab(window):
    t = window.tab_pages["calibration"]
    window.tabs.setCurrentWidget(t)
    t.state.apply_loaded(("/data/six_face.txt", six_face_session()))
    return t


def test_six_face_session_gives_bias_and_scale(qtbot, window, tab):
    tab.lat.setValue(45.0)
    tab.detect()
    assert wait_job(qtbot, window) == "done"
    labels = [w.label for w in tab.state.cal.windows]
    assert labels == list(FACES)
    assert tab.win_table.rowCount() == 6 and len(tab.regions) == 6
    tab.calibrate()
    assert wait_job(qtbot, window) == "done"
    rows = {(r[0], r[1], r[2]): r[3:] for r in result_rows(tab.state.cal.result)}
    assert rows[("accel", "x", "bias (mGal)")][0] == pytest.approx(0.02 / 1e-5, rel=0.02)
    assert rows[("accel", "y", "scale (ppm)")][0] == pytest.approx(-2e-3 / 1e-6, rel=0.02)
    assert tab.res_table.rowCount() == 12
    assert "gyro scale factor not estimated" in tab.messages.text()
    assert len(tab.resid.getPlotItem().listDataItems()) >= 2
    tab.apply_to_run()
    table = window.session.run["imu"]["calibration"]
    assert table["method"] == "six-face"
    assert table["accel_bias_mgal"][2] == pytest.approx(3000.0, rel=0.02)


def test_reassigning_a_face_is_used(qtbot, window, tab):
    tab.detect()
    wait_job(qtbot, window)
    tab.win_table.cellWidget(1, 2).setCurrentText("x+")
    assert tab.state.cal.windows[1].label == "x+"
    assert tab.state.cal.result is None


def test_dragging_a_calibration_window(qtbot, window, tab):
    tab.detect()
    wait_job(qtbot, window)
    r = tab.regions[0]
    r.setRegion((2.0, 10.0))
    r.sigRegionChangeFinished.emit(r)
    w = tab.state.cal.windows[0]
    assert (w.start_s, w.end_s) == pytest.approx((2.0, 10.0))
    assert w.label == "x+"
    assert np.isfinite(w.duration_s)
