"""Block-tridiagonal least squares: normal matrix, Cholesky, in-band covariance (thesis §4.2).

The batch ("geodetic") solution writes every state equation ``x_{k+1} - F_k x_k = r_k``
and every observation ``z_k = H_k x_k`` of a run as one least-squares problem.  Its normal
matrix is block tridiagonal (bandwidth twice the state size): ``diag[k]`` is block
``(k, k)`` and ``lower[k]`` block ``(k + 1, k)``.  Nothing dense is ever formed; memory is
``2 N n^2`` floats, and the factor and the covariance overwrite the normal matrix in place.

* :func:`add_transition`, :func:`add_observation` accumulate the normal equations;
* :func:`factor` equilibrates and computes a block Cholesky factor;
* :func:`solve` solves with the factor (:func:`factor` with a right-hand side does the
  first substitution in its own sweep, :func:`back_substitute` the second);
* :func:`inband_covariance` gives the blocks of ``N^-1`` inside the band -- each epoch's
  covariance and its cross-covariance with the next -- by the Erisman-Tinney (Takahashi)
  recursion, without the full inverse (and, given a first substitution, the solution in
  the same sweep);
* :func:`reweight` updates the solution and the in-band covariance when the weights of a
  few observations change (data snooping), without re-factoring.

The factor is *twisted* ("burn at both ends"): the epochs before a middle epoch ``m`` are
eliminated forwards from epoch 0, those after it backwards from epoch ``N - 1`` -- the
mirror image, ``N = U U'`` with ``U`` block upper bidiagonal -- and ``m``, which receives
the Schur complements of both sides, last.  It is the ordinary block Cholesky factor of
the epochs in the order ``0 .. m-1, N-1 .. m+1, m``: no fill, the same arithmetic, but two
independent recursions that run on two threads.  :func:`solve` substitutes from both ends
towards ``m`` and back outwards; :func:`inband_covariance` starts from ``cov(x_m)`` and
runs outwards in both directions.  Short runs (fewer than :data:`TWIST_MIN_EPOCHS`) use
``m = N - 1``: the one-sided factor ``N = L L'`` on one thread.

All kernels are numba-compiled and work in place on ``(N, n, n)`` arrays.
"""

from __future__ import annotations

import functools
import math
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Callable, NamedTuple

import numba
import numpy as np

from ..errors import ProcessingError
from .dense import matmul
from .rowvec import inverse_sqrt_diagonal, prefetch, row_combination, row_product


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


#: Runs with fewer epochs are factored one-sided on one thread (a second thread costs
#: more than it saves).
TWIST_MIN_EPOCHS = 2000

#: Floating-point freedoms for the block kernels: fused multiply-adds and reordered sums
#: (vectorised dot products); no assumption about NaN or infinity, so a matrix that is
#: not positive definite is still caught.
FAST = {"contract", "reassoc", "nsz", "arcp"}


@dataclass(frozen=True)
class Factor:
    """What :func:`factor` returns besides the factor left in ``diag`` and ``lower``.

    Attributes
    ----------
    scale : (N, n) ndarray
        The equilibration ``1 / sqrt(diag(N))``.
    middle : int
        The twist epoch, factored last (``N - 1``: the one-sided factor).
    """

    scale: np.ndarray
    middle: int


def _middle(n_ep: int, middle: int | None) -> int:
    if middle is None:
        return n_ep // 2 if n_ep >= TWIST_MIN_EPOCHS else n_ep - 1
    if not 0 <= middle < n_ep:
        raise ValueError(f"the twist epoch {middle} is outside the {n_ep} epochs")
    return middle


@functools.cache
def _helper() -> ThreadPoolExecutor:
    """The thread that runs the half from epoch 0 (started once)."""
    return ThreadPoolExecutor(max_workers=1, thread_name_prefix="banded")


def _both_halves(kernel, n_ep, middle, *args):
    """``kernel(*args, end, middle)`` for the half from epoch 0 and the half from epoch
    ``N - 1``, on two threads when both are there; returns both results."""
    first, last = (*args, 0, middle), (*args, n_ep - 1, middle)
    if middle == 0 or middle == n_ep - 1:
        return kernel(*first), kernel(*last)
    job = _helper().submit(kernel, *first)
    second = kernel(*last)
    return job.result(), second


#: Epochs ahead whose blocks the half kernels prefetch: the hardware prefetchers follow the
#: sweeps towards lower addresses (blocks descending, rows inside them ascending) poorly.
PREFETCH_AHEAD = 2


@numba.njit(cache=True, inline="always")
def _prefetch_blocks(diag, lower, k, n):
    """Prefetch ``diag[k]`` and ``lower[k]`` (when they exist)."""
    if 0 <= k < diag.shape[0]:
        for e in range(0, n * n, 8):
            prefetch(diag, k * n * n + e)
    if 0 <= k < lower.shape[0]:
        for e in range(0, n * n, 8):
            prefetch(lower, k * n * n + e)


@numba.njit(cache=True, inline="always")
def _equilibration(diag, scale, k, n):
    inverse_sqrt_diagonal(scale, k * n, diag, k * n * n, n)


# Block kernels.  The factor's diagonal blocks hold ``G`` in the lower triangle (and ``G'``
# in the upper one, the rows :func:`_cholesky` works on), with the reciprocals
# ``1 / G_jj`` on the diagonal (multiplications instead of divisions); the coupling block
# ``T`` of an epoch with its neighbour towards the twist is stored so that every product
# runs along contiguous rows (:func:`row_combination`).


