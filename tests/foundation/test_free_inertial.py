"""The free-inertial engine: solution and its propagated σ."""

import numpy as np
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation

from gino.earth import ned_error
from gino.engines.free_inertial import FreeInertialOptions, run
from gino.grades import load_grade
from gino.mechanization import mechanize
from gino.pipeline import RunInputs
from gino.simulate import simulate_mmv
from gino.types import InitialState

# the tactical grade without the errors the 21-state model does not describe
MODELLED = load_grade("tactical").replace(
    gyro_misalignment_rad=0.0, accel_misalignment_rad=0.0, gyro_quantization_rad=0.0,
    accel_quantization_mps=0.0, gyro_temp_coeff_rps_per_c=0.0,
    accel_temp_coeff_mps2_per_c=0.0, outlier_rate_hz=0.0)


def _initial(truth, sd_pos=1e-3, sd_vel=1e-3, sd_att=1e-5):
    return InitialState(truth.time_s[0], truth.llh[0], truth.vel_n[0], truth.q_nb[0],
                        np.full(3, sd_pos), np.full(3, sd_vel), np.full(3, sd_att))


def test_engine_returns_the_mechanization_with_growing_sigma(ideal_mmv):
    init = _initial(ideal_mmv.truth, sd_pos=0.05, sd_vel=0.02, sd_att=1e-4)
    res = run(RunInputs(ideal_mmv.imu, ideal_mmv.gnss, MODELLED), init,
              FreeInertialOptions(coning_sculling=True))
    traj = res.trajectory
    ref = mechanize(ideal_mmv.imu, init)
    assert res.engine == "free-inertial"
    assert_allclose(traj.llh, ref.llh, rtol=0, atol=0)
    assert_allclose(traj.sd_ned_m[0], 0.05, rtol=1e-6)
    assert_allclose(traj.sd_rpy_rad[0], 1e-4, rtol=1e-6)
    horizontal = np.hypot(traj.sd_ned_m[:, 0], traj.sd_ned_m[:, 1])
    assert horizontal[-1] > 100.0 * horizontal[0]
    assert np.all(np.diff(traj.sd_ned_m[:, 2]) >= -1e-9)
    assert res.summary["end_sd_ned_m"][2] == traj.sd_ned_m[-1, 2]


def test_propagated_sigma_is_consistent_with_the_actual_drift():
    z_pos, z_att = [], []
    for seed in range(24):
        sim = simulate_mmv(200.0, imu_rate_hz=50.0, grade=MODELLED, seed=seed, antennas=0,
                           static_start_s=60.0, static_end_s=30.0)
        truth = sim.truth
        traj = run(RunInputs(sim.imu, (), MODELLED), _initial(truth),
                   FreeInertialOptions()).trajectory
        e = ned_error(traj.llh[-1], truth.llh[-1])
        att = (Rotation.from_quat(traj.q_nb[-1]) * Rotation.from_quat(truth.q_nb[-1]).inv())
        z_pos.append(e / traj.sd_ned_m[-1])
        z_att.append(att.as_rotvec() / traj.sd_rpy_rad[-1])
    for z in (np.array(z_pos), np.array(z_att)):
        rms = np.sqrt(np.mean(z ** 2, axis=0))
        assert np.all((rms > 0.6) & (rms < 1.6)), rms
