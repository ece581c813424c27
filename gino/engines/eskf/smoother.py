"""Rauch-Tung-Striebel smoother of the ``eskf`` engine, over the filter's nodes.

The forward pass (:mod:`gino.engines.eskf.kernels`) corrects its nominal state by feedback,
so after each node the filtered error is zero and the smoother works on error states
relative to the stored nominal.  Between node ``j`` and ``j+1`` the forward filter's
prediction of the error is zero relative to the *predicted* nominal at ``j+1``, which
differs from the corrected nominal there by the correction ``delta_{j+1}`` fed back.  The
RTS recursion (:func:`gino.estimation.kalman.rts_step` with the predicted error
``-delta_{j+1}``) is therefore::

    A_j   = P_j|j Phi_j+1' P_j+1|j^-1
    dx_j  = A_j (dx_j+1 + delta_j+1)
    P^s_j = P_j|j + A_j (P^s_j+1 - P_j+1|j) A_j'

with ``dx = 0`` and ``P^s = P`` at the last node.  Between nodes the smoothed error is
re-propagated forward with the dominant error dynamics (attitude into velocity, biases
and scale factors into attitude and velocity, velocity into position) and the small
mismatch at the next node is spread linearly in time, so the smoothed trajectory is
continuous at every node.  Nodes are at most ``node_spacing_s`` apart, so the smoother
also fills GNSS outages.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ...estimation.dense import put, put_vector, unpacked
from ...estimation.kalman import rts_step
from ...rotation import quat_mult_kernel, quat_to_dcm_kernel, rotvec_to_quat_kernel
from .kernels import corrected_rates, sigma9
from .model import ATT, BA, BG, POS, VEL


@numba.njit(cache=True)
def rts_range(node_Ppred, node_Ppost, node_Phi, node_delta, j_lo, j_hi, scale, x_next,
              P_next, r_nodes, dxs, sig, var):
    """Backward RTS steps over the nodes ``j_hi - 1`` down to ``j_lo``, in place.

    Writes at each node ``j`` the smoothed error ``dxs[j]``, the smoothed 1-sigma NED
    position, velocity and attitude ``sig[j]`` (9,) (at the node's position ``r_nodes[j]``)
    and the diagonal ``var[j]`` of the smoothed covariance, which is not kept.

    ``x_next``/``P_next`` hold the smoothed (scaled) error and covariance at node
    ``j_hi`` on entry and at ``j_lo`` on return, so successive ranges continue the
    recursion (the caller starts from the last node, where smoothed = filtered).  The
    steps of :func:`gino.estimation.kalman.rts_step` run on the error state divided by
    ``scale`` (nx,) (its initial sigma), so that the solves with the predicted covariance
    see a matrix of unit diagonal order instead of one spanning 20 decades.
    """
    nx = node_Phi.shape[1]
    d = 1.0 / scale
    # outer products written out (np.outer compiles a wrapper of its own)
    D = np.empty((nx, nx))
    Phi_scale = np.empty((nx, nx))
    for a in range(nx):
        for b in range(nx):
            D[a, b] = d[a] * d[b]
            Phi_scale[a, b] = d[a] * scale[b]
    x_f = np.zeros(nx)
    for j in range(j_hi - 1, j_lo - 1, -1):
        x_s, P_s, _ = rts_step(x_f, unpacked(node_Ppost[j], nx) * D, -node_delta[j + 1] * d,
                               unpacked(node_Ppred[j + 1], nx) * D, x_next, P_next,
                               node_Phi[j + 1] * Phi_scale)
        put_vector(dxs[j], 0, x_s * scale)
        P_j = P_s / D
        put_vector(sig[j], 0, sigma9(P_j, r_nodes[j]))
        for a in range(nx):
            var[j, a] = P_j[a, a]
        put_vector(x_next, 0, x_s)
        put(P_next, 0, 0, P_s)


def rts(node_Ppred, node_Ppost, node_Phi, node_delta, n_nodes, scale, r_nodes, chunk=None,
        should_stop=None):
    """Smoothed error ``dx`` (N, nx), 1-sigma NED position, velocity and attitude (N, 9)
    and covariance diagonal (N, nx) at the nodes, whose ECEF positions are ``r_nodes``
    (N, 3).

    Runs :func:`rts_range` over ``chunk`` nodes at a time (all at once when None) and
    calls ``should_stop`` (:func:`gino.progress.check_stop`) between them.  The smoothed
    covariances themselves are not kept (as large as the nodes' own).
    """
    from ...progress import check_stop
    nx = node_Phi.shape[1]
    dxs = np.zeros((n_nodes, nx))
    sig = np.empty((n_nodes, 9))
    var = np.empty((n_nodes, nx))
    P_last = unpacked(node_Ppost[n_nodes - 1], nx)
    put_vector(sig[n_nodes - 1], 0, sigma9(P_last, r_nodes[n_nodes - 1]))
    put_vector(var[n_nodes - 1], 0, np.diagonal(P_last))
    x_next = np.zeros(nx)
    P_next = P_last / np.outer(scale, scale)
    step = chunk or n_nodes
    for j_hi in range(n_nodes - 1, 0, -step):
        check_stop(should_stop)
        rts_range(node_Ppred, node_Ppost, node_Phi, node_delta, max(0, j_hi - step), j_hi,
                  scale, x_next, P_next, r_nodes, dxs, sig, var)
    return dxs, sig, var


@numba.njit(cache=True)
def _propagate_error(dx, q_eb, dtheta, dvel, err, dt, lay):
    """One Euler step of the dominant error dynamics (see the module docstring), in place.

    ``dtheta``/``dvel`` are the raw increments of the step and ``err`` the nominal values
    of the non-navigation states; written out in scalars because this runs at every IMU
    epoch.
    """
    C = quat_to_dcm_kernel(q_eb)
    w, f = corrected_rates(dtheta, dvel, err, dt, lay)
    fe0 = C[0, 0] * f[0] + C[0, 1] * f[1] + C[0, 2] * f[2]
    fe1 = C[1, 0] * f[0] + C[1, 1] * f[1] + C[1, 2] * f[2]
    fe2 = C[2, 0] * f[0] + C[2, 1] * f[1] + C[2, 2] * f[2]
    p0, p1, p2 = dx[ATT], dx[ATT + 1], dx[ATT + 2]
    # body-frame drivers: accel bias (+ scale x f), gyro bias (+ scale x w)
    a0, a1, a2 = dx[BA], dx[BA + 1], dx[BA + 2]
    g0, g1, g2 = dx[BG], dx[BG + 1], dx[BG + 2]
    if lay.sa >= 0:
        a0 += f[0] * dx[lay.sa]
        a1 += f[1] * dx[lay.sa + 1]
        a2 += f[2] * dx[lay.sa + 2]
    if lay.sg >= 0:
        g0 += w[0] * dx[lay.sg]
        g1 += w[1] * dx[lay.sg + 1]
        g2 += w[2] * dx[lay.sg + 2]
    dv0 = -(fe1 * p2 - fe2 * p1) - (C[0, 0] * a0 + C[0, 1] * a1 + C[0, 2] * a2)
    dv1 = -(fe2 * p0 - fe0 * p2) - (C[1, 0] * a0 + C[1, 1] * a1 + C[1, 2] * a2)
    dv2 = -(fe0 * p1 - fe1 * p0) - (C[2, 0] * a0 + C[2, 1] * a1 + C[2, 2] * a2)
    dp0 = -(C[0, 0] * g0 + C[0, 1] * g1 + C[0, 2] * g2)
    dp1 = -(C[1, 0] * g0 + C[1, 1] * g1 + C[1, 2] * g2)
    dp2 = -(C[2, 0] * g0 + C[2, 1] * g1 + C[2, 2] * g2)
    for i in range(3):
        dx[POS + i] += dx[VEL + i] * dt
    dx[VEL] += dv0 * dt
    dx[VEL + 1] += dv1 * dt
    dx[VEL + 2] += dv2 * dt
    dx[ATT] += dp0 * dt
    dx[ATT + 1] += dp1 * dt
    dx[ATT + 2] += dp2 * dt


@numba.njit(cache=True)
def _smooth_interval(j, imu, fwd, nodes, dxs, sig_nodes, n_nodes, lay, base, sm, sm_err):
    """Smoothed state at the epochs from node ``j`` up to (not including) node ``j + 1``,
    written at row ``k - base`` of ``sm`` and ``sm_err`` for epoch ``k``."""
    t, out_q = imu.t, fwd.q
    nx = dxs.shape[1]
    jb = min(j + 1, n_nodes - 1)
    ka = nodes.k[j]
    kb = nodes.k[jb]
    m = kb - ka
    mismatch = np.zeros(nx)
    traj = np.empty((max(m, 1), nx))
    dx = dxs[j].copy()
    err = nodes.err[j]
    # forward re-propagation of the smoothed error over (ka, kb)
    for k in range(ka + 1, kb):
        _propagate_error(dx, out_q[k - 1], imu.dtheta[k], imu.dvel[k], err, t[k] - t[k - 1],
                         lay)
        put_vector(traj[k - ka - 1], 0, dx)
    if m > 0:
        if kb > ka + 1:
            _propagate_error(dx, out_q[kb - 1], imu.dtheta[kb], imu.dvel[kb], err,
                             t[kb] - t[kb - 1], lay)
        mismatch = dxs[jb] + nodes.delta[jb] - dx
    span = t[kb] - t[ka]
    e = np.empty(nx)
    for k in range(ka, max(kb, ka + 1)):
        w = 0.0
        if k == ka:
            put_vector(e, 0, dxs[j])
        else:
            w = (t[k] - t[ka]) / span
            for i in range(nx):
                e[i] = traj[k - ka - 1, i] + w * mismatch[i]
        row = k - base
        for i in range(3):
            sm.r[row, i] = fwd.r[k, i] + e[POS + i]
            sm.v[row, i] = fwd.v[k, i] + e[VEL + i]
        q = quat_mult_kernel(rotvec_to_quat_kernel(e[ATT:ATT + 3]), out_q[k])
        nrm = math.sqrt(q[0] ** 2 + q[1] ** 2 + q[2] ** 2 + q[3] ** 2)
        for i in range(4):
            sm.q[row, i] = q[i] / nrm
        for i in range(9):
            va = sig_nodes[j, i] ** 2
            vb = sig_nodes[jb, i] ** 2
            sm.sig[i // 3, row, i % 3] = math.sqrt((1.0 - w) * va + w * vb)
        for i in range(BG, nx):
            sm_err[row, i - BG] = err[i] + e[i]


@numba.njit(cache=True)
def smooth_epochs(j0, j1, imu, fwd, nodes, dxs, sig_nodes, n_nodes, lay, sm, sm_err):
    """Smoothed nominal, sigma and IMU errors at the epochs of node intervals ``[j0, j1)``.

    ``imu``, ``fwd`` (the forward solution), ``nodes`` and ``sm`` (the smoothed solution,
    written) are bundles of :mod:`.bundles`; ``dxs`` (m, nx) the smoothed errors and
    ``sig_nodes`` (m, 9) the smoothed sigmas at the nodes; ``sm_err`` (., nx - BG)
    receives the smoothed values of the non-navigation states (state ``BG + i`` in column
    ``i``).  ``sm`` and ``sm_err`` hold only these intervals' epochs, from node ``j0``'s
    on, so that the caller can smooth a long run piece by piece in small buffers.  Serial:
    numba's thread pool made this slower on a loaded two-core machine.
    """
    base = nodes.k[j0]
    for j in range(j0, j1):
        _smooth_interval(j, imu, fwd, nodes, dxs, sig_nodes, n_nodes, lay, base, sm, sm_err)