@numba.njit(cache=True, fastmath=FAST, inline="always")
def _equilibrate_block(A, s, n):
    for i in range(n):
        row_product(A, i * n, A, i * n, s, 0, s[i], n)


@numba.njit(cache=True, fastmath=FAST, inline="always")
def _schur_update(A, T, n):
    """``A -= T' T`` on the upper triangle (what :func:`_cholesky` reads)."""
    for i in range(n):
        row_combination(A, i * n, A, i * n, T, i, n, T, 0, n, 0, n, -1.0, 1.0, n, i, n)


@numba.njit(cache=True, fastmath=FAST, inline="always")
def _row_scale(Y, yo, Z, zo, beta, n):
    """``Y[yo:yo+n] = beta Z[zo:zo+n]`` (flat rows)."""
    row_combination(Y, yo, Z, zo, Z, 0, 0, Z, 0, 0, 0, 0, 0.0, beta, n, 0, n)


@numba.njit(cache=True, fastmath=FAST, inline="always")
def _cholesky(A, V, n):
    """Cholesky factor of the symmetric ``A`` (read from its upper triangle) in place
    (``G`` in the lower triangle, ``G'`` in the upper one, reciprocal diagonal); False when
    ``A`` is not positive definite.  ``V`` is scratch.

    By rows of ``R = D L'`` (``A = L D L'``, ``L`` unit lower triangular):
    ``R_j = A_j - sum_{m<j} R_mj V_m`` with ``V_m = R_m / d_m`` from the diagonal on
    (left of it, in whole vectors, is scratch); then ``G' = D^-1/2 R``.  Only a division
    per row is on the dependency chain from row to row, the square roots are not."""
    for j in range(n):
        row_combination(A, j * n, A, j * n, A, j, n, V, 0, n, 0, j, -1.0, 1.0, n, j, n)
        d = A[j, j]
        if not d > 0.0:
            return False
        _row_scale(V, j * n, A, j * n, 1.0 / d, n)
    inverse_sqrt_diagonal(V, 0, A, 0, n)
    for j in range(n):
        inv = V[0, j]
        _row_scale(A, j * n, A, j * n, inv, n)
        A[j, j] = inv
    for j in range(n):
        for i in range(j + 1, n):
            A[i, j] = A[j, i]
    return True


@numba.njit(cache=True, fastmath=FAST, inline="always")
def _lower_solve_rows(G, T, n):
    """``T = G^-1 T`` (reciprocal diagonal), row by row."""
    for j in range(n):
        row_combination(T, j * n, T, j * n, G, j * n, 1, T, 0, n, 0, j, -1.0, G[j, j], n,
                         0, n)


@numba.njit(cache=True, fastmath=FAST)
def _factor_half(diag, lower, scale, rhs, x, n, end, middle):
    """Equilibrate and factor the epochs from ``end`` (0 or N - 1) towards ``middle``
    (excluded), and -- when ``rhs`` has rows -- do the first substitution into ``x`` in the
    same sweep (:func:`_forward_epoch`); returns the first epoch that is not positive
    definite, or -1.

    Epoch ``k`` and its neighbour ``k + d`` towards the twist couple through
    ``B = block(k + d, k)``; the factor's coupling block is ``T = G_k^-1 B'`` (the
    transpose of ``S_k``), stored in the ``lower`` slot between them.  Going forwards
    ``lower[k]`` is ``B`` and is transposed in place; going backwards ``lower[k - 1]`` is
    ``B'`` already."""
    if end == middle:
        return -1
    d = 1 if middle > end else -1
    V = np.empty((n, n))
    _equilibration(diag, scale, end, n)
    k = end
    while k != middle:
        nb = k + d
        _prefetch_blocks(diag, lower, k + PREFETCH_AHEAD * d, n)
        if nb != middle:
            _equilibration(diag, scale, nb, n)
        A = diag[k]
        s = scale[k]
        _equilibrate_block(A, s, n)
        if k != end:
            _schur_update(A, lower[k - 1 if d > 0 else k], n)
        if not _cholesky(A, V, n):
            return k
        if rhs.shape[0]:
            _forward_epoch(diag, lower, scale, rhs, x, n, k, d, end)
        T = lower[k if d > 0 else k - 1]
        s1 = scale[nb]
        if d > 0:
            for i in range(n):
                T[i, i] *= s1[i] * s[i]
                for j in range(i + 1, n):
                    a = T[i, j]
                    T[i, j] = T[j, i] * s1[j] * s[i]
                    T[j, i] = a * s1[i] * s[j]
        else:
            for i in range(n):
                row_product(T, i * n, T, i * n, s1, 0, s[i], n)
        _lower_solve_rows(A, T, n)
        k = nb
    return -1


@numba.njit(cache=True, fastmath=FAST)
def _factor_twist(diag, lower, scale, n, middle):
    """Factor the twist block (equilibration already in ``scale``); False if not
    positive definite."""
    A = diag[middle]
    _equilibrate_block(A, scale[middle], n)
    if middle > 0:
        _schur_update(A, lower[middle - 1], n)
    if middle < diag.shape[0] - 1:
        _schur_update(A, lower[middle], n)
    return _cholesky(A, np.empty((n, n)), n)


