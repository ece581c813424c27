"""Engine ``seed-batch``: the thesis' batch ("geodetic") least-squares solution (§4.2).

The state equations and observations of the decoupled attitude and position models
(:mod:`.model`, the same as ``seed-kalman``) for *all* epochs form one least-squares
problem per model.  Its normal matrix is block tridiagonal; it is assembled without ever
forming a dense matrix, factored by a block Cholesky decomposition, and the covariance
blocks inside the band (each epoch's covariance and its cross-covariance with the next
epoch, which a Kalman filter does not give) come from the Erisman-Tinney/Takahashi
recursion (:mod:`gino.estimation.banded`).  Memory is ``2 N n^2`` floats for ``N`` epochs
of ``n`` states: 5 h at 100 Hz needs about 4 GB for the position model.

The attitude model is non-linear: Gauss-Newton iterations correct a nominal attitude
(the gyros integrated, re-anchored on far antenna attitudes) until the estimated
remaining error is below :data:`GN_TOLERANCE_RAD`.  The position model is linear apart
from gravity, linearised with its gradient: one step, a second one only when the first
correction is large.  Small corrections are followed by chord steps that re-use the
factored matrix (:func:`_iterate`); each snooping round starts from the previous
solution.

Reliability (§4.5): data snooping -- Baarda's w-test of the antenna attitudes and of the
GNSS positions (per NED component) with the residual covariance from the in-band blocks;
the worst observation above the critical value within :data:`SNOOPING_WINDOW_S` is
rejected (its worst component) and the solution re-adjusted, up to
:data:`MAX_SNOOPING_ROUNDS` (GNSS) or :data:`MAX_ATTITUDE_SNOOPING_ROUNDS` (antenna
attitudes) times.  The linear position model is re-adjusted by re-weighting the changed
observations in the solution and its in-band covariance (:func:`.banded.reweight`), the
attitude model by Gauss-Newton again.
"""

from __future__ import annotations

import threading
import time
from dataclasses import replace

import numpy as np

from ...estimation import banded
from ..options import ATTITUDE_ANTENNAS
from ..windows import PRIOR_INFLATION, run_windowed
from ...memory import empty
from ...progress import check_stop, report
from ...result import Result
from ...settings import Choice
from ...types import InitialState
from .assembly import diagonal_blocks
from .attitude_batch import apply_attitude, attitude_nominal, attitude_normals, attitude_residuals
from .bundles import AttitudeStates, AttitudeWeights, NormalEquations, PositionWeights
from .inputs import (Epochs, antenna_attitude_obs, antenna_names, epochs_from_imu, gnss_obs,
                     specific_force)
from .kalman import attitude_prior, position_model
from .model import N_ATT, N_POS
from .params import (SeedBatchOptions, SeedParams, accel_variance, gyro_variance,
                     seed_consider, seed_params)
from .position_batch import (gnss_changes, gnss_residuals, position_nominal, position_normals,
                             specific_force_weights)
from .result import BODY_AXES, NED, AttitudeSolution, PositionSolution, TestedObs, build_result
from .snooping import masked_weights, snoop

ENGINE = Choice("seed-batch", "Thesis: batch least squares (banded)",
                "the thesis' batch least-squares solution (§4.2) with its in-band covariance "
                "and data snooping; the attitude needs three antennas", SeedBatchOptions,
                facts={"min_antennas": 1, "attitude_antennas": ATTITUDE_ANTENNAS})


NAME = ENGINE.name
GN_TOLERANCE_RAD = 1e-5
MAX_GN_ITERATIONS = 8
POSITION_TOLERANCE_M = 1e-3
#: Relative error of one step of the position model, linear apart from gravity (its
#: second-order term, and the rounding of the factorisation: observed below 1e-4).
LINEAR_CONTRACTION = 1e-3
MAX_POSITION_ITERATIONS = 3
MAX_SNOOPING_ROUNDS = 8
#: The antenna attitudes are already screened by the rigid-geometry test of the
#: three-antenna attitude: fewer rounds than for the GNSS positions.
MAX_ATTITUDE_SNOOPING_ROUNDS = 2
#: Observations of one source closer than this (s) are snooped one at a time.
SNOOPING_WINDOW_S = 1.5


