"""The arrays the compiled loops of the thesis engines share, bundled by what they hold.

numba passes a :class:`typing.NamedTuple` of arrays to a compiled function as one typed
argument whose fields are read by name, so the filters, smoothers and normal equations
take a few bundles instead of twenty arrays and scalars, and no caller counts positions.
A bundle only refers to arrays: building one copies nothing, and a kernel writes into the
caller's arrays through it.  The observations are bundles of :mod:`.inputs`
(:class:`~.inputs.AttitudeObs`, :class:`~.inputs.GnssObs`).

Units are SI and radians; ``N`` is the number of IMU epochs, ``J`` of observations.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class GyroEpochs(NamedTuple):
    """The attitude model's inputs per IMU epoch.

    Attributes
    ----------
    dt : (N,) s, interval to the next epoch (the last repeats the one before)
    omega_m : (N, 3) rad/s, measured body rate of that interval
    has_next : (N,) bool, False at the last epoch (no sample after it)
    """

    dt: np.ndarray
    omega_m: np.ndarray
    has_next: np.ndarray


class ForceEpochs(NamedTuple):
    """The position model's inputs per IMU epoch.

    Attributes
    ----------
    dt : (N,) s, interval to the next epoch
    a_m : (M, 3) m/s^2, specific force in ECEF at mid-interval (``C_eb f_b``), of every
        epoch (M = N, seed-batch) or of one block of the position filter (row ``k - f0``,
        :class:`PositionFilterInputs`)
    C_eb : (M, 3, 3) the attitude that rotated it (designs the accelerometer error ``b``)
    has_next : (N,) bool, False at the last epoch (no sample after it)
    """

    dt: np.ndarray
    a_m: np.ndarray
    C_eb: np.ndarray
    has_next: np.ndarray


class AttitudeNoise(NamedTuple):
    """Process noise of the attitude model (:func:`.model.attitude_noise_into`).

    Attributes
    ----------
    q_omega : float, rad^2/s^3, density of the angular-rate random walk
    sd_gyro_bias : float, rad/s, steady sigma of the Gauss-Markov gyro bias
    tau_gyro_bias : float, s, its correlation time
    q_rot : (2,) s, ``[q_scale, q_misalignment]``, growth of the attitude-error variance
        per rad^2/s^2 of rotation rate (gyro scale factor and axis misalignment)
    """

    q_omega: float
    sd_gyro_bias: float
    tau_gyro_bias: float
    q_rot: np.ndarray


class PositionNoise(NamedTuple):
    """Process noise of the position model (:func:`.model.position_noise`).

    Attributes
    ----------
    q_accel : float, m^2/s^5, density of the specific-force random walk
    sd_accel_error : float, m/s^2, steady sigma of the wander of the slow accelerometer
        error ``b`` (Gauss-Markov)
    tau_accel_error : float, s, its correlation time
    q_tilt : (N,) m^2/s^4, growth per step of the variance of g times the tilt error
        (:func:`.params.tilt_growth`)
    """

    q_accel: float
    sd_accel_error: float
    tau_accel_error: float
    q_tilt: np.ndarray


class AttitudePrior(NamedTuple):
    """The attitude state known at the first epoch.

    Attributes
    ----------
    q : (4,) ``q_ib`` (scalar last)
    omega : (3,) rad/s, body rate
    P : (9, 9) covariance of the error ``[theta, omega, gyro bias]`` (rad, rad/s, rad/s)
    """

    q: np.ndarray
    omega: np.ndarray
    P: np.ndarray


class PositionPrior(NamedTuple):
    """The position state known at the first epoch.

    Attributes
    ----------
    s : (12,) ECEF ``[x, v, a, b]`` (m, m/s, m/s^2, m/s^2)
    P : (12, 12) its covariance
    """

    s: np.ndarray
    P: np.ndarray


class AttitudeStates(NamedTuple):
    """The attitude state at every epoch: a nominal, filtered or smoothed solution.

    Attributes
    ----------
    q : (N, 4) ``q_ib`` (scalar last)
    omega : (N, 3) rad/s, body rate
    bias : (N, 3) rad/s, gyro bias
    """

    q: np.ndarray
    omega: np.ndarray
    bias: np.ndarray


class Innovations(NamedTuple):
    """Per observation, what the forward filter's test made of it (written by the filter).

    Attributes
    ----------
    value : (J, 3) innovation (rad for antenna attitudes, m NED for GNSS positions)
    sd : (J, 3) its sigma (same units)
    accepted : (J, 3) bool, components used in the update
    statistic : (J, 3) slippage-test statistic of each component (0 without the test)
    """

    value: np.ndarray
    sd: np.ndarray
    accepted: np.ndarray
    statistic: np.ndarray


class SmootherBlock(NamedTuple):
    """Work arrays of one block ``hi .. lo + 1`` of smoother epochs
    (:func:`.filter_steps.two_stage`), row ``hi - k`` for epoch ``k`` (``P``: row
    ``k - lo - 1``).

    Attributes
    ----------
    X : (m, n, n) transposed Rauch-Tung-Striebel gain ``J_k'``
    P_pred : (m, n, n) covariance predicted from ``k`` to ``k + 1``
    x_pred : (m, n) that prediction of ``k + 1``: the error w.r.t. the filtered nominal
        (attitude) or the state (position)
    P : (m, n, n) the filtered covariances of the block, recomputed by the forward filter
        from its checkpoint (:class:`AttitudeCarry`, :class:`PositionCarry`); the
        smoothed ones once the block is smoothed
    """

    X: np.ndarray
    P_pred: np.ndarray
    x_pred: np.ndarray
    P: np.ndarray


class AttitudeFilterInputs(NamedTuple):
    """What the forward attitude filter reads and never changes, each time it filters a
    block (:class:`.attitude_filter.AttitudeForward`).

    Attributes
    ----------
    ep : :class:`GyroEpochs`
    prior_P : (9, 9) covariance of the prior
    noise : :class:`AttitudeNoise`
    R_gyro : (3, 3) (rad/s)^2, covariance of the gyro rates
    M_gyro : (3, 3) the gyro design's bias columns
    obs : :class:`.inputs.AttitudeObs`, the antenna attitudes
    critical : float, the test's critical value (tested when > 0)
    """

    ep: GyroEpochs
    prior_P: np.ndarray
    noise: AttitudeNoise
    R_gyro: np.ndarray
    M_gyro: np.ndarray
    obs: object
    critical: float


class PositionFilterInputs(NamedTuple):
    """What the forward position filter reads and never changes, each time it filters a
    block (:class:`.position_filter.PositionForward`).

    Attributes
    ----------
    ep : :class:`ForceEpochs`, the specific force of the block being filtered (its
        ``dt`` and ``has_next`` of every epoch)
    R_am : (M, 3, 3) (m/s^2)^2, covariance of the specific force of that block
    f0 : int, the block's first epoch (row ``k - f0`` of ``ep.a_m``, ``ep.C_eb``, ``R_am``)
    prior_P : (12, 12) covariance of the prior
    noise : :class:`PositionNoise`
    obs : :class:`.inputs.GnssObs`, the GNSS positions
    critical : float, the test's critical value (tested when > 0)
    n_antennas : int, antennas among ``obs``
    """

    ep: ForceEpochs
    R_am: np.ndarray
    f0: int
    prior_P: np.ndarray
    noise: PositionNoise
    obs: object
    critical: float
    n_antennas: int


class AttitudeCarry(NamedTuple):
    """What the forward attitude filter carries from one epoch to the next: after a block
    of epochs, a checkpoint from which the next block can be filtered again.

    Attributes
    ----------
    q : (4,) ``q_ib``, omega : (3,) rad/s, bias : (3,) rad/s, the state
    P : (9, 9) its error covariance
    j : (1,) int, the next antenna attitude to use
    """

    q: np.ndarray
    omega: np.ndarray
    bias: np.ndarray
    P: np.ndarray
    j: np.ndarray


class PositionCarry(NamedTuple):
    """What the forward position filter carries from one epoch to the next (besides its
    :class:`StepModel`), as :class:`AttitudeCarry`.

    Attributes
    ----------
    s : (12,) the state, P : (12, 12) its covariance
    cache : (5, 3) the gravity reference (:func:`.model.gravity_cache`)
    streak : (3,) int, last : (3,) int, the rejections of :func:`.position_filter._state_anomaly`
    j : (1,) int, the next GNSS position to use
    """

    s: np.ndarray
    P: np.ndarray
    cache: np.ndarray
    streak: np.ndarray
    last: np.ndarray
    j: np.ndarray


class NormalEquations(NamedTuple):
    """The block-tridiagonal normal equations of one model (:mod:`gino.estimation.banded`).

    Attributes
    ----------
    diag : (N, n, n) diagonal blocks
    lower : (N - 1, n, n) blocks below the diagonal (row ``k + 1``, column ``k``)
    rhs : (N, n) right-hand side
    """

    diag: np.ndarray
    lower: np.ndarray
    rhs: np.ndarray


class AttitudeWeights(NamedTuple):
    """Weights (inverse covariances) of the observations of the attitude adjustment.

    Attributes
    ----------
    prior : (9, 9) of the prior of the first epoch (:class:`AttitudePrior`)
    gyro : float, s^2/rad^2, isotropic weight of one gyro rate sample
    antenna : (J, 3, 3) 1/rad^2, of each antenna attitude, zero for rejected components
    """

    prior: np.ndarray
    gyro: float
    antenna: np.ndarray


class PositionWeights(NamedTuple):
    """Weights (inverse covariances) of the observations of the position adjustment.

    Attributes
    ----------
    prior : (12, 12) of the prior of the first epoch (:class:`PositionPrior`)
    accel : (N, 3, 3) s^4/m^2, of the specific force of each epoch
    gnss_keep : (J, 3) bool, the NED components of each GNSS position that are weighted
        (by the inverse of their covariance), the others rejected
    """

    prior: np.ndarray
    accel: np.ndarray
    gnss_keep: np.ndarray


class StepModel(NamedTuple):
    """The position model's step over one interval, kept while the interval and the
    gravity reference stay the same (:func:`.position_filter._step_model`).

    Attributes
    ----------
    h : float, s, the interval (-1 before the first step)
    phi : float, ``exp(-h / tau)`` of the accelerometer error
    A : (6, 6), B : (6, 3) Coriolis coefficients of position and velocity
    F : (12, 12) transition
    Q : (12, 12) process noise
    """

    h: float
    phi: float
    A: np.ndarray
    B: np.ndarray
    F: np.ndarray
    Q: np.ndarray
