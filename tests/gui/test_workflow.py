"""The whole workflow as a user drives it: open, look at the data, run, results, export."""

import csv

import numpy as np
import pytest

from gino.io.export import TRAJECTORY_HEADER
from gino.runfile import load_run

from .conftest import wait_job


def test_open_run_shows_data_and_report(loaded):
    s = loaded.session
    assert s.imu is not None and len(s.gnss) == 3 and s.reference is not None
    data = loaded.tab_pages["data"]
    assert data.gnss_table.rowCount() == 3
    assert data.gnss_table.item(1, 3).text() == "-0.900"
    assert len(data.gyro_plot.getPlotItem().listDataItems()) == 3
    assert len(data.track_plot.getPlotItem().listDataItems()) == 3
    text = data.report.toPlainText()
    assert "imu.txt" in text and "  rate      " in text and "ant3.pos" in text
    assert "[" not in text and "{" not in text    # no Python reprs
    assert not s.dirty
    assert loaded.windowTitle() == "run.toml — GINO"
    assert len(loaded.session.static_windows) == 2


def test_reference_formats_are_the_run_file_schema_s(loaded):
    from gino.io.formats import FORMATS
    data = loaded.tab_pages["data"]
    offered = [data.ref_format.itemText(i) for i in range(data.ref_format.count())]
    assert offered == list(FORMATS["reference"].names())
    assert data.ref_format.isEnabled() and data.ref_format.currentText() == "nav"
    data.ref_format.setCurrentText("trajectory-csv")
    assert loaded.session.run["reference"]["format"] == "trajectory-csv"
    assert loaded.session.dirty
    from gino_gui.state.data import GNSS_FORMATS, IMU_FORMATS, REFERENCE_FORMATS
    for kind, offered in (("imu", IMU_FORMATS), ("gnss", GNSS_FORMATS),
                          ("reference", REFERENCE_FORMATS)):
        assert offered == FORMATS[kind].names()


def test_lever_arm_edit_goes_into_the_run(loaded):
    data = loaded.tab_pages["data"]
    data.gnss_table.item(0, 5).setText("-1.5")
    assert loaded.session.run["gnss"][0]["lever_arm_m"] == [1.0, 0.0, -1.5]
    assert loaded.session.dirty


@pytest.mark.parametrize("typed", ["abc", "nan", "inf"])
def test_a_lever_arm_that_is_not_a_length_is_refused_in_words(loaded, gui_env, typed):
    data = loaded.tab_pages["data"]
    data.gnss_table.item(0, 4).setText(typed)
    box = gui_env[-1]
    assert box.text() == f"{typed!r} is not usable here."
    assert box.informativeText().startswith("the lever y of antenna 1 is a number in metres")
    assert loaded.session.run["gnss"][0]["lever_arm_m"] == [1.0, 0.0, -1.45]
    assert data.gnss_table.item(0, 4).text() == "0.000"           # the run's value again


@pytest.mark.parametrize("engine", ["eskf", "seed-kalman", "seed-batch", "free-inertial"])
def test_run_an_engine_and_look_at_the_results(qtbot, loaded, engine):
    integ = loaded.tab_pages["integration"]
    integ.engine.setCurrentIndex(integ.engine.findData(engine))
    assert loaded.session.run["processing"]["engine"] == engine
    integ.run_button.click()
    assert wait_job(qtbot, loaded) == "done"
    result = loaded.session.result
    assert result.engine == engine
    assert "engine" in integ.summary.toPlainText()
    # the engine's figures in words with units, not summary.json keys
    report = integ.summary.toPlainText()
    assert "processing time (s)" in report and "process_time_s" not in report
    assert "n_rejected" not in report and "n_imu" not in report
    if engine == "eskf":
        assert "smoother nodes" in report and "n_nodes" not in report
    res = loaded.tab_pages["results"]
    assert res.info.text().startswith(engine)
    assert len(res.att.plots[2].listDataItems()) >= 1
    assert len(res.err_pos.plots[0].listDataItems()) >= 1
    assert not res.err_pos.isHidden()
    # no outage simulated: no empty drift table, but how to get one
    assert res.drift.isHidden() and res.drift_plot.isHidden()
    assert "none simulated (Integration tab" in res.drift_label.text()
    if engine in ("eskf", "seed-kalman"):
        res.choose_series("separation_ned_m")
        # in words, not the identifier
        assert res.series_choice.currentText() == "forward filter minus smoothed position (m)"
        assert len(res.eng.plots[0].listDataItems()) == 1
        assert res.eng.plots[0].getAxis("left").labelText == "north (m)"
    if engine == "eskf":
        traj = result.trajectory
        from gino_gui.state import results as rs
        pos_err, _ = rs.errors(rs.comparison(traj, loaded.session.reference))
        assert np.sqrt(np.mean(pos_err.values[:, :2] ** 2)) < 0.2


