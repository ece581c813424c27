"""Kalman filter and Rauch-Tung-Striebel smoother as pure, compiled functions (thesis §4.1).

The functions work on one epoch of a linear(ised) state-space model

    x_k = F x_{k-1} + d + eps,   eps ~ N(0, Q)
    z_k = H x_k + e,             e ~ N(0, R)

and are numba-compiled so that the engines' per-epoch loops call them directly; they are
equally callable from Python.  Every function returns new arrays and leaves its inputs
untouched.  Products skip the zeros of the (sparse) transition and design matrices and
the covariances are kept exactly symmetric.
"""

from __future__ import annotations

import numba
import numpy as np

from .dense import matmul, matvec, sandwich, spd_solve


@numba.njit(cache=True)
def symmetrise(P):
    """``(P + P.T) / 2``."""
    return 0.5 * (P + P.T)


@numba.njit(cache=True)
def predict(x, P, F, Q, d):
    """Time update: ``F x + d`` and ``F P F' + Q``."""
    return matvec(F, x) + d, sandwich(F, P) + Q


@numba.njit(cache=True)
def correct(x, P, z, H, R):
    """Measurement update ``P - P H' S^-1 H P``, kept symmetric.

    Returns
    -------
    x, P : the corrected state and covariance
    v : (m,) innovation ``z - H x``
    S : (m, m) innovation covariance ``H P H' + R``
    """
    v = z - matvec(H, x)
    HP = matmul(H, P)                      # = (P H')'
    S = matmul(H, np.ascontiguousarray(HP.T)) + R
    S = symmetrise(S)
    Kt = spd_solve(S, HP)                  # K' = S^-1 H P
    n = P.shape[0]
    x_new = x + matvec(np.ascontiguousarray(Kt.T), v)
    P_new = np.empty((n, n))
    for i in range(n):
        for j in range(i + 1):
            t = P[i, j]
            for a in range(v.size):
                t -= HP[a, i] * Kt[a, j]
            P_new[i, j] = t
            P_new[j, i] = t
    return x_new, P_new, v, S


@numba.njit(cache=True)
def rts_step(x_f, P_f, x_p_next, P_p_next, x_s_next, P_s_next, F_next):
    """One backward step of the Rauch-Tung-Striebel smoother.

    Parameters
    ----------
    x_f, P_f : filtered state and covariance at epoch k
    x_p_next, P_p_next : predicted state and covariance at k+1 (from ``x_f, P_f``)
    x_s_next, P_s_next : smoothed state and covariance at k+1
    F_next : transition from k to k+1

    Returns
    -------
    x_s, P_s : smoothed state and covariance at k
    J : (n, n) the smoother gain; ``P_s_next J'`` is the smoothed cross-covariance
        ``cov(x_{k+1}, x_k)``
    """
    # J' = P_p^-1 F P_f, through a Cholesky solve with the symmetric P_p
    Jt = spd_solve(P_p_next, matmul(F_next, P_f))
    J = np.ascontiguousarray(Jt.T)
    x_s = x_f + matvec(J, x_s_next - x_p_next)
    P_s = P_f + sandwich(J, P_s_next - P_p_next)
    return x_s, P_s, J


def rts_smooth(x_f, P_f, x_p, P_p, F):
    """Smooth a whole filtered sequence.

    Parameters
    ----------
    x_f, P_f : (N, n), (N, n, n) filtered states and covariances
    x_p, P_p : (N, n), (N, n, n) predicted ones (row 0 unused)
    F : (N, n, n) transition into each epoch (row 0 unused)

    Returns
    -------
    x_s : (N, n), P_s : (N, n, n), C_s : (N - 1, n, n) with ``C_s[k] = cov(x_{k+1}, x_k)``
    """
    n_ep = x_f.shape[0]
    x_s = np.empty_like(x_f)
    P_s = np.empty_like(P_f)
    C_s = np.empty((n_ep - 1,) + P_f.shape[1:])
    x_s[-1], P_s[-1] = x_f[-1], P_f[-1]
    for k in range(n_ep - 2, -1, -1):
        x_s[k], P_s[k], J = rts_step(x_f[k], P_f[k], x_p[k + 1], P_p[k + 1],
                                     x_s[k + 1], P_s[k + 1], F[k + 1])
        C_s[k] = P_s[k + 1] @ J.T
    return x_s, P_s, C_s
