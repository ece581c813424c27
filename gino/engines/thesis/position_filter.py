"""Compiled forward filter and RTS smoother of the position model (thesis eqs. 19-21).

The equations are those of :mod:`.model`; the Kalman algebra is
:mod:`gino.estimation.kalman`; outliers among the GNSS positions are found by the
recursive slippage test (:mod:`gino.estimation.outliers`) on each epoch's innovation
before the update, and the identified components are left out of it.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ...earth import C_ne_kernel, ecef_to_llh_kernel
from ...estimation.dense import put, put_vector, sandwich
from ...estimation.kalman import correct
from ...estimation.outliers import slippage_test
from ...memory import empty
from .bundles import Innovations, StepModel
from .filter_steps import (predict_cov, rts_apply, rts_gain, select_kept, two_stage,
                           update_imu)
from .model import (N_POS, add_tilt_growth, coriolis_coefficients, gnss_design,
                    gravity_cache, position_noise, position_step, position_transition)


@numba.njit(cache=True)
def _gnss_rows(s, g_k, obs, j0, j1):
    """Stacked NED rows of the GNSS observations ``j0:j1`` (of ``obs``) of one epoch."""
    m = 3 * (j1 - j0)
    H = np.zeros((m, N_POS))
    v = np.empty(m)
    R = np.zeros((m, m))
    lat, lon, _ = ecef_to_llh_kernel(s[0], s[1], s[2])
    Cne = C_ne_kernel(lat, lon)
    for j in range(j0, j1):
        r = 3 * (j - j0)
        tau = obs.tau[j]
        He = gnss_design(tau)
        pred = He @ s + 0.5 * tau * tau * g_k
        put(H, r, 0, Cne @ He)
        put_vector(v, r, Cne @ (obs.z[j] - pred))
        put(R, r, r, Cne @ obs.R[j] @ Cne.T)
    return H, v, R


@numba.njit(cache=True)
def _step_model(x, h, model, cache, noise):
    """The :class:`.bundles.StepModel` for an interval ``h`` from the position ``x``.

    ``model`` is the previous one; it is recomputed only when the interval changes or
    gravity is re-evaluated (IMU intervals are nearly all equal), with the process
    ``noise`` (:class:`.bundles.PositionNoise`).  Returns the gravity at ``x`` and the
    (possibly new) model.
    """
    g, refreshed = gravity_cache(x, cache)
    phi, A, B, F, Q = model.phi, model.A, model.B, model.F, model.Q
    if h != model.h:
        phi = math.exp(-h / noise.tau_accel_error)
        A, B = coriolis_coefficients(h)
        Q = position_noise(math.sqrt(noise.q_accel * h), noise.sd_accel_error, phi)
        refreshed = True
    if refreshed:
        F = position_transition(A, B, cache[2:5], phi)
    return g, StepModel(h, phi, A, B, F, Q)


@numba.njit(cache=True)
def _initial_step_model():
    return StepModel(-1.0, 1.0, np.eye(6), np.zeros((6, 3)), np.eye(N_POS),
                     np.zeros((N_POS, N_POS)))


#: Consecutive epochs whose single antenna rejects the same component before the
#: prediction, not the antenna, is taken to be wrong, in a one-antenna run.
MAX_REJECTED_STREAK = 2


@numba.njit(cache=True)
def _state_anomaly(keep, v, S, antennas, n_antennas, streak, last):
    """Undo rejections that point at the predicted state rather than at an antenna.

    When a component (N, E or D) is rejected in every antenna of an epoch -- at once for
    two or more antennas, or in consecutive epochs by every antenna of the run in turn
    (they are often sampled at different instants; a one-antenna run needs
    :data:`MAX_REJECTED_STREAK` epochs) -- the antennas agree with each other and the
    prediction is what slipped (an unmodelled error of the inertial part).  The
    observations are kept; for a lone antenna the returned factor (>= 1) inflates the
    state covariance so that its innovation becomes consistent with it (adaptive fading),
    several antennas pull the state back by themselves.
    ``streak`` and ``last`` (antenna of the previous rejection) carry over epochs.
    """
    n_ant = keep.size // 3
    inflate = 1.0
    for c in range(3):
        rejected = True
        for a in range(n_ant):
            if keep[3 * a + c]:
                rejected = False
        if not rejected:
            streak[c] = 0
            last[c] = -1
            continue
        if n_ant >= 2 or antennas[0] != last[c] or n_antennas == 1:
            streak[c] += 1
        last[c] = antennas[0]
        if n_ant >= 2 or streak[c] >= max(MAX_REJECTED_STREAK, n_antennas):
            for a in range(n_ant):
                r = 3 * a + c
                keep[r] = True
                if n_ant == 1:
                    inflate = max(inflate, v[r] * v[r] / S[r, r])
            streak[c] = 0
            last[c] = -1
    return inflate


@numba.njit(cache=True)
def position_forward(ep, R_am, prior, noise, obs, critical, P_f):
    """Forward position filter over the epochs ``ep`` (:class:`.bundles.ForceEpochs`, the
    specific force of covariance ``R_am`` (N, 3, 3)) from the ``prior``
    (:class:`.bundles.PositionPrior`) with the process ``noise``
    (:class:`.bundles.PositionNoise`) and the GNSS positions ``obs``
    (:class:`.inputs.GnssObs`), tested when ``critical`` > 0; ``P_f`` (N, 12, 12)
    receives the covariances.

    Returns the filtered state (N, 12), its position and velocity covariances (N, 3, 3)
    each and the :class:`.bundles.Innovations` (NED) of the GNSS positions.
    """
    n_ep = ep.dt.size
    n_obs = obs.k.size
    s_f = np.empty((n_ep, N_POS))
    cov_pos = np.empty((n_ep, 3, 3))
    cov_vel = np.empty((n_ep, 3, 3))
    innov = np.zeros((n_obs, 3))
    sd = np.zeros((n_obs, 3))
    acc = np.ones((n_obs, 3), np.bool_)
    stat = np.zeros((n_obs, 3))
    s = prior.s.copy()
    T = np.empty((6, N_POS))
    W = np.empty((9, N_POS))
    j = 0
    model = _initial_step_model()
    cache = np.zeros((5, 3))
    streak = np.zeros(3, np.int64)
    last = np.full(3, -1, np.int64)
    n_antennas = np.unique(obs.antenna).size
    for k in range(n_ep):
        P = P_f[k]
        if k > 0:
            g, model = _step_model(s[0:3], ep.dt[k - 1], model, cache, noise)
            predict_cov(model.F, model.Q, 6, 3, P_f[k - 1], P, T)
            add_tilt_growth(P, noise.q_tilt[k - 1])
            s = position_step(s, model.A, model.B, g, model.phi)
        else:
            put(P, 0, 0, prior.P)
        if ep.has_next[k]:
            update_imu(s, P, ep.C_eb[k], ep.a_m[k], R_am[k], W)
        j1 = j
        while j1 < n_obs and obs.k[j1] == k:
            j1 += 1
        if j1 > j:
            H, v, R = _gnss_rows(s, gravity_cache(s[0:3], cache)[0], obs, j, j1)
            S = sandwich(H, P) + R
            if critical > 0.0:
                keep, wstat = slippage_test(v, S, critical)
                inflate = _state_anomaly(keep, v, S, obs.antenna[j:j1], n_antennas, streak,
                                         last)
                if inflate > 1.0:
                    P *= inflate
            else:
                keep, wstat = np.ones(v.size, np.bool_), np.zeros(v.size)
            for jj in range(j, j1):
                for c in range(3):
                    r = 3 * (jj - j) + c
                    innov[jj, c] = v[r]
                    sd[jj, c] = math.sqrt(S[r, r])
                    acc[jj, c] = keep[r]
                    stat[jj, c] = wstat[r]
            if keep.any():
                Hs, vs, Rs = select_kept(H, v, R, keep)
                s, P_g, _, _ = correct(s, P, Hs @ s + vs, Hs, Rs)
                put(P, 0, 0, P_g)
            j = j1
        put_vector(s_f[k], 0, s)
        put(cov_pos[k], 0, 0, P[0:3, 0:3])
        put(cov_vel[k], 0, 0, P[3:6, 3:6])
    return s_f, cov_pos, cov_vel, Innovations(innov, sd, acc, stat)


@numba.njit(cache=True, nogil=True)
def _position_gains(hi, lo, dt, s, P, noise, model, cache, blk):
    """Gains, predicted covariances and states (:class:`.bundles.SmootherBlock` ``blk``)
    of the epochs ``hi .. lo + 1`` of :func:`position_smooth`; ``model`` and ``cache``
    carry over blocks (the new ``model`` is returned)."""
    T = np.empty((6, N_POS))
    L = np.empty((N_POS, N_POS))
    for k in range(hi, lo, -1):
        i = hi - k
        g, model = _step_model(s[k, 0:3], dt[k], model, cache, noise)
        put_vector(blk.x_pred[i], 0, position_step(s[k], model.A, model.B, g, model.phi))
        predict_cov(model.F, model.Q, 6, 3, P[k], blk.P_pred[i], T)
        add_tilt_growth(blk.P_pred[i], noise.q_tilt[k])
        rts_gain(model.F, 6, 3, P[k], blk.P_pred[i], T, L, blk.X[i])
    return model


@numba.njit(cache=True, nogil=True)
def _position_apply(hi, lo, s, P, blk, cov_pos, cov_vel):
    """Smooth the epochs ``hi .. lo + 1`` with the gains of :func:`_position_gains`."""
    W = np.empty((2 * N_POS + 1, N_POS))
    for k in range(hi, lo, -1):
        i = hi - k
        rts_apply(s[k], P[k], blk.x_pred[i], blk.P_pred[i], s[k + 1], P[k + 1], blk.X[i], W)
        put(cov_pos[k], 0, 0, P[k, 0:3, 0:3])
        put(cov_vel[k], 0, 0, P[k, 3:6, 3:6])


def position_smooth(dt, s, P, noise):
    """RTS smoother of :func:`position_forward` (with its process ``noise``), in place on
    ``s`` and ``P``.

    Returns the smoothed position and velocity covariances (N, 3, 3) each.
    """
    n_ep = s.shape[0]
    cov_pos = empty((n_ep, 3, 3))
    cov_vel = empty((n_ep, 3, 3))
    cov_pos[-1] = P[-1, 0:3, 0:3]
    cov_vel[-1] = P[-1, 3:6, 3:6]
    state = [_initial_step_model(), np.zeros((5, 3))]

    def gains(hi, lo, blk):
        state[0] = _position_gains(hi, lo, dt, s, P, noise, state[0], state[1], blk)

    two_stage(gains, lambda hi, lo, blk: _position_apply(hi, lo, s, P, blk, cov_pos, cov_vel),
              n_ep, N_POS)
    return cov_pos, cov_vel