#: A chord step that shrinks the correction by less than this factor is followed by a
#: re-assembled and re-factored normal matrix.
CHORD_CONTRACTION = 0.1
#: Attitude corrections (rad) below which the next step keeps the factored matrix.  The
#: matrix depends on the nominal only through the rates (transition, the rate-dependent
#: attitude noise, antenna design); the rates move with the attitude corrections by
#: their time derivative, which is negligible for corrections of the gyro nominal
#: (measured: after a 7e-3 rad first step the chord step is 1.16e-4 rad, the Newton step
#: 1.23e-4 rad).
CHORD_MAX_STEP_RAD = 0.05


def _iterate(assemble, apply, diag, lower, rhs, tolerance, max_iterations, chord_max_step,
             first_ratio, should_stop, speculate=False):
    """Gauss-Newton iterations on the banded normal equations, with chord steps.

    ``assemble(with_matrix)`` fills the normal equations at the current nominal (only the
    right-hand side when ``with_matrix`` is False), ``apply(delta)`` corrects the nominal
    and returns the size of the correction.  The normal matrix depends on the nominal
    only weakly (through the rates and the gravity gradient), so after a correction
    smaller than ``chord_max_step`` the next step solves the new right-hand side with the
    matrix already factored: the same fixed point -- the least-squares solution -- at a
    fraction of the cost.  A chord step that converges slowly is followed by a re-factored
    one.

    The iterations stop when the remaining error of the solution, estimated from the
    contraction ``rho`` of the last two corrections as ``rho / (1 - rho)`` times the last
    one, is below ``tolerance`` (``first_ratio``, when given, is the contraction assumed
    for the first step: nearly linear models are solved in one step, and a re-adjustment
    after data snooping assumes the contraction of the adjustment before it).

    With ``speculate`` (a re-adjustment, which starts at the previous solution and is
    expected to need one step), the first step's second substitution is done in the sweep
    of the in-band covariance, which saves a sweep over the factor; should that step not
    converge after all, the next one re-factors.  Returns the factor (destroyed when the
    covariance is there), the number of steps, the contraction of the last step, and
    whether ``diag`` and ``lower`` hold the in-band covariance of the solution.
    """
    factors = None
    previous = np.inf
    refactor = True
    fused = False
    ratio = first_ratio
    for it in range(max_iterations):
        assemble(refactor)
        if refactor:
            factors, y = banded.factor(diag, lower, rhs=rhs)
            fused = speculate and it == 0
            x = (banded.inband_covariance(diag, lower, factors, y) if fused
                 else banded.back_substitute(diag, lower, factors, y))
        else:
            fused = False
            x = banded.solve(diag, lower, factors, rhs)
        step = apply(x)
        check_stop(should_stop)
        ratio = step / previous if it > 0 else first_ratio
        if step < tolerance or (ratio < CHORD_CONTRACTION
                                and ratio / (1.0 - ratio) * step < tolerance):
            break
        refactor = fused or step > chord_max_step or (not refactor and ratio > CHORD_CONTRACTION)
        previous = step
    return factors, it + 1, ratio, fused


def _rounds(max_snooping_rounds):
    """The adjustment and up to ``max_snooping_rounds`` re-adjustments after data
    snooping; yields True for the last one, whose rejections would not be re-adjusted
    and are therefore not made (its w values are reported as they are)."""
    for r in range(max_snooping_rounds + 1):
        yield r == max_snooping_rounds


def _unfinished_snooping(tested: TestedObs, critical: float, rounds: int) -> str:
    """A warning when data snooping stopped at its last round with accepted components
    still above the critical value (they are in the solution, not in the outliers)."""
    if critical <= 0:
        return ""
    above = tested.accepted & (np.abs(tested.statistic) > critical)
    if not above.any():
        return ""
    what = ", ".join(tested.sources)
    return (f"data snooping of {what} stopped after {rounds} re-adjustments with "
            f"{int(above.sum())} accepted component(s) still above the critical value "
            f"{critical:.2f} (|w| up to {np.abs(tested.statistic[above]).max():.1f}): "
            "check those epochs")


def _apply_position(s, delta):
    s += delta
    return float(np.max(np.abs(delta[:, 0:3])))


