"""Noise parameters of the seed engines from the IMU error model and ``[processing]``."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...estimation.outliers import critical_value
from ...settings import declare, setting
from ...types import ImuErrorModel
from ..consider import ConsiderOptions, consider_variance
from ..options import AntennaAttitudeOption, SmootherOption
from ..windows import WindowOptions
from .bundles import AttitudeNoise

#: Default vehicle dynamics: white angular acceleration (rad/s^2/sqrt(Hz)) and white jerk
#: (m/s^3/sqrt(Hz)) densities, large enough for speed bumps and kerbs, so that the rate
#: states follow the gyros and accelerometers and the filters never lag the motion.
ANGULAR_ACCEL_DENSITY = 3.0
JERK_DENSITY = 10.0
#: Correlation time (s) of the wandering part of the slow accelerometer error ``b``.
ACCEL_ERROR_TAU_S = 1000.0
GRAVITY_MPS2 = 9.81
#: Duration (s) of a typical manoeuvre (a turn), over which the gyro scale-factor and
#: misalignment errors ``M omega`` build up coherently into an attitude error (see
#: ``model.attitude_noise_into``).
MANOEUVRE_S = 5.0
#: Typical horizontal acceleration (m/s^2) of a vehicle's manoeuvres: the accelerometer
#: scale-factor and misalignment errors times it make ``b`` wander.
MANOEUVRE_ACCEL_MPS2 = 1.0


@declare("processing")
class SeedOptions(ConsiderOptions, AntennaAttitudeOption, WindowOptions):
    """``[processing]`` keys common to the thesis engines ``seed-kalman`` and
    ``seed-batch`` (each adds its outlier test)."""

    outlier_alpha: float = setting(0.001, lo=0.0, hi=1.0, lo_open=True, hi_open=True,
                                   advanced=True, label="Significance level",
                                   help="probability of rejecting a good observation "
                                        "component")
    attitude_sd_deg: float | None = setting(
        None, unit="deg", lo=0.0, hi=180.0, lo_open=True, advanced=True,
        needs={"use_antenna_attitude": True}, label="Antenna attitude sigma",
        help="sigma of a three-antenna attitude, replacing the one propagated from the "
             "antennas' position sigmas")
    omega_process_sd_rps: float | None = setting(
        None, unit="rad/s", lo=0.0, hi=100.0, lo_open=True, advanced=True,
        label="Angular-rate process sigma",
        help="random-walk sigma of the angular rate per step (attitude filter); default: "
             "vehicle dynamics of 3 rad/s^2/sqrt(Hz)")
    accel_process_sd_mps2: float | None = setting(
        None, unit="m/s^2", lo=0.0, hi=1000.0, lo_open=True, advanced=True,
        label="Acceleration process sigma",
        help="random-walk sigma of the acceleration per step (position filter); default: "
             "vehicle dynamics of 10 m/s^3/sqrt(Hz)")


@declare("processing")
class SeedKalmanOptions(SeedOptions, SmootherOption):
    """``[processing]`` keys of engine ``seed-kalman``."""

    outlier_test: str = setting("slippage", choices=("none", "slippage"),
                                label="Outlier test",
                                help="slippage: the recursive slippage test of Teunissen "
                                     "and Salzmann on each epoch's innovations")


@declare("processing")
class SeedBatchOptions(SeedOptions):
    """``[processing]`` keys of engine ``seed-batch``."""

    outlier_test: str = setting("w-test", choices=("none", "w-test"), label="Outlier test",
                                help="w-test: data snooping, Baarda's w-test of the "
                                     "residuals, worst observation removed and re-adjusted")


@dataclass(frozen=True, eq=False)
class SeedParams:
    """Noise of the seed models, SI units.

    Attributes
    ----------
    q_omega : float, density of the omega random walk (rad^2/s^3)
    q_accel : float, density of the specific-force random walk (m^2/s^5)
    sd_gyro_bias, tau_gyro_bias : gyro bias Gauss-Markov sigma (rad/s) and time (s)
    q_rot : (2,) ``[q_scale, q_misalignment]``, growth of the attitude-error variance about a body
        axis per rad^2/s^2 of rotation rate about that axis (gyro scale factor) and about
        the other two (axis misalignment), and second (s)
    gyro_noise_density : white gyro noise (rad/sqrt(s)) and
    gyro_quantization : angle quantum (rad)
    accel_noise_density, accel_quantization : the same for the accelerometers
    sd_accel_bias, tau_accel_bias : accelerometer bias sigma (m/s^2) and time (s)
    accel_scale : accelerometer scale-factor sigma
    sd_accel_wander : steady sigma (m/s^2) of the accelerometers' part of the wander of
        the slow accelerometer error ``b`` (:func:`accel_error_wander_sd`): the bias
        instability (the same driving density at ``tau_accel_error``) and the scale factor
        and misalignment times the manoeuvres' accelerations
    tau_accel_error : correlation time of that wander (s)
    critical : critical |w| of the slippage test / data snooping (0 = no test)
    """

    q_omega: float
    q_accel: float
    sd_gyro_bias: float
    tau_gyro_bias: float
    q_rot: np.ndarray
    gyro_noise_density: float
    gyro_quantization: float
    accel_noise_density: float
    accel_quantization: float
    sd_accel_bias: float
    tau_accel_bias: float
    accel_scale: float
    sd_accel_wander: float
    tau_accel_error: float
    critical: float

    def attitude_noise(self) -> AttitudeNoise:
        """The attitude model's process noise (for the compiled filter and normal equations)."""
        return AttitudeNoise(self.q_omega, self.sd_gyro_bias, self.tau_gyro_bias, self.q_rot)


