"""Lever-arm and boresight calibration against a known trajectory."""

import numpy as np
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation

from gino.alignment.boresight import calibrate, calibrated_run_data
from gino.earth import ecef_to_llh
from gino.rotation import rpy_to_dcm
from gino.runfile import parse_run
from gino.types import Trajectory
from gino.units import DEG

from ._synthetic import Circle

LEVERS = [np.array([1.1, 0.0, -1.5]), np.array([-0.7, 0.8, -1.5]), np.array([-0.7, -0.8, -1.4])]


def _truth(car, t, sd_pos=0.003, sd_att=0.02 * DEG):
    q = Rotation.from_matrix(car.C_nb(t)).as_quat()
    n = t.size
    return Trajectory(time_s=t, llh=ecef_to_llh(car.pos_e(t)), vel_n=car.vel_n(t), q_nb=q,
                      sd_ned_m=np.full((n, 3), sd_pos), sd_rpy_rad=np.full((n, 3), sd_att))


def _setup(seed=4):
    rng = np.random.default_rng(seed)
    car = Circle(turn=0.05)
    tg = 200.0 + np.arange(0.0, 120.0, 0.2)
    ants = [car.antenna(rng, lv, tg, sd_h=0.008, sd_v=0.016, name=f"ant{j + 1}")
            for j, lv in enumerate(LEVERS)]
    return car, ants, _truth(car, 200.0 + np.arange(-1.0, 121.0, 0.1))


def test_lever_arms_are_recovered_with_honest_sigma():
    car, ants, traj = _setup()
    cal = calibrate(ants, traj)
    err = cal.lever_arm_b - np.array(LEVERS)
    assert np.all(np.abs(err) < 4 * cal.sd_lever_arm_m), (err, cal.sd_lever_arm_m)
    assert np.all(cal.sd_lever_arm_m < 0.003)
    assert np.all(cal.n_epochs == 600)
    assert np.all(cal.rms_residual_m < 0.02)


def test_boresight_between_surveyed_antenna_frame_and_imu():
    car, ants, traj = _setup()
    C_bv = rpy_to_dcm(np.array([0.4, -0.8, 2.5]) * DEG)
    antenna_v = [C_bv.T @ lv for lv in LEVERS]
    cal = calibrate(ants, traj, antenna_v=antenna_v)
    theta = Rotation.from_matrix(cal.C_bv @ C_bv.T).as_rotvec()
    assert np.all(np.abs(theta) < 4 * cal.sd_boresight_rpy_rad.max())
    assert np.all(cal.sd_boresight_rpy_rad < 0.05 * DEG)
    assert_allclose(np.degrees(cal.boresight_rpy_rad), [0.4, -0.8, 2.5], atol=0.1)
    d = cal.to_dict()
    assert len(d["antennas"]) == 3 and len(d["vehicle_to_body_rpy_deg"]) == 3


def test_calibration_is_written_into_a_valid_run():
    car, ants, traj = _setup()
    cal = calibrate(ants, traj, antenna_v=[lv + 0.0 for lv in LEVERS])
    run = parse_run({"imu": {"file": "imu.txt"},
                     "gnss": [{"file": f"a{j}.pos"} for j in range(3)],
                     "alignment": {"method": "antennas",
                                   "antenna_b": [lv.tolist() for lv in LEVERS]}})
    data = calibrated_run_data(run.data, cal)
    again = parse_run(data)
    assert_allclose([g.lever_arm_m for g in again.gnss], cal.lever_arm_b, atol=1e-4)
    assert_allclose(again.alignment.vehicle_to_body_rpy_deg,
                    np.degrees(cal.boresight_rpy_rad), atol=1e-5)
    assert run.data["gnss"][0]["lever_arm_m"] == [0.0, 0.0, 0.0]    # the input is untouched


def test_boresight_from_the_imu_without_a_trajectory():
    from gino.alignment.boresight_imu import calibrate_from_imu
    from gino.pipeline import RunInputs
    from gino.simulate import simulate_mmv
    sim = simulate_mmv(300.0, grade="tactical", antennas=3, seed=3, static_start_s=40.0,
                       static_end_s=20.0)
    lev = np.array([g.lever_arm_b for g in sim.gnss])
    c = lev.mean(axis=0)
    C_bv = rpy_to_dcm(np.array([0.5, -0.7, 2.0]) * DEG)
    antenna_v = (lev - c) @ C_bv + c                  # surveyed in a frame turned by C_bv^T
    cal = calibrate_from_imu(RunInputs(imu=sim.imu, gnss=sim.gnss,
                                       error_model=sim.error_model), antenna_v)
    theta = Rotation.from_matrix(cal.C_bv @ C_bv.T).as_rotvec()
    sd = cal.sd_boresight_rpy_rad
    # gravity fixes the tilt well; the yaw rests on the few accelerations of the run
    assert np.all(np.abs(theta) < 3 * sd.max()) and np.all(np.abs(theta[:2]) < 0.3 * DEG)
    assert sd[0] < 2.0 * DEG and sd[1] < 2.0 * DEG and sd[2] > sd[0]
    assert_allclose(cal.lever_arm_b.mean(axis=0), c, atol=1e-9)    # the centroid is kept
    # the lever arms are the surveyed geometry turned by the boresight about its centroid
    assert_allclose(cal.lever_arm_b - c, (antenna_v - antenna_v.mean(axis=0)) @ cal.C_bv.T,
                    atol=1e-12)
