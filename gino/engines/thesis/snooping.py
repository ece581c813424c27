"""Data snooping of the batch solution (thesis §4.5): Baarda's w-test of the residuals,
and the weights of the observation components it keeps."""

from __future__ import annotations

import math

import numba
import numpy as np

from ...estimation.dense import put
from ...estimation.outliers import w_statistics


@numba.njit(cache=True)
def masked_weight(R, keep):
    """Weight of the kept components of an observation with covariance ``R``: the inverse
    of the kept block, zero rows and columns for the rejected ones."""
    m = R.shape[0]
    W = np.zeros((m, m))
    idx = np.flatnonzero(keep)
    if idx.size == 0:
        return W
    Ws = np.linalg.inv(_sub(R, idx))
    for a in range(idx.size):
        for c in range(idx.size):
            W[idx[a], idx[c]] = Ws[a, c]
    return W


#: Observations of different sources closer than this (s) compete in one snooping round.
SAME_EPOCH_S = 1.0


@numba.njit(cache=True)
def snoop(t_obs, source, e, R, Q_e, keep, critical, window_s):
    """One round of data snooping over the observations (J, 3 components each).

    Baarda's w-test of every kept component.  An outlier also raises the residuals of its
    neighbours through the solution, so -- as in classic one-at-a-time snooping, but for
    all independent parts of a long run at once -- an observation is rejected (its worst
    component, if above ``critical``) only when its ``|w|`` is the largest among the
    observations of the same source within ``window_s`` seconds and of every source
    within :data:`SAME_EPOCH_S` -- or, still the largest at its epoch, when the same
    component of the source's previous and next observations fails with the same sign
    (a persistent slip such as a wrong-fix height jump, rejected in one round).
    Components rejected in an earlier round whose residual is now within the critical
    value of its prediction are taken back (the outlier that masked them is gone).
    ``keep`` is updated in place.
    Returns the w values (J, 3) and the number of changes.
    """
    n_obs = e.shape[0]
    w_all = np.zeros((n_obs, 3))
    worst = np.zeros(n_obs)
    comp = np.full(n_obs, -1)
    new = 0
    for j in range(n_obs):
        for c in range(3):
            if not keep[j, c]:
                # a rejected component is predicted, not adjusted: var R + H S H'
                w_pred = e[j, c] / math.sqrt(max(2.0 * R[j, c, c] - Q_e[j, c, c], 1e-300))
                w_all[j, c] = w_pred
                if abs(w_pred) < critical:
                    keep[j, c] = True
                    new += 1
    for j in range(n_obs):
        idx = np.flatnonzero(keep[j])
        if idx.size == 0:
            continue
        w = w_statistics(e[j][idx], _sub(R[j], idx), _sub(Q_e[j], idx))
        for a in range(idx.size):
            if w_all[j, idx[a]] == 0.0:
                w_all[j, idx[a]] = w[a]
            if abs(w[a]) > worst[j]:
                worst[j], comp[j] = abs(w[a]), idx[a]
    prev_same, next_same = _neighbours(source)
    lo = 0
    hi = 0
    for j in range(n_obs):
        if worst[j] <= critical:
            continue
        while t_obs[lo] < t_obs[j] - window_s:
            lo += 1
        while hi < n_obs - 1 and t_obs[hi + 1] <= t_obs[j] + window_s:
            hi += 1
        is_max = True
        epoch_max = True
        for i in range(lo, hi + 1):
            larger = worst[i] > worst[j] or (worst[i] == worst[j] and i < j)
            if larger and abs(t_obs[i] - t_obs[j]) <= SAME_EPOCH_S and source[i] != source[j]:
                epoch_max = False
                is_max = False
                break
            if larger and source[i] == source[j]:
                is_max = False
        if is_max or (epoch_max and _persistent(j, comp[j], w_all, prev_same, next_same,
                                                critical)):
            keep[j, comp[j]] = False
            new += 1
    return w_all, new


@numba.njit(cache=True)
def _neighbours(source):
    """Index of the previous and next observation of the same source (-1 if none)."""
    n = source.size
    prev_same = np.full(n, -1)
    next_same = np.full(n, -1)
    last = np.full(source.max() + 1 if n else 1, -1)
    for j in range(n):
        i = last[source[j]]
        if i >= 0:
            prev_same[j] = i
            next_same[i] = j
        last[source[j]] = j
    return prev_same, next_same


@numba.njit(cache=True)
def _persistent(j, c, w, prev_same, next_same, critical):
    p, n = prev_same[j], next_same[j]
    if p < 0 or n < 0:
        return False
    return (abs(w[p, c]) > critical and abs(w[n, c]) > critical
            and w[p, c] * w[j, c] > 0.0 and w[n, c] * w[j, c] > 0.0)


@numba.njit(cache=True)
def _sub(M, idx):
    out = np.empty((idx.size, idx.size))
    for a in range(idx.size):
        for c in range(idx.size):
            out[a, c] = M[idx[a], idx[c]]
    return out


@numba.njit(cache=True)
def masked_weights(R, keep):
    """Weights (J, 3, 3) of observations with covariance ``R`` and kept components."""
    W = np.empty_like(R)
    for j in range(R.shape[0]):
        put(W[j], 0, 0, masked_weight(R[j], keep[j]))
    return W
