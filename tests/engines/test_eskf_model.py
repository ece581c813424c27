"""ESKF maths: exact discretisation, error dynamics and the observation models' Jacobians."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation

from gino.earth import C_ne, ecef_to_llh, llh_to_ecef
from gino.engines.eskf import measurements as meas
from gino.engines.eskf.kernels import apply_correction
from gino.engines.eskf.model import (ATT, BG, N_CORE, discretise_propagate, fill_F, fill_Qc,
                                     state_layout, van_loan)

POS_E = llh_to_ecef(np.array([0.79, 0.16, 210.0]))


LAYOUTS = {15: state_layout(False), 21: state_layout(True),
           24: state_layout(True, time_delay=True, nhc_boresight=True),
           25: state_layout(True, time_delay=True, nhc_boresight=True, nhc_compliance=True)}


def _model(nx, rng):
    F = np.zeros((nx, nx))
    Qc = np.zeros((nx, nx))
    C = Rotation.random(random_state=int(rng.integers(1 << 30))).as_matrix()
    fill_F(F, C, np.array([0.7, -1.3, -9.7]), np.array([0.2, -0.1, 0.35]), POS_E,
           1 / 3600, 1 / 1800, LAYOUTS[nx])
    fill_Qc(Qc, np.array([3e-9, 3e-6, 1e-15, 1e-13, 0.0, 0.0, 1e-8]), LAYOUTS[nx])
    A = rng.standard_normal((nx, nx))
    s = np.r_[[1.0] * 3, [0.1] * 3, [1e-3] * 3, [1e-5] * 3, [1e-3] * 3, [3e-4] * (nx - 15)]
    return F, Qc, (A @ A.T / nx) * np.outer(s, s), s


@pytest.mark.parametrize("nx", sorted(LAYOUTS))
@pytest.mark.parametrize("T", [0.005, 0.1, 1.0])
def test_series_discretisation_equals_van_loan_exponential(nx, T):
    F, Qc, P0, s = _model(nx, np.random.default_rng(nx + int(T * 1000)))
    Phi_ref, Qd_ref = van_loan(F, Qc, T)
    P_ref = Phi_ref @ P0 @ Phi_ref.T + Qd_ref
    P = P0.copy()
    Phi = np.zeros_like(P)
    discretise_propagate(F, Qc, T, P, Phi, np.zeros_like(P), np.zeros_like(P))
    scale = np.sqrt(np.outer(np.diag(P_ref), np.diag(P_ref)))
    assert np.max(np.abs(P - P_ref) / scale) < 1e-13
    assert np.max(np.abs(Phi - Phi_ref) * s[None, :] / s[:, None]) < 1e-13


def test_van_loan_of_gauss_markov_is_analytic():
    tau, sigma, T = 300.0, 2e-3, 7.0
    Phi, Qd = van_loan(np.array([[-1 / tau]]), np.array([[2 * sigma ** 2 / tau]]), T)
    assert_allclose(Phi[0, 0], math.exp(-T / tau), rtol=1e-14)
    assert_allclose(Qd[0, 0], sigma ** 2 * (1 - math.exp(-2 * T / tau)), rtol=1e-12)


def test_attitude_error_into_velocity_follows_specific_force():
    """phi about north with f = -g down gives dv_dot = -f x phi (a tilt feeds gravity in)."""
    F = np.zeros((15, 15))
    C_eb = np.eye(3)
    fill_F(F, C_eb, np.array([0.0, 0.0, -9.8]), np.zeros(3), POS_E, 0.0, 0.0, LAYOUTS[15])
    phi = np.array([1e-3, 0.0, 0.0])
    dv_dot = F[3:6, 6:9] @ phi
    assert_allclose(dv_dot, -np.cross([0.0, 0.0, -9.8], phi), atol=1e-15)
    assert_allclose(F[6:9, 9:12], -C_eb)


# --------------------------------------------------------------------- observation models
def _nominal(rng):
    r = POS_E.copy()
    v = np.array([12.0, -4.0, 1.5])
    q = Rotation.random(random_state=int(rng.integers(1 << 30))).as_quat()
    return r, v, q


def _perturbed(r, v, q, err, dx, lay):
    nav = np.concatenate([r, v, q])
    e = err.copy()
    apply_correction(nav, e, dx, lay)
    return nav[0:3], nav[3:6], nav[6:10], e


PAYLOADS = {
    meas.GNSS_POS: lambda r: np.r_[r + [1.0, -2.0, 0.5], 0.02, 0.02, 0.05, 0.3, -0.4, -1.2],
    meas.GNSS_VEL: lambda r: np.r_[3.0, 1.0, -0.2, 0.05, 0.05, 0.1, 0.3, -0.4, -1.2, 0.12],
    meas.ATTITUDE: None,   # built from the nominal attitude (the model is small-angle)
    meas.ZUPT: lambda r: np.r_[0.01, np.zeros(9)],
    meas.ZARU: lambda r: np.r_[1e-3, -2e-3, 5e-4, 1e-4, 2e-4, 1e-4, np.zeros(4)],
    meas.NHC: lambda r: np.r_[0.1, 0.1, np.zeros(8)],
}


@pytest.mark.parametrize("kind", sorted(PAYLOADS), ids=lambda k: meas.TYPE_NAMES[k])
@pytest.mark.parametrize("nx", sorted(LAYOUTS))
def test_observation_jacobian_matches_finite_differences(kind, nx):
    """y(est) - y(true) = H dx, with true = est corrected by dx (the feedback rule)."""
    rng = np.random.default_rng(100 + kind + nx)
    lay = LAYOUTS[nx]
    r, v, q = _nominal(rng)
    err = np.zeros(nx)
    err[BG:BG + 6] = [1e-5, -2e-5, 3e-5, 1e-3, 2e-3, -1e-3]
    if lay.td >= 0:
        err[lay.td] = 0.2
        err[lay.nb:lay.nb + 2] = [0.01, -0.02]
    if lay.nc >= 0:
        err[lay.nc] = -0.0056      # the drive's 0.32 deg per m/s^2
    w_b = np.array([0.05, -0.2, 0.3])
    f_b = np.array([0.4, -0.3, -9.7])
    if kind == meas.ATTITUDE:
        llh = ecef_to_llh(r)
        C_nb = C_ne(llh[0], llh[1]) @ Rotation.from_quat(q).as_matrix()
        rot = Rotation.from_rotvec([1e-4, -2e-4, 3e-4]) * Rotation.from_matrix(C_nb)
        pay = np.r_[rot.as_rotvec(), 1e-6, 2e-6, 3e-6, 1e-7, 0.0, -2e-7]
    else:
        pay = PAYLOADS[kind](r)
    y0, H, R = meas.model(kind, pay, 0.0, r, v, q, w_b, f_b, err, lay)
    assert R.shape == (y0.size, y0.size) and np.all(np.linalg.eigvalsh(R) > 0)
    scales = np.r_[[0.1] * 3, [0.01] * 3, [1e-4] * 3, [1e-6] * 3, [1e-4] * 3,
                   [1e-5] * (nx - N_CORE)]
    for j in range(nx):
        dx = np.zeros(nx)
        dx[j] = scales[j]
        r1, v1, q1, e1 = _perturbed(r, v, q, err, dx, lay)
        y1, _, _ = meas.model(kind, pay, 0.0, r1, v1, q1, w_b, f_b, e1, lay)
        assert_allclose(y0 - y1, H[:, j] * scales[j], atol=1e-3 * scales[j] * max(
            1.0, np.abs(H[:, j]).max()) + 1e-12, err_msg=f"state {j}")


def test_gnss_position_carries_lever_arm_and_time_offset():
    rng = np.random.default_rng(7)
    r, v, q = _nominal(rng)
    lever = np.array([0.3, -0.4, -1.2])
    C_eb = Rotation.from_quat(q).as_matrix()
    tau = 0.004
    antenna = r + C_eb @ lever - v * tau
    pay = np.r_[antenna, 0.02, 0.02, 0.05, lever, 0.0]
    y, _, _ = meas.model(meas.GNSS_POS, pay, tau, r, v, q, np.zeros(3), np.zeros(3), np.zeros(15),
                          LAYOUTS[15])
    assert_allclose(y, 0.0, atol=1e-6)
    llh = ecef_to_llh(r)
    pay[0:3] += C_ne(llh[0], llh[1]).T @ np.array([0.1, 0.0, 0.0])
    y, _, _ = meas.model(meas.GNSS_POS, pay, tau, r, v, q, np.zeros(3), np.zeros(3), np.zeros(15),
                          LAYOUTS[15])
    assert_allclose(y, [0.1, 0.0, 0.0], atol=1e-6)


def test_zaru_innovation_is_the_gyro_bias_at_rest():
    rng = np.random.default_rng(8)
    r, _, q = _nominal(rng)
    C_be = Rotation.from_quat(q).as_matrix().T
    w_ie_b = C_be @ np.array([0.0, 0.0, 7.292115e-5])
    bias = np.array([2e-5, -1e-5, 3e-5])
    pay = np.r_[w_ie_b + bias, 1e-5, 1e-5, 1e-5, np.zeros(4)]
    y, H, _ = meas.model(meas.ZARU, pay, 0.0, r, np.zeros(3), q, np.zeros(3), np.zeros(3),
                         np.zeros(15), LAYOUTS[15])
    assert_allclose(y, bias, atol=1e-15)
    assert_allclose(H[:, BG:BG + 3], np.eye(3))
    assert np.abs(H[:, ATT:ATT + 3]).max() < 1e-4


def test_schedule_is_time_sorted_and_gates_only_tested_kinds():
    parts = [(np.array([2.0, 4.0]), meas.GNSS_POS, np.ones((2, 10)), "ant1"),
             (np.array([1.0, 3.0]), meas.NHC, np.ones((2, 2)), "nhc"),
             (np.array([2.5]), meas.ZUPT, np.ones((1, 1)), "zupt")]
    s = meas.build_schedule(parts, alpha=1e-3)
    assert_allclose(s.time_s, [1.0, 2.0, 2.5, 3.0, 4.0])
    assert s.source == ("nhc", "ant1", "zupt", "nhc", "ant1")
    assert_allclose(s.gate[s.kind == meas.NHC], 0.0)
    assert_allclose(s.gate[s.kind == meas.GNSS_POS], 16.266, rtol=1e-4)
    assert_allclose(s.gate[s.kind == meas.ZUPT], 16.266, rtol=1e-4)
    assert np.all(meas.build_schedule(parts, alpha=None).gate == 0.0)
