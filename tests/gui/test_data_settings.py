"""Every setting of the run file for reading data is set, previewed and kept in the GUI."""

import numpy as np
import pytest

from gino.io.options import QUALITY_NAMES
from gino_gui.dialogs import files
from gino_gui.dialogs.column_mapping import ColumnMappingDialog
from gino_gui.state.columns import ColumnMap
from gino_gui.state.data import mounting_for_display
from gino_gui.state.wording import gui_words

from .conftest import wait_job


def test_the_columns_dialog_keeps_every_key_it_does_not_show(qtbot, tmp_path):
    path = tmp_path / "acc.csv"
    path.write_text("t,ax,ay,az\n" + "".join(
        f"{100 + k * 0.01:.2f},{32768 + k % 3},32768,{32768 + 1670}\n" for k in range(300)))
    (tmp_path / "gyro.csv").write_text(path.read_text())
    table = {"columns": {"time": "t", "ax": "ax", "ay": "ay", "az": "az"},
             "gyro_file": "gyro.csv", "gyro_columns": ["time", "gx", "gy", "gz"],
             "accel_unit": "counts", "gyro_unit": "counts", "accel_offset": 32768,
             "accel_scale": [0.00588, 0.00588, 0.00588], "gyro_offset": 32768.0,
             "gyro_scale": 1 / 6258, "skip_footer": 2, "temperature_unit": "K"}
    dlg = ColumnMappingDialog(path, "imu", table)
    qtbot.addWidget(dlg)
    assert dlg.numbers["accel_scale"].isEnabled() and dlg.skip_footer.value() == 2
    assert dlg.table() == {**table, "delimiter": "auto", "skip_header": 0, "comment": "#",
                           "time_format": "sow"}
    dlg.numbers["gyro_scale"].setText("0.001, 0.001, 0.002")
    dlg.numbers["gyro_scale"].editingFinished.emit()
    assert dlg.table()["gyro_scale"] == [0.001, 0.001, 0.002]
    assert dlg.table()["columns"] == table["columns"]        # untouched: still by header


def test_a_tick_run_opens_in_the_dialog_and_keeps_its_tag(qtbot, tmp_path):
    path = tmp_path / "imu.csv"
    path.write_text("".join(f"0.0,0.0,1.0,0.1,0.0,0.0,{1000 + 10 * k}\n" for k in range(50)))
    table = {"columns": ["ax", "ay", "az", "gx", "gy", "gz", "time"], "time_format": "tick-ms",
             "time_tag_file": str(tmp_path / "imu.csv.tag"), "skip_header": 1, "skip_footer": 1}
    cmap = ColumnMap.from_table("imu", table, 7)
    assert cmap.table()["time_tag_file"] == table["time_tag_file"]
    dlg = ColumnMappingDialog(path, "imu", table)
    qtbot.addWidget(dlg)
    # no tag file on disk: said in words, no KeyError, nothing lost
    assert "time-tag file" in dlg.result.text() and not dlg.ok_button.isEnabled()
    assert dlg.table()["skip_footer"] == 1 and dlg.table()["time_tag_file"]


def test_mounting_in_any_range_is_kept_not_clamped(loaded):
    data = loaded.tab_pages["data"]
    loaded.session.run["imu"]["sensor_to_body_rpy_deg"] = [-179.364, 6.76, 185.388]
    loaded.session.events.data_settings.emit()
    assert [s.value() for s in data.mount] == [-179.364, 6.76, 185.388]
    data.mount[1].setValue(6.5)
    assert loaded.session.run["imu"]["sensor_to_body_rpy_deg"] == [-179.364, 6.5, 185.388]
    assert mounting_for_display([540.0, -400.0, 0.0]) == [180.0, -40.0, 0.0]


def test_a_gnss_solution_is_refused_as_the_imu_file(loaded, sim_run, monkeypatch, gui_env):
    from gino_gui.dialogs import message
    monkeypatch.setattr(message, "RAISE", False)
    data = loaded.tab_pages["data"]
    before = dict(loaded.session.run["imu"])
    monkeypatch.setattr(files, "open_file", lambda *a, **k: str(sim_run.parent / "ant1.pos"))
    data.choose_imu()
    assert loaded.session.run["imu"] == before
    assert "Add antenna file" in gui_env[-1].informativeText()


