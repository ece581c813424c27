"""Block-tridiagonal least squares: normal matrix, Cholesky, in-band covariance (thesis §4.2).

The batch ("geodetic") solution writes every state equation ``x_{k+1} - F_k x_k = r_k``
and every observation ``z_k = H_k x_k`` of a run as one least-squares problem.  Its normal
matrix is block tridiagonal (bandwidth twice the state size): ``diag[k]`` is block
``(k, k)`` and ``lower[k]`` block ``(k + 1, k)``.  Nothing dense is ever formed; memory is
``2 N n^2`` floats, and the factor and the covariance overwrite the normal matrix in place.

* :func:`add_transition`, :func:`add_observation` accumulate the normal equations;
* :func:`factor` equilibrates and computes the block Cholesky factor ``N = L L'``;
* :func:`solve` solves with the factor;
* :func:`inband_covariance` gives the blocks of ``N^-1`` inside the band -- each epoch's
  covariance and its cross-covariance with the next -- by the Erisman-Tinney (Takahashi)
  recursion, without the full inverse.

All kernels are numba-compiled and work in place on ``(N, n, n)`` arrays.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..errors import ProcessingError
from .dense import matmul


@numba.njit(cache=True)
def add_transition(diag, lower, rhs, k, F, W, r):
    """Add the state equation ``x_{k+1} - F x_k = r`` with weight ``W = Q^-1``."""
    WF = matmul(W, F)
    Ft = np.ascontiguousarray(F.T)
    add_transition_products(diag, lower, rhs, k, matmul(Ft, WF), WF, W, r)


@numba.njit(cache=True)
def add_transition_products(diag, lower, rhs, k, FtWF, WF, W, r, with_matrix=True):
    """:func:`add_transition` with ``F' W F`` and ``W F`` given (for runs of
    epochs sharing the same transition and weight); ``with_matrix=False`` adds only the
    right-hand side."""
    n = W.shape[0]
    if with_matrix:
        for i in range(n):
            for j in range(n):
                diag[k, i, j] += FtWF[i, j]
                diag[k + 1, i, j] += W[i, j]
                lower[k, i, j] -= WF[i, j]
    for i in range(n):
        t = 0.0
        for j in range(n):
            t += W[i, j] * r[j]
        rhs[k + 1, i] += t
    for i in range(n):
        t = 0.0
        for j in range(n):
            t += WF[j, i] * r[j]
        rhs[k, i] -= t


@numba.njit(cache=True)
def add_transition_diagonal(diag, lower, rhs, k, F, w, r, with_matrix=True):
    """:func:`add_transition` with a diagonal weight ``diag(w)``, skipping the zeros of
    ``w`` and ``F``; ``with_matrix=False`` adds only the right-hand side."""
    n = w.size
    for a in range(n):
        if w[a] == 0.0:
            continue
        wr = w[a] * r[a]
        rhs[k + 1, a] += wr
        for i in range(n):
            f = F[a, i]
            if f != 0.0:
                rhs[k, i] -= f * wr
                if with_matrix:
                    lower[k, a, i] -= w[a] * f
                    wf = w[a] * f
                    for j in range(n):
                        diag[k, i, j] += wf * F[a, j]
        if with_matrix:
            diag[k + 1, a, a] += w[a]


@numba.njit(cache=True)
def add_observation(diag, rhs, k, H, W, z, with_matrix=True):
    """Add the observation ``z = H x_k`` with weight ``W = R^-1`` (skipping the zeros of
    ``H`` and ``W``); ``with_matrix=False`` adds only the right-hand side."""
    m, n = H.shape
    for a in range(m):
        t = 0.0
        for b in range(m):
            t += W[a, b] * z[b]
        for i in range(n):
            rhs[k, i] += H[a, i] * t
    if not with_matrix:
        return
    for a in range(m):
        for b in range(m):
            wab = W[a, b]
            if wab == 0.0:
                continue
            for i in range(n):
                h = H[a, i]
                if h != 0.0:
                    f = h * wab
                    for j in range(n):
                        diag[k, i, j] += f * H[b, j]


@numba.njit(cache=True)
def _equilibration(diag, scale, k, n):
    for i in range(n):
        d = diag[k, i, i]
        scale[k, i] = 1.0 / math.sqrt(d) if d > 0.0 else 1.0


#: Floating-point freedoms for the block kernels: fused multiply-adds and reordered sums
#: (vectorised dot products); no assumption about NaN or infinity, so a matrix that is
#: not positive definite is still caught.
FAST = {"contract", "reassoc", "nsz", "arcp"}


@numba.njit(cache=True, fastmath=FAST)
def _factor(diag, lower, scale, n):
    """Equilibrate and factor in place; only the lower triangles of the diagonal blocks
    are used (the kernels below read no other), their diagonals hold the reciprocals
    ``1 / G_jj`` (multiplications instead of divisions in every kernel), and ``lower[k]``
    holds ``S_k'`` (so that every inner loop runs along contiguous rows)."""
    n_ep = diag.shape[0]
    _equilibration(diag, scale, 0, n)
    for k in range(n_ep):
        A = diag[k]
        s = scale[k]
        if k < n_ep - 1:
            _equilibration(diag, scale, k + 1, n)
        for i in range(n):
            for j in range(n):
                A[i, j] *= s[i] * s[j]
        if k > 0:
            # Schur complement A - S S' = A - T' T of the previous block; the whole square
            # (rank-one updates of contiguous rows), of which the lower triangle is used
            T = lower[k - 1]
            for m in range(n):
                for i in range(n):
                    t = T[m, i]
                    for j in range(n):
                        A[i, j] -= t * T[m, j]
        for j in range(n):
            t = A[j, j]
            for m in range(j):
                t -= A[j, m] * A[j, m]
            if not t > 0.0:
                return k
            inv = 1.0 / math.sqrt(t)
            A[j, j] = inv
            for i in range(j + 1, n):
                t = A[i, j]
                for m in range(j):
                    t -= A[i, m] * A[j, m]
                A[i, j] = t * inv
        if k < n_ep - 1:
            # T_k = S_k' = G^-1 B': transpose (and scale) in place, then solve row by row
            T = lower[k]
            s1 = scale[k + 1]
            for i in range(n):
                T[i, i] *= s1[i] * s[i]
                for j in range(i + 1, n):
                    a = T[i, j]
                    T[i, j] = T[j, i] * s1[j] * s[i]
                    T[j, i] = a * s1[i] * s[j]
            for j in range(n):
                for m in range(j):
                    g = A[j, m]
                    for c in range(n):
                        T[j, c] -= g * T[m, c]
                inv = A[j, j]
                for c in range(n):
                    T[j, c] *= inv
    return -1


