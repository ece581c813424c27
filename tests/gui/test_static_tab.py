"""Static windows & denoising tab driven as a user would, on a synthetic record."""

import numpy as np
import pytest

from gino.errors import InputError

from .conftest import wait_job
from .data import static_moving_static


@pytest.fixture
def tab(window):
    window.session.imu = static_moving_static()
    window.session.events.data.emit()
    t = window.tab_pages["static"]
    window.tabs.setCurrentWidget(t)
    return t


def test_detect_shows_the_stationary_windows_as_regions(qtbot, window, tab):
    tab.windows_page.detect()
    assert wait_job(qtbot, window) == "done"
    w = window.session.static_windows
    assert len(w) == 2
    assert w[0].start_s == pytest.approx(1000.0, abs=1.5) and w[0].end_s == pytest.approx(1025.0, abs=1.5)
    assert w[1].end_s == pytest.approx(1120.0, abs=1.5)
    assert len(tab.windows_page.regions) == 2 and tab.windows_page.table.rowCount() == 2
    assert window.session.run["static"]["windows"][0] == [w[0].start_s, w[0].end_s]


def test_dragging_a_region_edits_the_window(qtbot, window, tab):
    tab.windows_page.detect()
    wait_job(qtbot, window)
    region = tab.windows_page.regions[0]
    region.setRegion((1002.0, 1012.0))
    region.sigRegionChangeFinished.emit(region)
    w = window.session.static_windows[0]
    assert (w.start_s, w.end_s) == pytest.approx((1002.0, 1012.0))
    assert window.session.run["static"]["windows"][0] == pytest.approx([1002.0, 1012.0])
    assert tab.windows_page.table.item(0, 0).text() == "1002.000"
    assert window.session.dirty


def test_add_edit_and_delete_windows(window, tab):
    tab.record.getPlotItem().setXRange(1030, 1050, padding=0)
    tab.windows_page.add_in_view()
    assert len(window.session.static_windows) == 1
    tab.windows_page.table.item(0, 1).setText("1049.5")
    assert window.session.static_windows[0].end_s == pytest.approx(1049.5)
    tab.windows_page.table.selectRow(0)
    tab.windows_page.delete_selected()
    assert window.session.static_windows == []
    assert window.session.run["static"]["windows"] == []


def test_denoise_preview_and_apply(qtbot, window, tab):
    tab.denoise_page.method.setCurrentText("wavelet")
    tab.denoise_page.level.setValue(3)
    tab.record.getPlotItem().setXRange(1000, 1020, padding=0)
    tab.denoise_page.preview()
    assert wait_job(qtbot, window) == "done"
    curves = tab.denoise_page.time_plot.getPlotItem().listDataItems()
    before, after = curves[0].yData, curves[1].yData
    assert before.size == pytest.approx(2000, abs=5)
    assert np.std(after) < 0.5 * np.std(before)
    assert len(tab.denoise_page.psd_plot.getPlotItem().listDataItems()) == 2
    tab.denoise_page.apply()
    assert window.session.run["imu"]["denoise"] == {"method": "wavelet", "wavelet": "haar",
                                                    "level": 3, "threshold": "soft",
                                                    "rule": "universal"}


def test_bias_fit_in_the_windows_and_use_it(qtbot, window, tab):
    tab.windows_page.detect()
    wait_job(qtbot, window)
    tab.bias_page.degree.setValue(1)
    tab.bias_page.fit()
    assert wait_job(qtbot, window) == "done"
    assert "gyro x: degree" in tab.bias_page.info.toPlainText()
    tab.bias_page.use()
    table = window.session.run["imu"]["bias"]
    assert table["variable"] == "time" and len(table["gyro_coeffs_deg_h"]) == 3
    # the synthetic constant bias 2e-5 rad/s = 4.125 deg/h on x
    assert table["gyro_coeffs_deg_h"][0][0] == pytest.approx(2e-5 * 180 / np.pi * 3600, abs=0.5)


def test_allan_deviation_and_error_model(qtbot, window, tab):
    tab.windows_page.detect()
    wait_job(qtbot, window)
    tab.allan_page.window.setCurrentIndex(1)
    tab.allan_page.compute()
    assert wait_job(qtbot, window) == "done"
    assert len(tab.allan_page.gyro_plot.getPlotItem().listDataItems()) == 6
    tab.allan_page.use()
    errors = window.session.run["imu"]["errors"]
    # white gyro noise 1e-4 rad/s at 100 Hz -> ARW = 1e-4/sqrt(100) rad/sqrt(s)
    arw = 1e-4 / 10 * 180 / np.pi * 60
    assert errors["gyro_arw_deg_sqrth"] == pytest.approx(arw, rel=0.3)
    # a bias state with a correlation time of seconds is noise the filter would turn into
    # bias: such terms are left to the grade, and the panel says so
    fit = window.session.allan.errors_table()
    for sensor in ("gyro", "accel"):
        kept = f"{sensor}_bias_corr_time_s" in errors
        assert kept == (fit[f"{sensor}_bias_corr_time_s"] >= 30.0)
        if not kept:
            assert f"{sensor} bias instability" in tab.allan_page.info.toPlainText()


def test_allan_takes_the_longest_static_window_and_names_the_terms(qtbot, window, tab):
    """The whole record mixes the motion into the noise: until the user chooses, the Allan
    page analyses the longest static window; the fitted terms are named as the
    Integration tab's error model names them, with units."""
    tab.windows_page.detect()
    wait_job(qtbot, window)
    windows = tab.state.windows
    longest = max(range(len(windows)), key=lambda i: windows[i].end_s - windows[i].start_s)
    page = tab.allan_page
    assert page.window.currentData() == longest
    page.compute()
    assert wait_job(qtbot, window) == "done"
    text = page.info.toPlainText()
    assert "Angle random walk (deg/sqrt(h)): " in text and "gyro_arw_deg_sqrth" not in text
    page.use()
    assert "_deg_sqrth" not in page.info.toPlainText()
    # a choice of the user is kept when the windows change
    page.window.setCurrentIndex(0)
    page.window.activated.emit(0)
    tab.windows_page.detect()
    wait_job(qtbot, window)
    assert page.window.currentData() is None


def test_detect_without_a_record_says_what_to_do(window):
    tab = window.tab_pages["static"]
    with pytest.raises(InputError, match="no IMU record is loaded"):
        tab.windows_page.detect()


def test_static_drift_from_the_alignment(qtbot, loaded, gui_env, monkeypatch):
    from gino_gui.dialogs import message
    tab = loaded.tab_pages["static"]
    tab.windows_page.detect()
    assert wait_job(qtbot, loaded) == "done"
    monkeypatch.setattr(message, "RAISE", False)
    tab.drift_page.compute()
    assert "align first" in gui_env[-1].informativeText()
    monkeypatch.setattr(message, "RAISE", True)
    loaded.tab_pages["alignment"].align()
    assert wait_job(qtbot, loaded) == "done"
    tab.drift_page.window.setCurrentIndex(0)
    tab.drift_page.compute()
    assert wait_job(qtbot, loaded) == "done"
    d = loaded.session.drift
    assert d.time_s[0] == pytest.approx(loaded.session.alignment.initial.time_s)
    assert len(tab.drift_page.plot.getPlotItem().listDataItems()) == 3
    assert "deg/min" in tab.drift_page.info.toPlainText()
