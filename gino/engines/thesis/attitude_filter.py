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
from .bundles import AttitudeCarry, AttitudeFilterInputs, AttitudeStates, Innovations
from .filter_steps import (block_rows, copied, filter_blocks, predict_cov, rts_apply,
                           rts_gain, select_kept, two_stage, update_imu)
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


@numba.njit(cache=True, nogil=True)
def _attitude_epochs(k0, k1, inputs, carry, P_rows, record, states, cov_f, inn):
    """Epochs ``k0 .. k1 - 1`` of :class:`AttitudeForward` (its
    :class:`.bundles.AttitudeFilterInputs`) from the ``carry``
    (:class:`.bundles.AttitudeCarry`, left with the state of ``k1 - 1``); ``P_rows``
    receives their covariances (row ``k - k0``); ``states``, ``cov_f`` and ``inn`` their
    solution when ``record``."""
    ep, prior_P, noise, R_gyro, M_gyro, obs, critical = inputs
    innov, sd, acc, stat = inn
    q, w, b = carry.q, carry.omega, carry.bias
    dx = np.zeros(N_ATT)
    z = np.empty(3)
    T = np.empty((3, N_ATT))
    W = np.empty((9, N_ATT))
    F = np.zeros((N_ATT, N_ATT))
    Q = np.zeros((N_ATT, N_ATT))
    n_obs = obs.k.size
    j = carry.j[0]
    for k in range(k0, k1):
        P = P_rows[k - k0]
        if k > 0:
            h = ep.dt[k - 1]
            phi = math.exp(-h / noise.tau_gyro_bias)
            attitude_transition_into(F, w, h, phi)
            attitude_noise_into(Q, h, math.sqrt(noise.q_omega * h), noise.sd_gyro_bias, phi,
                                noise.q_rot, w)
            q[0], q[1], q[2], q[3] = attitude_step_t(q, w, h)
            b *= phi
            predict_cov(F, Q, 3, 3, carry.P if k == k0 else P_rows[k - k0 - 1], P, T)
        else:
            put(P, 0, 0, prior_P)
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
            if record:
                for c in range(3):
                    sd[j, c] = math.sqrt(S[c, c])
                put_vector(innov[j], 0, v)
            if critical > 0.0:
                keep, wstat = slippage_test(v, S, critical)
            else:
                keep, wstat = np.ones(3, np.bool_), np.zeros(3)
            if record:
                put_vector(acc[j], 0, keep)
                put_vector(stat[j], 0, wstat)
            if keep.any():
                Hs, vs, Rs = select_kept(H, v, obs.R[j], keep)
                dx[:] = 0.0
                dx_a, P_a, _, _ = correct(dx, P, vs, Hs, Rs)
                put(P, 0, 0, P_a)
                _apply_attitude_correction(q, w, b, dx_a, q, w, b)
            j += 1
        if record:
            put_vector(states.q[k], 0, q)
            put_vector(states.omega[k], 0, w)
            put_vector(states.bias[k], 0, b)
            put(cov_f[k], 0, 0, P[0:3, 0:3])
    put(carry.P, 0, 0, P_rows[k1 - 1 - k0])
    carry.j[0] = j


class AttitudeForward:
    """The forward attitude filter over the epochs ``ep`` (:class:`.bundles.GyroEpochs`)
    from the ``prior`` (:class:`.bundles.AttitudePrior`) with the process ``noise``
    (:class:`.bundles.AttitudeNoise`), the gyro rates (covariance ``R_gyro`` (3, 3), design
    ``H_gyro`` (3, 9)) and the antenna attitudes ``obs`` (:class:`.inputs.AttitudeObs`),
    tested when ``critical`` > 0.

    :meth:`run` filters every epoch, keeping a checkpoint at the start of each block of
    :func:`.filter_steps.filter_blocks` when ``checkpoints``; :meth:`again` filters one
    block again from its checkpoint for its covariances (the smoother's).
    """

    def __init__(self, ep, prior, noise, R_gyro, H_gyro, obs, critical):
        self._inputs = AttitudeFilterInputs(ep, prior.P, noise, R_gyro,
                                            np.ascontiguousarray(H_gyro[:, 6:9]), obs, critical)
        self._prior = prior
        self._checkpoints = {}
        self.P_last = None

    def run(self, checkpoints: bool):
        """Returns the filtered :class:`.bundles.AttitudeStates`, their attitude
        covariances (N, 3, 3) and the :class:`.bundles.Innovations` of the antenna
        attitudes."""
        ep, obs = self._inputs.ep, self._inputs.obs
        n_ep, n_obs = ep.dt.size, obs.k.size
        states = AttitudeStates(np.empty((n_ep, 4)), np.empty((n_ep, 3)), np.empty((n_ep, 3)))
        cov_f = np.empty((n_ep, 3, 3))
        inn = Innovations(np.zeros((n_obs, 3)), np.zeros((n_obs, 3)),
                          np.ones((n_obs, 3), np.bool_), np.zeros((n_obs, 3)))
        carry = AttitudeCarry(self._prior.q.copy(), self._prior.omega.copy(), np.zeros(3),
                              np.zeros((N_ATT, N_ATT)), np.zeros(1, np.int64))
        rows = block_rows(n_ep, N_ATT)
        for k0 in filter_blocks(n_ep):
            if checkpoints:
                self._checkpoints[k0] = copied(carry)
            _attitude_epochs(k0, min(k0 + rows.shape[0], n_ep), self._inputs, carry, rows,
                             True, states, cov_f, inn)
        self.P_last = carry.P
        return states, cov_f, inn

    def again(self, k0: int, k1: int, P_rows) -> None:
        """The covariances of the epochs ``k0 .. k1 - 1`` (``k0`` the start of a block,
        ``k1`` at most the next one's) into ``P_rows``."""
        _attitude_epochs(k0, k1, self._inputs, copied(self._checkpoints[k0]), P_rows, False,
                         *_NO_SOLUTION)