def factor(diag, lower, middle: int | None = None, rhs=None):
    """Equilibrate and factor the normal matrix in place (and, with ``rhs``, do the first
    substitution of :func:`solve` in the same sweep).

    On return the lower triangle of ``diag[k]`` holds the diagonal block ``G_k`` of the
    (twisted) Cholesky factor of the equilibrated matrix, with ``1 / G_jj`` on its
    diagonal, and ``lower[k]`` the coupling block of epochs ``k`` and ``k + 1`` in the
    form :func:`solve` and :func:`inband_covariance` use.

    Parameters
    ----------
    diag : (N, n, n) ndarray, lower : (N - 1, n, n) ndarray
        The normal matrix, overwritten by the factor.
    middle : int, optional
        The twist epoch, factored last; by default ``N // 2`` (both halves on two threads)
        for runs of at least :data:`TWIST_MIN_EPOCHS` epochs, else ``N - 1`` (one-sided).
    rhs : (N, n) ndarray, optional
        A right-hand side.

    Returns
    -------
    Factor
        The equilibration and the twist epoch, for :func:`solve` and
        :func:`inband_covariance`.
    y : (N, n) ndarray
        Only with ``rhs``: its first substitution, for :func:`back_substitute` or
        :func:`inband_covariance` (which saves a sweep over the factor).

    Raises
    ------
    ProcessingError
        When the normal matrix is not positive definite (the run is not determined).
    """
    n_ep, n = diag.shape[:2]
    m = _middle(n_ep, middle)
    scale = np.empty((n_ep, n))
    _kernels(n).equilibration(diag, scale, m)
    with_rhs = rhs is not None
    rhs = rhs if with_rhs else np.empty((0, n))
    y = np.empty((n_ep, n)) if with_rhs else rhs
    halves = _both_halves(_kernels(n).factor_half, n_ep, m, diag, lower, scale, rhs, y)
    bad = [k for k in halves if k >= 0]
    if not bad and not _kernels(n).factor_twist(diag, lower, scale, m):
        bad = [m]
    if bad:
        raise ProcessingError(
            f"the batch normal matrix is not positive definite at epoch {min(bad)}: the "
            "states there are not determined by the observations and the state equations")
    factors = Factor(scale, m)
    if not with_rhs:
        return factors
    _kernels(n).forward_twist(diag, lower, scale, rhs, y, m)
    return factors, y


@numba.njit(cache=True, fastmath=FAST, inline="always")
def _lower_solve(G, y, n):
    """``y = G^-1 y`` (reciprocal diagonal)."""
    for i in range(n):
        t = y[i]
        for m in range(i):
            t -= G[i, m] * y[m]
        y[i] = t * G[i, i]


@numba.njit(cache=True, fastmath=FAST, inline="always")
def _upper_solve(G, y, n):
    """``y = G^-T y`` (reciprocal diagonal)."""
    for i in range(n - 1, -1, -1):
        t = y[i]
        for m in range(i + 1, n):
            t -= G[m, i] * y[m]
        y[i] = t * G[i, i]


@numba.njit(cache=True, fastmath=FAST, inline="always")
def _load_rhs(y, rhs, s, n):
    for i in range(n):
        y[i] = rhs[i] * s[i]


@numba.njit(cache=True, fastmath=FAST, inline="always")
def _subtract_transposed(y, T, x, n):
    """``y -= T' x``."""
    row_combination(y, 0, y, 0, x, 0, 1, T, 0, n, 0, n, -1.0, 1.0, n, 0, n)


@numba.njit(cache=True, fastmath=FAST, inline="always")
def _forward_epoch(diag, lower, scale, rhs, x, n, k, d, end):
    """First substitution at epoch ``k`` of the half from ``end`` (direction ``d``)."""
    y = x[k]
    _load_rhs(y, rhs[k], scale[k], n)
    if k != end:
        _subtract_transposed(y, lower[k - 1 if d > 0 else k], x[k - d], n)
    _lower_solve(diag[k], y, n)


@numba.njit(cache=True, fastmath=FAST)
def _forward_half(diag, lower, scale, rhs, x, n, end, middle):
    """First substitution (``L y = rhs``) from ``end`` towards ``middle`` (excluded)."""
    d = 1 if middle > end else -1
    k = end
    while k != middle:
        _prefetch_blocks(diag, lower, k + PREFETCH_AHEAD * d, n)
        _forward_epoch(diag, lower, scale, rhs, x, n, k, d, end)
        k += d


@numba.njit(cache=True, fastmath=FAST, inline="always")
def _back_epoch(diag, lower, scale, x, n, k, d, middle):
    """Second substitution at epoch ``k`` (its neighbour ``k + d`` towards the twist
    done), and ``x[k + d]`` back from equilibrated coordinates (but ``x[middle]``)."""
    y = x[k]
    T = lower[k if d > 0 else k - 1]
    xn = x[k + d]
    for i in range(n):
        t = 0.0
        for m in range(n):
            t += T[i, m] * xn[m]
        y[i] -= t
    _upper_solve(diag[k], y, n)
    if k + d != middle:
        for i in range(n):
            xn[i] *= scale[k + d, i]


@numba.njit(cache=True, fastmath=FAST)
def _back_half(diag, lower, scale, x, n, end, middle):
    """Second substitution (``L' x = y``) from ``middle`` (excluded) out to ``end``,
    then back from equilibrated coordinates (all but ``x[middle]``)."""
    if end == middle:
        return
    d = 1 if middle > end else -1
    k = middle - d
    while True:
        _prefetch_blocks(diag, lower, k - PREFETCH_AHEAD * d, n)
        _back_epoch(diag, lower, scale, x, n, k, d, middle)
        if k == end:
            break
        k -= d
    for i in range(n):
        x[end, i] *= scale[end, i]


