"""The chunked assembly of the batch models' normal equations (thesis §4.2).

Both models' normal equations (:mod:`.attitude_batch`, :mod:`.position_batch`) are
assembled in the chunks of epochs of :mod:`gino.chunks`, on threads, each chunk clearing
its epochs' blocks as it reaches them; the state equation across a chunk boundary is
added after them (:func:`add_epochs`).  The unknowns are the corrections ``delta_k`` to a
nominal trajectory (error coordinates of :mod:`.model`), so the numbers stay small and the
factorisation accurate.
"""

from __future__ import annotations

import numba
import numpy as np

from ...chunks import N_CHUNKS, chunk_bounds, run_chunks


def _crossings(n_ep: int) -> list[int]:
    """The last epochs of the chunks whose state equation leads into a later chunk: not
    of an empty chunk (runs shorter than :data:`gino.chunks.N_CHUNKS` epochs) nor of the
    chunk that ends the run."""
    b = chunk_bounds(n_ep)
    return [int(b[c + 1]) - 1 for c in range(N_CHUNKS - 1) if b[c] < b[c + 1] < n_ep]


def add_epochs(epochs, n_ep: int) -> None:
    """``epochs(k0, k1, chunk)`` over the ``n_ep`` epochs: for every chunk of
    :mod:`gino.chunks` (``chunk`` True), on threads, then for the state equation across
    each chunk boundary (``k1 = k0 + 1``, ``chunk`` False)."""
    run_chunks(lambda k0, k1: epochs(k0, k1, True), n_ep)
    for k in _crossings(n_ep):
        epochs(k, k + 1, False)


@numba.njit(cache=True)
def _clear(eqs, k, with_matrix):
    """Zero the blocks of epoch ``k`` of the :class:`.bundles.NormalEquations` ``eqs``
    (``diag``, ``rhs`` and ``lower`` of the same ``k``)."""
    eqs.rhs[k] = 0.0
    if with_matrix:
        eqs.diag[k] = 0.0
        if k < eqs.lower.shape[0]:
            eqs.lower[k] = 0.0


@numba.njit(cache=True)
def epoch_steps(eqs, k, k0, k1, chunk, with_matrix):
    """Whether epoch ``k`` of the pass ``k0 <= k < k1`` adds its state equation, having
    cleared the blocks of ``eqs`` it writes first.  A chunk (``chunk``) clears its epochs'
    blocks as it reaches them and adds the state equations inside it, so that each
    epoch's blocks stay in the cache from their clearing to their last addition; the one
    across a chunk boundary is a pass of its own (``chunk`` False, ``k1 = k0 + 1``)."""
    if not chunk:
        return True
    if k == k0:
        _clear(eqs, k, with_matrix)
    if k == k1 - 1:
        return False
    _clear(eqs, k + 1, with_matrix)
    return True


@numba.njit(cache=True, nogil=True)
def _copy_block(k0, k1, diag, a, out):
    m = out.shape[1]
    for k in range(k0, k1):
        for i in range(m):
            for j in range(m):
                out[k, i, j] = diag[k, a + i, a + j]


def diagonal_blocks(diag, starts, m):
    """The blocks ``diag[:, a:a + m, a:a + m]`` for each ``a`` of ``starts``, as new
    (N, m, m) arrays, copied in chunks on threads (numpy copies such strided blocks row
    by row, 5 times slower)."""
    n_ep = diag.shape[0]
    out = [np.empty((n_ep, m, m)) for _ in starts]
    for a, block in zip(starts, out):
        run_chunks(lambda k0, k1: _copy_block(k0, k1, diag, int(a), block), n_ep)
    return out