class Workspace:
    """Memory for the normal equations of both models, allocated once in small pages
    (:mod:`gino.memory`): the position model reuses the pages the attitude model touched,
    and the pages only the position model needs are touched by a background thread while
    the attitude model is solved (the first touch of fresh memory costs about 0.3 s per
    GB of page faults; numpy releases the GIL while it fills an array)."""

    def __init__(self, n_ep: int):
        n = max(N_ATT, N_POS)
        self._diag = empty(n_ep * n * n)
        self._lower = empty((n_ep - 1) * n * n)
        self._rhs = empty(n_ep * n)
        self.n_ep = n_ep
        m = min(N_ATT, N_POS)
        tails = (self._diag[n_ep * m * m:], self._lower[(n_ep - 1) * m * m:])
        self._toucher = threading.Thread(target=lambda: [t.fill(0.0) for t in tails],
                                         daemon=True)
        self._toucher.start()

    def blocks(self, n: int) -> NormalEquations:
        """The normal equations of ``n`` states: ``diag`` (N, n, n), ``lower``
        (N - 1, n, n) and ``rhs`` (N, n) views."""
        if n > min(N_ATT, N_POS):
            self._toucher.join()
        m = self.n_ep
        return NormalEquations(self._diag[:m * n * n].reshape(m, n, n),
                               self._lower[:(m - 1) * n * n].reshape(m - 1, n, n),
                               self._rhs[:m * n].reshape(m, n))


def batch_attitude(ep: Epochs, initial: InitialState, p: SeedParams, obs, should_stop=None,
                   work: Workspace | None = None):
    """Attitude by Gauss-Newton on the banded normal equations, with data snooping."""
    n_ep = ep.time_s.size
    prior = attitude_prior(initial, p, ep.omega_m[0])
    gyro_weight = 1.0 / gyro_variance(p, float(np.median(ep.dt_s)))
    gyro, noise = ep.gyro(), p.attitude_noise()
    nominal = AttitudeStates(attitude_nominal(gyro, prior.q, obs), ep.omega_m.copy(),
                             np.zeros((n_ep, 3)))
    eqs = (work or Workspace(n_ep)).blocks(N_ATT)
    diag, lower, rhs = eqs
    keep = np.ones((obs.k.size, 3), bool)
    P0_inv = np.linalg.inv(prior.P)
    iterations = 0
    w_stat = np.zeros((obs.k.size, 3))
    contraction = np.inf
    for last in _rounds(MAX_ATTITUDE_SNOOPING_ROUNDS):
        weights = AttitudeWeights(P0_inv, gyro_weight, masked_weights(obs.R, keep))
        factors, n_it, contraction, has_cov = _iterate(
            lambda with_matrix: attitude_normals(eqs, gyro, nominal, prior, weights, noise, obs,
                                                 with_matrix),
            lambda delta: apply_attitude(nominal, delta), diag, lower, rhs,
            GN_TOLERANCE_RAD, MAX_GN_ITERATIONS, CHORD_MAX_STEP_RAD, contraction, should_stop,
            speculate=iterations > 0)
        iterations += n_it
        if not has_cov:
            banded.inband_covariance(diag, lower, factors)
        e, Q_e = attitude_residuals(nominal, diag, obs)
        if p.critical <= 0 or obs.k.size == 0:
            break
        w_stat, new = snoop(obs.time_s, np.zeros(obs.k.size, np.int64), e, obs.R, Q_e,
                            keep.copy() if last else keep, p.critical, SNOOPING_WINDOW_S)
        if new == 0 or last:
            break
    sd = np.sqrt(np.maximum(np.diagonal(Q_e, axis1=1, axis2=2), 0.0)) if obs.k.size else e
    tested = TestedObs(obs.time_s, np.zeros(obs.k.size, np.int64), e, sd, keep, w_stat,
                       ("attitude",), BODY_AXES)
    cov_theta, = diagonal_blocks(diag, np.array([0]), 3)
    return (AttitudeSolution(nominal.q, nominal.omega, nominal.bias, cov_theta), tested,
            iterations)