@numba.njit(cache=True, fastmath=FAST)
def _forward_twist(diag, lower, scale, rhs, x, n, middle):
    """First substitution at the twist epoch (both halves done)."""
    n_ep = x.shape[0]
    y = x[middle]
    _load_rhs(y, rhs[middle], scale[middle], n)
    if middle > 0:
        _subtract_transposed(y, lower[middle - 1], x[middle - 1], n)
    if middle < n_ep - 1:
        _subtract_transposed(y, lower[middle], x[middle + 1], n)
    _lower_solve(diag[middle], y, n)


def solve(diag, lower, factors: Factor, rhs):
    """Solve ``N x = rhs`` with the factor from :func:`factor`; returns ``x`` (N, n)."""
    n_ep, n = diag.shape[:2]
    x = np.empty((n_ep, n))
    _both_halves(_kernels(n).forward_half, n_ep, factors.middle, diag, lower, factors.scale,
                 rhs, x)
    _kernels(n).forward_twist(diag, lower, factors.scale, rhs, x, factors.middle)
    return back_substitute(diag, lower, factors, x)


def back_substitute(diag, lower, factors: Factor, y):
    """The second substitution of :func:`solve`, in place on the first one ``y`` (from
    :func:`factor` with a right-hand side); returns ``x``."""
    n_ep, n = diag.shape[:2]
    m = factors.middle
    _upper_solve(diag[m], y[m], n)
    _both_halves(_kernels(n).back_half, n_ep, m, diag, lower, factors.scale, y)
    y[m] *= factors.scale[m]
    return y


@numba.njit(cache=True, fastmath=FAST, inline="always")
def _inverse_lower(G, X, eye, n):
    """``X = G^-1`` for a factor block ``G`` of :func:`_cholesky` (``X`` must come with
    zeros above the diagonal, which stay; ``eye`` is the identity)."""
    for j in range(n):
        row_combination(X, j * n, eye, j * n, G, j * n, 1, X, 0, n, 0, j, -1.0, G[j, j], n,
                         0, j + 1)


@numba.njit(cache=True, fastmath=FAST, inline="always")
def _inverse_gram(X, zero, out, n):
    """The lower triangle of ``out = (G G')^-1 = X' X`` from ``X = G^-1``
    (:func:`_inverse_lower`; ``zero`` is a row of zeros)."""
    for i in range(n):
        row_combination(out, i * n, zero, 0, X, i, n, X, 0, n, i, n, 1.0, 1.0, n, 0, i + 1)


@numba.njit(cache=True, fastmath=FAST, inline="always")
def _mirror_lower(S, n):
    """Copy the lower triangle of ``S`` onto the upper one (exact symmetry)."""
    for i in range(n):
        for j in range(i):
            S[j, i] = S[i, j]


@numba.njit(cache=True, fastmath=FAST)
def _inband_twist(diag, scale, sigma, n, middle):
    """``sigma = cov(x_middle)`` in equilibrated coordinates, and scaled back into
    ``diag[middle]``."""
    X = np.zeros((n, n))
    _inverse_lower(diag[middle], X, np.eye(n), n)
    _inverse_gram(X, np.zeros(n), sigma, n)
    _mirror_lower(sigma, n)
    s = scale[middle]
    D = diag[middle]
    for i in range(n):
        row_product(D, i * n, sigma, i * n, s, 0, s[i], n)


@numba.njit(cache=True, fastmath=FAST)
def _inband_half(diag, lower, scale, sigma_middle, x, n, end, middle):
    """The Takahashi recursion from ``middle`` (excluded, its covariance
    ``sigma_middle`` in equilibrated coordinates) out to ``end``, and -- when ``x`` has
    rows -- the second substitution in the same sweep (:func:`_back_half`)."""
    if end == middle:
        return
    d = 1 if middle > end else -1
    substitute = x.shape[0] > 0
    X = np.zeros((n, n))
    eye = np.eye(n)
    zero = np.zeros(n)
    Wt = np.empty((n, n))
    # the coupling covariance in the orientation of its lower slot: cov(x_k, x_{k+d})'
    # forwards, cov(x_k, x_{k+d}) backwards
    C = np.empty((n, n))
    # the recursion runs in equilibrated coordinates: sigma_next keeps them, diag gets
    # the scaled-back blocks
    sigma_next = sigma_middle.copy()
    sigma = np.empty((n, n))
    k = middle - d
    while True:
        _prefetch_blocks(diag, lower, k - PREFETCH_AHEAD * d, n)
        if substitute:
            _back_epoch(diag, lower, scale, x, n, k, d, middle)
        G = diag[k]
        T = lower[k if d > 0 else k - 1]
        # W' = T' G^-1 = T' X, by rows (W = G^-T T)
        _inverse_lower(G, X, eye, n)
        for c in range(n):
            row_combination(Wt, c * n, zero, 0, T, c, n, X, 0, n, 0, n, 1.0, 1.0, n, 0, n)
        # cov(x_k, x_{k+d}) = -W Sigma_{k+d}
        if d > 0:
            for i in range(n):
                row_combination(C, i * n, zero, 0, sigma_next, i * n, 1, Wt, 0, n, 0, n,
                                 -1.0, 1.0, n, 0, n)
        else:
            for i in range(n):
                row_combination(C, i * n, zero, 0, Wt, i, n, sigma_next, 0, n, 0, n,
                                 -1.0, 1.0, n, 0, n)
        # Sigma_kk = (G G')^-1 + W Sigma_{k+d} W'
        _inverse_gram(X, zero, sigma, n)
        if d > 0:
            for i in range(n):
                row_combination(sigma, i * n, sigma, i * n, C, i, n, Wt, 0, n, 0, n, -1.0,
                                 1.0, n, 0, i + 1)
        else:
            for i in range(n):
                row_combination(sigma, i * n, sigma, i * n, C, i * n, 1, Wt, 0, n, 0, n,
                                 -1.0, 1.0, n, 0, i + 1)
        _mirror_lower(sigma, n)
        s = scale[k]
        s1 = scale[k + d]
        for i in range(n):
            row_product(G, i * n, sigma, i * n, s, 0, s[i], n)
        if d > 0:
            for i in range(n):
                row_product(T, i * n, C, i * n, s, 0, s1[i], n)
        else:
            for i in range(n):
                row_product(T, i * n, C, i * n, s1, 0, s[i], n)
        if k == end:
            break
        sigma, sigma_next = sigma_next, sigma
        k -= d
    if substitute:
        for i in range(n):
            x[end, i] *= scale[end, i]


