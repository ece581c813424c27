"""Integration tab settings go into [processing] and [imu] of the run."""

import pytest


def test_engine_options_are_written_to_the_run(loaded):
    tab = loaded.tab_pages["integration"]
    proc = loaded.session.run["processing"]
    tab.states.setCurrentText("21")
    tab.zupt.setChecked(True)
    tab.outlier_test.setCurrentText("slippage")
    assert (proc["states"], proc["zupt"], proc["outlier_test"]) == (21, True, "slippage")
    assert tab.zaru.isEnabled() and tab.zaru.isChecked()
    tab.zaru.setChecked(False)
    assert proc["zaru"] is False
    tab.zupt.setChecked(False)
    assert not tab.zaru.isEnabled()
    tab.zupt.setChecked(True)
    assert not tab.antenna_attitude.isEnabled()
    tab.engine.setCurrentIndex(tab.engine.findData("seed-kalman"))
    assert tab.antenna_attitude.isEnabled() and not tab.zupt.isEnabled()
    tab.antenna_attitude.setChecked(False)
    assert proc["use_antenna_attitude"] is False
    tab.engine.setCurrentIndex(tab.engine.findData("free-inertial"))
    assert not tab.smoother.isEnabled() and not tab.outlier_test.isEnabled()
    loaded.session.config()


def test_error_model_overrides_and_grade(loaded):
    tab = loaded.tab_pages["integration"]
    tab.grade.setCurrentText("navigation")
    assert loaded.session.run["imu"]["grade"] == "navigation"
    assert loaded.tab_pages["data"].imu_grade.currentText() == "navigation"
    assert tab.errors.item(0, 1).text() != ""
    tab.errors.item(0, 2).setText("0.05")
    assert loaded.session.run["imu"]["errors"] == {"gyro_bias_deg_h": 0.05}
    tab.errors.item(0, 2).setText("")
    assert "errors" not in loaded.session.run["imu"]
    from gino.grades import error_model
    assert error_model(loaded.session.config().imu).gyro_bias_rps == pytest.approx(
        error_model({"grade": "navigation"}).gyro_bias_rps)


def test_processing_window(qtbot, loaded):
    from .conftest import wait_job
    tab = loaded.tab_pages["integration"]
    tab.use_window.setChecked(True)
    tab.win_start.setValue(388800.0)
    tab.win_end.setValue(388900.0)
    proc = loaded.session.run["processing"]
    assert (proc["start_s"], proc["end_s"]) == (388800.0, 388900.0)
    tab.run()
    assert wait_job(qtbot, loaded) == "done"
    t = loaded.session.result.trajectory.time_s
    assert t[0] == pytest.approx(388800.0, abs=0.05) and t[-1] == pytest.approx(388900.0, abs=0.05)
    tab.use_window.setChecked(False)
    assert "start_s" not in proc and "end_s" not in proc
