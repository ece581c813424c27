"""Kalman filter and Rauch-Tung-Striebel smoother as pure, compiled functions (thesis §4.1).

The functions work on one epoch of a linear(ised) state-space model

    x_k = F x_{k-1} + d + eps,   eps ~ N(0, Q)
    z_k = H x_k + e,             e ~ N(0, R)

and are numba-compiled so that the engines' per-epoch loops call them directly; they are
equally callable from Python.  Every function returns new arrays and leaves its inputs
untouched.  The updates use the Joseph form so that covariances stay symmetric and
positive definite over hundreds of thousands of epochs.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def symmetrise(P):
    """``(P + P.T) / 2``."""
    return 0.5 * (P + P.T)


@numba.njit(cache=True)
def predict(x, P, F, Q, d):
    """Time update: ``F x + d`` and ``F P F' + Q``."""
    return F @ x + d, symmetrise(F @ P @ F.T + Q)


@numba.njit(cache=True)
def correct(x, P, z, H, R):
    """Measurement update (Joseph form).

    Returns
    -------
    x, P : the corrected state and covariance
    v : (m,) innovation ``z - H x``
    S : (m, m) innovation covariance ``H P H' + R``
    """
    v = z - H @ x
    PHt = P @ H.T
    S = symmetrise(H @ PHt + R)
    K = np.linalg.solve(S, PHt.T).T
    IKH = np.eye(P.shape[0]) - K @ H
    P_new = symmetrise(IKH @ P @ IKH.T + K @ R @ K.T)
    return x + K @ v, P_new, v, S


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
    C_s : (n, n) smoothed cross-covariance ``cov(x_{k+1}, x_k)``
    """
    # J = P_f F' P_p^-1, through a solve with the symmetric P_p
    J = np.linalg.solve(P_p_next, F_next @ P_f).T
    x_s = x_f + J @ (x_s_next - x_p_next)
    P_s = symmetrise(P_f + J @ (P_s_next - P_p_next) @ J.T)
    return x_s, P_s, P_s_next @ J.T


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
        x_s[k], P_s[k], C_s[k] = rts_step(x_f[k], P_f[k], x_p[k + 1], P_p[k + 1],
                                          x_s[k + 1], P_s[k + 1], F[k + 1])
    return x_s, P_s, C_s
