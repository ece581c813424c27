"""Compiled forward filters and RTS smoothers of the decoupled attitude and position models.

The equations are those of :mod:`.seed_model`; the Kalman algebra is
:mod:`gino.estimation.kalman`; outliers among the antenna attitudes and the GNSS positions
are found by the recursive slippage test (:mod:`gino.estimation.outliers`) on each epoch's
innovation before the update, and the identified components are left out of it.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..earth import C_ne_kernel, ecef_to_llh_kernel
from ..estimation.dense import sandwich
from ..estimation.kalman import correct, rts_step
from ..estimation.outliers import slippage_test
from ..rotation import quat_mult_kernel, rotvec_to_quat_kernel
from .seed_model import (N_ATT, N_POS, accel_design, add_tilt_growth, antenna_attitude_design, attitude_noise,
                         attitude_predicted_error, attitude_step, attitude_transition,
                         coriolis_coefficients, gnss_design, gravity_cache, position_noise,
                         position_step, position_transition, rotation_residual)


@numba.njit(cache=True)
def _apply_attitude_correction(q, w, b, dx):
    q_new = quat_mult_kernel(q, rotvec_to_quat_kernel(dx[0:3]))
    q_new /= math.sqrt(np.sum(q_new * q_new))
    return q_new, w + dx[3:6], b + dx[6:9]


@numba.njit(cache=True)
def _select(H, v, R, keep):
    idx = np.flatnonzero(keep)
    m = idx.size
    Hs = np.empty((m, H.shape[1]))
    vs = np.empty(m)
    Rs = np.empty((m, m))
    for a in range(m):
        Hs[a] = H[idx[a]]
        vs[a] = v[idx[a]]
        for c in range(m):
            Rs[a, c] = R[idx[a], idx[c]]
    return Hs, vs, Rs


@numba.njit(cache=True)
def attitude_forward(t, dt, omega_m, has_next, q0, w0, P0, R_gyro, H_gyro, q_omega, sd_bg,
                     tau_g, q_rot, obs_k, obs_tau, obs_q, obs_R, critical):
    """Forward attitude filter.

    Returns the filtered nominal ``q`` (N, 4), ``omega`` (N, 3), ``bias`` (N, 3), the
    error covariance ``P`` (N, 9, 9) and per antenna-attitude observation its innovation
    (J, 3), innovation sigma (J, 3), acceptance (J, 3) and slippage statistic (J, 3).
    """
    n_ep = t.size
    n_obs = obs_k.size
    q_f = np.empty((n_ep, 4))
    w_f = np.empty((n_ep, 3))
    b_f = np.empty((n_ep, 3))
    P_f = np.empty((n_ep, N_ATT, N_ATT))
    innov = np.zeros((n_obs, 3))
    sd = np.zeros((n_obs, 3))
    acc = np.ones((n_obs, 3), np.bool_)
    stat = np.zeros((n_obs, 3))
    q, w, b, P = q0.copy(), w0.copy(), np.zeros(3), P0.copy()
    zero = np.zeros(N_ATT)
    j = 0
    for k in range(n_ep):
        if k > 0:
            h = dt[k - 1]
            phi = math.exp(-h / tau_g)
            F = attitude_transition(w, h, phi)
            q = attitude_step(q, w, h)
            b = phi * b
            P = sandwich(F, P) + attitude_noise(h, math.sqrt(q_omega * h), sd_bg, phi, q_rot, w)
        if has_next[k]:
            z = omega_m[k] - w - b
            dx, P, _, _ = correct(zero, P, z, H_gyro, R_gyro)
            q, w, b = _apply_attitude_correction(q, w, b, dx)
        while j < n_obs and obs_k[j] == k:
            q_pred = attitude_step(q, w, obs_tau[j])
            v = rotation_residual(q_pred, obs_q[j])
            H = antenna_attitude_design(w, obs_tau[j])
            S = sandwich(H, P) + obs_R[j]
            for c in range(3):
                sd[j, c] = math.sqrt(S[c, c])
            innov[j] = v
            if critical > 0.0:
                keep, wstat = slippage_test(v, S, critical)
            else:
                keep, wstat = np.ones(3, np.bool_), np.zeros(3)
            acc[j] = keep
            stat[j] = wstat
            if keep.any():
                Hs, vs, Rs = _select(H, v, obs_R[j], keep)
                dx, P, _, _ = correct(zero, P, vs, Hs, Rs)
                q, w, b = _apply_attitude_correction(q, w, b, dx)
            j += 1
        q_f[k], w_f[k], b_f[k], P_f[k] = q, w, b, P
    return q_f, w_f, b_f, P_f, innov, sd, acc, stat


@numba.njit(cache=True)
def attitude_smooth(dt, q_f, w_f, b_f, P, q_omega, sd_bg, tau_g, q_rot):
    """RTS smoother of :func:`attitude_forward`; ``P`` becomes the smoothed covariance.

    The forward errors are zero after each reset, so the smoothed error w.r.t. the
    filtered nominal obeys ``e_k = J_k (e_{k+1} - c_k)`` with ``c_k`` the filtered nominal
    at ``k + 1`` seen from the propagated one (:func:`attitude_predicted_error`).
    Returns the smoothed ``q``, ``omega``, ``bias``.
    """
    n_ep = q_f.shape[0]
    e_next = np.zeros(N_ATT)
    q_s = q_f.copy()
    w_s = w_f.copy()
    b_s = b_f.copy()
    zero = np.zeros(N_ATT)
    for k in range(n_ep - 2, -1, -1):
        h = dt[k]
        phi = math.exp(-h / tau_g)
        F = attitude_transition(w_f[k], h, phi)
        P_p = sandwich(F, P[k]) + attitude_noise(h, math.sqrt(q_omega * h), sd_bg, phi, q_rot,
                                                 w_f[k])
        c = attitude_predicted_error(q_f[k], w_f[k], b_f[k], q_f[k + 1], w_f[k + 1],
                                     b_f[k + 1], h, phi)
        # delta_{k+1} = F delta_k + c, so the prediction of k+1 is c when x_f(k) = 0
        e, P_s, _ = rts_step(zero, P[k], c, P_p, e_next, P[k + 1], F)
        P[k] = P_s
        q_s[k], w_s[k], b_s[k] = _apply_attitude_correction(q_f[k], w_f[k], b_f[k], e)
        e_next = e
    return q_s, w_s, b_s


@numba.njit(cache=True)
def _gnss_rows(s, g_k, obs_z, obs_R, obs_tau, j0, j1):
    """Stacked NED rows of the GNSS observations ``j0:j1`` of one epoch."""
    m = 3 * (j1 - j0)
    H = np.zeros((m, N_POS))
    v = np.empty(m)
    R = np.zeros((m, m))
    lat, lon, _ = ecef_to_llh_kernel(s[0], s[1], s[2])
    Cne = C_ne_kernel(lat, lon)
    for j in range(j0, j1):
        r = 3 * (j - j0)
        tau = obs_tau[j]
        He = gnss_design(tau)
        pred = He @ s + 0.5 * tau * tau * g_k
        H[r:r + 3] = Cne @ He
        v[r:r + 3] = Cne @ (obs_z[j] - pred)
        R[r:r + 3, r:r + 3] = Cne @ obs_R[j] @ Cne.T
    return H, v, R


@numba.njit(cache=True)
def _position_step_update(x, h, model, cache, q_accel, sd_b, tau_b):
    """Transition ``F``, noise ``Q`` and the step coefficients for an interval ``h``.

    ``model`` is the previous ``(h, phi, A, B, F, Q)``; it is recomputed only when the
    interval changes or gravity is re-evaluated (IMU intervals are nearly all equal).
    Returns the gravity at ``x`` and the (possibly new) model.
    """
    g, refreshed = gravity_cache(x, cache)
    h_prev, phi, A, B, F, Q = model
    if h != h_prev:
        phi = math.exp(-h / tau_b)
        A, B = coriolis_coefficients(h)
        Q = position_noise(math.sqrt(q_accel * h), sd_b, phi)
        refreshed = True
    if refreshed:
        F = position_transition(A, B, cache[2:5], phi)
    return g, (h, phi, A, B, F, Q)


@numba.njit(cache=True)
def _initial_step_model():
    return (-1.0, 1.0, np.eye(6), np.zeros((6, 3)), np.eye(N_POS), np.zeros((N_POS, N_POS)))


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
def position_forward(t, dt, a_m, R_am, C_eb, has_next, s0, P0, q_accel, sd_b, tau_b, q_tilt,
                     obs_ant, obs_k, obs_tau, obs_z, obs_R, critical):
    """Forward position filter.

    Returns the filtered state (N, 12), covariance (N, 12, 12) and per GNSS observation
    its NED innovation (J, 3), innovation sigma (J, 3), acceptance (J, 3) and slippage
    statistic (J, 3).
    """
    n_ep = t.size
    n_obs = obs_k.size
    s_f = np.empty((n_ep, N_POS))
    P_f = np.empty((n_ep, N_POS, N_POS))
    innov = np.zeros((n_obs, 3))
    sd = np.zeros((n_obs, 3))
    acc = np.ones((n_obs, 3), np.bool_)
    stat = np.zeros((n_obs, 3))
    s, P = s0.copy(), P0.copy()
    j = 0
    model = _initial_step_model()
    cache = np.zeros((5, 3))
    streak = np.zeros(3, np.int64)
    last = np.full(3, -1, np.int64)
    n_antennas = np.unique(obs_ant).size
    for k in range(n_ep):
        if k > 0:
            g, model = _position_step_update(s[0:3], dt[k - 1], model, cache, q_accel, sd_b,
                                             tau_b)
            P = add_tilt_growth(sandwich(model[4], P) + model[5], q_tilt[k - 1])
            s = position_step(s, model[2], model[3], g, model[1])
        if has_next[k]:
            s, P, _, _ = correct(s, P, a_m[k], accel_design(C_eb[k]), R_am[k])
        j1 = j
        while j1 < n_obs and obs_k[j1] == k:
            j1 += 1
        if j1 > j:
            H, v, R = _gnss_rows(s, gravity_cache(s[0:3], cache)[0], obs_z, obs_R, obs_tau,
                                 j, j1)
            S = sandwich(H, P) + R
            if critical > 0.0:
                keep, wstat = slippage_test(v, S, critical)
                inflate = _state_anomaly(keep, v, S, obs_ant[j:j1], n_antennas, streak,
                                         last)
                if inflate > 1.0:
                    P = P * inflate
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
                Hs, vs, Rs = _select(H, v, R, keep)
                s, P, _, _ = correct(s, P, Hs @ s + vs, Hs, Rs)
            j = j1
        s_f[k], P_f[k] = s, P
    return s_f, P_f, innov, sd, acc, stat


@numba.njit(cache=True)
def position_smooth(dt, s, P, q_accel, sd_b, tau_b, q_tilt):
    """RTS smoother of :func:`position_forward`, in place on ``s`` and ``P``."""
    n_ep = s.shape[0]
    model = _initial_step_model()
    cache = np.zeros((5, 3))
    for k in range(n_ep - 2, -1, -1):
        g, model = _position_step_update(s[k, 0:3], dt[k], model, cache, q_accel, sd_b, tau_b)
        s_p = position_step(s[k], model[2], model[3], g, model[1])
        P_p = add_tilt_growth(sandwich(model[4], P[k]) + model[5], q_tilt[k])
        s[k], P[k], _ = rts_step(s[k], P[k], s_p, P_p, s[k + 1], P[k + 1], model[4])