def inband_covariance(diag, lower, factors: Factor, y=None):
    """Blocks of ``N^-1`` inside the band, in place (Erisman-Tinney / Takahashi).

    With the factor ``P P'`` of :func:`factor` the identity ``P' Sigma = P^-1`` (zero
    outside the factor's pattern) gives, outwards from the twist epoch ``m`` where
    ``Sigma_mm = (G_m G_m')^-1``, for each epoch ``k`` and its neighbour ``k + d``
    towards the twist ``Sigma_{k,k+d} = -W_k Sigma_{k+d,k+d}`` and
    ``Sigma_kk = (G_k G_k')^-1 + W_k Sigma_{k+d,k+d} W_k'`` with ``W_k = G_k^-T T_k``.
    On return ``diag[k]`` is ``cov(x_k)`` and ``lower[k]`` is ``cov(x_{k+1}, x_k)``.
    The factor is destroyed.  With ``y``, the first substitution of a right-hand side
    (:func:`factor`), the second one is done in the same sweep and the solution ``x`` is
    returned (``y`` is overwritten by it).
    """
    n_ep, n = diag.shape[:2]
    m = factors.middle
    x = y if y is not None else np.empty((0, n))
    if y is not None:
        _upper_solve(diag[m], y[m], n)
    sigma = np.empty((n, n))
    _kernels(n).inband_twist(diag, factors.scale, sigma, m)
    _both_halves(_kernels(n).inband_half, n_ep, m, diag, lower, factors.scale, sigma, x)
    if y is None:
        return None
    x[m] *= factors.scale[m]
    return x


class _Kernels(NamedTuple):
    equilibration: Callable
    factor_half: Callable
    factor_twist: Callable
    forward_half: Callable
    forward_twist: Callable
    back_half: Callable
    inband_half: Callable
    inband_twist: Callable


@functools.cache
def _kernels(n: int) -> _Kernels:
    """The kernels for block size ``n``, a compile-time constant there (the row
    primitives need it): the small loops are unrolled and vectorised for the sizes in use
    (one compiled and cached version per size).  ``n`` is bound in a closure rather than
    passed through ``numba.literally``, whose dispatch re-types the call (milliseconds)
    every time."""

    @numba.njit(cache=True)
    def equilibration(diag, scale, k):
        _equilibration(diag, scale, k, n)

    @numba.njit(cache=True, nogil=True)
    def factor_half(diag, lower, scale, rhs, x, end, middle):
        return _factor_half(diag, lower, scale, rhs, x, n, end, middle)

    @numba.njit(cache=True)
    def factor_twist(diag, lower, scale, middle):
        return _factor_twist(diag, lower, scale, n, middle)

    @numba.njit(cache=True, nogil=True)
    def forward_half(diag, lower, scale, rhs, x, end, middle):
        _forward_half(diag, lower, scale, rhs, x, n, end, middle)

    @numba.njit(cache=True)
    def forward_twist(diag, lower, scale, rhs, x, middle):
        _forward_twist(diag, lower, scale, rhs, x, n, middle)

    @numba.njit(cache=True, nogil=True)
    def back_half(diag, lower, scale, x, end, middle):
        _back_half(diag, lower, scale, x, n, end, middle)

    @numba.njit(cache=True, nogil=True)
    def inband_half(diag, lower, scale, sigma_middle, x, end, middle):
        _inband_half(diag, lower, scale, sigma_middle, x, n, end, middle)

    @numba.njit(cache=True)
    def inband_twist(diag, scale, sigma, middle):
        _inband_twist(diag, scale, sigma, n, middle)

    return _Kernels(equilibration, factor_half, factor_twist, forward_half, forward_twist,
                    back_half, inband_half, inband_twist)


# ----------------------------------------------------------------------------- re-weighting
#: Correlation with the re-weighted observation below which a column of the covariance is
#: no longer followed along the run: the update of the solution and of the covariance
#: beyond it is smaller than this, relative to their standard deviations.
REWEIGHT_CORRELATION = 1e-9
#: Memory for the covariance columns of one re-weighting, beyond which :func:`reweight`
#: declines (a run where the correlations do not decay: re-factoring is cheaper).
REWEIGHT_MAX_BYTES = 256 * 2 ** 20
#: Epochs covered by the columns below which the update runs on one thread.
REWEIGHT_PARALLEL_EPOCHS = 2000

