"""seed-batch's compiled assembly of the normal equations against a plain per-epoch
reference built from the model's generic pieces (transition, noise, design matrices and
``banded.add_*``), for runs shorter and longer than the number of parallel chunks; and the
first nominal attitude."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation

from gino.earth import llh_to_ecef
from gino.engines.thesis import attitude_batch, position_batch
from gino.engines.thesis import model as sm
from gino.engines.thesis.bundles import (AttitudeNoise, AttitudePrior, AttitudeStates,
                                         AttitudeWeights, ForceEpochs, GyroEpochs,
                                         NormalEquations, PositionNoise, PositionPrior,
                                         PositionWeights)
from gino.engines.thesis.inputs import AttitudeObs, GnssObs
from gino.engines.thesis.snooping import masked_weight
from gino.estimation import banded

Q_OMEGA, SD_BG, TAU_G, Q_ROT = 1e-6, 1e-5, 300.0, np.array([1e-5, 1e-4])
Q_ACCEL, SD_B, TAU_B = 1e-4, 1e-3, 1000.0


def _nan_equations(n, m):
    """Normal equations full of NaN: every block must be cleared before it is accumulated."""
    return NormalEquations(np.full((n, m, m), np.nan), np.full((n - 1, m, m), np.nan),
                           np.full((n, m), np.nan))


def _attitude_inputs(rng, n):
    dt = np.full(n, 0.01)
    omega_m = rng.normal(0.0, 0.1, (n, 3))
    w = omega_m + rng.normal(0.0, 1e-3, (n, 3))
    b = rng.normal(0.0, 1e-5, (n, 3))
    q = Rotation.from_rotvec(rng.normal(0.0, 0.3, (n, 3))).as_quat()
    has_next = np.r_[np.ones(n - 1, bool), False]
    obs_k = np.array([0, n // 2, n - 1], np.int64)
    obs_tau = np.array([0.0, 0.004, 0.0])
    obs_q = Rotation.from_rotvec(rng.normal(0.0, 0.3, (3, 3))).as_quat()
    obs_W = np.broadcast_to(np.diag([1e4, 2e4, 5e4]), (3, 3, 3)).copy()
    P0_inv = np.diag(rng.uniform(1.0, 1e4, 9))
    prior_q = Rotation.from_rotvec(rng.normal(0.0, 0.1, 3)).as_quat()
    # the normals read the weights, not the covariances of the prior and the observations
    obs = AttitudeObs(obs_k, obs_tau, np.zeros(3), obs_q, np.full((3, 3, 3), np.nan))
    return (GyroEpochs(dt, omega_m, has_next), AttitudeStates(q, w, b),
            AttitudePrior(prior_q, omega_m[0], np.full((9, 9), np.nan)),
            AttitudeWeights(P0_inv, 1e6, obs_W), AttitudeNoise(Q_OMEGA, SD_BG, TAU_G, Q_ROT),
            obs)


def _attitude_reference(n, args):
    ep, nominal, prior, weights, noise, obs = args
    dt, omega_m, has_next = ep
    q, w, b = nominal
    prior_q, prior_w, P0_inv, gyro_weight = prior.q, prior.omega, weights.prior, weights.gyro
    q_omega, sd_bg, tau_g, q_rot = noise
    obs_k, obs_tau, obs_q, obs_W = obs.k, obs.tau, obs.q_ib, weights.antenna
    D, L, r = np.zeros((n, 9, 9)), np.zeros((n - 1, 9, 9)), np.zeros((n, 9))
    for k in range(n - 1):
        h = dt[k]
        phi = math.exp(-h / tau_g)
        F = sm.attitude_transition(w[k], h, phi)
        Q, c = np.zeros((9, 9)), np.empty(9)
        sm.attitude_noise_into(Q, h, math.sqrt(q_omega * h), sd_bg, phi, q_rot, w[k])
        sm.attitude_predicted_error_into(c, q[k], w[k], b[k], q[k + 1], w[k + 1], b[k + 1], h,
                                         phi)
        banded.add_transition_diagonal(D, L, r, k, F, 1.0 / np.diag(Q), c)
    for k in np.flatnonzero(has_next):
        banded.add_observation(D, r, k, sm.gyro_design(), gyro_weight * np.eye(3),
                               omega_m[k] - w[k] - b[k])
    r0 = np.r_[sm.rotation_residual(q[0], prior_q), prior_w - w[0], -b[0]]
    banded.add_observation(D, r, 0, np.eye(9), P0_inv, r0)
    for j, k in enumerate(obs_k):
        z = sm.rotation_residual(sm.attitude_step(q[k], w[k], obs_tau[j]), obs_q[j])
        banded.add_observation(D, r, k, sm.antenna_attitude_design(w[k], obs_tau[j]),
                               obs_W[j], z)
    return D, L, r


@pytest.mark.parametrize("n", [3, 5, 15, 16, 40])
def test_attitude_normals_equal_the_per_epoch_reference(n):
    rng = np.random.default_rng(n)
    args = _attitude_inputs(rng, n)
    D, L, r = _attitude_reference(n, args)
    eqs = _nan_equations(n, 9)
    attitude_batch.attitude_normals(eqs, *args)
    assert_allclose(eqs.diag, D, rtol=1e-12, atol=1e-9)
    assert_allclose(eqs.lower, L, rtol=1e-12, atol=1e-9)
    assert_allclose(eqs.rhs, r, rtol=1e-12, atol=1e-9)
    # without the matrix only the right-hand side is written, whole, and the matrix is kept
    fresh = eqs._replace(rhs=np.full((n, 9), np.nan))
    attitude_batch.attitude_normals(fresh, *args, False)
    assert_allclose(fresh.rhs, r, rtol=1e-12, atol=1e-9)
    assert_allclose(eqs.diag, D, rtol=1e-12, atol=1e-9)
    assert_allclose(eqs.lower, L, rtol=1e-12, atol=1e-9)
    attitude_batch.attitude_normals(eqs, *args, False)
    assert_allclose(eqs.rhs, r, rtol=1e-12, atol=1e-9)


def _position_inputs(rng, n):
    dt = np.full(n, 0.01)
    x0 = llh_to_ecef(np.array([[0.79, 0.16, 150.0]]))[0]
    s = np.zeros((n, 12))
    s[:, 0:3] = x0 + np.cumsum(rng.normal(0.0, 0.1, (n, 3)), axis=0)
    s[:, 3:6] = rng.normal(0.0, 10.0, (n, 3))
    s[:, 6:9] = rng.normal(0.0, 1.0, (n, 3))
    s[:, 9:12] = rng.normal(0.0, 1e-3, (n, 3))
    a_m = s[:, 6:9] + rng.normal(0.0, 0.01, (n, 3))
    C_eb = Rotation.from_rotvec(rng.normal(0.0, 1.0, (n, 3))).as_matrix()
    A = rng.normal(0.0, 1.0, (n, 3, 3))
    W_am = A @ np.swapaxes(A, 1, 2) * 1e3 + np.eye(3) * 1e2
    has_next = np.r_[np.ones(n - 1, bool), False]
    q_tilt = np.where(np.arange(n) % 2 == 0, 1e-6, 0.0)
    prior = s[0] + rng.normal(0.0, 0.01, 12)
    P0_inv = np.diag(rng.uniform(1.0, 1e4, 12))
    obs_k = np.array([0, n - 1], np.int64)
    obs_tau = np.array([0.0, 0.002])
    obs_z = s[obs_k, 0:3] + rng.normal(0.0, 0.02, (2, 3))
    obs_R = np.broadcast_to(np.eye(3) * 4e-4, (2, 3, 3)).copy()
    keep = np.array([[True, True, True], [True, False, True]])
    obs = GnssObs(obs_k, obs_tau, np.zeros(2), np.zeros(2, np.int64), obs_z, obs_R)
    return (ForceEpochs(dt, a_m, C_eb, has_next), s,
            PositionPrior(prior, np.full((12, 12), np.nan)), PositionWeights(P0_inv, W_am, keep),
            PositionNoise(Q_ACCEL, SD_B, TAU_B, q_tilt), obs)


def _position_reference(n, args):
    ep, s, prior, weights, noise, obs = args
    dt, a_m, C_eb, has_next = ep
    prior, P0_inv, W_am, keep = prior.s, weights.prior, weights.accel, weights.gnss_keep
    q_accel, sd_b, tau_b, q_tilt = noise
    obs_k, obs_tau, obs_z, obs_R = obs.k, obs.tau, obs.z, obs.R
    D, L, r = np.zeros((n, 12, 12)), np.zeros((n - 1, 12, 12)), np.zeros((n, 12))
    for k in range(n - 1):
        h = dt[k]
        phi = math.exp(-h / tau_b)
        A, B = sm.coriolis_coefficients(h)
        cache = np.zeros((5, 3))
        g, _ = sm.gravity_cache(s[k, 0:3], cache)
        F = sm.position_transition(A, B, cache[2:5], phi)
        Q = sm.add_tilt_growth(sm.position_noise(math.sqrt(q_accel * h), sd_b, phi), q_tilt[k])
        c = sm.position_step(s[k], A, B, g, phi) - s[k + 1]
        banded.add_transition(D, L, r, k, F, np.diag(1.0 / np.diag(Q)), c)
    for k in np.flatnonzero(has_next):
        H = sm.accel_design(C_eb[k])
        banded.add_observation(D, r, k, H, W_am[k], a_m[k] - H @ s[k])
    banded.add_observation(D, r, 0, np.eye(12), P0_inv, prior - s[0])
    for j, k in enumerate(obs_k):
        cache = np.zeros((5, 3))
        g, _ = sm.gravity_cache(s[k, 0:3], cache)
        Hn, en, Rn = position_batch._gnss_ned(s[k], g, obs_z[j], obs_R[j], obs_tau[j])
        banded.add_observation(D, r, k, Hn, masked_weight(Rn, keep[j]), en)
    return D, L, r


@pytest.mark.parametrize("n", [3, 5, 15, 16, 40])
def test_position_normals_equal_the_per_epoch_reference(n):
    rng = np.random.default_rng(100 + n)
    args = _position_inputs(rng, n)
    D, L, r = _position_reference(n, args)
    eqs = _nan_equations(n, 12)
    position_batch.position_normals(eqs, *args)
    scale = np.sqrt(np.abs(np.diagonal(D, axis1=1, axis2=2)))
    for got, want in ((eqs.diag, D), (eqs.lower, L)):
        # gravity linearised about each chunk's reference point: below 1e-9 m/s^2
        s = scale[:len(got)]
        assert np.max(np.abs(got - want) / (s[:, :, None] * s[:, None, :])) < 1e-9
    assert_allclose(eqs.rhs, r, rtol=1e-8, atol=1e-6 * np.abs(r).max())


def test_the_nominal_attitude_is_re_anchored_on_two_far_antenna_attitudes_in_a_row():
    n = 500
    dt = np.full(n, 0.01)
    omega = np.zeros((n, 3))
    q0 = np.array([0.0, 0.0, 0.0, 1.0])
    far = Rotation.from_rotvec([0.0, 0.0, 0.5]).as_quat()
    near = Rotation.from_rotvec([0.0, 0.0, 0.05]).as_quat()
    R = np.broadcast_to(np.eye(3) * 1e-4, (4, 3, 3)).copy()
    k = np.array([100, 200, 300, 400], np.int64)
    tau = np.zeros(4)

    ep = GyroEpochs(dt, omega, np.r_[np.ones(n - 1, bool), False])

    def heading(obs, R=R):
        q = attitude_batch.attitude_nominal(ep, q0, AttitudeObs(k, tau, tau, np.array(obs), R))
        return Rotation.from_quat(q).as_rotvec()[:, 2]

    # one far attitude alone (a gross error) and near ones: the gyros are kept
    assert_allclose(heading([near, far, near, near]), 0.0, atol=1e-12)
    # two far ones in a row: re-anchored on the second, kept from there on
    h = heading([near, far, far, near])
    assert_allclose(h[:300], 0.0, atol=1e-12)
    assert_allclose(h[300:], 0.5, atol=1e-12)
    # far but within 5 sigma of a noisy antenna attitude: not re-anchored
    noisy = np.broadcast_to(np.eye(3) * 0.2 ** 2, (4, 3, 3)).copy()
    assert_allclose(heading([far, far, far, far], noisy), 0.0, atol=1e-12)
