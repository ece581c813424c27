"""Error-state model of the ``eskf`` engine: state layout, error dynamics, discretisation, update.

The error state lives in ECEF, the frame of the nominal mechanization (docs/design.md §5).  The
first 15 slots are always there; the others are blocks a run switches on, at the slots
its :class:`StateLayout` names (``-1``: not estimated):

========== ======= =========================================================================
slot       name    meaning (true minus estimated)
========== ======= =========================================================================
POS 0:3    dr_e    position error (m)
VEL 3:6    dv_e    velocity error (m/s)
ATT 6:9    phi_e   attitude error (rad): ``C_eb_true = (I + [phi_e x]) C_eb_est``
BG 9:12    dbg     gyro bias error (rad/s)
BA 12:15   dba     accelerometer bias error (m/s^2)
``sg`` +3  dsg     gyro scale-factor error (-)
``sa`` +3  dsa     accelerometer scale-factor error (-)
``td`` +1  dtd     GNSS time delay (s): a GNSS epoch tagged ``t`` is the state at IMU time
                   ``t - td`` (the residual of ``[imu] time_offset_s``, which it adds to)
``nb`` +2  dnb     NHC boresight (rad): pitch and yaw of the vehicle frame, in which the
                   non-holonomic constraint holds, from the IMU body frame
``nc`` +1  dnc     NHC pitch compliance (rad per m/s^2): the boresight pitch grows by this
                   times the longitudinal acceleration (the body squats and dives on its
                   suspension)
========== ======= =========================================================================

The sensor model is ``w_meas = (1 + s_g) w_true + b_g + noise`` (and the same for the
specific force), so the error dynamics are, with ``f_e = C_eb f_b``::

    d(dr)/dt  = dv
    d(dv)/dt  = G dr - 2 [w_ie x] dv - [f_e x] phi - C_eb dba - C_eb diag(f_b) dsa + C_eb n_a
    d(phi)/dt = -[w_ie x] phi - C_eb dbg - C_eb diag(w_b) dsg + C_eb n_g
    d(db)/dt  = -db / tau + n_b      (first-order Gauss-Markov; tau = inf: random walk)
    d(ds)/dt  = 0                    (random constant)
    d(dtd)/dt = n_td                 (random walk: the drift of the two clocks)
    d(dnb)/dt = 0                    (random constant)
    d(dnc)/dt = 0                    (random constant)

``G`` is the gradient of normal gravity (gravitation plus centrifugal) in ECEF.

Discretisation is exact for F constant over a block: the transition ``expm(F T)`` and the
propagated covariance are the Taylor series of van Loan's matrix exponential, summed until
the terms vanish in double precision (the error dynamics are nearly nilpotent, so a handful
of terms suffice); :func:`van_loan` gives the same result with ``scipy.linalg.expm`` and is
the reference the tests compare the compiled kernel with.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np
from scipy.linalg import expm

from ...earth import GM, OMEGA_E

POS, VEL, ATT, BG, BA = 0, 3, 6, 9, 12
#: Slots always present (navigation and biases).
N_CORE = 15
#: Index of the noise array (see :func:`gino.engines.eskf.engine.noise_array`) entries.
N_ARW2, N_VRW2, N_QBG, N_QBA, N_ITG, N_ITA, N_QTD = range(7)


class StateLayout(NamedTuple):
    """Slots of the optional error-state blocks (``-1``: not estimated) and the size."""

    nx: int
    sg: int
    sa: int
    td: int
    nb: int
    nc: int


def state_layout(scale_factors: bool = True, time_delay: bool = False,
                 nhc_boresight: bool = False, nhc_compliance: bool = False) -> StateLayout:
    """The layout with the optional blocks appended in a fixed order."""
    slots = {}
    nx = N_CORE
    for name, on, size in (("sg", scale_factors, 3), ("sa", scale_factors, 3),
                           ("td", time_delay, 1), ("nb", nhc_boresight, 2),
                           ("nc", nhc_compliance, 1)):
        slots[name] = nx if on else -1
        nx += size if on else 0
    return StateLayout(nx=nx, **slots)

#: Largest order of the discretisation series (never reached in practice).
MAX_SERIES_ORDER = 40


def van_loan(F: np.ndarray, Qc: np.ndarray, T: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact discrete transition and process noise of ``dx/dt = F x + w``, ``E[w w'] = Qc``.

    Van Loan (1978): ``expm([[-F, Qc], [0, F']] T) = [[., Phi^-1 Qd], [0, Phi']]``.

    Returns
    -------
    Phi : (n, n) ndarray
    Qd : (n, n) ndarray, symmetric
    """
    n = F.shape[0]
    M = np.zeros((2 * n, 2 * n))
    M[:n, :n] = -F
    M[:n, n:] = Qc
    M[n:, n:] = F.T
    E = expm(M * T)
    Phi = E[n:, n:].T
    Qd = Phi @ E[:n, n:]
    return Phi, 0.5 * (Qd + Qd.T)