def batch_position(ep: Epochs, initial: InitialState, p: SeedParams, gnss, att,
                   should_stop=None, work: Workspace | None = None):
    """Position by least squares on the banded normal equations, with data snooping."""
    n_ep = ep.time_s.size
    a_m, R_am, C_eb = specific_force(ep, att.q_ib, att.omega, att.cov_theta,
                                     accel_variance(p, ep.dt_s))
    W_am = specific_force_weights(R_am)
    del R_am
    obs = gnss_obs(gnss, ep, att.q_ib, att.omega, att.cov_theta)
    prior, noise = position_model(ep, initial, p, att, a_m[0])
    force = ep.force(a_m, C_eb)
    s = position_nominal(ep.time_s, force, prior.s, obs)
    eqs = (work or Workspace(n_ep)).blocks(N_POS)
    diag, lower, rhs = eqs
    keep = np.ones((obs.k.size, 3), bool)
    weights = PositionWeights(np.linalg.inv(prior.P), W_am, keep)
    w_stat = np.zeros((obs.k.size, 3))
    iterations = 0
    adjust = True
    for last in _rounds(MAX_SNOOPING_ROUNDS):
        if adjust:
            factors, n_it, _, has_cov = _iterate(
                lambda with_matrix: position_normals(eqs, force, s, prior, weights, noise, obs,
                                                     with_matrix),
                lambda delta: _apply_position(s, delta), diag, lower, rhs,
                POSITION_TOLERANCE_M, MAX_POSITION_ITERATIONS, np.inf, LINEAR_CONTRACTION,
                should_stop, speculate=iterations > 0)
            iterations += n_it
            if not has_cov:
                banded.inband_covariance(diag, lower, factors)
        e, Q_e, R_n = gnss_residuals(s, diag, obs)
        if p.critical <= 0 or obs.k.size == 0:
            break
        before = keep.copy()
        w_stat, new = snoop(obs.time_s, obs.antenna, e, R_n, Q_e,
                            keep.copy() if last else keep, p.critical, SNOOPING_WINDOW_S)
        if new == 0 or last:
            break
        # the re-adjustment: the model is linear, so re-weighting the changed observations
        # in the solution and its in-band covariance (Woodbury) is exact; re-assembled and
        # re-factored when that is singular or would cost more (banded.reweight declines)
        changed = np.flatnonzero(np.any(keep != before, axis=1))
        H, e_changed, dW = gnss_changes(s, obs, changed, before, keep)
        delta = banded.reweight(diag, lower, obs.k[changed], H, dW, e_changed)
        adjust = delta is None
        if not adjust:
            s += delta
            iterations += 1
        check_stop(should_stop)
    sd = np.sqrt(np.maximum(np.diagonal(Q_e, axis1=1, axis2=2), 0.0))
    tested = TestedObs(obs.time_s, obs.antenna, e, sd, keep, w_stat, antenna_names(gnss), NED)
    cov_pos, cov_vel = diagonal_blocks(diag, np.array([0, 3]), 3)
    sol = PositionSolution(s, cov_pos, cov_vel)
    return sol, tested, iterations, lower


def run(inputs, initial: InitialState, opts: SeedBatchOptions, progress=None,
        should_stop=None) -> Result:
    """Process a run with the batch least-squares solution (a long run in overlapping
    windows, :mod:`.windows`)."""
    return run_windowed(_run_one, lambda r: (r.trajectory, PRIOR_INFLATION), inputs, initial,
                        opts, progress, should_stop)


def _run_one(inputs, initial: InitialState, opts: SeedBatchOptions, progress=None,
             should_stop=None) -> Result:
    t_start = time.perf_counter()
    ep = epochs_from_imu(inputs.imu, initial.time_s)
    p = seed_params(inputs.error_model, opts, float(np.median(ep.dt_s)))
    report(progress, 0.0, "batch attitude")
    att_obs = antenna_attitude_obs(inputs, ep, opts)
    work = Workspace(ep.time_s.size)
    att, att_tested, it_att = batch_attitude(ep, initial, p, att_obs, should_stop, work)
    report(progress, 0.45, "batch position")
    pos, gnss_tested, it_pos, cross = batch_position(ep, initial, p, inputs.gnss, att,
                                                     should_stop, work)
    report(progress, 0.9, "result")
    # correlation of each epoch's position with the next one's (in-band blocks)
    sd_x = np.sqrt(np.diagonal(pos.cov_pos, axis1=1, axis2=2))
    corr_next = np.diagonal(cross[:, 0:3, 0:3], axis1=1, axis2=2) / (sd_x[1:] * sd_x[:-1])
    warnings = [_unfinished_snooping(t, p.critical, rounds)
                for t, rounds in ((gnss_tested, MAX_SNOOPING_ROUNDS),
                                  (att_tested, MAX_ATTITUDE_SNOOPING_ROUNDS))]
    summary = {"warnings": [w for w in warnings if w],
               "n_antenna_attitudes": int(att_obs.k.size), "attitude_iterations": it_att,
               "position_iterations": it_pos,
               "median_position_correlation_next": float(np.median(corr_next)),
               "engine_time_s": round(time.perf_counter() - t_start, 3)}
    del cross, work
    consider = seed_consider(inputs, opts)
    result = build_result(NAME, ep, initial, att, pos, [gnss_tested, att_tested],
                          opts.outlier_test, None, summary, consider)
    corr = np.vstack([corr_next, corr_next[-1:]])
    return replace(result, series={**result.series, "position_corr_next": corr})