#: The solution arrays :meth:`AttitudeForward.again` does not record.
_NO_SOLUTION = (AttitudeStates(np.empty((0, 4)), np.empty((0, 3)), np.empty((0, 3))),
                np.empty((0, 3, 3)), Innovations(np.empty((0, 3)), np.empty((0, 3)),
                                                 np.empty((0, 3), np.bool_), np.empty((0, 3))))


@numba.njit(cache=True, nogil=True)
def _attitude_gains(hi, lo, dt, filt, noise, blk):
    """Gains, predicted covariances and predicted errors (:class:`.bundles.SmootherBlock`
    ``blk``) of the epochs ``hi .. lo + 1`` of :func:`attitude_smooth`, from the filtered
    states ``filt`` and covariances ``blk.P``."""
    T = np.empty((3, N_ATT))
    L = np.empty((N_ATT, N_ATT))
    F = np.zeros((N_ATT, N_ATT))
    Q = np.zeros((N_ATT, N_ATT))
    q_f, w_f, b_f = filt.q, filt.omega, filt.bias
    for k in range(hi, lo, -1):
        i = hi - k
        P = blk.P[k - lo - 1]
        h = dt[k]
        phi = math.exp(-h / noise.tau_gyro_bias)
        attitude_transition_into(F, w_f[k], h, phi)
        attitude_noise_into(Q, h, math.sqrt(noise.q_omega * h), noise.sd_gyro_bias, phi,
                            noise.q_rot, w_f[k])
        predict_cov(F, Q, 3, 3, P, blk.P_pred[i], T)
        attitude_predicted_error_into(blk.x_pred[i], q_f[k], w_f[k], b_f[k], q_f[k + 1],
                                      w_f[k + 1], b_f[k + 1], h, phi)
        rts_gain(F, 3, 3, P, blk.P_pred[i], T, L, blk.X[i])


@numba.njit(cache=True, nogil=True)
def _attitude_apply(hi, lo, filt, blk, P_next, e_next, smooth, cov_s):
    """Smooth the epochs ``hi .. lo + 1`` with the gains of :func:`_attitude_gains` into
    the states ``smooth`` and attitude covariances ``cov_s`` (N, 3, 3); ``e_next`` and
    ``P_next`` hold the smoothed error and covariance of ``hi + 1`` and are left with those
    of ``lo + 1``."""
    W = np.empty((2 * N_ATT + 1, N_ATT))
    e = np.empty(N_ATT)
    for k in range(hi, lo, -1):
        i = hi - k
        P = blk.P[k - lo - 1]
        # delta_{k+1} = F delta_k + c, so the prediction of k+1 is c when x_f(k) = 0
        e[:] = 0.0
        rts_apply(e, P, blk.x_pred[i], blk.P_pred[i], e_next,
                  P_next if k == hi else blk.P[k - lo], blk.X[i], W)
        _apply_attitude_correction(filt.q[k], filt.omega[k], filt.bias[k], e, smooth.q[k],
                                   smooth.omega[k], smooth.bias[k])
        put(cov_s[k], 0, 0, P[0:3, 0:3])
        put_vector(e_next, 0, e)
    put(P_next, 0, 0, blk.P[0])


def attitude_smooth(dt, filt: AttitudeStates, forward: AttitudeForward, noise):
    """RTS smoother of the forward filter ``forward`` (run with checkpoints; its states
    ``filt``) with the process ``noise``.

    The forward errors are zero after each reset, so the smoothed error w.r.t. the
    filtered nominal obeys ``e_k = J_k (e_{k+1} - c_k)`` with ``c_k`` the filtered nominal
    at ``k + 1`` seen from the propagated one (:func:`attitude_predicted_error_into`).
    Returns the smoothed :class:`.bundles.AttitudeStates` and attitude covariance
    (N, 3, 3).
    """
    n_ep = filt.q.shape[0]
    smooth = AttitudeStates(filt.q.copy(), filt.omega.copy(), filt.bias.copy())
    cov_s = empty((n_ep, 3, 3))
    P_next = forward.P_last.copy()
    cov_s[-1] = P_next[0:3, 0:3]
    e_next = np.zeros(N_ATT)

    def gains(hi, lo, blk):
        forward.again(lo + 1, hi + 1, blk.P)
        _attitude_gains(hi, lo, dt, filt, noise, blk)

    def apply(hi, lo, blk):
        _attitude_apply(hi, lo, filt, blk, P_next, e_next, smooth, cov_s)

    two_stage(gains, apply, n_ep, N_ATT)
    return smooth, cov_s
