"""Block-tridiagonal Cholesky, solve and Takahashi in-band covariance against dense
linear algebra."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gino.errors import ProcessingError
from gino.estimation import banded


def _random_system(rng, n_ep=30, n=5):
    diag = np.zeros((n_ep, n, n))
    lower = np.zeros((n_ep - 1, n, n))
    rhs = np.zeros((n_ep, n))
    for k in range(n_ep - 1):
        F = np.eye(n) + 0.3 * rng.standard_normal((n, n))
        M = rng.standard_normal((n, n))
        banded.add_transition(diag, lower, rhs, k, F, M @ M.T + n * np.eye(n),
                              rng.standard_normal(n))
    for k in range(0, n_ep, 3):
        H = rng.standard_normal((2, n))
        banded.add_observation(diag, rhs, k, H, np.diag([4.0, 9.0]), rng.standard_normal(2))
    banded.add_observation(diag, rhs, 0, np.eye(n), np.eye(n), np.zeros(n))
    return diag, lower, rhs


def _dense(diag, lower):
    n_ep, n = diag.shape[:2]
    A = np.zeros((n_ep * n, n_ep * n))
    for k in range(n_ep):
        A[k * n:(k + 1) * n, k * n:(k + 1) * n] = diag[k]
        if k < n_ep - 1:
            A[(k + 1) * n:(k + 2) * n, k * n:(k + 1) * n] = lower[k]
            A[k * n:(k + 1) * n, (k + 1) * n:(k + 2) * n] = lower[k].T
    return A


def test_solve_and_inband_covariance_match_the_dense_inverse():
    rng = np.random.default_rng(5)
    diag, lower, rhs = _random_system(rng)
    n_ep, n = diag.shape[:2]
    A = _dense(diag, lower)
    A_inv = np.linalg.inv(A)
    x_dense = np.linalg.solve(A, rhs.ravel()).reshape(n_ep, n)
    scale = banded.factor(diag, lower)
    x = banded.solve(diag, lower, scale, rhs)
    assert_allclose(x, x_dense, rtol=1e-9, atol=1e-9 * np.abs(x_dense).max())
    banded.inband_covariance(diag, lower, scale)
    for k in range(n_ep):
        assert_allclose(diag[k], A_inv[k * n:(k + 1) * n, k * n:(k + 1) * n],
                        rtol=1e-8, atol=1e-10)
        if k < n_ep - 1:
            assert_allclose(lower[k], A_inv[(k + 1) * n:(k + 2) * n, k * n:(k + 1) * n],
                            rtol=1e-8, atol=1e-10)


def test_an_undetermined_state_is_reported_with_its_epoch():
    n_ep, n = 6, 2
    diag = np.zeros((n_ep, n, n))
    lower = np.zeros((n_ep - 1, n, n))
    for k in range(n_ep):
        diag[k] = np.diag([1.0, 1.0 if k != 3 else 0.0])
    with pytest.raises(ProcessingError, match="epoch 3"):
        banded.factor(diag, lower)
