"""Compiled forward pass of the ``eskf`` engine.

One call of :func:`forward_chunk` advances the filter over IMU epochs ``[k0, k1)``; the
caller loops over chunks so that progress can be reported and a cancel honoured.  All
state lives in arrays the caller owns, so a chunk boundary changes nothing.

Per IMU epoch: the nominal state (ECEF position, velocity, ``q_eb``) is advanced by the
mechanization kernel of :mod:`gino.mechanization` with the increments corrected for the
estimated biases and scale factors.  The covariance is propagated once per block of
``block_len`` samples (or earlier when an observation falls due) with the exact
discretisation of :func:`gino.engines.eskf.model.discretise_propagate`, the error dynamics
linearised at the block's mean specific force and rate and its middle attitude.

Every observation epoch, and every ``node_spacing_s`` without one, is a smoother *node*:
the kernel stores the predicted and updated covariance there, the transition from the
previous node and the correction fed back, which is all the RTS pass needs
(:mod:`gino.engines.eskf.smoother`).  Memory is therefore linear in the number of nodes,
not IMU epochs.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ...earth import C_ne_kernel, ecef_to_llh_kernel
from ...estimation.dense import put, put_packed, put_vector
from ...estimation.kalman import correct
from ...mechanization import (increments_kernel, navigation_state_kernel, q_eb_kernel,
                             strapdown_step_kernel)
from ...rotation import quat_mult_kernel, quat_to_dcm_kernel, rotvec_to_quat_kernel
from .measurements import ZARU, ZUPT, model
from .model import (ATT, BA, BG, N_ITA, N_ITG, POS, VEL, discretise_propagate, fill_F,
                         fill_Qc)

# integer state slots
I_PTR, I_NODE, I_BLOCK_K0, I_BLOCK_N = range(4)
# float state slots
F_T_NODE, F_BLOCK_T = range(2)
# columns of the innovation statistics: normalised innovation squared, log det of its
# covariance (for the likelihood of the noise estimation)
STAT_NIS, STAT_LOGDET = range(2)


@numba.njit(cache=True)
def apply_correction(nav, err, dx, lay):
    """Feed the error estimate ``dx`` back into the nominal state ``nav`` and the nominal
    values ``err`` (nx,) of the other states (same slots; the first nine unused)."""
    for i in range(3):
        nav[i] += dx[POS + i]
        nav[3 + i] += dx[VEL + i]
    for i in range(BG, lay.nx):
        err[i] += dx[i]
    dq = rotvec_to_quat_kernel(dx[ATT:ATT + 3])
    q = quat_mult_kernel(dq, nav[6:10])
    nrm = math.sqrt(q[0] ** 2 + q[1] ** 2 + q[2] ** 2 + q[3] ** 2)
    for i in range(4):
        nav[6 + i] = q[i] / nrm


@numba.njit(cache=True)
def corrected_increments(dth, dv, err, dt, lay):
    """Increments of one sample with the estimated biases and scale factors removed."""
    th = np.empty(3)
    v = np.empty(3)
    for i in range(3):
        th[i] = dth[i] - err[BG + i] * dt
        v[i] = dv[i] - err[BA + i] * dt
        if lay.sg >= 0:
            th[i] /= 1.0 + err[lay.sg + i]
        if lay.sa >= 0:
            v[i] /= 1.0 + err[lay.sa + i]
    return th, v


@numba.njit(cache=True)
def corrected_rates(dth, dv, err, dt, lay):
    """Angular rate and specific force of one sample, estimated biases and scales removed."""
    w = np.empty(3)
    f = np.empty(3)
    for i in range(3):
        w[i] = dth[i] / dt - err[BG + i]
        f[i] = dv[i] / dt - err[BA + i]
        if lay.sg >= 0:
            w[i] /= 1.0 + err[lay.sg + i]
        if lay.sa >= 0:
            f[i] /= 1.0 + err[lay.sa + i]
    return w, f


@numba.njit(cache=True)
def sigma9(P, r_e):
    """1-sigma position, velocity (m, m/s) and attitude (rad) in NED from ECEF ``P``."""
    lat, lon, _ = ecef_to_llh_kernel(r_e[0], r_e[1], r_e[2])
    C = C_ne_kernel(lat, lon)
    out = np.empty(9)
    for b in range(3):
        o = 3 * b
        for i in range(3):
            acc = 0.0
            for j in range(3):
                row = 0.0
                for m in range(3):
                    row += P[o + j, o + m] * C[i, m]
                acc += C[i, j] * row
            out[o + i] = math.sqrt(max(acc, 0.0))
    return out


@numba.njit(cache=True)
def _flush_block(k, nav_q, st, tun, F, Qc, Phi, wa, wb, sig_now):
    """Propagate ``st.P`` over the open block (epochs ist[I_BLOCK_K0]+1 .. k)."""
    ist, fst, blk = st.ist, st.fst, st.blk
    n_s = ist[I_BLOCK_N]
    T = fst[F_BLOCK_T]
    if n_s == 0 or T <= 0.0:
        return
    w_b, f_b = corrected_rates(blk[0:3], blk[3:6], st.err, T, tun.lay)
    # linearise at the attitude in the middle of the block (epochs K0+1 .. k)
    C = quat_to_dcm_kernel(nav_q[(ist[I_BLOCK_K0] + 1 + k) // 2])
    fill_F(F, C, f_b, w_b, st.nav[0:3], tun.noise[N_ITG], tun.noise[N_ITA], tun.lay)
    fill_Qc(Qc, tun.noise, tun.lay)
    discretise_propagate(F, Qc, T, st.P, Phi, wa, wb)
    Pc = Phi @ st.Phi_chain
    put(st.Phi_chain, 0, 0, Pc)
    for i in range(6):
        blk[i] = 0.0
    ist[I_BLOCK_N] = 0
    ist[I_BLOCK_K0] = k
    fst[F_BLOCK_T] = 0.0
    s = sigma9(st.P, st.nav[0:3])
    for i in range(9):
        sig_now[i] = s[i]


@numba.njit(cache=True)
def _update(p, k, j, imu, st, tun, sched, nodes, inn, w_last, f_last):
    """Observation ``p`` at IMU epoch ``k`` (node ``j``): test, correct, record."""
    nx = st.P.shape[0]
    kind = sched.kind[p]
    y, H, R = model(kind, sched.pay[p], imu.t[k] - sched.t[p], st.nav[0:3], st.nav[3:6],
                    st.nav[6:10], w_last, f_last, st.err, tun.lay)
    gate = sched.gate[p]
    if st.reject_run[kind] >= tun.max_reject and kind != ZUPT and kind != ZARU:
        gate = 0.0
    S = H @ st.P @ H.T + R
    nis = y @ np.linalg.solve(S, y)
    ok = not (gate > 0.0 and nis > gate)
    if ok:
        dx, Pn, _, _ = correct(np.zeros(nx), st.P, y, H, R)
        put(st.P, 0, 0, Pn)
        apply_correction(st.nav, st.err, dx, tun.lay)
        for a in range(nx):
            nodes.delta[j, a] += dx[a]
        st.reject_run[kind] = 0
    else:
        st.reject_run[kind] += 1
    for c in range(y.size):
        inn.val[p, c] = y[c]
        inn.sd[p, c] = math.sqrt(S[c, c])
    inn.ok[p] = ok
    inn.stat[p, STAT_NIS] = nis
    inn.stat[p, STAT_LOGDET] = np.linalg.slogdet(S)[1]
    inn.k[p] = k


@numba.njit(cache=True)
def forward_chunk(k0, k1, imu, st, tun, sched, out, nodes, inn):
    """Advance the filter over IMU epochs ``[k0, k1)``, ``k0 >= 1`` (epoch 0 is the start).

    The bundles are those of :mod:`.bundles`: ``imu`` the increments, ``st`` the running
    state (updated in place), ``tun`` the fixed settings, ``sched`` the observations,
    ``out`` the forward solution per epoch, ``nodes`` the smoother's nodes and ``inn`` the
    innovations (all written in place).

    ``st.reject_run`` counts consecutive rejections per observation type; after
    ``tun.max_reject`` in a row the next one is accepted whatever its test (the filter,
    not the data, has lost its way), except for ZUPT and ZARU, whose rejection in a row
    means the vehicle is moving.
    """
    t, ist, fst, nav = imu.t, st.ist, st.fst, st.nav
    nx = st.P.shape[0]
    F = np.zeros((nx, nx))
    Qc = np.zeros((nx, nx))
    Phi = np.zeros((nx, nx))
    wa = np.zeros((nx, nx))
    wb = np.zeros((nx, nx))
    sig_now = st.sig
    m_total = sched.t.size
    for k in range(k0, k1):
        dt = t[k] - t[k - 1]
        th, dv = corrected_increments(imu.dtheta[k], imu.dvel[k], st.err, dt, tun.lay)
        w_last = th / dt
        f_last = dv / dt
        # the inertial frame of the step coincides with ECEF at its start, so q_ib = q_eb
        dphi, dv_b = increments_kernel(th, dv, st.prev[0:3], st.prev[3:6], True)
        r, v, q_ib = strapdown_step_kernel(nav[0:3], nav[3:6], nav[6:10], 0.0, dphi, dv_b, dt)
        put_vector(nav, 0, r)
        put_vector(nav, 3, v)
        put_vector(nav, 6, q_eb_kernel(q_ib, dt))
        put_vector(st.prev, 0, th)
        put_vector(st.prev, 3, dv)
        for i in range(3):
            st.blk[i] += imu.dtheta[k, i]
            st.blk[3 + i] += imu.dvel[k, i]
        fst[F_BLOCK_T] += dt
        ist[I_BLOCK_N] += 1
        # nominal before any update at this epoch (the middle-of-block attitude uses it)
        put_vector(out.q[k], 0, nav[6:10])
        due = ist[I_PTR] < m_total and sched.t[ist[I_PTR]] <= t[k] + 1e-9
        new_node = due or (t[k] - fst[F_T_NODE] >= tun.node_spacing_s) or k == t.size - 1
        if ist[I_BLOCK_N] >= tun.block_len or new_node:
            _flush_block(k, out.q, st, tun, F, Qc, Phi, wa, wb, sig_now)
        if new_node:
            j = ist[I_NODE]
            nodes.k[j] = k
            put_packed(nodes.Ppred[j], st.P)
            put(nodes.Phi[j], 0, 0, st.Phi_chain)
            nodes.delta[j, :] = 0.0
            for a in range(nx):
                for b in range(nx):
                    st.Phi_chain[a, b] = 1.0 if a == b else 0.0
            while ist[I_PTR] < m_total and sched.t[ist[I_PTR]] <= t[k] + 1e-9:
                _update(ist[I_PTR], k, j, imu, st, tun, sched, nodes, inn, w_last, f_last)
                ist[I_PTR] += 1
            put_packed(nodes.Ppost[j], st.P)
            put_vector(nodes.err[j], 0, st.err)
            ist[I_NODE] = j + 1
            fst[F_T_NODE] = t[k]
            s = sigma9(st.P, nav[0:3])
            for i in range(9):
                sig_now[i] = s[i]
        put_vector(out.r[k], 0, nav[0:3])
        put_vector(out.v[k], 0, nav[3:6])
        put_vector(out.q[k], 0, nav[6:10])
        if k % tun.sig_step == 0:
            row = k // tun.sig_step
            for b in range(3):
                for i in range(3):
                    out.sig[b, row, i] = sig_now[3 * b + i]


@numba.njit(cache=True)
def ecef_to_navigation(r_e, v_e, q_eb, sig, consider, llh, vel_n, q_nb, sd):
    """Geodetic position, NED velocity, ``q_nb`` and sigmas of every epoch.

    The sigmas ``sd`` (3, n, 3) (position, velocity, attitude) are
    ``sqrt(sig^2 + consider)``: the filter's sigma ``sig`` (3, n, 3) with the variance
    (9,) of the errors it does not estimate added.  Every output may be its input (``llh``
    the array of ``r_e``, ``vel_n`` of ``v_e``, ``q_nb`` of ``q_eb``, ``sd`` of ``sig``):
    each epoch is read before it is written, so a solution can become a trajectory in place
    without a second copy.  Serial: the caller converts in chunks (for cancel), and numba's
    thread pool costs more than it gains on chunks of this size on a loaded two-core
    machine.
    """
    for k in range(r_e.shape[0]):
        llh_k, vel_k, q_k = navigation_state_kernel(r_e[k], v_e[k], q_eb[k], 0.0)
        put_vector(llh[k], 0, llh_k)
        put_vector(vel_n[k], 0, vel_k)
        put_vector(q_nb[k], 0, q_k)
        for b in range(3):
            for i in range(3):
                sd[b, k, i] = math.sqrt(sig[b, k, i] * sig[b, k, i] + consider[3 * b + i])


@numba.njit(cache=True)
def ned_difference(llh_ref, r_a, r_b, out):
    """``C_ne (r_a - r_b)`` at every epoch (NED at ``llh_ref``), in place."""
    for k in range(r_a.shape[0]):
        C = C_ne_kernel(llh_ref[k, 0], llh_ref[k, 1])
        for i in range(3):
            out[k, i] = (C[i, 0] * (r_a[k, 0] - r_b[k, 0]) + C[i, 1] * (r_a[k, 1] - r_b[k, 1])
                         + C[i, 2] * (r_a[k, 2] - r_b[k, 2]))
