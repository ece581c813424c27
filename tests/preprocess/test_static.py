import numpy as np
import pytest

from gino.errors import InputError
from gino.types import StaticWindow
from gino.preprocess.static import (add_window, delete_window, detect_static, detect_static_windows,
                                    edit_window, merge_windows, window_mask, windows_to_list)

from .helpers import poses_record


def test_detection_finds_each_pose_of_a_synthetic_record():
    rng = np.random.default_rng(1)
    imu = poses_record(rng, [(10.0, 3.0), (6.0, 2.0), (5.0, 4.0), (8.0, 0.0)])
    windows = detect_static_windows(imu)
    assert len(windows) == 4
    starts = [0.0, 13.0, 21.0, 30.0]
    ends = [10.0, 19.0, 26.0, 38.0]
    assert_close = np.testing.assert_allclose
    assert_close([w.start_s for w in windows], starts, atol=0.6)
    assert_close([w.end_s for w in windows], ends, atol=0.6)


def test_thresholds_adapt_to_the_noise_level_and_units():
    rng = np.random.default_rng(2)
    segs = [(10.0, 3.0), (6.0, 2.0), (5.0, 0.0)]
    a = detect_static(poses_record(rng, segs))
    b = detect_static(poses_record(np.random.default_rng(2), segs, gyro_sd=1e-2, accel_sd=0.1))
    assert len(a.windows) == len(b.windows) == 3
    assert b.gyro_threshold > 50 * a.gyro_threshold


def test_minimum_duration_drops_short_pauses():
    rng = np.random.default_rng(3)
    imu = poses_record(rng, [(10.0, 3.0), (1.5, 3.0), (10.0, 0.0)])
    assert len(detect_static_windows(imu, min_duration_s=2.0)) == 2
    assert len(detect_static_windows(imu, min_duration_s=0.2)) == 3


def test_detection_rejects_bad_options():
    rng = np.random.default_rng(4)
    imu = poses_record(rng, [(5.0, 0.0)])
    with pytest.raises(InputError, match="noise_quantile"):
        detect_static(imu, noise_quantile=0.9)
    with pytest.raises(InputError, match="shorter than"):
        detect_static(imu, window_s=100.0)


def test_edit_merge_delete_add():
    w = [StaticWindow(0.0, 5.0, "a"), StaticWindow(5.5, 9.0, "b"), StaticWindow(20.0, 30.0, "c")]
    merged = merge_windows(w, max_gap_s=1.0)
    assert windows_to_list(merged) == [[0.0, 9.0], [20.0, 30.0]]
    assert merged[0].label == "a"
    assert windows_to_list(delete_window(w, 1)) == [[0.0, 5.0], [20.0, 30.0]]
    edited = edit_window(w, 2, start_s=21.0, label="x+")
    assert edited[2] == StaticWindow(21.0, 30.0, "x+")
    assert windows_to_list(add_window(w, 10.0, 12.0)) == [[0.0, 5.0], [5.5, 9.0], [10.0, 12.0],
                                                          [20.0, 30.0]]
    with pytest.raises(InputError, match="out of range"):
        delete_window(w, 3)
    with pytest.raises(InputError, match="before end_s"):
        edit_window(w, 0, end_s=-1.0)
    mask = window_mask(np.array([1.0, 7.0, 15.0, 25.0]), w)
    assert mask.tolist() == [True, True, False, True]


def test_xsens_record_has_about_38_static_poses(xsens_imu):
    windows = detect_static_windows(xsens_imu)
    assert 36 <= len(windows) <= 40
    assert windows[0].duration_s > 45.0          # the initial ~50 s interval
    assert all(w.duration_s >= 2.0 for w in windows)