def test_cancel_processing_midway(qtbot, loaded, monkeypatch):
    import threading

    from gino import pipeline
    release = threading.Event()
    real = pipeline.process

    def slow_process(cfg, progress=None, should_stop=None, inputs=None):
        def slowed_stop():
            release.wait(0.01)
            return should_stop()
        return real(cfg, progress, slowed_stop, inputs)

    monkeypatch.setattr(pipeline, "process", slow_process)
    integ = loaded.tab_pages["integration"]
    integ.run_button.click()
    assert loaded.runner.busy and integ.cancel_button.isEnabled()
    assert loaded.cancel_button.isVisible()
    with qtbot.waitSignal(loaded.runner.finished, timeout=30000) as blocker:
        loaded.cancel_button.click()
    assert blocker.args == ["cancelled"]
    assert loaded.session.result is None
    assert loaded.status_label.text() == "Cancelled"
    assert integ.run_button.isEnabled()


def test_outage_windows_are_drawn_and_draggable(qtbot, loaded):
    integ = loaded.tab_pages["integration"]
    integ.outage_start.setValue(388850.0)
    integ.outage_len.setValue(20.0)
    integ.add_outage()
    assert loaded.session.run["processing"]["gnss_outages"] == [[388850.0, 388870.0]]
    assert len(integ.outage_items) == 1
    r = integ.outage_items[0]
    r.setRegion((388855.0, 388880.0))
    r.sigRegionChangeFinished.emit(r)
    assert loaded.session.run["processing"]["gnss_outages"] == [[388855.0, 388880.0]]
    integ.run_button.click()
    assert wait_job(qtbot, loaded) == "done"
    res = loaded.tab_pages["results"]
    assert res.drift.rowCount() == 1 and not res.drift.isHidden()
    assert res.drift_label.text() == "Drift during GNSS outages"
    assert float(res.drift.item(0, 2).text()) > 0
    curve = res.drift_plot.getPlotItem().listDataItems()[0]
    assert curve.xData[0] >= 0 and curve.xData[-1] <= 25.0
    assert np.max(curve.yData) == pytest.approx(float(res.drift.item(0, 2).text()), rel=1e-3)


