"""Joining the results of consecutive pieces of a run (windows, pieces between IMU gaps)."""

from dataclasses import replace

import numpy as np
from numpy.testing import assert_array_equal

from gino.result import InnovationSeries, Outlier, Result
from gino.result_join import join
from gino.types import Trajectory


def _trajectory(t, rng, sigmas=True):
    n = t.size
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1)[:, None]
    sd = rng.uniform(0.01, 1.0, (n, 3)) if sigmas else None
    return Trajectory(t, rng.normal(size=(n, 3)), rng.normal(size=(n, 3)), q, sd_ned_m=sd,
                      name="smoothed")


def _piece(t0, rng, *, forward=True, sigmas=True, zupt=False, bias_epochs=None):
    t = t0 + np.arange(10.0)
    innovations = {"gnss_pos": InnovationSeries(t[::2], rng.normal(size=(5, 3)),
                                                np.ones((5, 3)), np.ones(5, bool),
                                                ("N", "E", "D"))}
    if zupt:
        innovations["zupt"] = InnovationSeries(t[:2], rng.normal(size=(2, 3)),
                                               np.ones((2, 3)), np.ones(2, bool),
                                               ("N", "E", "D"))
    tb = t[::5] if bias_epochs is None else bias_epochs
    return Result("eskf", _trajectory(t, rng, sigmas), initial=None,
                  forward=_trajectory(t[::5], rng) if forward else None,
                  outliers=(Outlier(t0 + 1.0, "ant1", "N", 5.0, "chi2"),),
                  innovations=innovations,
                  series={"separation_ned_m": rng.normal(size=(10, 3)),
                          "gyro_bias_rps": rng.normal(size=(tb.size, 3))},
                  series_time_s={"gyro_bias_rps": tb}, summary={"n": int(t0)})


def test_pieces_are_put_one_after_the_other_and_the_list_is_emptied():
    rng = np.random.default_rng(7)
    parts = [_piece(0.0, rng), _piece(10.0, rng, zupt=True), _piece(20.0, rng)]
    expected_t = np.concatenate([p.trajectory.time_s for p in parts])
    expected_llh = np.concatenate([p.trajectory.llh for p in parts])
    expected_bias = np.concatenate([p.series["gyro_bias_rps"] for p in parts])
    expected_fwd = np.concatenate([p.forward.time_s for p in parts])
    zupt = parts[1].innovations["zupt"]
    joined = join(parts, summary={"n": 30})
    assert parts == []
    assert_array_equal(joined.trajectory.time_s, expected_t)
    assert_array_equal(joined.trajectory.llh, expected_llh)
    assert_array_equal(joined.forward.time_s, expected_fwd)
    assert joined.trajectory.sd_ned_m.shape == (30, 3)
    assert_array_equal(joined.series["gyro_bias_rps"], expected_bias)
    assert_array_equal(joined.series_epochs("gyro_bias_rps"), expected_fwd)
    assert joined.series["separation_ned_m"].shape == (30, 3)
    assert joined.innovations["gnss_pos"].time_s.size == 15
    # a series only one piece has is kept for the epochs of that piece
    assert_array_equal(joined.innovations["zupt"].value, zupt.value)
    assert [o.time_s for o in joined.outliers] == [1.0, 11.0, 21.0]
    assert joined.summary == {"n": 30}


def test_what_not_every_piece_has_is_left_out_rather_than_misaligned():
    rng = np.random.default_rng(8)
    short = _piece(10.0, rng, forward=False, sigmas=False, bias_epochs=np.array([10.0]))
    short = replace(short, series={**short.series, "gyro_bias_rps": np.zeros((2, 3))})
    joined = join([_piece(0.0, rng), short])
    assert joined.forward is None
    assert joined.trajectory.sd_ned_m is None
    assert "gyro_bias_rps" not in joined.series
    assert "gyro_bias_rps" not in joined.series_time_s
    assert joined.series["separation_ned_m"].shape == (20, 3)


def test_a_series_at_its_own_epochs_in_one_piece_only_keeps_rows_and_epochs_together():
    rng = np.random.default_rng(9)

    def every(t0):
        p = _piece(t0, rng)
        return replace(p, series={**p.series, "gyro_bias_rps": rng.normal(size=(10, 3))},
                       series_time_s={})
    for parts in ([every(0.0), _piece(10.0, rng)], [_piece(0.0, rng), every(10.0)]):
        joined = join(parts)
        rows = joined.series["gyro_bias_rps"]
        assert rows.shape == (12, 3)
        assert joined.series_epochs("gyro_bias_rps").shape == (12,)


def test_the_joined_summary_adds_up_counts_and_times_and_states_the_solution_again():
    rng = np.random.default_rng(10)
    parts = [_piece(0.0, rng), _piece(10.0, rng)]
    for p, n in zip(parts, (7, 9)):
        object.__setattr__(p, "summary", {
            "n_epochs": 99, "median_sd_horizontal_m": 5.0, "engine_time_s": 0.1 * n,
            "n_observations": {"gnss_pos": n}, "gnss_time_delay_s": 0.01 * n,
            "warnings": ["gap", f"piece {n}"], "n_outliers_by_source": {"ant1": 40}})
    sd = np.concatenate([p.trajectory.sd_ned_m for p in parts])
    joined = join(parts)
    s = joined.summary
    assert s["n_epochs"] == 20                                  # not 99 + 99
    assert s["median_sd_horizontal_m"] == np.median(np.hypot(sd[:, 0], sd[:, 1]))
    assert s["n_outliers_by_source"] == {"ant1": 2}             # from the joined outliers
    assert s["engine_time_s"] == 1.6 and s["n_observations"] == {"gnss_pos": 16}
    assert s["gnss_time_delay_s"] == 0.07                       # an estimate: the first's
    assert s["warnings"] == ["gap", "piece 7", "piece 9"]
