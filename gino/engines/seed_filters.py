"""Compiled forward filters and RTS smoothers of the decoupled attitude and position models.

The equations are those of :mod:`.seed_model`; the Kalman algebra is
:mod:`gino.estimation.kalman`; outliers among the antenna attitudes and the GNSS positions
are found by the recursive slippage test (:mod:`gino.estimation.outliers`) on each epoch's
innovation before the update, and the identified components are left out of it.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor

import numba
import numpy as np

from ..earth import C_ne_kernel, ecef_to_llh_kernel
from ..estimation.dense import chol_lower, chol_solve, sandwich
from ..estimation.kalman import correct
from ..estimation.outliers import slippage_test
from ..memory import empty
from .seed_model import (N_ATT, N_POS, add_tilt_growth, antenna_attitude_design,
                         attitude_noise_into, attitude_predicted_error_into, attitude_step,
                         attitude_step_t, attitude_transition_into, coriolis_coefficients,
                         gnss_design, gravity_cache, position_noise, position_step,
                         position_transition, rotation_residual)


# The transitions of both filters are ``F = [[G, 0, 0], [0, I_c, 0], [0, 0, phi I]]`` with
# ``G = F[:m, :m + c]`` (attitude: m = c = 3; position: m = 6, c = 3), the process noise is
# diagonal, and the IMU measurements' design is ``H = [0, I_3, M]`` on the last six states
# (gyro: M = I, accelerometers: M = C_eb).  The kernels below exploit that structure and
# work in place on preallocated arrays: a dense product per epoch would cost several times
# more, and an allocation per epoch as much as the arithmetic.
@numba.njit(cache=True)
def _predict_cov(F, Q, m, c, P, out, T):
    """``out = F P F' + Q`` (symmetric) for the block transition above; ``T`` (m, n)
    receives ``G P[:m + c]``, the first ``m`` rows of ``F P``."""
    n = P.shape[0]
    mc = m + c
    phi = F[n - 1, n - 1]
    for i in range(m):
        for j in range(n):
            T[i, j] = 0.0
        for a in range(mc):
            f = F[i, a]
            for j in range(n):
                T[i, j] += f * P[a, j]
    for i in range(m):
        for j in range(i + 1):
            t = 0.0
            for a in range(mc):
                t += T[i, a] * F[j, a]
            out[i, j] = t
            out[j, i] = t
        for j in range(m, mc):
            out[i, j] = T[i, j]
            out[j, i] = T[i, j]
        for j in range(mc, n):
            t = phi * T[i, j]
            out[i, j] = t
            out[j, i] = t
    for i in range(m, mc):
        for j in range(m, mc):
            out[i, j] = P[i, j]
        for j in range(mc, n):
            t = phi * P[i, j]
            out[i, j] = t
            out[j, i] = t
    phi2 = phi * phi
    for i in range(mc, n):
        for j in range(mc, n):
            out[i, j] = phi2 * P[i, j]
    for i in range(n):
        out[i, i] += Q[i, i]


@numba.njit(cache=True)
def _update_imu(x, P, M, z, R, W):
    """Kalman update in place of ``x`` and ``P`` with ``z = H x + e``, ``cov(e) = R``,
    ``H = [0, I_3, M]`` on the last six states.  ``W`` (9, n) is work space."""
    n = P.shape[0]
    o = n - 6
    HP = W[0:3]
    Kt = W[3:6]
    S = W[6:9, 0:3]
    L = W[6:9, 3:6]
    v = W[6, 6:9]
    for r in range(3):
        for j in range(n):
            HP[r, j] = P[o + r, j]
        for c in range(3):
            f = M[r, c]
            for j in range(n):
                HP[r, j] += f * P[o + 3 + c, j]
    for r in range(3):
        for s in range(3):
            t = HP[r, o + s]
            for c in range(3):
                t += HP[r, o + 3 + c] * M[s, c]
            S[r, s] = t + R[r, s]
    for r in range(3):
        for s in range(r):
            t = 0.5 * (S[r, s] + S[s, r])
            S[r, s] = t
            S[s, r] = t
    for r in range(3):
        t = z[r] - x[o + r]
        for c in range(3):
            t -= M[r, c] * x[o + 3 + c]
        v[r] = t
    for r in range(3):
        for j in range(n):
            Kt[r, j] = HP[r, j]
    if chol_lower(S, L):
        chol_solve(L, Kt)
    else:
        Kt[:, :] = np.linalg.solve(S, HP)
    for r in range(3):
        for j in range(n):
            x[j] += Kt[r, j] * v[r]
    for i in range(n):
        for j in range(i + 1):
            t = P[i, j]
            for a in range(3):
                t -= HP[a, i] * Kt[a, j]
            P[i, j] = t
            P[j, i] = t


@numba.njit(cache=True)
def _rts_gain(F, m, c, P, P_p, T, L, X):
    """``X = J' = P_p^-1 F P``, the transposed Rauch-Tung-Striebel gain of epoch k.

    ``P``: filtered covariance of k; ``P_p``: its prediction of ``k + 1`` through ``F``,
    with ``T`` the first ``m`` rows of ``F P`` (as left by :func:`_predict_cov`);
    ``L`` (n, n) is work space.
    """
    n = P.shape[0]
    mc = m + c
    phi = F[n - 1, n - 1]
    for i in range(m):
        for j in range(n):
            X[i, j] = T[i, j]
    for i in range(m, mc):
        for j in range(n):
            X[i, j] = P[i, j]
    for i in range(mc, n):
        for j in range(n):
            X[i, j] = phi * P[i, j]
    if chol_lower(P_p, L):
        chol_solve(L, X)
    else:
        X[:, :] = np.linalg.solve(P_p, X.copy())


@numba.njit(cache=True)
def _rts_apply(x, P, x_p, P_p, x_next, P_next, X, W):
    """The smoothed ``x``, ``P`` of epoch k in place on the filtered ones, with the gain
    ``X = J'`` of :func:`_rts_gain`, the prediction ``x_p``, ``P_p`` of ``k + 1`` and the
    smoothed ``x_next``, ``P_next``.  ``W`` (2 n + 1, n) is work space."""
    n = P.shape[0]
    D = W[0:n]
    JD = W[n:2 * n]
    e = W[2 * n]
    for r in range(n):
        e[r] = x_next[r] - x_p[r]
    for r in range(n):
        for j in range(n):
            x[j] += X[r, j] * e[r]
    for i in range(n):
        for j in range(n):
            D[i, j] = P_next[i, j] - P_p[i, j]
    # JD = J D = X' D
    for i in range(n):
        for j in range(n):
            JD[i, j] = 0.0
    for r in range(n):
        for i in range(n):
            f = X[r, i]
            for j in range(n):
                JD[i, j] += f * D[r, j]
    # P += JD J' (lower triangle, mirrored)
    for i in range(n):
        for j in range(i + 1):
            t = 0.0
            for r in range(n):
                t += JD[i, r] * X[r, j]
            t += P[i, j]
            P[i, j] = t
            P[j, i] = t


#: Epochs per block of the smoothers: the gains of one block are computed (in a second
#: thread when there is a second core) while the previous block is smoothed.
SMOOTH_BLOCK = 2048


def _usable_cores() -> int:
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def _two_stage(gains, apply, n_ep: int, make_buffers) -> None:
    """Run a smoother over the epochs ``n_ep - 2 .. 0`` in blocks: ``gains(hi, lo, buf)``
    then ``apply(hi, lo, buf)`` for each block ``hi .. lo + 1`` (descending), the gains
    of the next block overlapping the smoothing of the current one when two cores are
    available.  The results do not depend on the overlap."""
    blocks = [(hi, max(hi - SMOOTH_BLOCK, -1)) for hi in range(n_ep - 2, -1, -SMOOTH_BLOCK)]
    if not blocks:
        return
    if _usable_cores() < 2 or len(blocks) == 1:
        buf = make_buffers()
        for hi, lo in blocks:
            gains(hi, lo, buf)
            apply(hi, lo, buf)
        return
    bufs = (make_buffers(), make_buffers())
    with ThreadPoolExecutor(1) as pool:
        pending = pool.submit(gains, *blocks[0], bufs[0])
        for i, (hi, lo) in enumerate(blocks):
            pending.result()
            if i + 1 < len(blocks):
                pending = pool.submit(gains, *blocks[i + 1], bufs[(i + 1) % 2])
            apply(hi, lo, bufs[i % 2])


@numba.njit(cache=True)
def _apply_attitude_correction(q, w, b, dx, q_out, w_out, b_out):
    """``q exp(dx[0:3])`` (unit), ``w + dx[3:6]``, ``b + dx[6:9]`` into the outputs (which
    may be the inputs)."""
    q_out[0], q_out[1], q_out[2], q_out[3] = attitude_step_t(q, dx, 1.0)
    for i in range(3):
        w_out[i] = w[i] + dx[3 + i]
        b_out[i] = b[i] + dx[6 + i]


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
                     tau_g, q_rot, obs_k, obs_tau, obs_q, obs_R, critical, P_f):
    """Forward attitude filter; ``P_f`` (N, 9, 9) receives the error covariances.

    Returns the filtered nominal ``q`` (N, 4), ``omega`` (N, 3), ``bias`` (N, 3), the
    error covariance ``P`` (N, 9, 9), its attitude block (N, 3, 3) and per
    antenna-attitude observation its innovation (J, 3), innovation sigma (J, 3),
    acceptance (J, 3) and slippage statistic (J, 3).
    """
    n_ep = t.size
    n_obs = obs_k.size
    q_f = np.empty((n_ep, 4))
    w_f = np.empty((n_ep, 3))
    b_f = np.empty((n_ep, 3))
    cov_f = np.empty((n_ep, 3, 3))
    innov = np.zeros((n_obs, 3))
    sd = np.zeros((n_obs, 3))
    acc = np.ones((n_obs, 3), np.bool_)
    stat = np.zeros((n_obs, 3))
    q, w, b = q0.copy(), w0.copy(), np.zeros(3)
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
            h = dt[k - 1]
            phi = math.exp(-h / tau_g)
            attitude_transition_into(F, w, h, phi)
            attitude_noise_into(Q, h, math.sqrt(q_omega * h), sd_bg, phi, q_rot, w)
            q[0], q[1], q[2], q[3] = attitude_step_t(q, w, h)
            b *= phi
            _predict_cov(F, Q, 3, 3, P_f[k - 1], P, T)
        else:
            P[:, :] = P0
        if has_next[k]:
            dx[:] = 0.0
            for i in range(3):
                z[i] = omega_m[k, i] - w[i] - b[i]
            _update_imu(dx, P, M_gyro, z, R_gyro, W)
            _apply_attitude_correction(q, w, b, dx, q, w, b)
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
                dx[:] = 0.0
                dx_a, P_a, _, _ = correct(dx, P, vs, Hs, Rs)
                P[:, :] = P_a
                _apply_attitude_correction(q, w, b, dx_a, q, w, b)
            j += 1
        q_f[k], w_f[k], b_f[k] = q, w, b
        cov_f[k] = P[0:3, 0:3]
    return q_f, w_f, b_f, P_f, cov_f, innov, sd, acc, stat


@numba.njit(cache=True, nogil=True)
def _attitude_gains(hi, lo, dt, q_f, w_f, b_f, P, q_omega, sd_bg, tau_g, q_rot, X, P_p, c):
    """Gains ``X``, predicted covariances ``P_p`` and predicted errors ``c`` of the
    epochs ``hi .. lo + 1`` (row ``hi - k``) of :func:`attitude_smooth`."""
    T = np.empty((3, N_ATT))
    L = np.empty((N_ATT, N_ATT))
    F = np.zeros((N_ATT, N_ATT))
    Q = np.zeros((N_ATT, N_ATT))
    for k in range(hi, lo, -1):
        i = hi - k
        h = dt[k]
        phi = math.exp(-h / tau_g)
        attitude_transition_into(F, w_f[k], h, phi)
        attitude_noise_into(Q, h, math.sqrt(q_omega * h), sd_bg, phi, q_rot, w_f[k])
        _predict_cov(F, Q, 3, 3, P[k], P_p[i], T)
        attitude_predicted_error_into(c[i], q_f[k], w_f[k], b_f[k], q_f[k + 1], w_f[k + 1],
                                      b_f[k + 1], h, phi)
        _rts_gain(F, 3, 3, P[k], P_p[i], T, L, X[i])


@numba.njit(cache=True, nogil=True)
def _attitude_apply(hi, lo, q_f, w_f, b_f, P, X, P_p, c, e_next, q_s, w_s, b_s, cov_s):
    """Smooth the epochs ``hi .. lo + 1`` with the gains of :func:`_attitude_gains`;
    ``e_next`` holds the smoothed error of ``hi + 1`` and is left with that of
    ``lo + 1``."""
    W = np.empty((2 * N_ATT + 1, N_ATT))
    e = np.empty(N_ATT)
    for k in range(hi, lo, -1):
        i = hi - k
        # delta_{k+1} = F delta_k + c, so the prediction of k+1 is c when x_f(k) = 0
        e[:] = 0.0
        _rts_apply(e, P[k], c[i], P_p[i], e_next, P[k + 1], X[i], W)
        _apply_attitude_correction(q_f[k], w_f[k], b_f[k], e, q_s[k], w_s[k], b_s[k])
        cov_s[k] = P[k, 0:3, 0:3]
        e_next[:] = e


def attitude_smooth(dt, q_f, w_f, b_f, P, q_omega, sd_bg, tau_g, q_rot, smoothed=None):
    """RTS smoother of :func:`attitude_forward`; ``P`` becomes the smoothed covariance.

    The forward errors are zero after each reset, so the smoothed error w.r.t. the
    filtered nominal obeys ``e_k = J_k (e_{k+1} - c_k)`` with ``c_k`` the filtered nominal
    at ``k + 1`` seen from the propagated one (:func:`attitude_predicted_error_into`).
    ``smoothed(k0, k1, q, omega, cov)``, optional, is called as the epochs ``k0 .. k1 - 1``
    are done (while the next gains are being computed).
    Returns the smoothed ``q``, ``omega``, ``bias`` and attitude covariance (N, 3, 3).
    """
    n_ep = q_f.shape[0]
    q_s, w_s, b_s = q_f.copy(), w_f.copy(), b_f.copy()
    cov_s = empty((n_ep, 3, 3))
    cov_s[-1] = P[-1, 0:3, 0:3]
    e_next = np.zeros(N_ATT)
    done = smoothed if smoothed is not None else (lambda k0, k1, q, w, cov: None)
    done(n_ep - 1, n_ep, q_s, w_s, cov_s)

    def apply(hi, lo, b):
        _attitude_apply(hi, lo, q_f, w_f, b_f, P, *b, e_next, q_s, w_s, b_s, cov_s)
        done(lo + 1, hi + 1, q_s, w_s, cov_s)

    def buffers():
        m = min(SMOOTH_BLOCK, n_ep)
        return (np.empty((m, N_ATT, N_ATT)), np.empty((m, N_ATT, N_ATT)),
                np.empty((m, N_ATT)))

    _two_stage(
        lambda hi, lo, b: _attitude_gains(hi, lo, dt, q_f, w_f, b_f, P, q_omega, sd_bg,
                                          tau_g, q_rot, *b),
        apply, n_ep, buffers)
    return q_s, w_s, b_s, cov_s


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
                     obs_ant, obs_k, obs_tau, obs_z, obs_R, critical, P_f):
    """Forward position filter; ``P_f`` (N, 12, 12) receives the covariances.

    Returns the filtered state (N, 12), covariance (N, 12, 12), its position and
    velocity blocks (N, 3, 3) each and per GNSS observation its NED innovation (J, 3),
    innovation sigma (J, 3), acceptance (J, 3) and slippage statistic (J, 3).
    """
    n_ep = t.size
    n_obs = obs_k.size
    s_f = np.empty((n_ep, N_POS))
    cov_pos = np.empty((n_ep, 3, 3))
    cov_vel = np.empty((n_ep, 3, 3))
    innov = np.zeros((n_obs, 3))
    sd = np.zeros((n_obs, 3))
    acc = np.ones((n_obs, 3), np.bool_)
    stat = np.zeros((n_obs, 3))
    s = s0.copy()
    T = np.empty((6, N_POS))
    W = np.empty((9, N_POS))
    j = 0
    model = _initial_step_model()
    cache = np.zeros((5, 3))
    streak = np.zeros(3, np.int64)
    last = np.full(3, -1, np.int64)
    n_antennas = np.unique(obs_ant).size
    for k in range(n_ep):
        P = P_f[k]
        if k > 0:
            g, model = _position_step_update(s[0:3], dt[k - 1], model, cache, q_accel, sd_b,
                                             tau_b)
            _predict_cov(model[4], model[5], 6, 3, P_f[k - 1], P, T)
            add_tilt_growth(P, q_tilt[k - 1])
            s = position_step(s, model[2], model[3], g, model[1])
        else:
            P[:, :] = P0
        if has_next[k]:
            _update_imu(s, P, C_eb[k], a_m[k], R_am[k], W)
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
                Hs, vs, Rs = _select(H, v, R, keep)
                s, P_g, _, _ = correct(s, P, Hs @ s + vs, Hs, Rs)
                P[:, :] = P_g
            j = j1
        s_f[k] = s
        cov_pos[k] = P[0:3, 0:3]
        cov_vel[k] = P[3:6, 3:6]
    return s_f, P_f, cov_pos, cov_vel, innov, sd, acc, stat


@numba.njit(cache=True, nogil=True)
def _position_gains(hi, lo, dt, s, P, q_accel, sd_b, tau_b, q_tilt, model, cache, X, P_p,
                    s_p):
    """Gains ``X``, predicted covariances ``P_p`` and states ``s_p`` of the epochs
    ``hi .. lo + 1`` (row ``hi - k``) of :func:`position_smooth`; ``model`` and ``cache``
    carry over blocks (the new ``model`` is returned)."""
    T = np.empty((6, N_POS))
    L = np.empty((N_POS, N_POS))
    for k in range(hi, lo, -1):
        i = hi - k
        g, model = _position_step_update(s[k, 0:3], dt[k], model, cache, q_accel, sd_b, tau_b)
        s_p[i] = position_step(s[k], model[2], model[3], g, model[1])
        _predict_cov(model[4], model[5], 6, 3, P[k], P_p[i], T)
        add_tilt_growth(P_p[i], q_tilt[k])
        _rts_gain(model[4], 6, 3, P[k], P_p[i], T, L, X[i])
    return model


@numba.njit(cache=True, nogil=True)
def _position_apply(hi, lo, s, P, X, P_p, s_p, cov_pos, cov_vel):
    """Smooth the epochs ``hi .. lo + 1`` with the gains of :func:`_position_gains`."""
    W = np.empty((2 * N_POS + 1, N_POS))
    for k in range(hi, lo, -1):
        i = hi - k
        _rts_apply(s[k], P[k], s_p[i], P_p[i], s[k + 1], P[k + 1], X[i], W)
        cov_pos[k] = P[k, 0:3, 0:3]
        cov_vel[k] = P[k, 3:6, 3:6]


def position_smooth(dt, s, P, q_accel, sd_b, tau_b, q_tilt):
    """RTS smoother of :func:`position_forward`, in place on ``s`` and ``P``.

    Returns the smoothed position and velocity covariances (N, 3, 3) each.
    """
    n_ep = s.shape[0]
    cov_pos = empty((n_ep, 3, 3))
    cov_vel = empty((n_ep, 3, 3))
    cov_pos[-1] = P[-1, 0:3, 0:3]
    cov_vel[-1] = P[-1, 3:6, 3:6]
    state = [_initial_step_model(), np.zeros((5, 3))]

    def gains(hi, lo, b):
        state[0] = _position_gains(hi, lo, dt, s, P, q_accel, sd_b, tau_b, q_tilt, state[0],
                                   state[1], *b)

    def buffers():
        m = min(SMOOTH_BLOCK, n_ep)
        return (np.empty((m, N_POS, N_POS)), np.empty((m, N_POS, N_POS)),
                np.empty((m, N_POS)))

    _two_stage(gains, lambda hi, lo, b: _position_apply(hi, lo, s, P, *b, cov_pos, cov_vel),
               n_ep, buffers)
    return cov_pos, cov_vel