# The columns ``Sigma_{t,k} u`` are chained outwards from their epochs ``k``, all columns
# of one direction in one sweep: the transition ``Sigma_{t,t-d} Sigma_{t-d,t-d}^-1`` is the
# same for every column, so each epoch is factored once for all the columns passing it.
# The forward sweep (which also keeps each column's value at its own epoch) and the
# backward one run on two threads and fill one buffer of rows from either end, epoch by
# epoch -- the rows of the columns at an epoch together, with their column numbers --
# which is the order the update needs.  The budget is shared: the sweeps decline as soon
# as both together reach it, so the two ends never meet in a result that is used.
# The per-epoch loops index arrays element by element: array views, or calls passing
# many arrays, cost more there than the arithmetic.


class _Columns(NamedTuple):
    """The rows of the columns of both sweeps (capacity: the budget).

    The forward sweep's row ``r`` is ``rows[r]`` (n,), the backward one's
    ``rows[capacity - 1 - r]``; ``column`` says whose.  Epoch ``epoch[e]`` of a sweep has
    its rows ``end[e - 1]`` (0 for the first) to ``end[e]`` (forward: ``fwd_*``,
    backward: ``bwd_*``)."""

    rows: np.ndarray
    column: np.ndarray
    fwd_epoch: np.ndarray
    fwd_end: np.ndarray
    bwd_epoch: np.ndarray
    bwd_end: np.ndarray

    @classmethod
    def empty(cls, capacity: int, n: int) -> _Columns:
        return cls(np.empty((capacity, n)), np.empty(capacity, np.int64),
                   *(np.empty(capacity, np.int64) for _ in range(4)))


@numba.njit(cache=True, fastmath=FAST)
def _sweep(diag, lower, k, U, tol, order, d, rows, column, epoch, end, counts, me, budget,
           max_square, n):
    """Chain the columns ``Sigma_{t,k_c} U[c]`` in direction ``d`` while some state's
    correlation with ``U[c]' x_{k_c}`` is at least ``tol`` (the first row below it is
    kept); ``order`` lists the columns by epoch in that direction.  Row ``r`` goes into
    ``rows[r]`` forwards, ``rows[budget - 1 - r]`` backwards, the epochs into ``epoch``
    and ``end`` (:class:`_Columns`); returns how many epochs, or -1 to decline.

    ``counts[me]`` and ``counts[2 + me]`` publish this sweep's rows and its sum of the
    squared number of columns per epoch (their pairwise products); ``counts[1 - me]`` and
    ``counts[3 - me]`` are the other sweep's, running at the same time (read as they grow,
    they can only bring the decline sooner): it declines when the rows reach ``budget``
    or the products exceed ``max_square``."""
    n_ep = diag.shape[0]
    p = k.size
    active = np.empty(p, np.int64)
    # the active columns' values at s
    cur = np.empty((p, n))
    threshold = np.empty(p)
    A = np.empty((n, n))
    V = np.empty((n, n))
    y = np.empty(n)
    n_active = 0
    n_epochs = 0
    n_rows = 0
    square = 0
    j = 0
    s = k[order[0]]
    while True:
        # the columns starting here: their own epoch's value, and their threshold
        # c_i^2 >= tol^2 (u' Sigma_kk u) Sigma_ii for the correlation
        first_new = n_active
        while j < p and k[order[j]] == s:
            c = order[j]
            uc = 0.0
            for i in range(n):
                t = 0.0
                for m in range(n):
                    t += diag[s, i, m] * U[c, m]
                cur[n_active, i] = t
                uc += U[c, i] * t
            threshold[c] = tol * tol * max(uc, 1e-300)
            active[n_active] = c
            n_active += 1
            j += 1
        n_new = n_active if d > 0 else first_new
        if n_new:
            square += n_new * n_new
            if (n_rows + n_new + counts[1 - me] >= budget
                    or square + counts[3 - me] > max_square):
                return -1
            for a in range(n_new):
                r = n_rows + a if d > 0 else budget - 1 - n_rows - a
                for i in range(n):
                    rows[r, i] = cur[a, i]
                column[r] = active[a]
            n_rows += n_new
            epoch[n_epochs] = s
            end[n_epochs] = n_rows
            n_epochs += 1
            counts[me] = n_rows
            counts[2 + me] = square
        # the chained columns that have decayed end here
        kept = 0
        for a in range(n_active):
            c = active[a]
            alive = a >= first_new
            if not alive:
                for i in range(n):
                    if cur[a, i] * cur[a, i] >= threshold[c] * max(diag[s, i, i], 1e-300):
                        alive = True
                        break
            if alive:
                if kept != a:
                    active[kept] = c
                    for i in range(n):
                        cur[kept, i] = cur[a, i]
                kept += 1
        n_active = kept
        nb = s + d
        if n_active and 0 <= nb < n_ep:
            # read in the sweep's direction (the hardware prefetches the next block)
            for r in range(n):
                i = r if d > 0 else n - 1 - r
                for m in range(n):
                    A[i, m] = diag[s, i, m]
            if not _cholesky(A, V, n):
                n_active = 0
        else:
            n_active = 0
        if n_active == 0:
            if j == p:
                return n_epochs
            s = k[order[j]]
            continue
        # Sigma_{nb,s} Sigma_ss^-1 with Sigma_{nb,s} = lower[s] forwards, lower[nb]'
        # backwards
        for a in range(n_active):
            for i in range(n):
                y[i] = cur[a, i]
            _lower_solve(A, y, n)
            _upper_solve(A, y, n)
            if d > 0:
                for i in range(n):
                    t = 0.0
                    for m in range(n):
                        t += lower[s, i, m] * y[m]
                    cur[a, i] = t
            else:
                for i in range(n):
                    cur[a, i] = 0.0
                for r in range(n):
                    m = n - 1 - r
                    ym = y[m]
                    for i in range(n):
                        cur[a, i] += lower[nb, m, i] * ym
        s = nb


