"""Per-epoch steps shared by the compiled filters and smoothers of the decoupled models.

The transitions of both filters are ``F = [[G, 0, 0], [0, I_c, 0], [0, 0, phi I]]`` with
``G = F[:m, :m + c]`` (attitude: m = c = 3; position: m = 6, c = 3), the process noise is
diagonal, and the IMU measurements' design is ``H = [0, I_3, M]`` on the last six states
(gyro: M = I, accelerometers: M = C_eb).  The kernels here exploit that structure and work
in place on preallocated arrays: a dense product per epoch would cost several times more,
and an allocation per epoch as much as the arithmetic.  :func:`two_stage` runs a smoother
in blocks, the gains of the next block on a second thread.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numba
import numpy as np

from ...chunks import usable_cores as _usable_cores
from ...estimation.dense import chol_lower, chol_solve, put, put_vector
from .bundles import SmootherBlock


@numba.njit(cache=True)
def predict_cov(F, Q, m, c, P, out, T):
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
def update_imu(x, P, M, z, R, W):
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
        put(Kt, 0, 0, np.linalg.solve(S, HP))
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
def rts_gain(F, m, c, P, P_p, T, L, X):
    """``X = J' = P_p^-1 F P``, the transposed Rauch-Tung-Striebel gain of epoch k.

    ``P``: filtered covariance of k; ``P_p``: its prediction of ``k + 1`` through ``F``,
    with ``T`` the first ``m`` rows of ``F P`` (as left by :func:`.filter_steps.predict_cov`);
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
        put(X, 0, 0, np.linalg.solve(P_p, X.copy()))


@numba.njit(cache=True)
def rts_apply(x, P, x_p, P_p, x_next, P_next, X, W):
    """The smoothed ``x``, ``P`` of epoch k in place on the filtered ones, with the gain
    ``X = J'`` of :func:`.filter_steps.rts_gain`, the prediction ``x_p``, ``P_p`` of ``k + 1`` and the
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


#: Epochs per block of the filters and smoothers.  The forward filters keep their state
#: and covariance only at the start of each block (a checkpoint); the smoother filters a
#: block again from its checkpoint to have its covariances, and computes the gains of one
#: block (in a second thread when there is a second core) while the previous block is
#: smoothed.  Memory: one block's covariances instead of every epoch's.
SMOOTH_BLOCK = 2048


def filter_blocks(n_ep: int) -> range:
    """The first epochs of the blocks of a forward filter over ``n_ep`` epochs."""
    return range(0, n_ep, SMOOTH_BLOCK)


def block_rows(n_ep: int, n_states: int) -> np.ndarray:
    """Memory for the covariances of one block of ``n_states`` states."""
    return np.empty((min(SMOOTH_BLOCK, n_ep), n_states, n_states))


def copied(carry):
    """A copy of a forward filter's carry (a bundle of arrays), as a checkpoint."""
    return type(carry)(*(a.copy() for a in carry))


def _smoother_block(m: int, n: int) -> SmootherBlock:
    """Work arrays for a smoother block of at most ``m`` epochs of ``n`` states."""
    return SmootherBlock(np.empty((m, n, n)), np.empty((m, n, n)), np.empty((m, n)),
                         np.empty((m, n, n)))


def two_stage(gains, apply, n_ep: int, n_states: int) -> None:
    """Run a smoother of ``n_states`` states over the epochs ``n_ep - 2 .. 0`` in blocks:
    ``gains(hi, lo, blk)`` then ``apply(hi, lo, blk)`` for each block ``hi .. lo + 1``
    (descending; ``lo + 1`` the first epoch of a block of :func:`filter_blocks`), ``blk`` a
    :class:`.bundles.SmootherBlock` of the size of a block, the gains of the next block
    overlapping the smoothing of the current one when two cores are available.  The
    results do not depend on the overlap."""
    blocks = [(min(k0 + SMOOTH_BLOCK, n_ep - 1) - 1, k0 - 1)
              for k0 in reversed(filter_blocks(n_ep - 1))]
    if not blocks:
        return
    m = min(SMOOTH_BLOCK, n_ep)
    if _usable_cores() < 2 or len(blocks) == 1:
        buf = _smoother_block(m, n_states)
        for hi, lo in blocks:
            gains(hi, lo, buf)
            apply(hi, lo, buf)
        return
    bufs = (_smoother_block(m, n_states), _smoother_block(m, n_states))
    with ThreadPoolExecutor(1) as pool:
        pending = pool.submit(gains, *blocks[0], bufs[0])
        for i, (hi, lo) in enumerate(blocks):
            pending.result()
            if i + 1 < len(blocks):
                pending = pool.submit(gains, *blocks[i + 1], bufs[(i + 1) % 2])
            apply(hi, lo, bufs[i % 2])


@numba.njit(cache=True)
def select_kept(H, v, R, keep):
    idx = np.flatnonzero(keep)
    m = idx.size
    Hs = np.empty((m, H.shape[1]))
    vs = np.empty(m)
    Rs = np.empty((m, m))
    for a in range(m):
        put_vector(Hs[a], 0, H[idx[a]])
        vs[a] = v[idx[a]]
        for c in range(m):
            Rs[a, c] = R[idx[a], idx[c]]
    return Hs, vs, Rs
