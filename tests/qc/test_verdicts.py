"""Issue #15's table, on the sample: every damaged set-up gets a warn or fail verdict with
the right reason and time span, its outputs complete; the sample itself passes."""

import numpy as np
import pytest

from .conftest import END_S, START_S


def time_of(line: str) -> float:
    return float(line.split(maxsplit=1)[0])


def drop_imu(t0, t1):
    return lambda lines: [s for s in lines if not t0 < time_of(s) <= t1]


def set_column(t_s, column, value):
    def edit(lines):
        out = []
        for s in lines:
            if abs(time_of(s) - t_s) < 1e-6:
                v = s.split()
                v[column] = value
                s = " ".join(v) + "\n"
            out.append(s)
        return out
    return edit


def assert_fails_with(p, code, t0=None, t1=None, tol=2.0):
    assert p.qc["verdict"] == "fail", p.qc
    assert p.code == 1
    assert len(p.err) == 1 and p.err[0].startswith("gino process: quality verdict fail:")
    found = p.reasons(code)
    assert found and any(r["severity"] == "fail" for r in found), p.qc["reasons"]
    if t0 is not None:
        assert any(abs(r["t0_s"] - t0) <= tol and abs(r["t1_s"] - t1) <= tol
                   for r in found), found
    p.check_outputs_complete()


def test_the_cropped_sample_passes_with_quality_class_1(process_sample):
    p = process_sample()
    assert p.code == 0 and p.qc["verdict"] == "pass", p.qc["reasons"]
    _, quality = p.check_outputs_complete()
    assert np.all(quality == 1)


@pytest.mark.parametrize("how", ["outage", "file"])
def test_no_gnss_at_all_fails_with_gnss_none(process_sample, how):
    if how == "outage":
        changes = {"processing": {"gnss_outages": [[0.0, 700000.0]]}}
    else:       # the antennas' files hold nothing inside the processing window
        changes = {"processing": {"gnss_outages": [[START_S - 10.0, END_S + 10.0]]}}
    p = process_sample(changes)
    assert_fails_with(p, "gnss_none", START_S, END_S, tol=0.1)
    assert p.err[0].endswith(p.reasons("gnss_none")[0]["message"])
    _, quality = p.check_outputs_complete()
    assert np.all(quality == 6)


def test_a_window_without_gnss_fails_with_gnss_none(process_sample):
    # the sample's antennas have no solution from 389433 to 389447 s
    p = process_sample(window=(389434.0, 389446.0))
    assert_fails_with(p, "gnss_none", 389434.0, 389446.0, tol=0.1)


@pytest.mark.parametrize("yaw_deg", [90.0, -45.0, 180.0])
def test_a_wrong_mounting_yaw_fails(process_sample, yaw_deg):
    p = process_sample({"imu": {"sensor_to_body_rpy_deg": [0.0, 0.0, yaw_deg]}})
    assert p.qc["verdict"] == "fail" and p.code == 1
    codes = {r["code"] for r in p.qc["reasons"] if r["severity"] == "fail"}
    assert codes & {"heading_course", "gnss_rejected", "nis_high"}, p.qc["reasons"]
    p.check_outputs_complete()


def test_gnss_sigmas_far_too_small_without_outlier_test_fail(process_sample):
    gnss = [{"file": f"ant{i}.pos", "format": "rtklib-pos", "name": f"ant{i}",
             "lever_arm_m": arm, "sd_m": [1e-4, 1e-4, 1e-4]}
            for i, arm in ((1, [1.0, 0.0, -1.45]), (2, [-0.9, -0.65, -1.45]),
                           (3, [-0.9, 0.65, -1.45]))]
    p = process_sample({"gnss": gnss, "processing": {"outlier_test": "none"}})
    assert_fails_with(p, "nis_high")
    assert p.reasons("sigma_gnss")[0]["severity"] == "warn"
    _, quality = p.check_outputs_complete()
    assert np.mean(quality == 6) > 0.9


# beyond the tactical grade's range (490 m/s^2, 1000 deg/s); the 1e6 m/s increment
# (1e8 m/s^2 at 100 Hz) is a spike too; only a number beyond any measurement (1e9 SI) is a
# damaged line the reader refuses
@pytest.mark.parametrize("column, value, sensor", [(4, "30.0", "accel"), (1, "-0.5", "gyro"),
                                                   (4, "1e6", "accel"), (3, "1e4", "gyro")])
def test_an_imu_spike_is_bridged_and_reported(process_sample, column, value, sensor):
    t_spike = 389250.0
    p = process_sample(imu_edit=set_column(t_spike, column, value))
    assert p.code == 0 and p.qc["verdict"] == "warn", p.qc["reasons"]
    (r,) = p.reasons("imu_spike")
    assert r["t0_s"] == r["t1_s"] == pytest.approx(t_spike) and sensor in r["message"]
    assert [x["code"] for x in p.qc["reasons"] if x["severity"] != "info"] == ["imu_spike"]
    p.check_outputs_complete()


@pytest.mark.parametrize("t0, length", [(389260.0, 60.0), (389260.0, 10.0), (389220.0, 2.0)])
def test_after_an_imu_gap_the_solution_restarts_and_warns(process_sample, t0, length):
    p = process_sample(imu_edit=drop_imu(t0, t0 + length))
    assert p.code == 0 and p.qc["verdict"] == "warn", p.qc["reasons"]
    (r,) = p.reasons("imu_gap")
    assert r["t0_s"] == pytest.approx(t0, abs=0.02)
    assert r["t1_s"] == pytest.approx(t0 + length, abs=0.02)
    (restart,) = p.summary["restarts"]
    assert restart["position"] == "gnss" and restart["attitude"] == "antennas"
    # the restarted solution is as good as the undamaged one: no rejections pile up
    assert not p.reasons("gnss_rejected") and not p.reasons("nis_high")
    traj, quality = p.check_outputs_complete()
    assert not np.any((traj.time_s > t0 + 1e-6) & (traj.time_s < t0 + length - 1e-6))


@pytest.mark.parametrize("engine", ["eskf", "seed-kalman"])
def test_short_pieces_between_imu_gaps_with_one_or_no_gnss_epoch_are_processed(
        process_sample, engine):
    # IMU left only in (t0 + 4.9, t0 + 5.5] (each antenna's one epoch: at .0, .2 and .45 s)
    # and in (t0 + 20.5, t0 + 20.9] (no GNSS epoch) before the record goes on at t0 + 30
    t0 = 389260.0
    keep = [(t0 + 4.9, t0 + 5.5), (t0 + 20.5, t0 + 20.9)]
    edit = lambda lines: [s for s in lines if not t0 < time_of(s) <= t0 + 30.0
                          or any(a < time_of(s) <= b for a, b in keep)]
    p = process_sample({"processing": {"engine": engine}}, imu_edit=edit)
    assert p.code == 0 and p.qc["verdict"] == "warn", p.qc["reasons"]
    assert len(p.reasons("imu_gap")) == 3 and len(p.summary["restarts"]) == 3
    traj, quality = p.check_outputs_complete()
    # the joined summary states the joined solution's figures, not the pieces' sums
    assert p.summary.get("n_epochs", len(traj)) == len(traj)


def test_the_rejection_thresholds_are_settings(process_sample):
    p = process_sample({"qc": {"rejection_warn_fraction": 0.0,
                               "rejection_fail_fraction": 0.0}})
    if p.summary["n_outliers"]:
        assert_fails_with(p, "gnss_rejected")
    else:
        assert p.qc["verdict"] == "pass"
