"""The identity that proves both solutions right: on a linear-Gaussian model the RTS
smoother and the batch least-squares solution give the same estimates and the same
in-band covariances."""

import numpy as np
from numpy.testing import assert_allclose

from gino.estimation import banded, kalman


def _model(rng, n_ep=400, dt=0.1):
    """A jerk model [x, v, a] plus a random-constant bias, observed by a biased
    accelerometer every epoch and by a position every 10th epoch."""
    n = 4
    F = np.eye(n)
    F[0, 1], F[0, 2], F[1, 2] = dt, 0.5 * dt * dt, dt
    q = 0.02
    Q = q * np.array([[dt**5 / 20, dt**4 / 8, dt**3 / 6, 0.0],
                      [dt**4 / 8, dt**3 / 3, dt**2 / 2, 0.0],
                      [dt**3 / 6, dt**2 / 2, dt, 0.0],
                      [0.0, 0.0, 0.0, 0.0]])
    # independent noise on every state keeps Q (and the normal matrix) well conditioned
    Q += np.diag([1e-4, 1e-4, 1e-4, 1e-6]) * dt
    d = np.array([0.0, 0.0, 0.0, 0.0])
    x0 = np.array([1.0, 0.2, 0.01, 0.05])
    P0 = np.diag([4.0, 1.0, 0.25, 0.01])
    L = np.linalg.cholesky(Q)
    x = np.empty((n_ep, n))
    x[0] = x0 + np.linalg.cholesky(P0) @ rng.standard_normal(n)
    for k in range(1, n_ep):
        x[k] = F @ x[k - 1] + d + L @ rng.standard_normal(n)
    obs = []
    for k in range(n_ep):
        if k % 10 == 0:
            H = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 1.0]])
            R = np.diag([0.02**2, 0.05**2])
        else:
            H = np.array([[0.0, 0.0, 1.0, 1.0]])
            R = np.array([[0.05**2]])
        z = H @ x[k] + np.sqrt(np.diag(R)) * rng.standard_normal(H.shape[0])
        obs.append((H, R, z))
    return (F, Q, d, x0, P0, obs), x


def _kalman(F, Q, d, x0, P0, obs):
    n_ep, n = len(obs), x0.size
    x_f, P_f = np.empty((n_ep, n)), np.empty((n_ep, n, n))
    x_p, P_p = np.empty((n_ep, n)), np.empty((n_ep, n, n))
    Fs = np.broadcast_to(F, (n_ep, n, n)).copy()
    x, P = x0.copy(), P0.copy()
    for k, (H, R, z) in enumerate(obs):
        if k > 0:
            x, P = kalman.predict(x, P, F, Q, d)
        x_p[k], P_p[k] = x, P
        x, P, _, _ = kalman.correct(x, P, z, H, R)
        x_f[k], P_f[k] = x, P
    return kalman.rts_smooth(x_f, P_f, x_p, P_p, Fs)


def _batch(F, Q, d, x0, P0, obs):
    n_ep, n = len(obs), x0.size
    diag = np.zeros((n_ep, n, n))
    lower = np.zeros((n_ep - 1, n, n))
    rhs = np.zeros((n_ep, n))
    banded.add_observation(diag, rhs, 0, np.eye(n), np.linalg.inv(P0), x0)
    W = np.linalg.inv(Q)
    for k in range(n_ep - 1):
        banded.add_transition(diag, lower, rhs, k, F, W, d)
    for k, (H, R, z) in enumerate(obs):
        banded.add_observation(diag, rhs, k, H, np.linalg.inv(R), z)
    scale = banded.factor(diag, lower)
    x = banded.solve(diag, lower, scale, rhs)
    banded.inband_covariance(diag, lower, scale)
    return x, diag, lower


def test_rts_and_batch_agree_on_estimates_and_inband_covariances():
    rng = np.random.default_rng(11)
    model, _ = _model(rng)
    x_s, P_s, C_s = _kalman(*model)
    x_b, P_b, C_b = _batch(*model)
    sd = np.sqrt(np.einsum("kii->ki", P_s))
    assert np.max(np.abs(x_b - x_s) / sd) < 1e-6
    assert_allclose(P_b, P_s, rtol=1e-6, atol=1e-12 * np.max(P_s))
    # cross-covariance of each epoch with the next, scaled to correlations
    sd_next = sd[1:, :, None] * sd[:-1, None, :]
    assert np.max(np.abs(C_b - C_s) / sd_next) < 1e-6


def test_smoothed_errors_are_covered_by_their_sigma():
    rng = np.random.default_rng(12)
    z = []
    for _ in range(4):
        model, truth = _model(rng)
        x_s, P_s, _ = _kalman(*model)
        z.append((x_s - truth) / np.sqrt(np.einsum("kii->ki", P_s)))
    # the bias is nearly one draw per run: judge x, v, a, which decorrelate in time
    rms = np.sqrt(np.mean(np.concatenate(z)[:, :3] ** 2, axis=0))
    assert np.all((rms > 0.7) & (rms < 1.3)), rms