def test_time_offset_qualities_and_sigma_go_into_the_run(qtbot, loaded):
    from .conftest import wait_job
    data = loaded.tab_pages["data"]
    data.time_offset.setValue(-0.125)
    assert loaded.session.run["imu"]["time_offset_s"] == -0.125
    data.gnss_table.cellWidget(0, 6).setCurrentIndex(
        data.gnss_table.cellWidget(0, 6).findData("fix-float"))
    assert loaded.session.run["gnss"][0]["qualities"] == ["fix", "float"]
    data.gnss_table.item(0, 7).setText("0.02 0.02 0.05")
    assert loaded.session.run["gnss"][0]["sd_m"] == [0.02, 0.02, 0.05]
    qtbot.waitUntil(lambda: not data._reload_timer.isActive(), timeout=5000)
    assert wait_job(qtbot, loaded) == "done"
    assert loaded.session.imu.time_s[0] == pytest.approx(
        loaded.session.inspect[next(iter(loaded.session.inspect))]["t0_s"])
    np.testing.assert_allclose(loaded.session.gnss[0].sd_ned_m[0], [0.02, 0.02, 0.05])


def test_messages_name_the_gui_fields_not_the_run_file_keys():
    assert gui_words("/x/run.toml: imu: missing (required): the run file needs an [imu] "
                     "table") == "Choose the IMU file on the Data tab."
    text = gui_words("check the [imu] units (gyro deg/s or rad/s), kind, frame and "
                     "sensor_to_body_rpy_deg, the [[gnss]] lever_arm_m and [imu] time_offset_s")
    assert "[" not in text and "lever arms (Data tab)" in text and "time offset" in text


def test_cancelling_the_export_dialog_leaves_the_project_clean(qtbot, loaded):
    from gino_gui.dialogs.export_dialog import ExportDialog
    exp = loaded.tab_pages["export"]
    assert not loaded.session.dirty
    dlg = ExportDialog(exp.state, loaded)
    qtbot.addWidget(dlg)
    dlg.form.format_boxes["sbet"].setChecked(True)
    dlg.reject()
    assert not loaded.session.dirty and not loaded.windowTitle().startswith("*")


def test_a_new_run_writes_into_documents_not_the_working_folder(window, tmp_path):
    window.act_new.trigger()
    out = window.tab_pages["export"].state.out_dir()
    assert out == tmp_path / "documents" / "GINO" / "out"


def test_a_failed_antenna_file_leaves_table_and_plots_alike(qtbot, loaded, tmp_path,
                                                            monkeypatch, gui_env):
    from gino_gui.dialogs import message

    from .conftest import wait_job
    monkeypatch.setattr(message, "RAISE", False)
    data = loaded.tab_pages["data"]
    loaded.session.run["gnss"].pop()                  # two antennas, room for one more
    loaded.session.events.data_settings.emit()
    data.load()
    assert wait_job(qtbot, loaded) == "done"
    bad = tmp_path / "bad.pos"
    bad.write_text("%  GPST latitude(deg) longitude(deg) height(m) Q ns sdn(m) sde(m) sdu(m)\n"
                   "2025/07/08 19:34:18.499 40.0 -105.1 1601.4 1 21 0.01 0.01 x\n")
    monkeypatch.setattr(files, "open_file", lambda *a, **k: str(bad))
    data.add_antenna()
    assert wait_job(qtbot, loaded) == "failed"
    assert len(loaded.session.run["gnss"]) == len(loaded.session.gnss) == 2
    assert data.gnss_table.rowCount() == 2
    assert len(data.track_plot.getPlotItem().listDataItems()) == 2


def test_file_new_clears_the_list_of_exported_files(loaded):
    exp = loaded.tab_pages["export"]
    exp.log.setPlainText("Written:\n  /old/sbet.out")
    loaded.act_new.trigger()
    assert exp.log.toPlainText() == ""


