"""Normal equations of the attitude model for the batch solution (thesis §4.2), compiled.

Every state equation, gyro rate and antenna attitude of the run is linearised about a
nominal attitude (:func:`attitude_nominal` first) and accumulated into the
block-tridiagonal normal matrix (:mod:`.assembly`); the model is non-linear and solved by
Gauss-Newton iterations (:mod:`.batch`), each correcting the nominal
(:func:`apply_attitude`).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ...chunks import run_chunks
from ...estimation.banded import add_observation, add_transition_diagonal
from ...estimation.dense import put, put_vector, sandwich
from .assembly import add_epochs, epoch_steps
from .model import (N_ATT, antenna_attitude_design, attitude_noise_t,
                    attitude_predicted_error_into, attitude_step, attitude_step_t,
                    attitude_transition_into, rotation_residual)

#: Disagreement of the integrated gyros with an antenna attitude beyond which the nominal
#: is re-anchored on the antenna attitude: more than this (rad) and more than
#: :data:`REANCHOR_SIGMA` of the antenna attitude's standard deviation on some axis, and
#: the next antenna attitude disagrees as much (one alone may be a gross error).
REANCHOR_RAD = 0.1
REANCHOR_SIGMA = 5.0


@numba.njit(cache=True)
def _far(q, q_obs, R):
    d = rotation_residual(q, q_obs)
    if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] <= REANCHOR_RAD ** 2:
        return False
    for i in range(3):
        if d[i] * d[i] > REANCHOR_SIGMA ** 2 * R[i, i]:
            return True
    return False


@numba.njit(cache=True)
def attitude_nominal(ep, q0, obs):
    """A first nominal attitude over the epochs ``ep`` (:class:`.bundles.GyroEpochs`): the
    gyros integrated from ``q0``, re-anchored on an antenna attitude of ``obs``
    (:class:`.inputs.AttitudeObs`) when two in a row are far from it (:func:`_far`): a
    wrong start or a long gap.  Between re-anchorings the gyros alone are closer to the
    least-squares attitude than the noisy antenna attitudes."""
    n_ep = ep.dt.size
    q = np.empty((n_ep, 4))
    put_vector(q[0], 0, q0)
    j = 0
    pending = False
    for k in range(n_ep):
        if k > 0:
            q[k, 0], q[k, 1], q[k, 2], q[k, 3] = attitude_step_t(q[k - 1], ep.omega_m[k - 1],
                                                                 ep.dt[k - 1])
        while j < obs.k.size and obs.k[j] == k:
            q_obs = attitude_step(obs.q_ib[j], ep.omega_m[k], -obs.tau[j])
            far = _far(q[k], q_obs, obs.R[j])
            if far and pending:
                put_vector(q[k], 0, q_obs)
            pending = far and not pending
            j += 1
    return q


@numba.njit(cache=True, nogil=True)
def _attitude_epochs(eqs, k0, k1, chunk, ep, nominal, gyro_weight, noise, with_matrix):
    """State equations (and, for a chunk, gyro observations of weight ``gyro_weight``) of
    the attitude model for the epochs ``k0 <= k < k1`` in one pass
    (:func:`.assembly.epoch_steps`)."""
    diag, rhs = eqs.diag, eqs.rhs
    q, w, b = nominal.q, nominal.omega, nominal.bias
    weight = np.empty(N_ATT)
    F = np.zeros((N_ATT, N_ATT))
    c = np.empty(N_ATT)
    for k in range(k0, k1):
        if epoch_steps(eqs, k, k0, k1, chunk, with_matrix):
            h = ep.dt[k]
            phi = math.exp(-h / noise.tau_gyro_bias)
            attitude_transition_into(F, w[k], h, phi)
            theta, var_omega, var_bias = attitude_noise_t(h, math.sqrt(noise.q_omega * h),
                                                          noise.sd_gyro_bias, phi,
                                                          noise.q_rot, w[k])
            for i in range(3):
                weight[i] = 1.0 / theta[i]
                weight[3 + i] = 1.0 / var_omega
                weight[6 + i] = 1.0 / var_bias
            attitude_predicted_error_into(c, q[k], w[k], b[k], q[k + 1], w[k + 1], b[k + 1],
                                          h, phi)
            add_transition_diagonal(diag, eqs.lower, rhs, k, F, weight, c, with_matrix)
        if chunk and ep.has_next[k]:
            # the gyro observation omega_m = omega + bias (:func:`.model.gyro_design`),
            # isotropic weight ``gyro_weight`` (1 / variance), written out
            wg = gyro_weight
            for i in range(3):
                wz = wg * (ep.omega_m[k, i] - w[k, i] - b[k, i])
                rhs[k, 3 + i] += wz
                rhs[k, 6 + i] += wz
                if with_matrix:
                    diag[k, 3 + i, 3 + i] += wg
                    diag[k, 3 + i, 6 + i] += wg
                    diag[k, 6 + i, 3 + i] += wg
                    diag[k, 6 + i, 6 + i] += wg


def attitude_normals(eqs, ep, nominal, prior, weights, noise, obs, with_matrix=True):
    """Accumulate the attitude normal equations ``eqs`` (:class:`.bundles.NormalEquations`,
    in place) about the ``nominal`` (:class:`.bundles.AttitudeStates`) over the epochs
    ``ep`` (:class:`.bundles.GyroEpochs`): the state equations with the process ``noise``
    (:class:`.bundles.AttitudeNoise`), the gyro rates, the ``prior``
    (:class:`.bundles.AttitudePrior`) and the antenna attitudes ``obs``
    (:class:`.inputs.AttitudeObs`), with the ``weights`` (:class:`.bundles.AttitudeWeights`);
    ``with_matrix=False`` only the right-hand side (``diag``, ``lower`` untouched).

    The normal matrix depends on the nominal only through the rates (transition, process
    noise and antenna design), not on the attitude.  The epochs are assembled in the
    chunks of :mod:`gino.chunks`, on threads."""
    add_epochs(lambda k0, k1, chunk: _attitude_epochs(eqs, k0, k1, chunk, ep, nominal,
                                                      weights.gyro, noise, with_matrix),
               ep.dt.size)
    _attitude_observations(eqs, nominal, prior, weights, obs, with_matrix)


@numba.njit(cache=True)
def _attitude_observations(eqs, nominal, prior, weights, obs, with_matrix):
    """The prior of the first epoch and the antenna attitudes."""
    q, w, b = nominal.q, nominal.omega, nominal.bias
    r0 = np.zeros(N_ATT)
    put_vector(r0, 0, rotation_residual(q[0], prior.q))
    put_vector(r0, 3, prior.omega - w[0])
    put_vector(r0, 6, -b[0])
    add_observation(eqs.diag, eqs.rhs, 0, np.eye(N_ATT), weights.prior, r0, with_matrix)
    for j in range(obs.k.size):
        k = obs.k[j]
        z = rotation_residual(attitude_step(q[k], w[k], obs.tau[j]), obs.q_ib[j])
        add_observation(eqs.diag, eqs.rhs, k, antenna_attitude_design(w[k], obs.tau[j]),
                        weights.antenna[j], z, with_matrix)


@numba.njit(cache=True, nogil=True)
def _apply_attitude_chunk(k0, k1, nominal, delta):
    q, w, b = nominal.q, nominal.omega, nominal.bias
    worst = 0.0
    for k in range(k0, k1):
        q[k, 0], q[k, 1], q[k, 2], q[k, 3] = attitude_step_t(q[k], delta[k], 1.0)
        for i in range(3):
            w[k, i] += delta[k, 3 + i]
            b[k, i] += delta[k, 6 + i]
            worst = max(worst, abs(delta[k, i]))
    return worst


def apply_attitude(nominal, delta):
    """Correct the ``nominal`` (:class:`.bundles.AttitudeStates`) by ``delta`` (N, 9) in
    place; returns max |theta| (rad)."""
    return max(run_chunks(lambda k0, k1: _apply_attitude_chunk(k0, k1, nominal, delta),
                          nominal.q.shape[0]))


@numba.njit(cache=True)
def attitude_residuals(nominal, cov, obs):
    """Residuals (J, 3) of the antenna attitudes ``obs`` at the ``nominal`` and their
    covariance ``R - H S H'`` (J, 3, 3), ``S`` the in-band covariance ``cov`` (N, 9, 9)."""
    q, w = nominal.q, nominal.omega
    n_obs = obs.k.size
    e = np.empty((n_obs, 3))
    Q_e = np.empty((n_obs, 3, 3))
    for j in range(n_obs):
        k = obs.k[j]
        H = antenna_attitude_design(w[k], obs.tau[j])
        put_vector(e[j], 0, rotation_residual(attitude_step(q[k], w[k], obs.tau[j]),
                                              obs.q_ib[j]))
        put(Q_e[j], 0, 0, obs.R[j] - sandwich(H, cov[k]))
    return e, Q_e