def factor(diag, lower):
    """Equilibrate and factor the normal matrix in place.

    On return the lower triangle of ``diag[k]`` holds the diagonal block ``G_k`` of the
    Cholesky factor, with ``1 / G_jj`` on its diagonal, and ``lower[k]`` the transpose
    of its sub-diagonal block ``S_k`` (of the equilibrated matrix): the form
    :func:`solve` and :func:`inband_covariance` use.

    Returns
    -------
    scale : (N, n) the equilibration ``1 / sqrt(diag(N))`` that :func:`solve` and
        :func:`inband_covariance` need.

    Raises
    ------
    ProcessingError
        When the normal matrix is not positive definite (the run is not determined).
    """
    scale = np.empty(diag.shape[:2])
    bad = _factor_n(diag, lower, scale, diag.shape[1])
    if bad >= 0:
        raise ProcessingError(
            f"the batch normal matrix is not positive definite at epoch {bad}: the states "
            "there are not determined by the observations and the state equations")
    return scale


def solve(diag, lower, scale, rhs):
    """Solve ``N x = rhs`` with the factor from :func:`factor`; returns ``x`` (N, n)."""
    return _solve_n(diag, lower, scale, rhs, diag.shape[1])


@numba.njit(cache=True, fastmath=FAST)
def _solve(diag, lower, scale, rhs, n):
    n_ep = rhs.shape[0]
    x = np.empty((n_ep, n))
    for k in range(n_ep):
        G = diag[k]
        y = x[k]
        for i in range(n):
            y[i] = rhs[k, i] * scale[k, i]
        if k > 0:
            T = lower[k - 1]
            for m in range(n):
                xm = x[k - 1, m]
                for i in range(n):
                    y[i] -= T[m, i] * xm
        for i in range(n):
            t = y[i]
            for m in range(i):
                t -= G[i, m] * y[m]
            y[i] = t * G[i, i]
    for k in range(n_ep - 1, -1, -1):
        G = diag[k]
        y = x[k]
        if k < n_ep - 1:
            T = lower[k]
            for i in range(n):
                t = 0.0
                for m in range(n):
                    t += T[i, m] * x[k + 1, m]
                y[i] -= t
        for i in range(n - 1, -1, -1):
            t = y[i]
            for m in range(i + 1, n):
                t -= G[m, i] * y[m]
            y[i] = t * G[i, i]
    for k in range(n_ep - 1, -1, -1):
        for i in range(n):
            x[k, i] *= scale[k, i]
    return x


