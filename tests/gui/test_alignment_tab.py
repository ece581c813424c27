"""Alignment tab: method, window, result with σ and warnings; freezing it as 'given'."""

import pytest

from .conftest import wait_job


def test_given_method_shows_the_typed_state(qtbot, loaded):
    tab = loaded.tab_pages["alignment"]
    assert tab.method.currentData() == "given"
    assert tab.forms["given"].widget("lat_deg").value() == pytest.approx(45.4781)
    tab.align()
    assert wait_job(qtbot, loaded) == "done"
    assert tab.table.rowCount() == 8
    assert tab.table.item(5, 0).text() == "heading (°)"
    assert "Method given" in tab.result_label.text()


def test_antenna_alignment_then_freeze_it(qtbot, loaded):
    tab = loaded.tab_pages["alignment"]
    truth_heading = loaded.session.run["alignment"]["heading_deg"]
    tab.method.setCurrentIndex(tab.method.findData("antennas"))
    assert loaded.session.run["alignment"]["method"] == "antennas"
    assert "lat_deg" not in loaded.session.run["alignment"]
    tab.use_window.setChecked(True)
    tab.start.setValue(388800.0)
    tab.end.setValue(388825.0)
    assert loaded.session.run["alignment"]["start_s"] == 388800.0
    tab.use_window.setChecked(False)
    assert "start_s" not in loaded.session.run["alignment"]
    tab.align()
    assert wait_job(qtbot, loaded) == "done"
    rep = loaded.session.alignment
    assert rep.method == "antennas"
    d = rep.to_dict()
    assert abs((d["heading_deg"] - truth_heading + 180) % 360 - 180) < 3 * d["sd_heading_deg"] + 0.5
    assert tab.table.item(5, 2).text() not in ("", "not determined")
    # as many digits as the σ warrants: 0.001 deg, 1e-8 deg (1 mm) of latitude
    assert tab.table.item(5, 1).text() == f"{d['heading_deg']:.3f}"
    assert tab.table.item(0, 1).text() == f"{d['lat_deg']:.8f}"
    assert tab.warnings.toPlainText() in ("No warnings.", "\n".join(rep.warnings))
    tab.freeze_button.click()
    t = loaded.session.run["alignment"]
    assert t["method"] == "given" and t["heading_deg"] == pytest.approx(d["heading_deg"])
    loaded.session.config()


def test_switching_back_restores_the_given_values(loaded):
    tab = loaded.tab_pages["alignment"]
    tab.method.setCurrentIndex(tab.method.findData("static-coarse"))
    tab.method.setCurrentIndex(tab.method.findData("given"))
    assert loaded.session.run["alignment"]["lat_deg"] == pytest.approx(45.4781)
    loaded.session.config()
