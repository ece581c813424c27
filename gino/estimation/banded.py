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
from .dense import chol_lower as _chol_lower
from .dense import matmul, matvec
from .dense import lower_solve as _lower_solve
from .dense import upper_solve as _upper_solve


@numba.njit(cache=True)
def add_transition(diag, lower, rhs, k, F, W, r):
    """Add the state equation ``x_{k+1} - F x_k = r`` with weight ``W = Q^-1``."""
    WF = matmul(W, F)
    Ft = np.ascontiguousarray(F.T)
    add_transition_products(diag, lower, rhs, k, Ft, WF, matmul(Ft, WF), W, r)


@numba.njit(cache=True)
def add_transition_products(diag, lower, rhs, k, Ft, WF, FtWF, W, r):
    """:func:`add_transition` with ``F'``, ``W F`` and ``F' W F`` given (for runs of
    epochs sharing the same transition and weight)."""
    diag[k] += FtWF
    diag[k + 1] += W
    lower[k] -= WF
    Wr = matvec(W, r)
    rhs[k] -= matvec(Ft, Wr)
    rhs[k + 1] += Wr


@numba.njit(cache=True)
def add_observation(diag, rhs, k, H, W, z):
    """Add the observation ``z = H x_k`` with weight ``W = R^-1``."""
    HtW = matmul(np.ascontiguousarray(H.T), W)
    diag[k] += matmul(HtW, H)
    rhs[k] += matvec(HtW, z)


@numba.njit(cache=True)
def _factor(diag, lower, scale):
    n_ep, n = diag.shape[0], diag.shape[1]
    for k in range(n_ep):
        for i in range(n):
            scale[k, i] = 1.0 / math.sqrt(diag[k, i, i]) if diag[k, i, i] > 0.0 else 1.0
    G = np.empty((n, n))
    for k in range(n_ep):
        A = diag[k]
        for i in range(n):
            for j in range(n):
                A[i, j] *= scale[k, i] * scale[k, j]
        if k > 0:
            S = lower[k - 1]
            A -= S @ S.T
        if not _chol_lower(A, G):
            return k
        diag[k] = G
        if k < n_ep - 1:
            B = lower[k]
            for i in range(n):
                for j in range(n):
                    B[i, j] *= scale[k + 1, i] * scale[k, j]
            # S_k = B G^-T  <=>  S_k' = G^-1 B'
            St = np.ascontiguousarray(B.T)
            _lower_solve(G, St)
            lower[k] = St.T
    return -1


def factor(diag, lower):
    """Equilibrate and factor the normal matrix in place.

    On return ``diag[k]`` holds the lower-triangular diagonal block ``G_k`` of the Cholesky
    factor and ``lower[k]`` its sub-diagonal block ``S_k`` (of the equilibrated matrix).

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
    bad = _factor(diag, lower, scale)
    if bad >= 0:
        raise ProcessingError(
            f"the batch normal matrix is not positive definite at epoch {bad}: the states "
            "there are not determined by the observations and the state equations")
    return scale


@numba.njit(cache=True)
def solve(diag, lower, scale, rhs):
    """Solve ``N x = rhs`` with the factor from :func:`factor`; returns ``x`` (N, n)."""
    n_ep, n = rhs.shape
    y = np.empty((n_ep, n))
    for k in range(n_ep):
        b = (rhs[k] * scale[k]).copy()
        if k > 0:
            b -= lower[k - 1] @ y[k - 1]
        bb = b.reshape(n, 1)
        _lower_solve(diag[k], bb)
        y[k] = bb[:, 0]
    x = np.empty((n_ep, n))
    for k in range(n_ep - 1, -1, -1):
        b = y[k].copy()
        if k < n_ep - 1:
            b -= lower[k].T @ x[k + 1]
        bb = b.reshape(n, 1)
        _upper_solve(diag[k], bb)
        x[k] = bb[:, 0]
    return x * scale


@numba.njit(cache=True)
def _inverse_gram(G):
    """``(G G')^-1 = G^-T G^-1`` for lower-triangular ``G``."""
    n = G.shape[0]
    Ginv = np.eye(n)
    _lower_solve(G, Ginv)
    return Ginv.T @ Ginv


@numba.njit(cache=True)
def inband_covariance(diag, lower, scale):
    """Blocks of ``N^-1`` inside the band, in place (Erisman-Tinney / Takahashi).

    With ``N = L L'`` the identity ``L' Sigma = L^-1`` (upper triangle) gives, backwards,
    ``Sigma_{k,k+1} = -W_k Sigma_{k+1,k+1}`` and
    ``Sigma_kk = (G_k G_k')^-1 + W_k Sigma_{k+1,k+1} W_k'`` with ``W_k = G_k^-T S_k'``.
    On return ``diag[k]`` is ``cov(x_k)`` and ``lower[k]`` is ``cov(x_{k+1}, x_k)``.
    The factor is destroyed.
    """
    n_ep, n = diag.shape[0], diag.shape[1]
    sigma_next = _inverse_gram(diag[n_ep - 1])
    diag[n_ep - 1] = sigma_next
    for k in range(n_ep - 2, -1, -1):
        G = diag[k]
        W = np.ascontiguousarray(lower[k].T)
        _upper_solve(G, W)
        cross = -W @ sigma_next          # Sigma_{k,k+1}
        sigma = _inverse_gram(G) - cross @ W.T
        sigma = 0.5 * (sigma + sigma.T)
        diag[k] = sigma
        lower[k] = cross.T
        sigma_next = sigma
    for k in range(n_ep):
        for i in range(n):
            for j in range(n):
                diag[k, i, j] *= scale[k, i] * scale[k, j]
                if k < n_ep - 1:
                    lower[k, i, j] *= scale[k + 1, i] * scale[k, j]