@numba.njit(cache=True)
def skew_kernel(v, out, r0, c0, scale):
    """Write ``scale * [v x]`` into ``out[r0:r0+3, c0:c0+3]``."""
    out[r0, c0 + 1] = -scale * v[2]
    out[r0, c0 + 2] = scale * v[1]
    out[r0 + 1, c0] = scale * v[2]
    out[r0 + 1, c0 + 2] = -scale * v[0]
    out[r0 + 2, c0] = -scale * v[1]
    out[r0 + 2, c0 + 1] = scale * v[0]


@numba.njit(cache=True)
def fill_F(F, C_eb, f_b, w_b, pos_e, inv_tau_g, inv_tau_a, lay):
    """Continuous error dynamics ``F`` (nx, nx) at one linearisation point, in place.

    ``f_b`` and ``w_b`` are the corrected specific force (m/s^2) and angular rate (rad/s)
    in the body frame; ``inv_tau_*`` are 1/correlation time (0 for a random walk);
    ``lay`` the :class:`StateLayout`.  The time delay, the boresight and the compliance have no
    dynamics.
    """
    F[:, :] = 0.0
    f_e = C_eb @ f_b
    # position
    for i in range(3):
        F[POS + i, VEL + i] = 1.0
    # gravity gradient: gravitation -GM/r^3 (I - 3 u u') and centrifugal -[w x]^2
    r2 = pos_e[0] ** 2 + pos_e[1] ** 2 + pos_e[2] ** 2
    r = math.sqrt(r2)
    k = GM / (r2 * r)
    for i in range(3):
        for j in range(3):
            F[VEL + i, POS + j] = 3.0 * k * pos_e[i] * pos_e[j] / r2
        F[VEL + i, POS + i] -= k
    w2 = OMEGA_E * OMEGA_E
    F[VEL + 0, POS + 0] += w2
    F[VEL + 1, POS + 1] += w2
    # Coriolis and Earth rate: [w_ie x] with w_ie = (0, 0, OMEGA_E)
    F[VEL + 0, VEL + 1] = 2.0 * OMEGA_E
    F[VEL + 1, VEL + 0] = -2.0 * OMEGA_E
    F[ATT + 0, ATT + 1] = OMEGA_E
    F[ATT + 1, ATT + 0] = -OMEGA_E
    skew_kernel(f_e, F, VEL, ATT, -1.0)
    for i in range(3):
        for j in range(3):
            F[VEL + i, BA + j] = -C_eb[i, j]
            F[ATT + i, BG + j] = -C_eb[i, j]
        F[BG + i, BG + i] = -inv_tau_g
        F[BA + i, BA + i] = -inv_tau_a
    if lay.sg >= 0:
        for i in range(3):
            for j in range(3):
                F[ATT + i, lay.sg + j] = -C_eb[i, j] * w_b[j]
    if lay.sa >= 0:
        for i in range(3):
            for j in range(3):
                F[VEL + i, lay.sa + j] = -C_eb[i, j] * f_b[j]


