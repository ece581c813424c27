"""Every alignment method against the simulator's truth (gino.simulate)."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from ._synthetic import fake_run
from gino.alignment import align, three_antenna_attitude
from gino.earth import OMEGA_E, ned_error
from gino.pipeline import RunInputs
from gino.rotation import wrap_pi
from gino.simulate import simulate_mmv, simulate_static
from gino.units import DEG


def _run(method, **kw):
    return fake_run({"method": method, **kw})


def _inputs(sim, gnss=None):
    return RunInputs(imu=sim.imu, gnss=sim.gnss if gnss is None else gnss,
                     error_model=sim.error_model, static_windows=())


@pytest.fixture(scope="module")
def static_nav():
    return simulate_static(300.0, grade="navigation", lat_deg=45.0, rpy_deg=(1.0, -2.0, 30.0),
                           seed=1, temperature_c=(20.0, 20.0, 900.0))


@pytest.fixture(scope="module")
def mmv3():
    return simulate_mmv(150.0, grade="tactical", antennas=3, seed=2, static_start_s=30.0,
                        static_end_s=10.0)


def test_static_coarse_error_is_the_sensor_error_over_g_and_earth_rate(static_nav):
    sim = static_nav
    rep = align(_inputs(sim), _run("static-coarse"))
    s = rep.initial
    truth_rpy = np.array([1.0, -2.0, 30.0]) * DEG
    err = wrap_pi(s.rpy_rad - truth_rpy)
    assert np.all(np.abs(err) < 3 * s.sd_rpy_rad), (np.degrees(err), np.degrees(s.sd_rpy_rad))
    # theory: the mean sensor errors of the window, in NED
    w, f = sim.imu.rates()
    w0, f0 = sim.imu_ideal.rates()
    C_nb = Rotation.from_quat(sim.truth.q_nb[0]).as_matrix()
    e_g = C_nb @ (w - w0).mean(axis=0)
    e_a = C_nb @ (f - f0).mean(axis=0)
    g = np.linalg.norm(f0.mean(axis=0))
    assert abs(err[2] - (-e_g[1] / (OMEGA_E * math.cos(45 * DEG)))) < 0.1 * abs(err[2]) + 1e-5
    # level-frame tilt errors: east accel error tilts about north (roll-like), north about east
    tilt = np.array([-e_a[1] / g, e_a[0] / g])
    E = np.array([[math.cos(truth_rpy[2]), -math.sin(truth_rpy[2])],
                  [math.sin(truth_rpy[2]), math.cos(truth_rpy[2])]])
    assert np.allclose(E @ err[:2], tilt, atol=0.2 * np.abs(tilt).max())
    assert 0.02 * DEG < s.sd_rpy_rad[2] < 0.2 * DEG
    assert np.all(np.abs(ned_error(s.llh, sim.truth.llh[0])) < 0.1)


def test_three_antennas_on_the_simulated_vehicle(mmv3):
    sim = mmv3
    t_ant = sim.gnss[0].time_s
    idx = np.searchsorted(sim.truth.time_s, t_ant).clip(0, len(sim.truth) - 1)
    att = three_antenna_attitude(sim.gnss, sim.truth.time_s[idx])
    k = att.used
    assert k.mean() > 0.8
    C_est = Rotation.from_quat(att.q_nb[k])
    C_true = Rotation.from_quat(sim.truth.q_nb[idx[k]])
    err = wrap_pi(C_est.as_euler("ZYX")[:, ::-1] - C_true.as_euler("ZYX")[:, ::-1])
    sd = att.sd_rpy_rad[k]
    assert 0.1 * DEG < np.median(sd[:, 2]) < 0.5 * DEG
    ratio = np.sqrt(np.mean((err / sd) ** 2, axis=0))
    # half of the simulated RTK error is common to the antennas and cancels in the attitude
    assert np.all((ratio > 0.5) & (ratio < 1.3)), ratio


def test_align_antennas_and_kinematic_on_the_simulated_vehicle(mmv3):
    sim = mmv3
    rep = align(_inputs(sim), _run("antennas"))
    i = int(np.searchsorted(sim.truth.time_s, rep.initial.time_s))
    theta = (Rotation.from_quat(rep.initial.q_nb)
             * Rotation.from_quat(sim.truth.q_nb[i]).inv()).as_rotvec()
    assert np.all(np.abs(theta) < 4 * rep.initial.sd_rpy_rad.max())
    assert np.all(np.abs(ned_error(rep.initial.llh, sim.truth.llh[i])) < 0.1)


def test_kinematic_on_a_simulated_one_antenna_run():
    sim = simulate_mmv(150.0, grade="tactical", antennas=1, seed=5, static_start_s=30.0,
                       static_end_s=10.0, mount_rpy_deg=(0.0, 0.0, 0.0))
    rep = align(_inputs(sim), _run("kinematic"))
    s = rep.initial
    i = int(np.searchsorted(sim.truth.time_s, s.time_s))
    err = wrap_pi(s.rpy_rad - sim.truth.rpy_rad[i])
    assert np.all(np.abs(err) < 3 * s.sd_rpy_rad), (np.degrees(err), np.degrees(s.sd_rpy_rad))
    assert s.sd_rpy_rad[2] < 1.0 * DEG
    assert np.all(np.abs(s.vel_n - sim.truth.vel_n[i]) < 0.1)
