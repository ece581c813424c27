"""Closed-form ECEF mechanization against analytic cases and simulated truth."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

from gino.earth import OMEGA_E, ned_error
from gino.errors import InputError
from gino.mechanization import (coriolis_step_kernel, coriolis_transition, increments_kernel,
                                initial_ecef, mechanize, navigation_state_kernel, q_eb_kernel,
                                q_ib_kernel, strapdown_step_kernel)
from gino.simulate import simulate_mmv, simulate_static
from gino.types import ImuData, InitialState


def _initial(truth, index=0, time_s=None):
    z = np.zeros(3)
    return InitialState(truth.time_s[index] if time_s is None else time_s, truth.llh[index],
                        truth.vel_n[index], truth.q_nb[index], z, z, z)


def _errors(traj, truth):
    """Max horizontal, vertical (m) and attitude (deg) error at the common epochs."""
    idx = np.searchsorted(truth.time_s, traj.time_s)
    assert_allclose(truth.time_s[idx], traj.time_s, atol=1e-9)
    e = ned_error(traj.llh, truth.llh[idx])
    att = (Rotation.from_quat(traj.q_nb) * Rotation.from_quat(truth.q_nb[idx]).inv()).magnitude()
    return (float(np.hypot(e[:, 0], e[:, 1]).max()), float(np.abs(e[:, 2]).max()),
            float(np.degrees(att.max())))


def test_perfect_stationary_imu_at_45N_drifts_less_than_1mm_in_one_hour():
    sim = simulate_static(3600.0, imu_rate_hz=100.0, grade=None, lat_deg=45.0, lon_deg=9.0,
                          h_m=200.0, rpy_deg=(2.0, -1.5, 30.0), antennas=0)
    traj = mechanize(sim.imu, _initial(sim.truth))
    hor, ver, att = _errors(traj, sim.truth)
    assert len(traj) == len(sim.truth)
    assert hor < 1e-3 and ver < 1e-3
    assert att < 1e-6
    assert np.abs(traj.vel_n).max() < 1e-6


def test_noise_free_mmv_with_coning_and_sculling_matches_truth(ideal_mmv):
    traj = mechanize(ideal_mmv.imu, _initial(ideal_mmv.truth), compensate=True)
    hor, ver, att = _errors(traj, ideal_mmv.truth)
    assert ideal_mmv.info["scenario"]["distance_m"] > 4000
    assert hor < 0.05
    assert att < 0.001


def test_rate_data_give_the_same_solution_as_increments(ideal_mmv):
    rates = ideal_mmv.imu.as_kind("rate")
    a = mechanize(ideal_mmv.imu.select(slice(0, 20000)), _initial(ideal_mmv.truth))
    b = mechanize(rates.select(slice(0, 20000)), _initial(ideal_mmv.truth))
    assert_allclose(a.llh[:, 2], b.llh[:, 2], atol=1e-9)
    assert_allclose(a.q_nb, b.q_nb, atol=1e-12)


def test_plain_closed_form_error_shrinks_as_the_rate_rises():
    errs = []
    for rate in (50.0, 100.0, 200.0):
        sim = simulate_mmv(300.0, imu_rate_hz=rate, grade=None, seed=2, static_start_s=30.0,
                           static_end_s=20.0, antennas=0)
        errs.append(_errors(mechanize(sim.imu, _initial(sim.truth), compensate=False),
                            sim.truth))
    hor = [e[0] for e in errs]
    att = [e[2] for e in errs]
    assert hor[0] > 2.0 * hor[1] > 4.0 * hor[2] > 0
    assert att[0] > 2.0 * att[1] > 4.0 * att[2] > 0


def test_start_between_samples_is_pro_rated(ideal_mmv):
    truth = ideal_mmv.truth
    # the vehicle stands still for 60 s: the state half a sample later is the same
    t0 = truth.time_s[100] + 0.005
    traj = mechanize(ideal_mmv.imu.select(slice(0, 3000)), _initial(truth, 100, t0))
    assert traj.time_s[0] == t0
    assert traj.time_s[1] == truth.time_s[101]
    hor, ver, att = _errors(traj.select(slice(1, None)), truth)
    assert hor < 1e-6 and ver < 1e-6 and att < 1e-8


def test_initial_epoch_outside_the_record_is_refused(ideal_mmv):
    imu = ideal_mmv.imu.select(slice(0, 100))
    with pytest.raises(InputError, match="before the IMU record"):
        mechanize(imu, _initial(ideal_mmv.truth, 0, imu.time_s[0] - 1.0))
    with pytest.raises(InputError, match="at or after the last IMU sample"):
        mechanize(imu, _initial(ideal_mmv.truth, 0, imu.time_s[-1]))


def test_coriolis_closed_form_matches_numerical_integration():
    pos = np.array([4.4e6, 0.7e6, 4.5e6])
    vel = np.array([12.0, -7.0, 3.0])
    acc = np.array([0.3, -0.2, 0.1])
    w = np.array([0.0, 0.0, OMEGA_E])
    for dt in (0.01, 1.0, 300.0):
        p, v = coriolis_step_kernel(pos, vel, acc, dt)

        def rhs(_t, y):
            return np.concatenate([y[3:], acc - 2.0 * np.cross(w, y[3:])])

        sol = solve_ivp(rhs, (0.0, dt), np.concatenate([pos, vel]) - np.r_[pos, 0, 0, 0],
                        rtol=1e-12, atol=1e-12)
        assert_allclose(p - pos, sol.y[:3, -1], atol=1e-9 * max(1.0, dt))
        assert_allclose(v, sol.y[3:, -1], atol=1e-10 * max(1.0, dt))
        F, G = coriolis_transition(dt)
        y = F @ np.r_[pos, vel] + G @ acc
        assert_allclose(y[:3], p, rtol=0, atol=1e-8)
        assert_allclose(y[3:], v, rtol=0, atol=1e-12)
    with pytest.raises(InputError, match="dt must be a positive"):
        coriolis_transition(0.0)


def test_quaternion_step_is_exact_for_a_constant_rate():
    w = np.array([0.3, -0.2, 0.5])
    dt = 0.01
    q = np.array([0.0, 0.0, 0.0, 1.0])
    pos = np.array([6378137.0, 0.0, 0.0])
    vel = np.zeros(3)
    for _ in range(1000):
        dphi, dv = increments_kernel(w * dt, np.zeros(3), w * dt, np.zeros(3), True)
        pos, vel, q = strapdown_step_kernel(pos, vel, q, 0.0, dphi, dv, dt)
    expected = Rotation.from_rotvec(w * 10.0).as_quat()
    assert_allclose(np.sign(q[3]) * q, np.sign(expected[3]) * expected, atol=1e-12)


def test_q_eb_and_q_ib_are_inverse_and_follow_the_earth_rotation():
    q_ib = Rotation.from_euler("xyz", [0.1, 0.2, 0.3]).as_quat()
    t = 3600.0
    q_eb = q_eb_kernel(q_ib, t)
    assert_allclose(q_ib_kernel(q_eb, t), q_ib, atol=1e-15)
    expected = Rotation.from_rotvec([0, 0, -OMEGA_E * t]) * Rotation.from_quat(q_ib)
    assert_allclose(Rotation.from_quat(q_eb).as_matrix(), expected.as_matrix(), atol=1e-14)


def test_initial_ecef_round_trips_the_navigation_state():
    z = np.zeros(3)
    init = InitialState(0.0, [math.radians(-33.0), math.radians(151.0), 40.0], [3.0, -4.0, 0.5],
                        Rotation.from_euler("ZYX", [1.0, 0.05, -0.02]).as_quat(), z, z, z)
    pos, vel, q_eb = initial_ecef(init)
    llh, vel_n, q_nb = navigation_state_kernel(pos, vel, q_eb, 0.0)
    assert_allclose(llh[:2], init.llh[:2], atol=1e-14)
    assert_allclose(llh[2], init.llh[2], atol=1e-8)
    assert_allclose(vel_n, init.vel_n, atol=1e-14)
    assert_allclose(np.sign(q_nb[3]) * q_nb, np.sign(init.q_nb[3]) * init.q_nb, atol=1e-14)


def test_progress_is_reported_and_a_stop_request_cancels(ideal_mmv):
    from gino.errors import Cancelled

    seen = []
    mechanize(ideal_mmv.imu, _initial(ideal_mmv.truth), block=10_000,
              progress=lambda f, msg: seen.append(f))
    assert seen == sorted(seen) and seen[-1] == 1.0 and len(seen) >= 6
    with pytest.raises(Cancelled):
        mechanize(ideal_mmv.imu, _initial(ideal_mmv.truth), should_stop=lambda: True)


@pytest.mark.parametrize("kind", ["rate", "increment"])
def test_derived_imu_arrays_are_read_only_like_the_stored_ones(kind):
    """numba compiles a kernel again for every mix of read-only and writable arguments: the
    rates and increments of any IMU file must reach the kernels with one set of flags, or
    the first real run after the sample compiles the engine's kernels a second time."""
    n = 5
    imu = ImuData(time_s=np.arange(n) * 0.01, gyro=np.full((n, 3), 0.1),
                  accel=np.full((n, 3), 9.8), kind=kind)
    for arr in (*imu.rates(), *imu.increments()):
        assert not arr.flags.writeable
    derived = imu.increments()[0] if kind == "rate" else imu.rates()[0]
    assert_allclose(derived, np.full((n, 3), 0.1 * 0.01 if kind == "rate" else 0.1 / 0.01))
