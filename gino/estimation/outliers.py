"""Reliability tests (thesis §4.5): the recursive slippage test and data snooping.

* :func:`slippage_test` -- Teunissen & Salzmann (1989): for the innovation ``v`` of an
  epoch with covariance ``S``, the most powerful test of a slippage (a bias of unknown
  size) in observation ``i`` has the statistic
  ``w_i = (c_i' S^-1 v) / sqrt(c_i' S^-1 c_i)`` (standard normal without the slippage).
  The observation with the largest ``|w_i|`` above the critical value is identified and
  removed, and the test is repeated on the remaining observations of the epoch, so that
  several bad components (for example two antennas at once) are found one after the other
  without re-running the filter.
* :func:`w_statistics` -- Baarda's w-test for data snooping in a least-squares adjustment:
  ``w_i = (R^-1 e)_i / sqrt((R^-1 Q_e R^-1)_ii)`` with residuals ``e`` and their
  covariance ``Q_e = R - H Sigma H'``.

Both are numba-compiled (they run inside the engines' loops).  :func:`critical_value`
turns a significance level into the two-sided normal quantile.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from scipy.special import ndtri


def critical_value(alpha: float) -> float:
    """Two-sided critical value of a standard normal test at significance ``alpha``."""
    return float(-ndtri(0.5 * alpha))


@numba.njit(cache=True)
def slippage_statistics(v, S, active):
    """``w_i`` of the slippage test for the active components (others get 0)."""
    idx = np.flatnonzero(active)
    w = np.zeros(v.size)
    if idx.size == 0:
        return w
    Sa = np.empty((idx.size, idx.size))
    va = np.empty(idx.size)
    for a in range(idx.size):
        va[a] = v[idx[a]]
        for b in range(idx.size):
            Sa[a, b] = S[idx[a], idx[b]]
    Sinv = np.linalg.inv(Sa)
    g = Sinv @ va
    for a in range(idx.size):
        w[idx[a]] = g[a] / math.sqrt(Sinv[a, a])
    return w


@numba.njit(cache=True)
def slippage_test(v, S, critical):
    """Identify and remove slipped observations of one epoch, one at a time.

    Parameters
    ----------
    v : (m,) innovation
    S : (m, m) its covariance
    critical : float, critical value of ``|w|``

    Returns
    -------
    accepted : (m,) bool, False for the observations identified as outliers
    w : (m,) the statistic of each component when it was rejected, or its final value
    """
    m = v.size
    accepted = np.ones(m, np.bool_)
    w_out = np.zeros(m)
    for _ in range(m):
        w = slippage_statistics(v, S, accepted)
        worst, i_worst = 0.0, -1
        for i in range(m):
            if accepted[i]:
                w_out[i] = w[i]
                if abs(w[i]) > worst:
                    worst, i_worst = abs(w[i]), i
        if i_worst < 0 or worst <= critical:
            break
        accepted[i_worst] = False
    return accepted, w_out


@numba.njit(cache=True)
def w_statistics(e, R, Q_e):
    """Baarda's w-test values of residuals ``e`` (m,) with weight ``R^-1`` and ``Q_e``."""
    Rinv = np.linalg.inv(R)
    g = Rinv @ e
    M = Rinv @ Q_e @ Rinv
    w = np.empty(e.size)
    for i in range(e.size):
        w[i] = g[i] / math.sqrt(max(M[i, i], 1e-300))
    return w
