"""Kinematic alignment on the real rtklibexplorer drive (consumer MEMS IMU, u-blox RTK)."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from gino.alignment import align, straight_stretches
from gino.errors import AlignmentError
from gino.pipeline import load_inputs
from gino.runfile import parse_run

# PROVENANCE: misalignment rpy [180, 0, 180] + [0, -6.79, 5.35] deg maps body to sensor; the
# run file wants C_bs, its transpose, as roll, pitch, yaw
SENSOR_TO_BODY_RPY_DEG = [-179.364, 6.760, 185.388]


def _run_dict(folder, alignment):
    return {
        "imu": {"file": str(folder / "DERIVED_imu_1934_gpst_si.csv"), "format": "csv",
                "kind": "rate", "grade": "mems", "sensor_to_body_rpy_deg": SENSOR_TO_BODY_RPY_DEG,
                "csv": {"columns": ["time", "ax", "ay", "az", "gx", "gy", "gz"],
                        "delimiter": ",", "time_format": "unix-gpst"}},
        "gnss": [{"file": str(folder / "gnss_1934_sf.pos"), "format": "rtklib-pos",
                  "lever_arm_m": [0.0, -0.05, 0.0]}],
        "alignment": alignment,
    }


@pytest.fixture(scope="module")
def drive(shared_data):
    folder = shared_data / "rtklibexplorer_gnss_imu" / "drive_0708"
    run = parse_run(_run_dict(folder, {"method": "kinematic"}))
    inputs = load_inputs(run)
    return inputs, align(inputs, run)


def test_static_start_of_the_mems_drive_refuses_heading(drive, shared_data):
    inputs, _ = drive
    run = parse_run(_run_dict(shared_data / "rtklibexplorer_gnss_imu" / "drive_0708",
                              {"method": "static-coarse"}))
    with pytest.raises(AlignmentError, match="cannot determine the heading.*kinematic"):
        align(inputs, run)


def _course_deg(g, t):
    v = g.vel_ned_mps
    return np.degrees(np.arctan2(np.interp(t, g.time_s, v[:, 1]), np.interp(t, g.time_s, v[:, 0])))


def _diff_deg(a, b):
    return (a - b + 180.0) % 360.0 - 180.0


def test_heading_matches_the_course_of_the_first_straight_stretch(drive):
    inputs, rep = drive
    g = inputs.gnss[0]
    d = rep.to_dict()
    assert d["method"] == "kinematic"
    t0, t1 = rep.window
    course = _course_deg(g, np.linspace(t0, t1, 20))
    assert np.all(np.abs(_diff_deg(d["heading_deg"], course)) < 2.0)
    # a car on a road, IMU axes turned to the vehicle's by the mounting rotation
    assert abs(d["roll_deg"]) < 3.0 and abs(d["pitch_deg"]) < 3.0
    assert d["sd_heading_deg"] < 1.0 and d["sd_roll_deg"] < 1.0
    assert 5.0 < d["details"]["mean_speed_mps"] < 17.0


def test_gyro_carried_heading_meets_the_next_straight_stretch(drive):
    # the frames are right if the heading carried through the next turn (> 30 deg) by the gyros
    # (bias from the static start) still matches the GNSS course there
    inputs, rep = drive
    g = inputs.gnss[0]
    imu = inputs.imu
    t0 = rep.initial.time_s
    c0 = _course_deg(g, t0)
    nxt = [(g.time_s[a], g.time_s[b]) for a, b in straight_stretches(g.time_s, g.vel_ned_mps)
           if g.time_s[a] > t0 and abs(_diff_deg(_course_deg(g, g.time_s[a]), c0)) > 30.0]
    ta, tb = nxt[0]
    bias = np.radians(rep.details["gyro_bias_deg_s"])
    seg = imu.between(t0, tb)
    w, _ = seg.rates()
    steps = Rotation.from_rotvec((w[1:] - bias) * np.diff(seg.time_s)[:, None])
    q = Rotation.from_quat(rep.initial.q_nb)
    heading = [q.as_euler("ZYX")[0]]
    for s in steps:
        q = q * s
        heading.append(q.as_euler("ZYX")[0])
    k = (seg.time_s >= ta) & (seg.time_s <= tb)
    carried = np.degrees(np.array(heading)[k])
    assert np.all(np.abs(_diff_deg(carried, _course_deg(g, seg.time_s[k]))) < 2.0)
    assert tb - t0 < 120.0