def test_export_every_format(qtbot, loaded, tmp_path):
    integ = loaded.tab_pages["integration"]
    integ.run_button.click()
    assert wait_job(qtbot, loaded) == "done"
    exp = loaded.tab_pages["export"]
    for cb in exp.form.format_boxes.values():
        cb.setChecked(True)
    assert loaded.session.run["output"]["formats"] == ["csv", "pos-att", "sbet", "kml", "utm",
                                                       "project"]
    exp.form.rate.setValue(10.0)
    exp.form.epsg.setValue(32632)
    exp.form.use_range.setChecked(True)
    exp.form.start.setValue(388810.0)
    exp.form.end.setValue(388910.0)
    exp.export_now(out_dir=tmp_path / "out")
    assert wait_job(qtbot, loaded) == "done"
    out = tmp_path / "out"
    names = sorted(p.name for p in out.iterdir())
    assert names == [".gino-outputs.json", "crs.txt", "project.h5", "quality.csv", "sbet.out",
                     "smrmsg.out", "summary.json", "trajectory.csv", "trajectory.kml",
                     "trajectory_att.txt", "trajectory_pos.txt", "trajectory_utm.csv"]
    n = 1001
    assert (out / "sbet.out").stat().st_size == 136 * n
    assert (out / "smrmsg.out").stat().st_size == 80 * n
    assert "<kml" in (out / "trajectory.kml").read_text(encoding="utf-8")
    assert "32632" in (out / "trajectory_utm.csv").read_text(encoding="utf-8")[:2000]
    from gino.project import load_project
    project = load_project(out / "project.h5")
    assert len(project.result.trajectory) == len(loaded.session.result.trajectory)
    # the project carries the inputs the result was computed from
    assert loaded.session.inputs is not None and project.inputs is not None
    np.testing.assert_array_equal(project.inputs.imu.time_s, loaded.session.inputs.imu.time_s)
    with open(tmp_path / "out" / "trajectory.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert ",".join(rows[0]) == TRAJECTORY_HEADER
    t = np.array([float(r[0]) for r in rows[1:]])
    assert np.allclose(np.diff(t), 0.1, atol=1e-6)
    assert t[0] == pytest.approx(388810.0) and t[-1] == pytest.approx(388910.0)
    assert len(t) == n
    assert "Written" in exp.log.toPlainText()


def test_saved_run_file_reproduces_the_settings(qtbot, loaded, tmp_path, monkeypatch):
    from gino_gui.dialogs import files
    integ = loaded.tab_pages["integration"]
    integ.engine.setCurrentIndex(integ.engine.findData("seed-kalman"))
    integ.forms["seed-kalman"].widget("smoother").setChecked(False)
    dest = tmp_path / "elsewhere" / "saved.toml"
    dest.parent.mkdir()
    monkeypatch.setattr(files, "save_file", lambda *a, **k: str(dest))
    loaded.act_save_run.trigger()
    cfg = load_run(dest)
    assert cfg.engine == "seed-kalman" and cfg.engine_options.smoother is False
    assert cfg.resolve(cfg.imu.file).is_file()
    assert not cfg.imu.file.startswith("/")
    assert cfg.data["static"]["windows"] == loaded.session.run["static"]["windows"]


def test_results_cursor_is_linked_and_plots_export(qtbot, loaded, tmp_path):
    loaded.tab_pages["integration"].run()
    assert wait_job(qtbot, loaded) == "done"
    res = loaded.tab_pages["results"]
    res.att.cursor.set_x(388850.0)
    assert all(line.isVisible() and line.value() == 388850.0 for line in res.att.cursor.lines)
    png = res.export_plot("png", str(tmp_path / "att.png"))
    assert png.stat().st_size > 5000
    res.views.setCurrentIndex(5)
    svg = res.export_plot("svg", str(tmp_path / "track.svg"))
    assert svg.read_text(encoding="utf-8").lstrip().startswith("<?xml")


def test_a_bad_imu_file_keeps_what_was_loaded(qtbot, loaded, tmp_path, gui_env, monkeypatch):
    from gino_gui.dialogs import files, message
    monkeypatch.setattr(message, "RAISE", False)
    before_file = loaded.session.run["imu"]["file"]
    before_imu = loaded.session.imu
    bad = tmp_path / "broken_imu.txt"
    bad.write_text("388800.00 1e-5 2e-5 3e-5 1e-3 2e-3 -0.196\n"
                   "388800.02 1e-5 2e-5 3e-5 1e-3 2e-3\n" * 3, encoding="utf-8")
    monkeypatch.setattr(files, "open_file", lambda *a, **k: str(bad))
    loaded.tab_pages["data"].choose_imu()
    assert wait_job(qtbot, loaded) == "failed"
    assert gui_env and gui_env[-1].text() == "Could not read the files of the run."
    assert "broken_imu.txt" in gui_env[-1].informativeText()
    assert loaded.session.imu is before_imu
    assert loaded.session.run["imu"]["file"] == before_file
    assert loaded.tab_pages["data"].imu_file.text() == before_file


def test_a_binary_file_is_refused_before_anything_changes(loaded, tmp_path, gui_env,
                                                          monkeypatch):
    from gino_gui.dialogs import files, message
    monkeypatch.setattr(message, "RAISE", False)
    bad = tmp_path / "photo.jpg"
    bad.write_bytes(bytes(range(256)) * 10 + b"\x00")
    monkeypatch.setattr(files, "open_file", lambda *a, **k: str(bad))
    before = dict(loaded.session.run["reference"])
    loaded.tab_pages["data"].choose_reference()
    assert gui_env[-1].text() == "Could not use that reference file."
    assert "binary file" in gui_env[-1].informativeText()
    assert loaded.session.run["reference"] == before
    assert loaded.session.reference is not None


def test_gino_process_on_the_saved_run_reproduces_the_gui_result(qtbot, loaded, tmp_path,
                                                                  monkeypatch):
    from gino.pipeline import process
    from gino_gui.dialogs import files
    st = loaded.tab_pages["static"]
    st.denoise_page.method.setCurrentText("moving-average")
    st.denoise_page.window.setValue(3)
    st.denoise_page.apply()
    integ = loaded.tab_pages["integration"]
    integ.outage_start.setValue(388870.0)
    integ.outage_len.setValue(10.0)
    integ.add_outage()
    integ.run()
    assert wait_job(qtbot, loaded) == "done"
    dest = tmp_path / "again.toml"
    monkeypatch.setattr(files, "save_file", lambda *a, **k: str(dest))
    loaded.act_save_run.trigger()
    result, _ = process(load_run(dest))
    gui = loaded.session.result.trajectory
    assert np.array_equal(result.trajectory.llh, gui.llh)
    assert np.array_equal(result.trajectory.q_nb, gui.q_nb)


def test_file_export_dialog(qtbot, loaded, tmp_path, gui_env, monkeypatch):
    from gino_gui.dialogs import files, message
    monkeypatch.setattr(message, "RAISE", False)
    loaded.act_export.trigger()
    assert "nothing to export yet" in gui_env[-1].text()
    loaded.tab_pages["integration"].run()
    assert wait_job(qtbot, loaded) == "done"

    def fill(dlg):
        dlg.form.format_boxes["kml"].setChecked(True)
        dlg.form.dir.setText(str(tmp_path / "dialog_out"))
        dlg.form.dir.editingFinished.emit()
        dlg.form.rate.setValue(1.0)
        return True

    monkeypatch.setattr(files, "exec_dialog", fill)
    loaded.act_export.trigger()
    assert wait_job(qtbot, loaded) == "done"
    assert sorted(p.name for p in (tmp_path / "dialog_out").iterdir()) == [
        ".gino-outputs.json", "quality.csv", "summary.json", "trajectory.csv",
        "trajectory.kml"]
    exp = loaded.tab_pages["export"]
    assert exp.form.format_boxes["kml"].isChecked() and exp.form.rate.value() == 1.0


def test_cancelling_the_export_dialog_keeps_the_settings(qtbot, loaded):
    from gino_gui.dialogs.export_dialog import ExportDialog
    exp = loaded.tab_pages["export"]
    before = dict(loaded.session.run["output"])
    dlg = ExportDialog(exp.state, loaded)
    qtbot.addWidget(dlg)
    dlg.form.format_boxes["sbet"].setChecked(True)
    assert "sbet" in loaded.session.run["output"]["formats"]
    dlg.reject()
    assert loaded.session.run["output"] == before
    assert not exp.form.format_boxes["sbet"].isChecked()


def test_build_a_run_from_scratch(qtbot, window, sim_run, monkeypatch):
    """New run -> IMU file -> three antennas with lever arms -> reference -> align -> run."""
    from gino_gui.dialogs import files
    folder = sim_run.parent
    window.act_new.trigger()
    data = window.tab_pages["data"]
    picks = iter([folder / "imu.txt", folder / "ant1.pos", folder / "ant2.pos",
                  folder / "ant3.pos", folder / "truth.nav"])
    monkeypatch.setattr(files, "open_file", lambda *a, **k: str(next(picks)))
    data.choose_imu()
    assert not window.runner.busy and window.session.imu is None
    assert window.session.run["imu"]["format"] == "kfgins"
    levers = load_run(sim_run).gnss
    for i in range(3):
        data.add_antenna()
        wait_job(qtbot, window)
        for k in range(3):
            data.gnss_table.item(i, 3 + k).setText(str(levers[i].lever_arm_m[k]))
    data.choose_reference()
    assert wait_job(qtbot, window) == "done"
    s = window.session
    assert s.imu is not None and len(s.gnss) == 3 and s.reference is not None
    assert [g["format"] for g in s.run["gnss"]] == ["rtklib-pos"] * 3
    assert s.run["reference"]["format"] == "nav"
    assert not data.gnss_add.isEnabled()
    al = window.tab_pages["alignment"]
    al.method.setCurrentIndex(al.method.findData("antennas"))
    integ = window.tab_pages["integration"]
    integ.run()
    assert wait_job(qtbot, window) == "done"
    assert s.result.initial.method == "antennas"
    from gino_gui.state import results as rs
    pos_err, _ = rs.errors(rs.comparison(s.result.trajectory, s.reference))
    assert np.sqrt(np.mean(pos_err.values[:, :2] ** 2)) < 0.2
    data.gnss_table.selectRow(2)
    data.remove_antenna()
    assert len(s.run["gnss"]) == 2 and len(s.gnss) == 2 and data.gnss_add.isEnabled()
