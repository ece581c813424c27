"""Calibration tab: a six-face session, windows assigned to faces, estimate, apply to the run."""

import numpy as np
import pytest

from gino.errors import InputError
from gino_gui.state.calibration import FACES, result_rows

from .conftest import wait_job
from .data import six_face_session


@pytest.fixture
def tab(window):
    t = window.tab_pages["calibration"]
    window.tabs.setCurrentWidget(t)
    t.state.apply_loaded(("/data/six_face.txt", six_face_session(), None))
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
    assert "gyro scale factor not estimated" in tab.messages.toPlainText()
    assert len(tab.resid.getPlotItem().listDataItems()) >= 2
    # scaled to the faces, not to the spikes of the turns between them
    (_, _), (y0, y1) = tab.resid.getPlotItem().getViewBox().viewRange()
    raw = [d.yData for d in tab.resid.getPlotItem().listDataItems()][0]
    assert y1 - y0 < 0.5 * (np.max(raw) - np.min(raw))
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


def test_open_a_simulated_session_through_the_dialog(qtbot, window, six_face_run, monkeypatch):
    from gino_gui.dialogs import files
    tab = window.tab_pages["calibration"]
    monkeypatch.setattr(files, "open_file", lambda *a, **k: str(six_face_run))
    tab.open_session()
    assert wait_job(qtbot, window) == "done"
    assert tab.path.text().endswith("run.toml")
    tab.detect()
    assert wait_job(qtbot, window) == "done"
    assert sorted(w.label for w in tab.state.cal.windows)[:6] == sorted(FACES)
    tab.calibrate()
    assert wait_job(qtbot, window) == "done"
    assert tab.res_table.rowCount() == 12


def test_a_session_run_file_needs_no_gnss(qtbot, window, six_face_run, tmp_path,
                                          monkeypatch, gui_env):
    """A calibration table has no GNSS: its run file holds only [imu] (the Xsens record of
    the user guide); an error in it names that file and its key, not the Data tab."""
    import tomllib

    import tomli_w

    from gino_gui.dialogs import files
    run = tomllib.loads(six_face_run.read_text())
    del run["gnss"]
    run["imu"]["file"] = str(six_face_run.parent / run["imu"]["file"])
    session = tmp_path / "table.toml"
    session.write_text(tomli_w.dumps(run))
    tab = window.tab_pages["calibration"]
    monkeypatch.setattr(files, "open_file", lambda *a, **k: str(session))
    tab.open_session()
    assert wait_job(qtbot, window) == "done"
    assert tab.state.cal.imu is not None and tab.path.text().endswith("table.toml")
    assert "from the GNSS" not in tab.state.cal.site_note
    run["imu"]["grade"] = "consumer"
    session.write_text(tomli_w.dumps(run))
    monkeypatch.setattr("gino_gui.dialogs.message.RAISE", False)
    tab.open_session()
    assert wait_job(qtbot, window) == "failed"
    text = gui_env[-1].informativeText()
    assert "table.toml" in text and "imu.grade" in text and "Data tab" not in text, text


def test_an_imu_file_of_another_format_is_refused_with_advice(tmp_path):
    from gino_gui.state.calibration import read_session
    f = tmp_path / "session.pos"
    f.write_text("% GPST lat lon\n", encoding="utf-8")
    with pytest.raises(InputError, match="open the session's run file .* as the user guide's "
                                         "examples/xsens_multipos.toml"):
        read_session(f)


def _fit_multi_position(qtbot, window, tab, poses: int) -> str:
    """Method multi-position, detect (``poses`` found), calibrate; the messages, which say
    that |f| - g after the fit is under 0.05 % of g."""
    tab.method.setCurrentText("multi-position")
    assert tab.state.cal.method == "multi-position"
    tab.detect()
    assert wait_job(qtbot, window) == "done"
    assert len(tab.state.cal.windows) == poses
    tab.calibrate()
    assert wait_job(qtbot, window) == "done"
    text = tab.messages.toPlainText()
    assert f"{poses} static poses; |f| - g RMS: before" in text
    assert float(text.split("% of g, after ")[1].split()[0]) < 0.05
    return text


