"""Weighted least-squares rotation between two sets of vectors (Wahba's problem).

Given vector pairs ``s_j = C r_j + noise`` with weights ``w_j``, the rotation ``C`` that
minimises ``sum_j w_j |s_j - C r_j|^2`` is found exactly, without an orthonormalisation step,
as the eigenvector of the largest eigenvalue of Davenport's symmetric 4x4 matrix ``K`` built
from ``B = sum_j w_j s_j r_j^T`` (Sansò 1973; thesis §3).  Everything is vectorised over any
leading batch dimensions, so a Monte Carlo or a per-epoch attitude series is one call.

The accuracy of the estimate comes from first-order error propagation.  Write the estimate as
``C_hat = (I + [theta x]) C`` with ``theta`` a small rotation in the target frame of ``s``.
If observation ``j`` carries the error ``eps_j`` (expressed in the target frame, on the
``C r_j`` side), the normal equations of the least-squares problem give

    theta = sum_j G_j eps_j,    G_j = H^-1 w_j [s_j x]^T,    H = sum_j w_j (|s_j|^2 I - s_j s_j^T)

so the covariance of ``theta`` is ``sum_jk G_j cov(eps_j, eps_k) G_k^T`` for whatever
correlation the errors have (the sandwich form; it reduces to ``H^-1`` for independent
isotropic errors with ``w_j = 1/sigma_j^2``).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ..rotation import skew


def davenport_quat(B: np.ndarray) -> np.ndarray:
    """Scalar-last quaternion of the rotation ``C`` maximising ``trace(C^T B)``.

    Parameters
    ----------
    B : (..., 3, 3) float64
        Attitude profile matrix ``sum_j w_j s_j r_j^T`` for pairs ``s_j ~ C r_j``.

    Returns
    -------
    (..., 4) float64
        Unit quaternion of ``C`` (scalar last, ``w >= 0``).
    """
    B = np.asarray(B, dtype=np.float64)
    S = B + np.swapaxes(B, -1, -2)
    sigma = np.trace(B, axis1=-2, axis2=-1)
    z = np.stack([B[..., 1, 2] - B[..., 2, 1], B[..., 2, 0] - B[..., 0, 2],
                  B[..., 0, 1] - B[..., 1, 0]], axis=-1)
    K = np.zeros(B.shape[:-2] + (4, 4))
    K[..., :3, :3] = S - sigma[..., None, None] * np.eye(3)
    K[..., :3, 3] = z
    K[..., 3, :3] = z
    K[..., 3, 3] = sigma
    # eigh on a well-scaled matrix: B mixes vectors of very different size (g and the Earth
    # rate), so normalise by its largest entry before the eigen decomposition
    scale = np.max(np.abs(K), axis=(-2, -1), keepdims=True)
    _, vecs = np.linalg.eigh(K / np.where(scale > 0, scale, 1.0))
    q = vecs[..., :, -1]
    # Davenport's eigenvector is the quaternion of the passive (Shuster) attitude matrix,
    # i.e. the conjugate of the Hamilton quaternion of C
    q = q * np.array([-1.0, -1.0, -1.0, 1.0])
    return q * np.where(q[..., 3:] < 0, -1.0, 1.0)


def solve_rotation(s: np.ndarray, r: np.ndarray, w: np.ndarray) -> Rotation:
    """Rotation ``C`` with ``s_j ~ C r_j``, weighted least squares.

    Parameters
    ----------
    s, r : (..., m, 3) float64
        Target-frame and source-frame vectors of ``m`` pairs.
    w : (..., m) or (m,) float64
        Weights (> 0).
    """
    s = np.asarray(s, dtype=np.float64)
    r = np.asarray(r, dtype=np.float64)
    w = np.broadcast_to(np.asarray(w, dtype=np.float64), s.shape[:-1])
    B = np.einsum("...j,...ja,...jb->...ab", w, s, r)
    q = davenport_quat(B)
    return Rotation.from_quat(q.reshape(-1, 4)) if q.ndim > 1 else Rotation.from_quat(q)


def sensitivity(s: np.ndarray, w: np.ndarray) -> np.ndarray:
    """The matrices ``G_j`` with ``theta = sum_j G_j eps_j``.

    Parameters
    ----------
    s : (..., m, 3) float64
        Target-frame vectors (at the solution).
    w : (..., m) or (m,) float64
        The weights used in the solution (``s`` and ``w`` broadcast against each other).

    Returns
    -------
    (..., m, 3, 3) float64
    """
    s = np.asarray(s, dtype=np.float64)
    w = np.asarray(w, dtype=np.float64)
    batch = np.broadcast_shapes(s.shape[:-1], w.shape)
    s = np.broadcast_to(s, batch + (3,))
    w = np.broadcast_to(w, batch)
    ss = np.einsum("...ja,...jb->...jab", s, s)
    n2 = np.einsum("...ja,...ja->...j", s, s)
    H = np.einsum("...j,...jab->...ab", w, n2[..., None, None] * np.eye(3) - ss)
    Hinv = np.linalg.inv(H)
    sk_t = np.swapaxes(skew(s.reshape(-1, 3)).reshape(s.shape + (3,)), -1, -2)
    return np.einsum("...ab,...j,...jbc->...jac", Hinv, w, sk_t)


def euler_jacobian(rpy: np.ndarray) -> np.ndarray:
    """``E`` with ``theta_n = E @ d_rpy`` for a small change of roll, pitch, heading.

    ``theta_n`` is the small rotation ``C_nb_hat = (I + [theta_n x]) C_nb`` in the
    navigation frame.  (3, 3) or (n, 3, 3).
    """
    rpy = np.asarray(rpy, dtype=np.float64)
    p, h = rpy[..., 1], rpy[..., 2]
    cp, sp, ch, sh = np.cos(p), np.sin(p), np.cos(h), np.sin(h)
    z, o = np.zeros_like(p), np.ones_like(p)
    # columns: roll axis Rz Ry e1, pitch axis Rz e2, heading axis e3
    E = np.array([[ch * cp, -sh, z], [sh * cp, ch, z], [-sp, z, o]])
    return np.moveaxis(E, (0, 1), (-2, -1))


def rpy_covariance(cov_theta_n: np.ndarray, rpy: np.ndarray) -> np.ndarray:
    """Covariance of roll, pitch, heading from that of the small rotation ``theta_n``."""
    # the inverse of :func:`euler_jacobian` in closed form (a batched LU inverse costs
    # more than the rest of a long trajectory's output)
    rpy = np.asarray(rpy, dtype=np.float64)
    p, h = rpy[..., 1], rpy[..., 2]
    cp, ch, sh = np.cos(p), np.cos(h), np.sin(h)
    tp = np.tan(p)
    z, o = np.zeros_like(p), np.ones_like(p)
    Einv = np.moveaxis(np.array([[ch / cp, sh / cp, z], [-sh, ch, z], [ch * tp, sh * tp, o]]),
                       (0, 1), (-2, -1))
    return Einv @ cov_theta_n @ np.swapaxes(Einv, -1, -2)


def ar1_inflation(residuals: np.ndarray) -> float:
    """Variance inflation of a mean of time-correlated residuals (>= 1).

    GNSS errors are correlated from epoch to epoch, so ``n`` epochs carry fewer than ``n``
    independent errors.  With the lag-one autocorrelation ``rho`` of the residual series
    (largest over the components) an AR(1) process has ``n (1 - rho) / (1 + rho)``
    effectively independent samples; the variance of the mean grows by ``(1 + rho) / (1 - rho)``.
    """
    r = np.asarray(residuals, dtype=np.float64).reshape(len(residuals), -1)
    if r.shape[0] < 3:
        return 1.0
    r = r - r.mean(axis=0)
    den = np.sum(r * r, axis=0)
    rho = np.sum(r[1:] * r[:-1], axis=0) / np.where(den > 0, den, 1.0)
    rho = float(np.clip(np.max(rho), 0.0, 0.99))
    return (1.0 + rho) / (1.0 - rho)


def mean_rotation(C_k: np.ndarray, P_k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Information-weighted mean of rotations with small independent errors.

    ``C_k = (I + [delta_k x]) C`` with ``cov(delta_k) = P_k`` (left perturbations).  The
    chordal mean (Davenport on ``sum_k C_k``) is refined by the weighted mean of the residual
    rotations; its covariance ``(sum P_k^-1)^-1`` is scaled by the a-posteriori variance
    factor when the scatter exceeds the ``P_k``, and by :func:`ar1_inflation` of the residual
    series (``C_k`` in time order).

    Parameters
    ----------
    C_k : (n, 3, 3) float64
    P_k : (n, 3, 3) float64

    Returns
    -------
    C : (3, 3) float64
    P : (3, 3) float64
    """
    C0 = Rotation.from_quat(davenport_quat(np.sum(C_k, axis=0)))
    delta = (Rotation.from_matrix(C_k) * C0.inv()).as_rotvec()
    Pinv = np.linalg.inv(P_k)
    info = Pinv.sum(axis=0)
    mean = np.linalg.solve(info, np.einsum("nab,nb->a", Pinv, delta))
    r = delta - mean
    chi2 = float(np.einsum("na,nab,nb->", r, Pinv, r))
    dof = 3 * len(C_k) - 3
    factor = max(1.0, chi2 / dof) if dof > 0 else 1.0
    factor *= ar1_inflation(r)
    return (Rotation.from_rotvec(mean) * C0).as_matrix(), np.linalg.inv(info) * factor
