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
from .bundles import Innovations, PositionCarry, PositionFilterInputs, StepModel
from .filter_steps import (block_rows, copied, filter_blocks, predict_cov, rts_apply,
                           rts_gain, select_kept, two_stage, update_imu)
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


@numba.njit(cache=True, nogil=True)
def _position_epochs(k0, k1, inputs, carry, model, P_rows, record, s_f, cov_pos, cov_vel,
                     cov_step, inn):
    """Epochs ``k0 .. k1 - 1`` of :class:`PositionForward` (its
    :class:`.bundles.PositionFilterInputs`) from the ``carry``
    (:class:`.bundles.PositionCarry`, left with the state of ``k1 - 1``) and the step
    ``model``; ``P_rows`` receives their covariances (row ``k - k0``); ``s_f``, ``inn``
    and, at every ``cov_step``-th epoch (row ``k // cov_step``), ``cov_pos`` and
    ``cov_vel`` their solution when ``record``.  Returns the step model."""
    ep, R_am, f0, prior_P, noise, obs, critical, n_antennas = inputs
    innov, sd, acc, stat = inn
    n_obs = obs.k.size
    s = carry.s.copy()
    cache, streak, last = carry.cache, carry.streak, carry.last
    T = np.empty((6, N_POS))
    W = np.empty((9, N_POS))
    j = carry.j[0]
    for k in range(k0, k1):
        P = P_rows[k - k0]
        if k > 0:
            g, model = _step_model(s[0:3], ep.dt[k - 1], model, cache, noise)
            predict_cov(model.F, model.Q, 6, 3, carry.P if k == k0 else P_rows[k - k0 - 1],
                        P, T)
            add_tilt_growth(P, noise.q_tilt[k - 1])
            s = position_step(s, model.A, model.B, g, model.phi)
        else:
            put(P, 0, 0, prior_P)
        if ep.has_next[k]:
            update_imu(s, P, ep.C_eb[k - f0], ep.a_m[k - f0], R_am[k - f0], W)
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
            if record:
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
        if record:
            put_vector(s_f[k], 0, s)
            if k % cov_step == 0:
                put(cov_pos[k // cov_step], 0, 0, P[0:3, 0:3])
                put(cov_vel[k // cov_step], 0, 0, P[3:6, 3:6])
    put_vector(carry.s, 0, s)
    put(carry.P, 0, 0, P_rows[k1 - 1 - k0])
    carry.j[0] = j
    return model


class PositionForward:
    """The forward position filter over the epochs ``ep`` (:class:`.inputs.Epochs`) with
    the specific force ``force(k0, k1)`` (:class:`.inputs.ForceRows`: ``a_m``, its
    covariance and ``C_eb`` of the epochs ``k0 .. k1 - 1``, computed for each block as it
    is filtered, the smoother's blocks again) from the ``prior``
    (:class:`.bundles.PositionPrior`) with the process ``noise``
    (:class:`.bundles.PositionNoise`) and the GNSS positions ``obs``
    (:class:`.inputs.GnssObs`), tested when ``critical`` > 0.

    :meth:`run` filters every epoch, keeping a checkpoint at the start of each block of
    :func:`.filter_steps.filter_blocks` when ``checkpoints``; :meth:`again` filters one
    block again from its checkpoint for its covariances (the smoother's).
    """

    def __init__(self, ep, force, prior, noise, obs, critical):
        self._ep, self._force = ep, force
        self._inputs = PositionFilterInputs(None, None, 0, prior.P, noise, obs, critical,
                                            np.unique(obs.antenna).size)
        self._s0 = prior.s
        self._checkpoints = {}
        self.P_last = None

    def run(self, checkpoints: bool, cov_step: int = 1):
        """Returns the filtered state (N, 12), its position and velocity covariances
        (M, 3, 3) each at every ``cov_step``-th epoch from the first, and the
        :class:`.bundles.Innovations` (NED) of the GNSS positions."""
        obs = self._inputs.obs
        n_ep, n_obs = self._ep.dt_s.size, obs.k.size
        s_f = np.empty((n_ep, N_POS))
        n_cov = len(range(0, n_ep, cov_step))
        cov_pos = np.empty((n_cov, 3, 3))
        cov_vel = np.empty((n_cov, 3, 3))
        inn = Innovations(np.zeros((n_obs, 3)), np.zeros((n_obs, 3)),
                          np.ones((n_obs, 3), np.bool_), np.zeros((n_obs, 3)))
        carry = PositionCarry(self._s0.copy(), np.zeros((N_POS, N_POS)), np.zeros((5, 3)),
                              np.zeros(3, np.int64), np.full(3, -1, np.int64),
                              np.zeros(1, np.int64))
        model = _initial_step_model()
        rows = block_rows(n_ep, N_POS)
        for k0 in filter_blocks(n_ep):
            if checkpoints:
                self._checkpoints[k0] = (copied(carry), model)
            k1 = min(k0 + rows.shape[0], n_ep)
            model = _position_epochs(k0, k1, self._block(k0, k1), carry, model, rows, True,
                                     s_f, cov_pos, cov_vel, cov_step, inn)
        self.P_last = carry.P
        return s_f, cov_pos, cov_vel, inn

    def again(self, k0: int, k1: int, P_rows) -> None:
        """The covariances of the epochs ``k0 .. k1 - 1`` (``k0`` the start of a block,
        ``k1`` at most the next one's) into ``P_rows``."""
        carry, model = self._checkpoints[k0]
        _position_epochs(k0, k1, self._block(k0, k1), copied(carry), model, P_rows, False,
                         *_NO_SOLUTION)

    def _block(self, k0: int, k1: int) -> PositionFilterInputs:
        """The filter's inputs with the specific force of the epochs ``k0 .. k1 - 1``."""
        a_m, R_am, C_eb = self._force(k0, k1)
        return self._inputs._replace(ep=self._ep.force(a_m, C_eb), R_am=R_am, f0=k0)


#: The solution arrays :meth:`PositionForward.again` does not record.
_NO_SOLUTION = (np.empty((0, N_POS)), np.empty((0, 3, 3)), np.empty((0, 3, 3)), 1,
                Innovations(np.empty((0, 3)), np.empty((0, 3)), np.empty((0, 3), np.bool_),
                            np.empty((0, 3))))


@numba.njit(cache=True, nogil=True)
def _position_gains(hi, lo, dt, s, noise, model, cache, blk):
    """Gains, predicted covariances and states (:class:`.bundles.SmootherBlock` ``blk``)
    of the epochs ``hi .. lo + 1`` of :func:`position_smooth` from the filtered states
    ``s`` and covariances ``blk.P``; ``model`` and ``cache`` carry over blocks (the new
    ``model`` is returned)."""
    T = np.empty((6, N_POS))
    L = np.empty((N_POS, N_POS))
    for k in range(hi, lo, -1):
        i = hi - k
        P = blk.P[k - lo - 1]
        g, model = _step_model(s[k, 0:3], dt[k], model, cache, noise)
        put_vector(blk.x_pred[i], 0, position_step(s[k], model.A, model.B, g, model.phi))
        predict_cov(model.F, model.Q, 6, 3, P, blk.P_pred[i], T)
        add_tilt_growth(blk.P_pred[i], noise.q_tilt[k])
        rts_gain(model.F, 6, 3, P, blk.P_pred[i], T, L, blk.X[i])
    return model


@numba.njit(cache=True, nogil=True)
def _position_apply(hi, lo, s, blk, P_next, cov_pos, cov_vel):
    """Smooth the epochs ``hi .. lo + 1`` with the gains of :func:`_position_gains`, their
    position and velocity covariances into ``cov_pos``, ``cov_vel`` (row ``k - lo - 1``);
    ``P_next`` holds the smoothed covariance of ``hi + 1`` and is left with that of
    ``lo + 1``."""
    W = np.empty((2 * N_POS + 1, N_POS))
    for k in range(hi, lo, -1):
        i = hi - k
        P = blk.P[k - lo - 1]
        rts_apply(s[k], P, blk.x_pred[i], blk.P_pred[i], s[k + 1],
                  P_next if k == hi else blk.P[k - lo], blk.X[i], W)
        put(cov_pos[k - lo - 1], 0, 0, P[0:3, 0:3])
        put(cov_vel[k - lo - 1], 0, 0, P[3:6, 3:6])
    put(P_next, 0, 0, blk.P[0])


def position_smooth(dt, s, forward: PositionForward, noise, smoothed) -> None:
    """RTS smoother of the forward filter ``forward`` (run with checkpoints; with its
    process ``noise``), in place on its states ``s``.

    ``smoothed(k0, k1, state, cov_pos, cov_vel, forward_pos)`` receives the smoothed
    states ``s[k0:k1]``, the position and velocity covariances and the forward filter's
    positions (row ``k - k0``, arrays valid during the call) of the epochs ``k0 .. k1 - 1``
    as each block is done (the last epoch first, then the blocks downwards): no
    covariance nor forward position of every epoch is held.
    """
    n_ep = s.shape[0]
    P_next = forward.P_last.copy()
    smoothed(n_ep - 1, n_ep, s[n_ep - 1:], P_next[None, 0:3, 0:3], P_next[None, 3:6, 3:6],
             s[n_ep - 1:, 0:3])
    state = [_initial_step_model(), np.zeros((5, 3))]
    cov_pos, cov_vel = block_rows(n_ep, 3), block_rows(n_ep, 3)

    def gains(hi, lo, blk):
        forward.again(lo + 1, hi + 1, blk.P)
        state[0] = _position_gains(hi, lo, dt, s, noise, state[0], state[1], blk)

    def apply(hi, lo, blk):
        forward_pos = s[lo + 1:hi + 1, 0:3].copy()
        _position_apply(hi, lo, s, blk, P_next, cov_pos, cov_vel)
        smoothed(lo + 1, hi + 1, s[lo + 1:hi + 1], cov_pos[:hi - lo], cov_vel[:hi - lo],
                 forward_pos)

    two_stage(gains, apply, n_ep, N_POS)