def test_multi_position_calibration(qtbot, window):
    from .data import multi_pose_session
    tab = window.tab_pages["calibration"]
    tab.state.apply_loaded(("/data/poses.txt", multi_pose_session(), None))
    # the fit in words, misalignments included; no identifiers
    text = _fit_multi_position(qtbot, window, tab, 14)
    assert "_pct_g" not in text
    assert "accelerometer axis misalignment (arcsec, ± 1 sigma): yz" in text
    assert "gyro axis misalignment (arcsec, ± 1 sigma): yz" in text
    # one curve before, one after (the plot's title says so)
    curves = tab.resid.getPlotItem().listDataItems()
    assert [c.name() for c in curves] == ["before", "after"]
    tab.apply_to_run()
    assert window.session.run["imu"]["calibration"]["method"] == "multi-position"


def test_the_calibration_site_comes_from_the_gnss_of_the_run(qtbot, loaded, six_face_run):
    from gino_gui.state.calibration import session_site
    lat, h, note = session_site(six_face_run.parent / "imu.txt", loaded.session.gnss)
    first = loaded.session.gnss[0].llh[0]
    assert lat == pytest.approx(np.degrees(first[0])) and h == pytest.approx(first[2])
    assert "Data tab" in note
    assert session_site(six_face_run.parent / "imu.txt", []) is None


def test_the_xsens_record_of_the_guide_calibrates_through_the_page(qtbot, window, shared_data,
                                                                  monkeypatch):
    """docs/user-guide/examples/xsens_multipos.toml (two raw count files, no GNSS) opens,
    its 38 poses are found, multi-position fits them, and the estimate's numbers are not cut
    off on a narrow window."""
    from pathlib import Path

    from gino_gui.dialogs import files
    example = (Path(__file__).resolve().parents[2] / "docs" / "user-guide" / "examples" /
               "xsens_multipos.toml")
    tab = window.tab_pages["calibration"]
    window.tabs.setCurrentWidget(tab)
    monkeypatch.setattr(files, "open_file", lambda *a, **k: str(example))
    tab.open_session()
    assert wait_job(qtbot, window) == "done"
    _fit_multi_position(qtbot, window, tab, 38)
    window.resize(1000, 800)        # a laptop screen: as narrow as the window goes
    qtbot.waitUntil(lambda: window.width() < 1280)
    metrics = tab.res_table.fontMetrics()
    for row in range(tab.res_table.rowCount()):
        for column in (3, 4):
            text = tab.res_table.item(row, column).text()
            assert metrics.horizontalAdvance(text) < tab.res_table.columnWidth(column), text


def test_the_lever_arm_table_shows_each_value_whole(qtbot, loaded):
    """Lever arms and boresight fitted to the reference: every "value ± σ" on one line and
    not cut off, on a window as narrow as it goes."""
    cal = loaded.tab_pages["calibration"]
    loaded.tabs.setCurrentWidget(cal)
    cal.show_page("boresight")
    page = cal.boresight_page
    page.calibrate()
    assert wait_job(qtbot, loaded) == "done"
    assert page.table.rowCount() == 4                       # three antennas + boresight
    loaded.resize(1000, 800)
    qtbot.waitUntil(lambda: loaded.width() < 1280)
    metrics = page.table.fontMetrics()
    for row in range(page.table.rowCount()):
        for column in range(4):
            text = page.table.item(row, column).text()
            assert metrics.horizontalAdvance(text) < page.table.columnWidth(column), text
    assert page.table.horizontalScrollBar().maximum() == 0        # nothing scrolled away
    assert page.table.verticalScrollBar().maximum() == 0
