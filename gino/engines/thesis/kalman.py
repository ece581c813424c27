"""Engine ``seed-kalman``: the thesis' decoupled attitude and position Kalman filters (§4.4).

1. The attitude filter (state ``[q, omega, gyro bias]``, eqs. 15-18) runs over the gyro
   rates, with the three-antenna attitude as a measurement when the run has three
   antennas; a Rauch-Tung-Striebel pass smooths it (``[processing] smoother``).
2. ``C_eb`` of every epoch rotates the specific force to ECEF: ``a_m = C_eb f_b`` with a
   covariance from the accelerometer noise and the attitude covariance (eq. 20).
3. The position filter (state ``[x, v, a, b]`` in ECEF, eqs. 19-21) runs over ``a_m``
   and the GNSS positions (lever arms through ``C_eb``), then its smoother.

The recursive slippage test (§4.5) screens each epoch's antenna attitude and GNSS
positions; identified components are rejected and listed in the result.  See
:mod:`.model` for the equations and the handling of the quaternion's unit norm.
"""

from __future__ import annotations

import time

import numpy as np

from ..options import ATTITUDE_ANTENNAS
from ..windows import run_windowed
from ...progress import check_stop, report
from ...result import Result, forward_epochs
from ...settings import Choice
from ...types import InitialState
from .attitude_filter import AttitudeForward, attitude_smooth
from .bundles import AttitudePrior, PositionNoise, PositionPrior
from .inputs import (Epochs, ForceRows, antenna_attitude_obs, antenna_names,
                     epochs_from_imu, gnss_obs, initial_attitude, initial_position)
from .model import N_ATT, N_POS, gyro_design
from .params import (SeedKalmanOptions, SeedParams, accel_error_sd,
                          accel_error_wander_sd, accel_variance, gyro_variance,
                          seed_consider, seed_params, tilt_growth)
from .position_filter import PositionForward, position_smooth
from .result import (BODY_AXES, NED, AttitudeSolution, PositionSolution, SolutionRows,
                     TestedObs, build_result, forward_trajectory)

ENGINE = Choice("seed-kalman", "Thesis: decoupled attitude and position filters",
                "the thesis' decoupled attitude and position Kalman filters and smoother "
                "(§4.4); the attitude needs three antennas", SeedKalmanOptions,
                facts={"min_antennas": 1, "attitude_antennas": ATTITUDE_ANTENNAS})
NAME = ENGINE.name


def attitude_prior(initial: InitialState, p: SeedParams, omega0) -> AttitudePrior:
    """Initial nominal ``q_ib``, the rate ``omega0`` (3,) and the error covariance."""
    q0, cov_theta = initial_attitude(initial)
    P0 = np.zeros((N_ATT, N_ATT))
    P0[0:3, 0:3] = cov_theta
    P0[3:6, 3:6] = np.eye(3) * 1e-2
    P0[6:9, 6:9] = np.eye(3) * max(p.sd_gyro_bias, 1e-9) ** 2
    return AttitudePrior(q0, omega0, P0)


def tilt_variance(cov_theta) -> float:
    """Typical variance (rad^2) of the roll/pitch error of an attitude solution."""
    return float(np.median(cov_theta[:, 0, 0] + cov_theta[:, 1, 1])) / 2.0


def position_model(ep: Epochs, initial: InitialState, p: SeedParams, att,
                   a0) -> tuple[PositionPrior, PositionNoise]:
    """The prior (starting with the specific force ``a0``) and the process noise of the
    position model driven by the attitude solution ``att``, whose tilt error enters both
    the accelerometer error ``b`` and its growth."""
    tilt_var = tilt_variance(att.cov_theta)
    x0, v0, Pxv = initial_position(initial)
    s0 = np.concatenate([x0, v0, a0, np.zeros(3)])
    P0 = np.zeros((N_POS, N_POS))
    P0[0:6, 0:6] = Pxv
    P0[6:9, 6:9] = np.eye(3)
    P0[9:12, 9:12] = np.eye(3) * accel_error_sd(p, tilt_var) ** 2
    q_tilt = tilt_growth(att.cov_theta, att.omega, ep.dt_s, p.q_rot)
    return PositionPrior(s0, P0), PositionNoise(p.q_accel, accel_error_wander_sd(p, tilt_var),
                                                p.tau_accel_error, q_tilt)


def kalman_attitude(ep: Epochs, initial: InitialState, p: SeedParams, att_obs, smoother: bool):
    """Attitude filter (and smoother): the solution, the forward solution, the tests.

    With the smoother, the forward solution is that of the epochs
    :func:`gino.result.forward_epochs` only (one a second, ``Result.forward``'s).
    """
    R_gyro = np.eye(3) * gyro_variance(p, float(np.median(ep.dt_s)))
    noise = p.attitude_noise()
    fwd = AttitudeForward(ep.gyro(), attitude_prior(initial, p, ep.omega_m[0]), noise, R_gyro,
                          gyro_design(), att_obs, p.critical)
    filt, cov_f, inn = fwd.run(checkpoints=smoother)
    forward = AttitudeSolution(filt.q, filt.omega, filt.bias, cov_f)
    tested = TestedObs.of(att_obs.time_s, np.zeros(att_obs.k.size, np.int64), inn,
                          ("attitude",), BODY_AXES)
    if not smoother:
        return forward, forward, tested
    smooth, cov_s = attitude_smooth(ep.dt_s, filt, fwd, noise)
    keep = forward_epochs(ep.time_s)
    forward = AttitudeSolution(filt.q[keep].copy(), filt.omega[keep].copy(),
                               filt.bias[keep].copy(), cov_f[keep].copy())
    return AttitudeSolution(smooth.q, smooth.omega, smooth.bias, cov_s), forward, tested