def _gm_density(sd: float, tau_s: float) -> float:
    """Driving-noise density of a first-order Gauss-Markov process of steady sigma ``sd``
    and correlation time ``tau_s``; an infinite time makes it a random walk whose sigma
    grows by ``sd`` per hour."""
    return sd * sd / 3600.0 if math.isinf(tau_s) else 2.0 * sd * sd / tau_s


def seed_params(model: ImuErrorModel, opts: SeedOptions, dt_s: float) -> SeedParams:
    """Parameters for a run sampled every ``dt_s`` seconds."""
    sd_w, sd_a = opts.omega_process_sd_rps, opts.accel_process_sd_mps2
    q_omega = sd_w ** 2 / dt_s if sd_w else ANGULAR_ACCEL_DENSITY ** 2
    q_accel = sd_a ** 2 / dt_s if sd_a else JERK_DENSITY ** 2
    critical = 0.0 if opts.outlier_test == "none" else critical_value(opts.outlier_alpha)
    return SeedParams(
        q_omega=q_omega, q_accel=q_accel,
        sd_gyro_bias=math.hypot(model.gyro_bias_rps, model.gyro_bias_instability_rps),
        tau_gyro_bias=model.gyro_bias_corr_time_s,
        q_rot=np.array([model.gyro_scale ** 2, model.gyro_misalignment_rad ** 2]) * MANOEUVRE_S,
        gyro_noise_density=model.gyro_arw_rad_sqrts,
        gyro_quantization=model.gyro_quantization_rad,
        accel_noise_density=model.accel_vrw_mps_sqrts,
        accel_quantization=model.accel_quantization_mps,
        sd_accel_bias=math.hypot(model.accel_bias_mps2, model.accel_bias_instability_mps2),
        tau_accel_bias=model.accel_bias_corr_time_s, accel_scale=model.accel_scale,
        sd_accel_wander=math.sqrt(
            0.5 * ACCEL_ERROR_TAU_S * _gm_density(model.accel_bias_instability_mps2,
                                                  model.accel_bias_corr_time_s)
            + (model.accel_scale ** 2 + 2.0 * model.accel_misalignment_rad ** 2)
            * MANOEUVRE_ACCEL_MPS2 ** 2),
        tau_accel_error=min(ACCEL_ERROR_TAU_S, model.accel_bias_corr_time_s),
        critical=critical)


def seed_consider(inputs, opts: SeedOptions) -> np.ndarray:
    """The consider variances (9,) of a run (:func:`.consider.consider_variance`): the
    correlated GNSS part only, the gyro misalignment being in the attitude process noise
    (``q_rot``)."""
    return consider_variance(inputs.gnss, inputs.error_model, opts.gnss_corr_fraction,
                             opts.gnss_corr_time_s, gyro_misalignment=False)


def gyro_variance(p: SeedParams, dt_s: float) -> float:
    """Variance of one gyro rate sample (rad^2/s^2): white noise plus quantisation."""
    return p.gyro_noise_density ** 2 / dt_s + p.gyro_quantization ** 2 / (12.0 * dt_s ** 2)


def accel_variance(p: SeedParams, dt_s):
    """Variance of one specific-force sample (m^2/s^4)."""
    return p.accel_noise_density ** 2 / dt_s + p.accel_quantization ** 2 / (12.0 * dt_s ** 2)


def accel_error_sd(p: SeedParams, tilt_var: float) -> float:
    """Sigma (m/s^2) of the slow accelerometer error ``b``: bias, scale factor times g,
    and g times the tilt error of the attitude solution (variance ``tilt_var``, rad^2)."""
    return math.sqrt(p.sd_accel_bias ** 2 + (p.accel_scale * GRAVITY_MPS2) ** 2
                     + GRAVITY_MPS2 ** 2 * tilt_var)


def accel_error_wander_sd(p: SeedParams, tilt_var: float) -> float:
    """Steady sigma (m/s^2) of the Gauss-Markov wander of ``b`` (correlation time
    ``p.tau_accel_error``; its turn-on sigma is :func:`accel_error_sd`): the
    accelerometers' part and g times the tilt error of the attitude solution, which
    changes over the attitude filter's memory."""
    return math.sqrt(p.sd_accel_wander ** 2 + GRAVITY_MPS2 ** 2 * tilt_var)


def tilt_growth(cov_theta, omega, dt_s, q_rot) -> np.ndarray:
    """Per-step growth (N,) of the variance of g times the tilt error (m^2/s^4).

    Two parts: the growth of the attitude solution's tilt variance ``cov_theta`` (N, 3, 3),
    and the tilt that the gyro scale-factor and misalignment errors build up in the step
    at the rates ``omega`` (N, 3) (the roll and pitch part of the attitude process noise,
    :func:`.model.attitude_noise_into`).  The smoothed covariance spreads a turn's
    tilt change over the run, but the change happens in the turn and the specific force
    carries it from there on: without the second part the position filter mistakes the
    GNSS positions after every turn for outliers.
    """
    tilt = 0.5 * (cov_theta[:, 0, 0] + cov_theta[:, 1, 1])
    w2 = np.square(omega)
    total = w2.sum(axis=1)
    q_scale, q_mis = q_rot
    horizontal = w2[:, 0] + w2[:, 1]
    turned = 0.5 * (q_scale * horizontal + q_mis * (2.0 * total - horizontal))
    out = np.zeros(tilt.size)
    out[:-1] = (np.maximum(np.diff(tilt), 0.0) + turned[:-1] * dt_s[:-1]) * GRAVITY_MPS2 ** 2
    return out
