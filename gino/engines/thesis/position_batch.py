"""Normal equations of the position model for the batch solution (thesis §4.2), compiled.

Every state equation, specific force and GNSS position of the run is linearised about a
nominal trajectory (:func:`position_nominal` first) and accumulated into the
block-tridiagonal normal matrix (:mod:`.assembly`); the model is linear apart from
gravity, whose gradient is part of the linearisation.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ...chunks import run_chunks
from ...earth import C_ne_kernel, ecef_to_llh_kernel
from ...estimation.banded import add_observation, add_transition_diagonal, add_transition_products
from ...estimation.dense import matmul, put, put_vector, sandwich, spd_solve_into
from .assembly import add_epochs, epoch_steps
from .model import (N_POS, add_tilt_growth, coriolis_coefficients, gnss_design, gravity_cache,
                    gravity_cache_into, position_noise, position_step, position_step_into,
                    position_transition)
from .snooping import masked_weight


@numba.njit(cache=True)
def _diag_inverse(Q):
    W = np.zeros_like(Q)
    for i in range(Q.shape[0]):
        W[i, i] = 1.0 / Q[i, i]
    return W


def position_nominal(t, ep, s0, obs):
    """A first nominal ``[x, v, a, b]`` at the epochs ``t`` (N,) s: the GNSS positions
    ``obs`` (:class:`.inputs.GnssObs`) interpolated linearly (without two of them, the
    closed-form propagation from ``s0`` of the specific force of ``ep``,
    :class:`.bundles.ForceEpochs`), in chunks on threads."""
    n_ep = t.size
    s = np.zeros((n_ep, N_POS))
    s[:, 6:9] = ep.a_m
    if obs.k.size < 2:
        _propagated_nominal(s, ep.dt, ep.a_m, s0)
        return s
    t_obs = t[obs.k] + obs.tau
    run_chunks(lambda k0, k1: _interpolated_positions(k0, k1, s, t, t_obs, obs.z), n_ep)
    _differenced_velocities(s, ep.dt)
    return s


@numba.njit(cache=True)
def _propagated_nominal(s, dt, a_m, s0):
    put_vector(s[0], 0, s0)
    cache = np.zeros((5, 3))
    for k in range(1, s.shape[0]):
        A, B = coriolis_coefficients(dt[k - 1])
        g, _ = gravity_cache(s[k - 1, 0:3], cache)
        put_vector(s[k], 0, position_step(s[k - 1], A, B, g, 1.0))
        put_vector(s[k], 6, a_m[k])


@numba.njit(cache=True, nogil=True)
def _interpolated_positions(k0, k1, s, t, t_obs, obs_z):
    for i in range(3):
        x = np.interp(t[k0:k1], t_obs, obs_z[:, i])
        for k in range(k0, k1):
            s[k, i] = x[k - k0]


@numba.njit(cache=True)
def _differenced_velocities(s, dt):
    n_ep = s.shape[0]
    for k in range(n_ep - 1):
        for i in range(3):
            s[k, 3 + i] = (s[k + 1, i] - s[k, i]) / dt[k]
    for i in range(3):
        s[n_ep - 1, 3 + i] = s[n_ep - 2, 3 + i]


@numba.njit(cache=True)
def _gnss_ned(s_k, g_k, z, R, tau):
    """NED design, residual and weight of one GNSS observation at the state ``s_k``."""
    lat, lon, _ = ecef_to_llh_kernel(s_k[0], s_k[1], s_k[2])
    Cne = C_ne_kernel(lat, lon)
    He = gnss_design(tau)
    pred = He @ s_k + 0.5 * tau * tau * g_k
    Rn = Cne @ R @ Cne.T
    return Cne @ He, Cne @ (z - pred), Rn


@numba.njit(cache=True, nogil=True)
def _position_epochs(eqs, k0, k1, chunk, ep, W_am, s, noise, with_matrix):
    """State equations (and, for a chunk, specific-force observations of weights ``W_am``
    (N, 3, 3)) of the position model for the epochs ``k0 <= k < k1`` in one pass
    (:func:`.assembly.epoch_steps`)."""
    diag, lower, rhs = eqs.diag, eqs.lower, eqs.rhs
    cache = np.zeros((5, 3))
    h_prev = -1.0
    A = np.eye(6)
    B = np.zeros((6, 3))
    Q = np.eye(N_POS)
    W = np.eye(N_POS)
    F = np.eye(N_POS)
    WF = np.eye(N_POS)
    FtWF = np.eye(N_POS)
    dw = np.zeros(N_POS)
    Qk = np.empty((N_POS, N_POS))
    WC = np.empty((3, 3))
    g = np.empty(3)
    c = np.empty(N_POS)
    phi = 1.0
    for k in range(k0, k1):
        if epoch_steps(eqs, k, k0, k1, chunk, with_matrix):
            h = ep.dt[k]
            refreshed = gravity_cache_into(s[k], cache, g)
            if h != h_prev:
                h_prev = h
                phi = math.exp(-h / noise.tau_accel_error)
                A, B = coriolis_coefficients(h)
                Q = position_noise(math.sqrt(noise.q_accel * h), noise.sd_accel_error, phi)
                refreshed = True
            if refreshed:
                # the products are shared by every epoch until the interval or the gravity
                # reference changes
                W = _diag_inverse(Q)
                F = position_transition(A, B, cache[2:5], phi)
                WF = matmul(W, F)
                FtWF = matmul(np.ascontiguousarray(F.T), WF)
            position_step_into(c, s[k], A, B, g, phi)
            for i in range(N_POS):
                c[i] -= s[k + 1, i]
            add_transition_products(diag, lower, rhs, k, FtWF, WF, W, c, with_matrix)
            if noise.q_tilt[k] > 0.0:
                # the tilt growth changes a few diagonal weights: add the difference
                put(Qk, 0, 0, Q)
                add_tilt_growth(Qk, noise.q_tilt[k])
                for i in range(N_POS):
                    dw[i] = 1.0 / Qk[i, i] - W[i, i]
                add_transition_diagonal(diag, lower, rhs, k, F, dw, c, with_matrix)
        if chunk and ep.has_next[k]:
            _add_specific_force(diag, rhs, k, ep.a_m[k], W_am[k], ep.C_eb[k], s[k], WC,
                                with_matrix)


@numba.njit(cache=True)
def _add_specific_force(diag, rhs, k, a_m, W, C, s_k, WC, with_matrix):
    """Add the observation ``a_m = a + C b`` (20) with weight ``W`` at epoch ``k``: the
    design ``[0 0 I C]`` (:func:`.model.accel_design`) written out (``WC`` is (3, 3)
    scratch)."""
    b0, b1, b2 = s_k[9], s_k[10], s_k[11]
    z0 = a_m[0] - s_k[6] - (C[0, 0] * b0 + C[0, 1] * b1 + C[0, 2] * b2)
    z1 = a_m[1] - s_k[7] - (C[1, 0] * b0 + C[1, 1] * b1 + C[1, 2] * b2)
    z2 = a_m[2] - s_k[8] - (C[2, 0] * b0 + C[2, 1] * b1 + C[2, 2] * b2)
    for i in range(3):
        for j in range(3):
            WC[i, j] = W[i, 0] * C[0, j] + W[i, 1] * C[1, j] + W[i, 2] * C[2, j]
    wz0 = W[0, 0] * z0 + W[0, 1] * z1 + W[0, 2] * z2
    wz1 = W[1, 0] * z0 + W[1, 1] * z1 + W[1, 2] * z2
    wz2 = W[2, 0] * z0 + W[2, 1] * z1 + W[2, 2] * z2
    rhs[k, 6] += wz0
    rhs[k, 7] += wz1
    rhs[k, 8] += wz2
    for i in range(3):
        rhs[k, 9 + i] += C[0, i] * wz0 + C[1, i] * wz1 + C[2, i] * wz2
    if not with_matrix:
        return
    for i in range(3):
        for j in range(3):
            ctwc = C[0, i] * WC[0, j] + C[1, i] * WC[1, j] + C[2, i] * WC[2, j]
            diag[k, 6 + i, 6 + j] += W[i, j]
            diag[k, 6 + i, 9 + j] += WC[i, j]
            diag[k, 9 + j, 6 + i] += WC[i, j]
            diag[k, 9 + i, 9 + j] += ctwc


@numba.njit(cache=True, nogil=True)
def _invert_in_place(k0, k1, R_am):
    A = np.empty((3, 3))
    G = np.empty((3, 3))
    for k in range(k0, k1):
        W = R_am[k]
        for i in range(3):
            for j in range(3):
                A[i, j] = W[i, j]
                W[i, j] = 1.0 if i == j else 0.0
        spd_solve_into(A, W, G)


def specific_force_weights(R_am):
    """The weights ``R^-1`` (N, 3, 3) of the specific-force observations, computed in
    place of their covariances ``R_am`` (returned), in chunks on threads."""
    run_chunks(lambda k0, k1: _invert_in_place(k0, k1, R_am), R_am.shape[0])
    return R_am


def position_normals(eqs, ep, s, prior, weights, noise, obs, with_matrix=True):
    """Accumulate the position normal equations ``eqs`` (:class:`.bundles.NormalEquations`,
    in place) about the nominal ``s`` (N, 12) over the epochs ``ep``
    (:class:`.bundles.ForceEpochs`): the state equations with the process ``noise``
    (:class:`.bundles.PositionNoise`), the specific forces, the ``prior``
    (:class:`.bundles.PositionPrior`) and the GNSS positions ``obs``
    (:class:`.inputs.GnssObs`), with the ``weights`` (:class:`.bundles.PositionWeights`);
    ``with_matrix=False`` only the right-hand side (``diag``, ``lower`` untouched).
    The epochs are assembled in the chunks of :mod:`gino.chunks` on threads (each with
    its own gravity reference)."""
    add_epochs(lambda k0, k1, chunk: _position_epochs(eqs, k0, k1, chunk, ep, weights.accel,
                                                      s, noise, with_matrix),
               ep.dt.size)
    _position_observations(eqs, s, prior, weights, obs, with_matrix)


@numba.njit(cache=True)
def _position_observations(eqs, s, prior, weights, obs, with_matrix):
    """The prior of the first epoch and the GNSS positions."""
    add_observation(eqs.diag, eqs.rhs, 0, np.eye(N_POS), weights.prior, prior.s - s[0],
                    with_matrix)
    cache = np.zeros((5, 3))
    for j in range(obs.k.size):
        k = obs.k[j]
        g, _ = gravity_cache(s[k, 0:3], cache)
        Hn, en, Rn = _gnss_ned(s[k], g, obs.z[j], obs.R[j], obs.tau[j])
        W = masked_weight(Rn, weights.gnss_keep[j])
        add_observation(eqs.diag, eqs.rhs, k, Hn, W, en, with_matrix)


@numba.njit(cache=True)
def gnss_residuals(s, cov, obs):
    """NED residuals (J, 3) of the GNSS positions ``obs`` at the nominal ``s``, their
    covariance ``R - H S H'`` and ``R`` (J, 3, 3), ``S`` the in-band covariance ``cov``
    (N, 12, 12)."""
    n_obs = obs.k.size
    e = np.empty((n_obs, 3))
    Q_e = np.empty((n_obs, 3, 3))
    R_n = np.empty((n_obs, 3, 3))
    cache = np.zeros((5, 3))
    for j in range(n_obs):
        k = obs.k[j]
        g, _ = gravity_cache(s[k, 0:3], cache)
        Hn, en, Rn = _gnss_ned(s[k], g, obs.z[j], obs.R[j], obs.tau[j])
        put_vector(e[j], 0, en)
        put(R_n[j], 0, 0, Rn)
        put(Q_e[j], 0, 0, Rn - sandwich(Hn, cov[k]))
    return e, Q_e, R_n


@numba.njit(cache=True)
def gnss_changes(s, obs, idx, keep_old, keep_new):
    """For the GNSS observations ``idx`` of ``obs`` whose kept components changed: the NED
    design (J, 3, 12), the residual (J, 3) at ``s`` and the change of the weight
    (J, 3, 3)."""
    H = np.empty((idx.size, 3, N_POS))
    e = np.empty((idx.size, 3))
    dW = np.empty((idx.size, 3, 3))
    cache = np.zeros((5, 3))
    for a in range(idx.size):
        j = idx[a]
        g, _ = gravity_cache(s[obs.k[j], 0:3], cache)
        H[a], e[a], Rn = _gnss_ned(s[obs.k[j]], g, obs.z[j], obs.R[j], obs.tau[j])
        put(dW[a], 0, 0, masked_weight(Rn, keep_new[j]) - masked_weight(Rn, keep_old[j]))
    return H, e, dW