@numba.njit(cache=True, fastmath=FAST)
def _inverse_gram(G, Ginv, out, n):
    """``out = (G G')^-1 = G^-T G^-1`` for a factor block ``G`` of :func:`_factor`
    (reciprocal diagonal); ``Ginv`` is scratch."""
    for j in range(n):
        Ginv[j, j] = G[j, j]
        for i in range(j + 1, n):
            t = 0.0
            for m in range(j, i):
                t -= G[i, m] * Ginv[m, j]
            Ginv[i, j] = t * G[i, i]
    for i in range(n):
        for j in range(i + 1):
            t = 0.0
            for m in range(i, n):
                t += Ginv[m, i] * Ginv[m, j]
            out[i, j] = t
            out[j, i] = t


def inband_covariance(diag, lower, scale):
    """Blocks of ``N^-1`` inside the band, in place (Erisman-Tinney / Takahashi).

    With ``N = L L'`` the identity ``L' Sigma = L^-1`` (upper triangle) gives, backwards,
    ``Sigma_{k,k+1} = -W_k Sigma_{k+1,k+1}`` and
    ``Sigma_kk = (G_k G_k')^-1 + W_k Sigma_{k+1,k+1} W_k'`` with ``W_k = G_k^-T S_k'``.
    On return ``diag[k]`` is ``cov(x_k)`` and ``lower[k]`` is ``cov(x_{k+1}, x_k)``.
    The factor is destroyed.
    """
    _inband_n(diag, lower, scale, diag.shape[1])


@numba.njit(cache=True, fastmath=FAST)
def _inband(diag, lower, scale, n):
    n_ep = diag.shape[0]
    Ginv = np.empty((n, n))
    W = np.empty((n, n))
    cross = np.empty((n, n))
    # the recursion runs in equilibrated coordinates: sigma_next keeps them, diag gets
    # the scaled-back blocks
    sigma_next = np.empty((n, n))
    sigma = np.empty((n, n))
    _inverse_gram(diag[n_ep - 1], Ginv, sigma_next, n)
    s = scale[n_ep - 1]
    for i in range(n):
        for j in range(n):
            diag[n_ep - 1, i, j] = sigma_next[i, j] * s[i] * s[j]
    for k in range(n_ep - 2, -1, -1):
        G = diag[k]
        T = lower[k]
        # W = G^-T S' by back substitution, row by row
        for i in range(n - 1, -1, -1):
            for c in range(n):
                W[i, c] = T[i, c]
            for m in range(i + 1, n):
                g = G[m, i]
                for c in range(n):
                    W[i, c] -= g * W[m, c]
            inv = G[i, i]
            for c in range(n):
                W[i, c] *= inv
        # cross = Sigma_{k,k+1} = -W Sigma_{k+1,k+1}
        for i in range(n):
            for c in range(n):
                cross[i, c] = 0.0
            for m in range(n):
                w = W[i, m]
                for c in range(n):
                    cross[i, c] -= w * sigma_next[m, c]
        _inverse_gram(G, Ginv, sigma, n)
        for i in range(n):
            for j in range(i + 1):
                t = 0.0
                for m in range(n):
                    t += cross[i, m] * W[j, m]
                v = sigma[i, j] - t
                sigma[i, j] = v
                sigma[j, i] = v
        s = scale[k]
        s1 = scale[k + 1]
        for i in range(n):
            for j in range(n):
                diag[k, i, j] = sigma[i, j] * s[i] * s[j]
                lower[k, i, j] = cross[j, i] * s1[i] * s[j]
        sigma, sigma_next = sigma_next, sigma


# The block size as a compile-time constant: the small loops are unrolled and vectorised
# for the sizes in use (one compiled version per size).
@numba.njit(cache=True)
def _factor_n(diag, lower, scale, n):
    return _factor(diag, lower, scale, numba.literally(n))


@numba.njit(cache=True)
def _solve_n(diag, lower, scale, rhs, n):
    return _solve(diag, lower, scale, rhs, numba.literally(n))


@numba.njit(cache=True)
def _inband_n(diag, lower, scale, n):
    _inband(diag, lower, scale, numba.literally(n))
