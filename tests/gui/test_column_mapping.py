"""Generic text files: the column/unit mapping dialog with its live preview."""

import numpy as np
import pytest

from gino_gui.dialogs import files
from gino_gui.dialogs.column_mapping import ColumnMappingDialog
from gino_gui.state.columns import ColumnMap, preview

from .conftest import wait_job


@pytest.fixture
def imu_csv(tmp_path):
    """An IMU text file: header, comma separated, accel in g, gyro in deg/s, 100 Hz."""
    rng = np.random.default_rng(4)
    t = 388800.0 + np.arange(3000) / 100.0
    lines = ["timestamp,temp,ax_g,ay_g,az_g,wx_dps,wy_dps,wz_dps"]
    for ti in t:
        a = np.array([0.0, 0.0, -1.0]) + rng.normal(0, 1e-3, 3)
        w = rng.normal(0, 0.01, 3)
        lines.append(f"{ti:.3f},21.5,{a[0]:.6f},{a[1]:.6f},{a[2]:.6f},{w[0]:.5f},{w[1]:.5f},"
                     f"{w[2]:.5f}")
    path = tmp_path / "imu_export.csv"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def _map_as_user(dlg):
    for j, field in enumerate(["time", "temperature", "ax", "ay", "az", "gx", "gy", "gz"]):
        dlg.grid.cellWidget(0, j).setCurrentText(field)
    dlg.choose("accel_unit", "g")
    dlg.choose("gyro_unit", "deg/s")
    dlg.update_preview()


def test_preview_says_what_is_wrong_then_what_it_read(qtbot, imu_csv):
    dlg = ColumnMappingDialog(imu_csv, "imu")
    qtbot.addWidget(dlg)
    assert dlg.grid.columnCount() == 8 and dlg.grid.item(1, 0).text() == "timestamp"
    assert not dlg.ok_button.isEnabled()
    assert dlg.result.text().startswith("Cannot read it this way")
    _map_as_user(dlg)
    assert dlg.ok_button.isEnabled(), dlg.result.text()
    assert "at 100 Hz as rates" in dlg.result.text()
    assert "mean |f| = 9.80" in dlg.result.text()
    # the first sample as numbers, not as a Python array
    assert "first sample: gyro x " in dlg.result.text() and "[" not in dlg.result.text()
    t = dlg.table()
    assert t["columns"] == ["time", "temperature", "ax", "ay", "az", "gx", "gy", "gz"]
    assert t["accel_unit"] == "g" and t["gyro_unit"] == "deg/s"


def test_wrong_units_are_caught_by_the_reader_checks(imu_csv):
    cmap = ColumnMap.from_table("imu", None, 8)
    cmap.columns = ["time", "temperature", "ax", "ay", "az", "gx", "gy", "gz"]
    p = preview(imu_csv, cmap)
    assert not p.ok
    assert "imu_export.csv" in p.summary and "expected about 9.81" in p.summary


def test_data_tab_opens_the_mapping_for_an_unknown_text_file(qtbot, loaded, imu_csv,
                                                             monkeypatch):
    data = loaded.tab_pages["data"]
    monkeypatch.setattr(files, "open_file", lambda *a, **k: str(imu_csv))
    seen = []

    def accept(dlg):
        seen.append(dlg)
        _map_as_user(dlg)
        return True

    monkeypatch.setattr(files, "exec_dialog", accept)
    data.choose_imu()
    assert wait_job(qtbot, loaded) == "done"
    assert len(loaded.session.imu) == 3000 and loaded.session.imu.temperature_c is not None
    assert seen and loaded.session.run["imu"]["format"] == "csv"
    assert loaded.session.run["imu"]["csv"]["gyro_unit"] == "deg/s"
    assert data.imu_format.currentText() == "csv"
