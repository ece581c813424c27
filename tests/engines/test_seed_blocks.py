"""The block-wise parts of seed-kalman give the same numbers as the one-pass ones."""

import numpy as np
from numpy.testing import assert_allclose, assert_array_equal

from gino.engines.thesis import attitude_filter, filter_steps, kalman
from gino.engines.thesis.bundles import AttitudeNoise, AttitudePrior, GyroEpochs
from gino.earth import ecef_to_llh, ned_error
from gino.engines.thesis.inputs import (AttitudeObs, ForceRows, antenna_attitude_obs,
                                        epochs_from_imu, specific_force)
from gino.engines.thesis.model import gyro_design
from gino.engines.thesis.params import seed_params
from gino.engines.thesis.result import PositionSolution, SolutionRows, solution_trajectory
from gino.pipeline import RunInputs
from gino.simulate import simulate_mmv
from gino.types import InitialState


# q_omega, sd_gyro_bias, tau_gyro_bias and [q_scale, q_misalignment] (s) of the turn noise
NOISE = AttitudeNoise(1e-6, 1e-5, 300.0, np.array([1e-5, 1e-4]))


def _attitude_forward(n_ep, rng):
    dt = np.full(n_ep, 0.01)
    omega = rng.normal(0.0, 0.05, (n_ep, 3))
    P0 = np.diag(np.r_[np.full(3, 1e-4), np.full(3, 1e-2), np.full(3, 1e-8)])
    prior = AttitudePrior(np.array([0.0, 0.0, 0.0, 1.0]), omega[0], P0)
    ep = GyroEpochs(dt, omega, np.r_[np.ones(n_ep - 1, bool), False])
    fwd = attitude_filter.AttitudeForward(ep, prior, NOISE, np.eye(3) * 1e-6, gyro_design(),
                                          AttitudeObs.empty(), 0.0)
    filt, cov, _ = fwd.run(checkpoints=True)
    return dt, filt, cov, fwd


def _run(sim):
    """The true initial state (survey-grade sigmas), the inputs and seed-kalman's defaults."""
    tr = sim.truth
    init = InitialState(time_s=tr.time_s[0], llh=tr.llh[0], vel_n=tr.vel_n[0], q_nb=tr.q_nb[0],
                        sd_ned_m=np.array([0.02, 0.02, 0.04]), sd_vel_ned_mps=np.full(3, 0.01),
                        sd_rpy_rad=np.radians([0.05, 0.05, 0.3]))
    inputs = RunInputs(imu=sim.imu, gnss=sim.gnss, error_model=sim.error_model)
    return init, inputs, kalman.ENGINE.options.from_table({}, "processing")


def test_smoother_with_overlapped_gains_equals_the_sequential_one(monkeypatch):
    rng = np.random.default_rng(3)
    monkeypatch.setattr(filter_steps, "SMOOTH_BLOCK", 128)
    dt, filt, cov_f, fwd = _attitude_forward(1000, rng)
    results = []
    for cores in (1, 2):
        monkeypatch.setattr(filter_steps, "_usable_cores", lambda: cores)
        smooth, cov = attitude_filter.attitude_smooth(dt, filt, fwd, NOISE)
        results.append((*smooth, cov))
    for serial, overlapped in zip(*results):
        assert_array_equal(serial, overlapped)
    # the smoother moved the forward solution and did not grow its attitude sigma
    assert np.abs(results[0][0] - filt.q).max() > 1e-9
    assert np.all(results[0][3][:, 2, 2] <= cov_f[:, 2, 2] * (1.0 + 1e-9))


def test_filtering_blocks_again_from_checkpoints_equals_keeping_every_covariance(
        monkeypatch):
    # one block holds every epoch's covariance, as the filters did before checkpoints;
    # blocks of 100 epochs keep a checkpoint each and are filtered again for the smoother
    sim = simulate_mmv(75.0, imu_rate_hz=50.0, seed=5, static_start_s=10.0, static_end_s=5.0)
    init, inputs, opts = _run(sim)
    results = []
    for block in (10 ** 9, 100):
        monkeypatch.setattr(filter_steps, "SMOOTH_BLOCK", block)
        results.append(kalman.run(inputs, init, opts))
    whole, blocks = results
    for name in ("trajectory", "forward"):
        a, b = getattr(whole, name), getattr(blocks, name)
        for field in ("llh", "vel_n", "q_nb", "sd_ned_m", "sd_vel_ned_mps", "sd_rpy_rad"):
            assert_array_equal(getattr(a, field), getattr(b, field))
    for key, value in whole.series.items():
        assert_array_equal(value, blocks.series[key])
    assert [o.time_s for o in whole.outliers] == [o.time_s for o in blocks.outliers]
    # the smoother did something: the smoothed and forward solutions differ
    step = round(1.0 / float(np.median(np.diff(whole.trajectory.time_s))))
    assert np.abs(whole.trajectory.llh[::step] - whole.forward.llh).max() > 1e-10


