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
