"""The Results tab's QC banner and quality bar, from the Qt-free state."""

import numpy as np

from gino.result import Result
from gino.types import InitialState, Trajectory
from gino_gui.state import results as rs


def _result(quality, qc):
    n = len(quality)
    t = 100.0 + np.arange(n) * 0.01
    traj = Trajectory(t, np.tile([0.8, 0.16, 100.0], (n, 1)), np.zeros((n, 3)),
                      np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)))
    init = InitialState(t[0], traj.llh[0], np.zeros(3), traj.q_nb[0], np.ones(3), np.ones(3),
                        np.ones(3))
    return Result("eskf", traj, init, summary={"qc": qc}, quality=np.asarray(quality, np.int8))


def test_the_banner_names_the_verdict_and_the_first_serious_reason():
    qc = {"verdict": "warn", "reasons": [
        {"code": "imu_spike", "severity": "warn", "message": "1 accel sample removed",
         "t0_s": 100.0, "t1_s": 100.0},
        {"code": "gnss_gap", "severity": "warn", "message": "no GNSS", "t0_s": 1, "t1_s": 2},
        {"code": "nis_low", "severity": "info", "message": "pessimistic", "t0_s": 1,
         "t1_s": 2}]}
    verdict, text = rs.qc_banner(_result([1, 1], qc))
    assert verdict == "warn"
    assert text == "Quality: WARN — 1 accel sample removed (+1 more: see the run report)"
    verdict, text = rs.qc_banner(_result([1], {"verdict": "pass", "reasons": []}))
    assert (verdict, text) == ("pass", "Quality: PASS — every check passed")


def test_the_quality_bar_keeps_the_worst_class_of_each_bin():
    q = np.ones(1000, np.int8)
    q[500] = 6                  # one bad epoch survives thinning to 10 bins
    q[800:] = 3
    edges, classes = rs.quality_bar(_result(q, {}), max_bins=10)
    np.testing.assert_array_equal(classes, [1, 6, 1, 3])
    np.testing.assert_allclose(edges, [100.0, 105.0, 106.0, 108.0, 109.99])


def test_no_bar_without_classes():
    res = _result([1, 2], {})
    assert rs.quality_bar(Result("eskf", res.trajectory, res.initial)) is None


def test_without_a_reference_the_error_plots_are_hidden_behind_the_note(qtbot, window):
    res = window.tab_pages["results"]
    assert res.err_pos.isHidden() and res.drift_plot.isHidden()
    assert res.ref_note.text().startswith("Load a reference trajectory")


def test_innovation_plots_carry_their_colour_key_in_the_title_not_over_the_points(qtbot,
                                                                                  window):
    from gino.result import InnovationSeries

    base = _result([1, 1], {})
    t = np.arange(5.0)
    inn = InnovationSeries(t, np.ones((5, 3)), np.ones((5, 3)),
                           np.array([True, True, False, True, True]), ("N", "E", "D"))
    window.session.result = Result("eskf", base.trajectory, base.initial,
                                   innovations={"gnss_pos": inn})
    res = window.tab_pages["results"]
    res._show_result()
    (plot,) = res.innov_plots
    assert plot.legend is None
    title = plot.titleLabel.text
    for mark, label in (("&#9679;", "north"), ("&#9679;", "east"), ("&#9679;", "down"),
                        ("&#10005;", "rejected")):
        assert f"{mark}&nbsp;{label}</span>" in title


def test_engine_series_of_one_to_three_columns_carry_their_unit_sign_and_sigma():
    base = _result([1] * 4, {})
    k = np.radians(-0.32)          # the state: the opposite of the IMU's compliance
    series = {"nhc_pitch_compliance_rad_mps2": np.full((4, 1), k),
              "sd_nhc_pitch_compliance_rad_mps2": np.full((4, 1), np.radians(0.05)),
              "nhc_boresight_rad": np.tile(np.radians([0.5, -0.8]), (4, 1)),
              "accel_bias_mps2": np.full((4, 3), 1e-3), "sd_accel_bias_mps2": np.ones((4, 3)),
              "gnss_time_delay_s": np.full((4, 1), 0.02), "not_per_epoch": np.ones((2, 3))}
    res = Result("eskf", base.trajectory, base.initial, series=series)
    assert rs.plottable_series(res) == ["accel_bias_mps2", "gnss_time_delay_s",
                                        "nhc_boresight_rad", "nhc_pitch_compliance_rad_mps2"]
    assert rs.series_label("nhc_pitch_compliance_rad_mps2").endswith("(deg per m/s²)")
    assert rs.series_label("accel_bias_mps2") == "accelerometer bias (mGal)"
    s = rs.engine_series(res, "nhc_pitch_compliance_rad_mps2")
    assert s.labels == ("compliance",) and s.unit == "deg per m/s²"
    np.testing.assert_allclose(s.values, 0.32, rtol=1e-12)       # as the run report gives it
    np.testing.assert_allclose(s.sd, 0.05, rtol=1e-12)
    s = rs.engine_series(res, "nhc_boresight_rad")
    assert s.labels == ("pitch", "yaw") and s.sd is None
    np.testing.assert_allclose(s.values[0], [-0.5, 0.8], rtol=1e-12)
    np.testing.assert_allclose(rs.engine_series(res, "accel_bias_mps2").sd, 1e5)


def test_an_engine_series_at_epochs_of_its_own_is_plotted_at_them():
    base = _result([1] * 4, {})
    t = base.trajectory.time_s[::2]
    res = Result("eskf", base.trajectory, base.initial,
                 series={"gyro_bias_rps": np.zeros((2, 3)), "sd_gyro_bias_rps": np.ones((2, 3)),
                         "separation_ned_m": np.zeros((4, 3)), "accel_bias_mps2": np.ones((2, 3))},
                 series_time_s={"gyro_bias_rps": t, "sd_gyro_bias_rps": t})
    # a series of two rows without epochs of its own is not per epoch
    assert rs.plottable_series(res) == ["gyro_bias_rps", "separation_ned_m"]
    s = rs.engine_series(res, "gyro_bias_rps")
    np.testing.assert_array_equal(s.time_s, t)
    assert s.values.shape == s.sd.shape == (2, 3)


def test_a_one_column_engine_series_shows_one_plot(qtbot, window):
    base = _result([1] * 4, {})
    window.session.result = Result("eskf", base.trajectory, base.initial, series={
        "gnss_time_delay_s": np.full((4, 1), 0.02), "gyro_bias_rps": np.zeros((4, 3))})
    res = window.tab_pages["results"]
    res._show_result()
    res.choose_series("gnss_time_delay_s")
    assert [p.isVisible() for p in res.eng.plots] == [True, False, False]
    assert res.eng.plots[0].getAxis("left").labelText == "delay (s)"
    res.choose_series("gyro_bias_rps")
    assert [p.isVisible() for p in res.eng.plots] == [True] * 3
    assert res.eng.plots[2].getAxis("left").labelText == "z (deg/h)"