def test_time_axes_count_from_the_start_and_the_cursor_tells_gps_time(loaded):
    from gino_gui.plots import TimeAxis, TimeReadout
    data = loaded.tab_pages["data"]
    t0 = float(loaded.session.imu.time_s[0])
    axis = data.gyro_plot.getPlotItem().getAxis("bottom")
    assert isinstance(axis, TimeAxis) and axis.origin == t0
    assert axis.tickStrings([t0 + 10.0, t0 + 20.0], 1.0, 10.0) == ["10", "20"]
    for spacing, values in axis.tickValues(t0, t0 + 100.0, 600):   # round elapsed seconds
        steps = (np.asarray(values) - t0) / spacing
        np.testing.assert_allclose(steps, np.round(steps), atol=1e-6)
    TimeReadout.show(data.gyro_plot.getPlotItem(), t0 + 12.5)
    assert f"12.500 s since the start = GPS {t0 + 12.5:.3f} s of week" in axis.labelText


def test_tracks_are_drawn_whole_not_thinned_by_x(loaded):
    data = loaded.tab_pages["data"]
    items = data.track_plot.getPlotItem().listDataItems()
    for item, g in zip(items, loaded.session.gnss, strict=True):
        assert not item.opts["clipToView"] and not item.opts["autoDownsample"]
        assert len(item.xData) == len(g)


def test_per_quality_sigma_cells_read_pairs_and_refuse_anything_else():
    from gino.errors import InputError
    from gino_gui.state.data import by_quality_text, parse_by_quality
    assert parse_by_quality("fix = 0.02, float: 0.2", "σ floor") == {"fix": 0.02, "float": 0.2}
    assert parse_by_quality("  ", "σ floor") is None                 # the key removed
    assert by_quality_text({"fix": 0.12, "float": 0.12}) == "fix 0.12, float 0.12"
    for bad in ("float", "0.15", "rtk 0.1", "float -1", "fix 0.1 float"):
        with pytest.raises(InputError, match="σ floor: expected pairs of a solution quality"):
            parse_by_quality(bad, "σ floor")


def test_the_antenna_table_leaves_the_plots_their_width(loaded):
    # a row of seven fields once squeezed the plots to a few pixels, whose painting of a
    # long record then never ended
    data = loaded.tab_pages["data"]
    assert data.gyro_plot.width() > 0.3 * data.width()


def test_a_resting_gyro_above_the_grade_in_deg_s_is_not_called_deg_s_read_as_rad_s(
        qtbot, window, sim_run, tmp_path, monkeypatch):
    """A consumer gyro logged in °/s and read as °/s, with the default (tactical) grade: the
    inspection report asks about the grade in the GUI's words, and does not suggest that
    the °/s were read as rad/s (drive_0708 with the grade not yet set)."""
    import tomllib

    import tomli_w

    from gino.io.kfgins import read_imu
    imu = read_imu(sim_run.parent / "imu.txt")
    gyro, accel = imu.rates()
    gyro_deg_s = np.degrees(gyro) + 0.18          # a MEMS gyro's bias at rest
    csv = tmp_path / "imu.csv"
    csv.write_text("t,ax,ay,az,gx,gy,gz\n" + "".join(
        f"{t:.4f},{a[0]:.6f},{a[1]:.6f},{a[2]:.6f},{g[0]:.6f},{g[1]:.6f},{g[2]:.6f}\n"
        for t, a, g in zip(imu.time_s, accel, gyro_deg_s)))
    run = tomllib.loads(sim_run.read_text())
    run["imu"].update(file=str(csv), format="csv", kind="rate")
    run["imu"]["csv"] = {"columns": ["time", "ax", "ay", "az", "gx", "gy", "gz"],
                         "gyro_unit": "deg/s"}
    for g in run["gnss"]:
        g["file"] = str(sim_run.parent / g["file"])
    run.pop("reference", None)
    path = tmp_path / "run.toml"
    path.write_text(tomli_w.dumps(run))
    monkeypatch.setattr(files, "open_file", lambda *a, **k: str(path))
    window.act_open.trigger()
    assert wait_job(qtbot, window) == "done"
    text = window.tab_pages["data"].report.toPlainText()
    assert "more than the grade's bias allows" in text, text
    assert "the IMU grade (Data tab)" in text and "[imu]" not in text
    assert "read as rad/s" not in text, text