@numba.njit(cache=True)
def fill_Qc(Qc, noise, lay):
    """Continuous process-noise density (diagonal), in place.

    ``noise`` is indexed by ``N_*``: white rate/specific-force noise densities squared
    (rad^2/s, m^2/s^3; isotropic, so invariant under the body-to-ECEF rotation), bias
    driving-noise densities (rad^2/s^3, m^2/s^5) and the time-delay random walk (s^2/s).
    """
    Qc[:, :] = 0.0
    for i in range(3):
        Qc[VEL + i, VEL + i] = noise[N_VRW2]
        Qc[ATT + i, ATT + i] = noise[N_ARW2]
        Qc[BG + i, BG + i] = noise[N_QBG]
        Qc[BA + i, BA + i] = noise[N_QBA]
    if lay.td >= 0:
        Qc[lay.td, lay.td] = noise[N_QTD]


@numba.njit(cache=True)
def _nonzeros(F):
    nx = F.shape[0]
    cnt = 0
    for i in range(nx):
        for j in range(nx):
            if F[i, j] != 0.0:
                cnt += 1
    rows = np.empty(cnt, np.int64)
    cols = np.empty(cnt, np.int64)
    vals = np.empty(cnt)
    c = 0
    for i in range(nx):
        for j in range(nx):
            if F[i, j] != 0.0:
                rows[c] = i
                cols[c] = j
                vals[c] = F[i, j]
                c += 1
    return rows, cols, vals


@numba.njit(cache=True)
def _sparse_mult(rows, cols, vals, M, out):
    """out = F @ M with F given by its nonzeros (F is about 20 % full)."""
    out[:, :] = 0.0
    n = M.shape[1]
    for c in range(rows.size):
        i = rows[c]
        j = cols[c]
        v = vals[c]
        for m in range(n):
            out[i, m] += v * M[j, m]


@numba.njit(cache=True)
def discretise_propagate(F, Qc, T, P, Phi, work_a, work_b):
    """Propagate ``P`` over ``T`` with constant ``F``, ``Qc``; also return ``Phi = expm(F T)``.

    ``P(T) = sum_k T^k/k! P^(k)`` with ``P^(1) = F P + P F' + Qc`` and
    ``P^(k+1) = F P^(k) + (F P^(k))'``: the Taylor series of the solution of
    ``dP/dt = F P + P F' + Qc``, i.e. ``Phi P Phi' + Qd`` of van Loan, summed until every
    term is below 1e-15 of its scale ``sqrt(P_ii P_jj)`` (``P`` in place, ``Phi`` output).
    ``work_a``/``work_b`` are (nx, nx) scratch arrays.
    """
    nx = P.shape[0]
    rows, cols, vals = _nonzeros(F)
    scale = np.empty(nx)
    for i in range(nx):
        scale[i] = math.sqrt(max(P[i, i], 1e-300))
    # transition matrix
    for i in range(nx):
        for j in range(nx):
            Phi[i, j] = 1.0 if i == j else 0.0
            work_a[i, j] = Phi[i, j]
    for order in range(1, MAX_SERIES_ORDER):
        _sparse_mult(rows, cols, vals, work_a, work_b)
        c = T / order
        big = 0.0
        for i in range(nx):
            for j in range(nx):
                t = work_b[i, j] * c
                work_a[i, j] = t
                Phi[i, j] += t
                rel = abs(t) * scale[j] / scale[i]
                if rel > big:
                    big = rel
        if big < 1e-15:
            break
    # covariance: term 1 includes Qc
    _sparse_mult(rows, cols, vals, P, work_b)
    for i in range(nx):
        for j in range(nx):
            work_a[i, j] = (work_b[i, j] + work_b[j, i] + Qc[i, j]) * T
    for i in range(nx):
        for j in range(nx):
            P[i, j] += work_a[i, j]
    for order in range(2, MAX_SERIES_ORDER):
        _sparse_mult(rows, cols, vals, work_a, work_b)
        c = T / order
        big = 0.0
        for i in range(nx):
            for j in range(i, nx):
                t = (work_b[i, j] + work_b[j, i]) * c
                work_a[i, j] = t
                work_a[j, i] = t
                P[i, j] += t
                if j != i:
                    P[j, i] += t
                rel = abs(t) / (scale[i] * scale[j])
                if rel > big:
                    big = rel
        if big < 1e-15:
            break