@numba.njit(cache=True)
def _merge(fwd_epoch, fwd_end, n_fwd, bwd_epoch, bwd_end, n_bwd, capacity):
    """The epochs of both sweeps in increasing order with the rows of each in the buffer
    (:class:`_Columns`): ``epoch`` (m,) and ``span`` (m, 4) -- the forward sweep's rows
    ``span[e, 0]`` to ``span[e, 1]``, the backward one's ``span[e, 2]`` to ``span[e, 3]``
    -- and the sum of the squared number of columns per epoch (the columns' pairwise
    products)."""
    size = n_fwd + n_bwd
    epoch = np.empty(size, np.int64)
    span = np.zeros((size, 4), np.int64)
    square = 0
    i, j, m = 0, n_bwd - 1, 0
    never = np.iinfo(np.int64).max
    while i < n_fwd or j >= 0:
        tf = fwd_epoch[i] if i < n_fwd else never
        tb = bwd_epoch[j] if j >= 0 else never
        t = min(tf, tb)
        epoch[m] = t
        if tf == t:
            span[m, 0] = fwd_end[i - 1] if i > 0 else 0
            span[m, 1] = fwd_end[i]
            i += 1
        if tb == t:
            span[m, 2] = capacity - bwd_end[j]
            span[m, 3] = capacity - (bwd_end[j - 1] if j > 0 else 0)
            j -= 1
        count = span[m, 1] - span[m, 0] + span[m, 3] - span[m, 2]
        square += count * count
        m += 1
    return epoch[:m], span[:m], square


@numba.njit(cache=True, fastmath=FAST)
def _woodbury_matrix(U, sign, k, epoch, span, rows, column):
    """``M = D^-1 + U' Sigma U`` from the columns at each column's own epoch."""
    p, n = U.shape
    M = np.zeros((p, p))
    for a in range(p):
        M[a, a] = sign[a]
        e = np.searchsorted(epoch, k[a])
        for part in range(2):
            for r in range(span[e, 2 * part], span[e, 2 * part + 1]):
                t = 0.0
                for i in range(n):
                    t += U[a, i] * rows[r, i]
                M[a, column[r]] += t
    return M


@numba.njit(cache=True, fastmath=FAST, inline="always")
def _weighted_columns(V, G, ids, at, q, rows, n_at, use, n):
    """``V[a] = sum_b G[c_a, c_b] C_b`` over the columns ``b`` at an epoch with ``use[b]``
    (zero rows where not ``use[a]``): ``C_b`` is ``rows[at[q, b]]``, ``c_b`` is
    ``ids[q, b]`` (:func:`_update`)."""
    for a in range(n_at):
        for i in range(n):
            V[a, i] = 0.0
        if not use[a]:
            continue
        for b in range(n_at):
            if use[b]:
                g = G[ids[q, a], ids[q, b]]
                rb = at[q, b]
                for i in range(n):
                    V[a, i] += g * rows[rb, i]


@numba.njit(cache=True, fastmath=FAST)
def _update(diag, lower, delta, G, z, epoch, span, rows, column, first, last, n):
    """For the merged epochs ``first .. last - 1`` (:func:`_merge`), with ``C_t`` the
    columns at ``t``: ``delta[t] += C_t z``, ``diag[t] -= C_t G C_t'`` and
    ``lower[t] -= C_{t+1} G C_t'`` over the columns at both ``t`` and ``t + 1``."""
    p = G.shape[0]
    size = epoch.size
    # the rows (and column numbers) at merged epoch e in slot q, at e + 1 in slot 1 - q
    at = np.empty((2, p), np.int64)
    ids = np.empty((2, p), np.int64)
    count = np.zeros(2, np.int64)
    V = np.empty((p, n))
    # the place of a column at e + 1 (-1: not there), and of those at e
    where = np.full(p, -1, np.int64)
    pair = np.empty(p, np.int64)
    use = np.empty(p, np.bool_)
    q = 1
    for e in range(first - 1, last):
        q = 1 - q
        if e + 1 < size:
            c = 0
            for part in range(2):
                for r in range(span[e + 1, 2 * part], span[e + 1, 2 * part + 1]):
                    at[1 - q, c] = r
                    ids[1 - q, c] = column[r]
                    c += 1
            count[1 - q] = c
        if e < first:
            continue
        t = epoch[e]
        n_at = count[q]
        # V = G C_t' (rows: the columns)
        use[:n_at] = True
        _weighted_columns(V, G, ids, at, q, rows, n_at, use, n)
        for a in range(n_at):
            za = z[ids[q, a]]
            ra = at[q, a]
            for i in range(n):
                ci = rows[ra, i]
                delta[t, i] += za * ci
                for j in range(n):
                    diag[t, i, j] -= ci * V[a, j]
        if not (e + 1 < size and epoch[e + 1] == t + 1):
            continue
        n_next = count[1 - q]
        for b in range(n_next):
            where[ids[1 - q, b]] = b
        both = 0
        for a in range(n_at):
            pair[a] = where[ids[q, a]]
            if pair[a] >= 0:
                both += 1
        if both < n_at:
            # V over the columns at both epochs only
            for a in range(n_at):
                use[a] = pair[a] >= 0
            _weighted_columns(V, G, ids, at, q, rows, n_at, use, n)
        for a in range(n_at):
            if pair[a] < 0:
                continue
            rn = at[1 - q, pair[a]]
            for i in range(n):
                ci = rows[rn, i]
                for j in range(n):
                    lower[t, i, j] -= ci * V[a, j]
        for b in range(n_next):
            where[ids[1 - q, b]] = -1