def kalman_position(ep: Epochs, initial: InitialState, p: SeedParams, gnss, att, smoother,
                    with_forward=None, smoothed=None):
    """Position filter (and smoother) driven by the attitude solution ``att`` (its
    specific force computed block by block, :class:`.inputs.ForceRows`): the solution and
    the tests.

    When the smoother runs, ``with_forward(solution)`` receives the forward
    :class:`PositionSolution` before the smoother overwrites its states in place (so that
    the forward states are not copied), and ``smoothed(k0, k1, state, cov_pos, cov_vel,
    forward_pos)`` each block's smoothed states and covariances with the forward position
    they replace (:func:`.position_filter.position_smooth`; the solution returned has no
    covariances).
    """
    force = ForceRows(ep, att.q_ib, att.omega, att.cov_theta, accel_variance(p, ep.dt_s))
    obs = gnss_obs(gnss, ep, att.q_ib, att.omega, att.cov_theta)
    prior, noise = position_model(ep, initial, p, att, force(0, 1)[0][0])
    fwd = PositionForward(ep, force, prior, noise, obs, p.critical)
    # with the smoother, the forward covariances only where Result.forward is kept
    s, cov_pos, cov_vel, inn = fwd.run(checkpoints=smoother,
                                       cov_step=forward_epochs(ep.time_s).step if smoother
                                       else 1)
    tested = TestedObs.of(obs.time_s, obs.antenna, inn, antenna_names(gnss), NED)
    if smoother:
        if with_forward is not None:
            with_forward(PositionSolution(s, cov_pos, cov_vel))
        del cov_pos, cov_vel
        position_smooth(ep.dt_s, s, fwd, noise, smoothed)
        return PositionSolution(s, None, None), tested
    return PositionSolution(s, cov_pos, cov_vel), tested


def run(inputs, initial: InitialState, opts: SeedKalmanOptions, progress=None,
        should_stop=None) -> Result:
    """Process a run with the decoupled Kalman filters (and smoothers); a long run in
    overlapping windows (:mod:`.windows`), each started from the previous one's forward
    filter."""
    return run_windowed(_run_one, _forward_prior, inputs,
                        initial, opts, progress, should_stop)


def _forward_prior(res: Result):
    """The next window starts from the forward filter (the run's solution without smoother)."""
    return (res.forward if res.forward is not None else res.trajectory), 1.0


def _run_one(inputs, initial: InitialState, opts: SeedKalmanOptions, progress=None,
             should_stop=None) -> Result:
    t_start = time.perf_counter()
    smoother = opts.smoother
    ep = epochs_from_imu(inputs.imu, initial.time_s)
    p = seed_params(inputs.error_model, opts, float(np.median(ep.dt_s)))
    report(progress, 0.0, "attitude filter")
    att_obs = antenna_attitude_obs(inputs, ep, opts)
    att, att_fwd, att_tested = kalman_attitude(ep, initial, p, att_obs, smoother)
    check_stop(should_stop)
    report(progress, 0.4, "position filter")
    consider = seed_consider(inputs, opts)
    # the forward-only solution: forward position driven by the smoothed attitude is what
    # a surveyor compares with; its attitude sigma is the forward one.  Its trajectory (at
    # one epoch a second, from the forward solutions kept there) is made before the
    # position smoother overwrites the forward states, and the forward solutions are let
    # go before that smoother runs (``pending`` holds the only reference to the forward
    # attitude).  The smoother spreads its covariances into the smoothed trajectory, and
    # its forward positions into the separation, block by block (``rows``).
    rows = SolutionRows(ep, att, consider) if smoother else None
    pending, forward = [att_fwd], []
    del att_fwd

    def with_forward(pos_fwd):
        forward.append(forward_trajectory(ep, pending.pop(), pos_fwd, NAME + " forward",
                                          consider))

    pos, gnss_tested = kalman_position(ep, initial, p, inputs.gnss, att, smoother,
                                       with_forward, rows)
    del pending
    check_stop(should_stop)
    report(progress, 0.9, "result")
    traj = None
    if smoother:
        traj = rows.trajectory(NAME)
        forward = [(forward[0], rows.separation)]
    del rows
    summary = {"smoother": smoother, "n_antenna_attitudes": int(att_obs.k.size),
               "engine_time_s": round(time.perf_counter() - t_start, 3)}
    return build_result(NAME, ep, initial, att, pos, [gnss_tested, att_tested],
                        opts.outlier_test, forward[0] if forward else None, summary, consider,
                        traj)
