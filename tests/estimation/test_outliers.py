"""Slippage test and w-test: identification of the slipped observation, false alarms."""

import numpy as np
from numpy.testing import assert_allclose

from gino.estimation.outliers import critical_value, slippage_test, w_statistics


def _innovations(rng, m=6):
    M = rng.standard_normal((m, m))
    S = M @ M.T + m * np.eye(m)
    return S, np.linalg.cholesky(S)


def test_slippage_test_identifies_the_slipped_component():
    rng = np.random.default_rng(1)
    S, L = _innovations(rng)
    crit = critical_value(0.001)
    found = 0
    for _ in range(200):
        i = rng.integers(6)
        v = L @ rng.standard_normal(6)
        v[i] += 8.0 * np.sqrt(S[i, i])
        accepted, w = slippage_test(v, S, crit)
        found += (not accepted[i]) and accepted.sum() == 5
    assert found >= 190


def test_two_slipped_components_are_both_removed():
    rng = np.random.default_rng(2)
    S, L = _innovations(rng)
    v = L @ rng.standard_normal(6)
    v[1] += 15 * np.sqrt(S[1, 1])
    v[4] -= 12 * np.sqrt(S[4, 4])
    accepted, w = slippage_test(v, S, critical_value(0.001))
    assert accepted.tolist() == [True, False, True, True, False, True]
    assert abs(w[1]) > 3.29 and abs(w[4]) > 3.29


def test_false_alarm_rate_matches_the_significance_level():
    rng = np.random.default_rng(3)
    S, L = _innovations(rng, 3)
    alpha = 0.01
    crit = critical_value(alpha)
    n = 4000
    alarms = sum(not slippage_test(L @ rng.standard_normal(3), S, crit)[0].all()
                 for _ in range(n))
    # three components, each tested at alpha: at most 3 alpha (Bonferroni)
    assert 0.5 * alpha < alarms / n < 3 * alpha


def test_w_statistics_are_standard_normal_for_a_least_squares_adjustment():
    rng = np.random.default_rng(4)
    A = rng.standard_normal((8, 3))
    R = np.diag(rng.uniform(0.5, 2.0, 8))
    Rinv = np.linalg.inv(R)
    Sigma = np.linalg.inv(A.T @ Rinv @ A)
    Q_e = R - A @ Sigma @ A.T
    ws = []
    for _ in range(3000):
        y = np.sqrt(np.diag(R)) * rng.standard_normal(8)
        e = y - A @ (Sigma @ A.T @ Rinv @ y)
        ws.append(w_statistics(e, R, Q_e))
    assert_allclose(np.std(ws, axis=0), 1.0, atol=0.06)