class _ReweightKernels(NamedTuple):
    sweep: Callable
    update: Callable


@functools.cache
def _reweight_kernels(n: int) -> _ReweightKernels:
    """:func:`_sweep` and :func:`_update` for block size ``n`` (as :func:`_kernels`)."""

    @numba.njit(cache=True, nogil=True)
    def sweep(diag, lower, k, U, tol, order, d, rows, column, epoch, end, counts, me,
              budget, max_square):
        return _sweep(diag, lower, k, U, tol, order, d, rows, column, epoch, end, counts, me,
                      budget, max_square, n)

    @numba.njit(cache=True, nogil=True)
    def update(diag, lower, delta, G, z, epoch, span, rows, column, first, last):
        _update(diag, lower, delta, G, z, epoch, span, rows, column, first, last, n)

    return _ReweightKernels(sweep, update)


def reweight(diag, lower, k_obs, H, dW, e, tol: float = REWEIGHT_CORRELATION):
    """Change the weights of some observations of a solved problem, without re-factoring.

    ``diag``, ``lower`` hold the in-band covariance of the least-squares solution
    (:func:`inband_covariance`); observation ``i`` at epoch ``k_obs[i]`` has the design
    ``H[i]`` (m, n) and the residual ``e[i]`` (m,) at the solution, and its weight changes
    by ``dW[i]`` (m, m) -- a component rejected or restored by data snooping.  With
    ``dW_i = V_i D_i V_i'`` (``D`` = +-1), ``U_i = H_i' V_i``, ``C = Sigma U`` and
    ``M = D^-1 + U' Sigma U`` (Woodbury) the new solution is ``x + C M^-1 V' e`` and the
    new covariance ``Sigma - C M^-1 C'``: updated in place inside the band.  The columns
    ``C`` are chained through the in-band blocks (:func:`_sweep`, both directions on two
    threads) as far as their correlation exceeds ``tol``.

    Returns the correction of the solution (N, n), or None -- re-factor instead -- when
    ``M`` is singular (the re-weighted observations determined a state alone), or the
    columns would cover more epochs than the run has or need more than
    :data:`REWEIGHT_MAX_BYTES`, or their pairwise products more than four times the run's
    epochs (then a re-factorisation is cheaper; the chaining stops as soon as that is
    clear).  ``diag`` and ``lower`` are untouched when it returns None.
    """
    n_ep, n = diag.shape[:2]
    k, U, sign, ve = [], [], [], []
    for ki, Hi, dWi, ei in zip(k_obs, H, dW, e):
        lam, V = np.linalg.eigh(0.5 * (dWi + dWi.T))
        big = np.abs(lam) > 1e-12 * max(np.abs(lam).max(), 1e-300)
        for lam_j, v in zip(lam[big], V[:, big].T):
            v = v * math.sqrt(abs(lam_j))
            k.append(int(ki))
            U.append(Hi.T @ v)
            sign.append(math.copysign(1.0, lam_j))
            ve.append(float(v @ ei))
    delta = np.zeros((n_ep, n))
    if not k:
        return delta
    k = np.array(k, np.int64)
    U = np.ascontiguousarray(U, dtype=float)
    # the columns, their products and the update cost about as much per row as a
    # re-adjustment per epoch: decline when they would cover more than the run
    budget = min(n_ep, REWEIGHT_MAX_BYTES // (8 * n))
    order = np.argsort(k, kind="stable")
    kernels = _reweight_kernels(n)
    cols = _Columns.empty(budget, n)
    counts = np.zeros(4, np.int64)
    common = (diag, lower, k, U, float(tol))
    limits = (budget, 4 * n_ep)
    job = _helper().submit(kernels.sweep, *common, order, 1, cols.rows, cols.column,
                           cols.fwd_epoch, cols.fwd_end, counts, 0, *limits)
    n_bwd = kernels.sweep(*common, order[::-1].copy(), -1, cols.rows, cols.column,
                          cols.bwd_epoch, cols.bwd_end, counts, 1, *limits)
    n_fwd = job.result()
    if n_fwd < 0 or n_bwd < 0 or counts[0] + counts[1] >= budget:
        return None
    epoch, span, square = _merge(cols.fwd_epoch, cols.fwd_end, n_fwd, cols.bwd_epoch,
                                 cols.bwd_end, n_bwd, budget)
    if square > 4 * n_ep:
        return None
    M = _woodbury_matrix(U, np.array(sign), k, epoch, span, cols.rows, cols.column)
    M = 0.5 * (M + M.T)
    if not np.all(np.isfinite(M)) or np.linalg.cond(M) > 1e12:
        return None
    G = np.ascontiguousarray(np.linalg.inv(M))
    z = G @ np.array(ve)
    args = (diag, lower, delta, G, z, epoch, span, cols.rows, cols.column)
    size = epoch.size
    if size < REWEIGHT_PARALLEL_EPOCHS:
        kernels.update(*args, 0, size)
    else:
        job = _helper().submit(kernels.update, *args, 0, size // 2)
        kernels.update(*args, size // 2, size)
        job.result()
    return delta
