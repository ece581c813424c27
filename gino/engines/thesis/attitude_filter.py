"""Compiled forward filter and RTS smoother of the attitude model (thesis eqs. 15-18).

The equations are those of :mod:`.model`; the Kalman algebra is
:mod:`gino.estimation.kalman`; outliers among the antenna attitudes are found by the
recursive slippage test (:mod:`gino.estimation.outliers`) on each epoch's innovation
before the update, and the identified components are left out of it.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ...estimation.dense import put, put_vector, sandwich
from ...estimation.kalman import correct
from ...estimation.outliers import slippage_test
from ...memory import empty
from .bundles import AttitudeStates, Innovations
from .filter_steps import (predict_cov, rts_apply, rts_gain, select_kept, two_stage,
                           update_imu)
from .model import (N_ATT, antenna_attitude_design, attitude_noise_into,
                    attitude_predicted_error_into, attitude_step, attitude_step_t,
                    attitude_transition_into, rotation_residual)


@numba.njit(cache=True)
def _apply_attitude_correction(q, w, b, dx, q_out, w_out, b_out):
    """``q exp(dx[0:3])`` (unit), ``w + dx[3:6]``, ``b + dx[6:9]`` into the outputs (which
    may be the inputs)."""
    q_out[0], q_out[1], q_out[2], q_out[3] = attitude_step_t(q, dx, 1.0)
    for i in range(3):
        w_out[i] = w[i] + dx[3 + i]
        b_out[i] = b[i] + dx[6 + i]


@numba.njit(cache=True)
def attitude_forward(ep, prior, noise, R_gyro, H_gyro, obs, critical, P_f):
    """Forward attitude filter over the epochs ``ep`` (:class:`.bundles.GyroEpochs`) from
    the ``prior`` (:class:`.bundles.AttitudePrior`) with the process ``noise``
    (:class:`.bundles.AttitudeNoise`), the gyro rates (covariance ``R_gyro`` (3, 3), design
    ``H_gyro`` (3, 9)) and the antenna attitudes ``obs`` (:class:`.inputs.AttitudeObs`),
    tested when ``critical`` > 0; ``P_f`` (N, 9, 9) receives the error covariances.

    Returns the filtered :class:`.bundles.AttitudeStates`, the attitude block (N, 3, 3) of
    ``P_f`` and the :class:`.bundles.Innovations` of the antenna attitudes.
    """
    n_ep = ep.dt.size
    n_obs = obs.k.size
    q_f = np.empty((n_ep, 4))
    w_f = np.empty((n_ep, 3))
    b_f = np.empty((n_ep, 3))
    cov_f = np.empty((n_ep, 3, 3))
    innov = np.zeros((n_obs, 3))
    sd = np.zeros((n_obs, 3))
    acc = np.ones((n_obs, 3), np.bool_)
    stat = np.zeros((n_obs, 3))
    q, w, b = prior.q.copy(), prior.omega.copy(), np.zeros(3)
    M_gyro = np.ascontiguousarray(H_gyro[:, 6:9])
    dx = np.zeros(N_ATT)
    z = np.empty(3)
    T = np.empty((3, N_ATT))
    W = np.empty((9, N_ATT))
    F = np.zeros((N_ATT, N_ATT))
    Q = np.zeros((N_ATT, N_ATT))
    j = 0
    for k in range(n_ep):
        P = P_f[k]
        if k > 0:
            h = ep.dt[k - 1]
            phi = math.exp(-h / noise.tau_gyro_bias)
            attitude_transition_into(F, w, h, phi)
            attitude_noise_into(Q, h, math.sqrt(noise.q_omega * h), noise.sd_gyro_bias, phi,
                                noise.q_rot, w)
            q[0], q[1], q[2], q[3] = attitude_step_t(q, w, h)
            b *= phi
            predict_cov(F, Q, 3, 3, P_f[k - 1], P, T)
        else:
            put(P, 0, 0, prior.P)
        if ep.has_next[k]:
            dx[:] = 0.0
            for i in range(3):
                z[i] = ep.omega_m[k, i] - w[i] - b[i]
            update_imu(dx, P, M_gyro, z, R_gyro, W)
            _apply_attitude_correction(q, w, b, dx, q, w, b)
        while j < n_obs and obs.k[j] == k:
            q_pred = attitude_step(q, w, obs.tau[j])
            v = rotation_residual(q_pred, obs.q_ib[j])
            H = antenna_attitude_design(w, obs.tau[j])
            S = sandwich(H, P) + obs.R[j]
            for c in range(3):
                sd[j, c] = math.sqrt(S[c, c])
            put_vector(innov[j], 0, v)
            if critical > 0.0:
                keep, wstat = slippage_test(v, S, critical)
            else:
                keep, wstat = np.ones(3, np.bool_), np.zeros(3)
            put_vector(acc[j], 0, keep)
            put_vector(stat[j], 0, wstat)
            if keep.any():
                Hs, vs, Rs = select_kept(H, v, obs.R[j], keep)
                dx[:] = 0.0
                dx_a, P_a, _, _ = correct(dx, P, vs, Hs, Rs)
                put(P, 0, 0, P_a)
                _apply_attitude_correction(q, w, b, dx_a, q, w, b)
            j += 1
        put_vector(q_f[k], 0, q)
        put_vector(w_f[k], 0, w)
        put_vector(b_f[k], 0, b)
        put(cov_f[k], 0, 0, P[0:3, 0:3])
    return AttitudeStates(q_f, w_f, b_f), cov_f, Innovations(innov, sd, acc, stat)


@numba.njit(cache=True, nogil=True)
def _attitude_gains(hi, lo, dt, filt, P, noise, blk):
    """Gains, predicted covariances and predicted errors (:class:`.bundles.SmootherBlock`
    ``blk``) of the epochs ``hi .. lo + 1`` of :func:`attitude_smooth`, from the filtered
    states ``filt`` and covariances ``P`` (N, 9, 9)."""
    T = np.empty((3, N_ATT))
    L = np.empty((N_ATT, N_ATT))
    F = np.zeros((N_ATT, N_ATT))
    Q = np.zeros((N_ATT, N_ATT))
    q_f, w_f, b_f = filt.q, filt.omega, filt.bias
    for k in range(hi, lo, -1):
        i = hi - k
        h = dt[k]
        phi = math.exp(-h / noise.tau_gyro_bias)
        attitude_transition_into(F, w_f[k], h, phi)
        attitude_noise_into(Q, h, math.sqrt(noise.q_omega * h), noise.sd_gyro_bias, phi,
                            noise.q_rot, w_f[k])
        predict_cov(F, Q, 3, 3, P[k], blk.P_pred[i], T)
        attitude_predicted_error_into(blk.x_pred[i], q_f[k], w_f[k], b_f[k], q_f[k + 1],
                                      w_f[k + 1], b_f[k + 1], h, phi)
        rts_gain(F, 3, 3, P[k], blk.P_pred[i], T, L, blk.X[i])


@numba.njit(cache=True, nogil=True)
def _attitude_apply(hi, lo, filt, P, blk, e_next, smooth, cov_s):
    """Smooth the epochs ``hi .. lo + 1`` with the gains of :func:`_attitude_gains` into
    the states ``smooth`` and attitude covariances ``cov_s`` (N, 3, 3); ``e_next`` holds
    the smoothed error of ``hi + 1`` and is left with that of ``lo + 1``."""
    W = np.empty((2 * N_ATT + 1, N_ATT))
    e = np.empty(N_ATT)
    for k in range(hi, lo, -1):
        i = hi - k
        # delta_{k+1} = F delta_k + c, so the prediction of k+1 is c when x_f(k) = 0
        e[:] = 0.0
        rts_apply(e, P[k], blk.x_pred[i], blk.P_pred[i], e_next, P[k + 1], blk.X[i], W)
        _apply_attitude_correction(filt.q[k], filt.omega[k], filt.bias[k], e, smooth.q[k],
                                   smooth.omega[k], smooth.bias[k])
        put(cov_s[k], 0, 0, P[k, 0:3, 0:3])
        put_vector(e_next, 0, e)


def attitude_smooth(dt, filt: AttitudeStates, P, noise, smoothed=None):
    """RTS smoother of :func:`attitude_forward` (its states ``filt``, covariances ``P``,
    which become the smoothed ones, and process ``noise``).

    The forward errors are zero after each reset, so the smoothed error w.r.t. the
    filtered nominal obeys ``e_k = J_k (e_{k+1} - c_k)`` with ``c_k`` the filtered nominal
    at ``k + 1`` seen from the propagated one (:func:`attitude_predicted_error_into`).
    ``smoothed(k0, k1, q, omega, cov)``, optional, is called as the epochs ``k0 .. k1 - 1``
    are done (while the next gains are being computed).
    Returns the smoothed :class:`.bundles.AttitudeStates` and attitude covariance
    (N, 3, 3).
    """
    n_ep = filt.q.shape[0]
    smooth = AttitudeStates(filt.q.copy(), filt.omega.copy(), filt.bias.copy())
    cov_s = empty((n_ep, 3, 3))
    cov_s[-1] = P[-1, 0:3, 0:3]
    e_next = np.zeros(N_ATT)
    done = smoothed if smoothed is not None else (lambda k0, k1, q, w, cov: None)
    done(n_ep - 1, n_ep, smooth.q, smooth.omega, cov_s)

    def apply(hi, lo, blk):
        _attitude_apply(hi, lo, filt, P, blk, e_next, smooth, cov_s)
        done(lo + 1, hi + 1, smooth.q, smooth.omega, cov_s)

    two_stage(lambda hi, lo, blk: _attitude_gains(hi, lo, dt, filt, P, noise, blk),
              apply, n_ep, N_ATT)
    return smooth, cov_s
