"""Small dense kernels for the compiled per-epoch loops.

numba's ``@`` and ``np.linalg`` go through BLAS/LAPACK with an allocation and a call for
every product, which dominates for the 3x3 to 12x12 matrices of the engines.  These loops
are cheaper and skip the zeros of sparse transition matrices.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True)
def chol_lower(A, out):
    """Cholesky factor of the SPD block ``A`` into ``out``; False if not positive."""
    n = A.shape[0]
    for j in range(n):
        s = A[j, j]
        for m in range(j):
            s -= out[j, m] * out[j, m]
        if not s > 0.0:
            return False
        d = math.sqrt(s)
        out[j, j] = d
        for i in range(j + 1, n):
            t = A[i, j]
            for m in range(j):
                t -= out[i, m] * out[j, m]
            out[i, j] = t / d
        for i in range(j):
            out[i, j] = 0.0
    return True


@numba.njit(cache=True)
def lower_solve(G, B):
    """``G^-1 B`` for lower-triangular ``G``, in place on ``B`` (n, m); row by row, so
    that the inner loops run along contiguous rows."""
    n = G.shape[0]
    m = B.shape[1]
    for i in range(n):
        for p in range(i):
            f = G[i, p]
            for j in range(m):
                B[i, j] -= f * B[p, j]
        d = G[i, i]
        for j in range(m):
            B[i, j] /= d


@numba.njit(cache=True)
def upper_solve(G, B):
    """``G'^-1 B`` for lower-triangular ``G``, in place on ``B`` (n, m); row by row."""
    n = G.shape[0]
    m = B.shape[1]
    for i in range(n - 1, -1, -1):
        for p in range(i + 1, n):
            f = G[p, i]
            for j in range(m):
                B[i, j] -= f * B[p, j]
        d = G[i, i]
        for j in range(m):
            B[i, j] /= d


@numba.njit(cache=True)
def chol_solve(G, B):
    """``(G G')^-1 B`` in place on ``B`` (n, m), ``G`` the factor of :func:`chol_lower`."""
    lower_solve(G, B)
    upper_solve(G, B)


@numba.njit(cache=True)
def sandwich(F, P):
    """``F P F'`` (symmetric), skipping the zeros of ``F`` (n, m)."""
    n, m = F.shape
    out = np.empty((n, n))
    sandwich_into(F, P, np.empty((n, m)), out)
    return out


@numba.njit(cache=True)
def sandwich_into(F, P, FP, out):
    """:func:`sandwich` into ``out`` (n, n), with ``FP`` (n, m) scratch."""
    n, m = F.shape
    FP[:, :] = 0.0
    for i in range(n):
        for a in range(m):
            f = F[i, a]
            if f != 0.0:
                for j in range(m):
                    FP[i, j] += f * P[a, j]
    for i in range(n):
        for j in range(i + 1):
            t = 0.0
            for a in range(m):
                f = F[j, a]
                if f != 0.0:
                    t += FP[i, a] * f
            out[i, j] = t
            out[j, i] = t


@numba.njit(cache=True)
def matmul(A, B):
    """``A B``, skipping the zeros of ``A``."""
    n, m = A.shape
    out = np.zeros((n, B.shape[1]))
    for i in range(n):
        for a in range(m):
            f = A[i, a]
            if f != 0.0:
                for j in range(B.shape[1]):
                    out[i, j] += f * B[a, j]
    return out


@numba.njit(cache=True)
def matvec(A, x):
    """``A x``."""
    n, m = A.shape
    out = np.zeros(n)
    for i in range(n):
        t = 0.0
        for a in range(m):
            t += A[i, a] * x[a]
        out[i] = t
    return out


@numba.njit(cache=True)
def spd_solve(A, B):
    """``A^-1 B`` for symmetric positive definite ``A`` (n, n) and ``B`` (n, m)."""
    n = A.shape[0]
    X = B.copy()
    spd_solve_into(A, X, np.empty((n, n)))
    return X


@numba.njit(cache=True)
def spd_solve_into(A, X, G):
    """``X = A^-1 X`` in place (``X`` (n, m) not sharing memory with ``A``), with ``G``
    (n, n) scratch for the Cholesky factor; a general solve when ``A`` is not positive
    definite."""
    if chol_lower(A, G):
        chol_solve(G, X)
    else:
        put(X, 0, 0, np.linalg.solve(A, X))


# Copies written out, for the kernels' per-epoch loops: numba checks the shapes of a slice
# assignment from an array (``a[i:j] = b``) with an error message whose string formatting
# it compiles into each kernel that assigns so (a second or more of compile time each).
# Inlined where they are called: numba would otherwise compile them once per literal offset.
@numba.njit(cache=True, inline="always")
def put(dst, r0, c0, src):
    """``dst[r0:r0 + m, c0:c0 + n] = src`` for ``src`` (m, n)."""
    for i in range(src.shape[0]):
        for j in range(src.shape[1]):
            dst[r0 + i, c0 + j] = src[i, j]


@numba.njit(cache=True, inline="always")
def put_vector(dst, i0, src):
    """``dst[i0:i0 + n] = src`` for ``src`` (n,)."""
    for i in range(src.size):
        dst[i0 + i] = src[i]


@numba.njit(cache=True, inline="always")
def put_packed(dst, src):
    """The upper triangle of the symmetric ``src`` (n, n) into ``dst`` (n (n + 1) / 2,),
    row by row (the order of ``numpy.triu_indices``)."""
    n = src.shape[0]
    c = 0
    for i in range(n):
        for j in range(i, n):
            dst[c] = src[i, j]
            c += 1


@numba.njit(cache=True)
def unpacked(src, n):
    """The symmetric (n, n) matrix whose upper triangle ``src`` holds (:func:`put_packed`)."""
    out = np.empty((n, n))
    c = 0
    for i in range(n):
        for j in range(i, n):
            out[i, j] = src[c]
            out[j, i] = src[c]
            c += 1
    return out


def packed_size(n: int) -> int:
    """Length of the packed upper triangle of an (n, n) matrix."""
    return n * (n + 1) // 2


def packed_diagonal(packed: np.ndarray, n: int) -> np.ndarray:
    """The diagonals (..., n) of packed symmetric matrices (..., n (n + 1) / 2)."""
    i = np.arange(n)
    return packed[..., i * n - i * (i - 1) // 2]