def test_specific_force_computed_by_blocks_equals_all_at_once():
    # the position filter and its smoother compute each block's specific force
    # (ForceRows) instead of keeping every epoch's
    sim = simulate_mmv(75.0, imu_rate_hz=50.0, seed=4, static_start_s=5.0, static_end_s=5.0)
    ep = epochs_from_imu(sim.imu, sim.truth.time_s[0])
    n = ep.time_s.size
    rng = np.random.default_rng(4)
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    omega = rng.normal(0.0, 0.1, (n, 3))
    cov = np.broadcast_to(np.diag([1e-6, 2e-6, 3e-6]), (n, 3, 3)).copy()
    whole = specific_force(ep, q, omega, cov, 1e-4)
    rows = ForceRows(ep, q, omega, cov, 1e-4)
    blocks = [rows(max(k1 - 97, 0), k1) for k1 in range(n, 0, -97)][::-1]
    for a, b in zip(whole, zip(*blocks)):
        assert_array_equal(a, np.concatenate(b))
    # a_m is C_eb f_b: its norm is that of the measured specific force
    assert_allclose(np.linalg.norm(whole[0], axis=1),
                    np.linalg.norm(ep.dv_b / ep.dt_s[:, None], axis=1), rtol=1e-12)


def test_smoothed_covariances_spread_block_by_block_equal_the_whole_array_conversion(
        monkeypatch):
    # the position smoother hands each block's covariances and forward positions to
    # SolutionRows (trajectory and separation rows) instead of keeping every epoch's;
    # collected into whole arrays and converted at once they give the same bytes
    monkeypatch.setattr(filter_steps, "SMOOTH_BLOCK", 100)
    sim = simulate_mmv(75.0, imu_rate_hz=50.0, seed=6, static_start_s=10.0, static_end_s=5.0)
    init, inputs, opts = _run(sim)
    ep = epochs_from_imu(sim.imu, init.time_s)
    p = seed_params(sim.error_model, opts, float(np.median(ep.dt_s)))
    att, _, _ = kalman.kalman_attitude(ep, init, p, antenna_attitude_obs(inputs, ep, opts),
                                       True)
    consider = np.linspace(1e-6, 9e-6, 9)
    n = ep.time_s.size
    rows = SolutionRows(ep, att, consider)
    whole_cov = (np.full((n, 3, 3), np.nan), np.full((n, 3, 3), np.nan))
    forward_llh = []
    blocks = []

    def smoothed(k0, k1, state, cov_pos, cov_vel, forward_pos):
        blocks.append(k1 - k0)
        whole_cov[0][k0:k1] = cov_pos
        whole_cov[1][k0:k1] = cov_vel
        rows(k0, k1, state, cov_pos, cov_vel, forward_pos)

    def with_forward(pos_fwd):
        forward_llh.append(ecef_to_llh(pos_fwd.state[:, 0:3]))

    pos, _ = kalman.kalman_position(ep, init, p, sim.gnss, att, True, with_forward, smoothed)
    assert pos.cov_pos is None and max(blocks) == 100 and sum(blocks) == n
    whole = solution_trajectory(ep, att, PositionSolution(pos.state, *whole_cov), "x",
                                consider)
    by_blocks = rows.trajectory("x")
    for field in ("time_s", "llh", "vel_n", "q_nb", "sd_ned_m", "sd_vel_ned_mps",
                  "sd_rpy_rad"):
        assert_array_equal(getattr(by_blocks, field), getattr(whole, field))
    assert_array_equal(rows.separation, ned_error(forward_llh[0], whole.llh))
    # the smoother moved the position: the separation is not zero
    assert np.abs(rows.separation).max() > 1e-4
