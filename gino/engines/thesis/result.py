"""Solutions of the seed engines and their :class:`gino.result.Result`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...earth import ecef_to_llh, ned_error
from ...result import InnovationSeries, Outlier, Result, forward_epochs, solution_statistics
from ...types import InitialState, Trajectory
from .bundles import Innovations
from .inputs import Epochs, convert_rows, trajectory, trajectory_arrays, trajectory_of

NED = ("N", "E", "D")
BODY_AXES = ("x", "y", "z")


@dataclass(frozen=True, eq=False)
class AttitudeSolution:
    """``q_ib`` (N, 4), ``omega`` (N, 3) rad/s, ``gyro_bias`` (N, 3) rad/s and the
    body-frame attitude-error covariance ``cov_theta`` (N, 3, 3)."""

    q_ib: np.ndarray
    omega: np.ndarray
    gyro_bias: np.ndarray
    cov_theta: np.ndarray


@dataclass(frozen=True, eq=False)
class PositionSolution:
    """ECEF ``state`` (N, 12) ``[x, v, a, b]`` and the covariances of position and
    velocity (N, 3, 3); None for a smoothed solution, whose smoother spreads them into
    its trajectory block by block (:class:`SolutionRows`)."""

    state: np.ndarray
    cov_pos: np.ndarray
    cov_vel: np.ndarray


@dataclass(frozen=True, eq=False)
class TestedObs:
    """Per observation (J,) of one kind: time, source index, value/sd/accepted/statistic
    (J, 3); ``sources`` names the source indices, ``components`` the three columns."""

    time_s: np.ndarray
    source: np.ndarray
    value: np.ndarray
    sd: np.ndarray
    accepted: np.ndarray
    statistic: np.ndarray
    sources: tuple[str, ...]
    components: tuple[str, ...]

    @classmethod
    def of(cls, time_s, source, inn: Innovations, sources, components) -> "TestedObs":
        """From the :class:`.bundles.Innovations` of a filter or an adjustment."""
        return cls(time_s, source, inn.value, inn.sd, inn.accepted, inn.statistic, sources,
                   components)

    def series(self) -> dict:
        out = {}
        for i, name in enumerate(self.sources):
            sel = self.source == i
            if sel.any():
                out[name] = InnovationSeries(
                    time_s=self.time_s[sel], value=self.value[sel], sd=self.sd[sel],
                    accepted=self.accepted[sel].all(axis=1), components=self.components)
        return out

    def outliers(self, test: str) -> list[Outlier]:
        rows, cols = np.nonzero(~self.accepted)
        return [Outlier(float(self.time_s[r]), self.sources[self.source[r]],
                        self.components[c], float(self.statistic[r, c]), test)
                for r, c in zip(rows, cols)]


def solution_trajectory(ep: Epochs, att: AttitudeSolution, pos: PositionSolution,
                        name: str, consider: np.ndarray, rows: slice = slice(None)
                        ) -> Trajectory:
    """The trajectory of a solution at the epochs ``rows`` of ``ep``, with the variances
    ``consider`` (9,) added (:mod:`.consider`)."""
    return trajectory(ep, att.q_ib, att.cov_theta, pos.state[:, 0:3], pos.state[:, 3:6],
                      pos.cov_pos, pos.cov_vel, name, consider, rows)


class SolutionRows:
    """The trajectory of the attitude solution ``att`` and the smoothed position states,
    filled block by block as the position smoother finishes them (it calls
    ``rows(k0, k1, state, cov_pos, cov_vel, forward_pos)``, the arrays of the epochs
    ``k0 .. k1 - 1``), with the variances ``consider`` (9,) added, and the
    :attr:`separation` (N, 3: the forward minus the smoothed position, NED) of the same
    epochs.  No covariance nor forward position of every epoch is held, and the arrays
    are allocated at the first block (once the forward solution is let go)."""

    def __init__(self, ep: Epochs, att: AttitudeSolution, consider: np.ndarray):
        self._ep, self._att, self._consider = ep, att, consider
        self.out = None
        self.separation = None

    def __call__(self, k0: int, k1: int, state, cov_pos, cov_vel, forward_pos) -> None:
        ep, att = self._ep, self._att
        if self.out is None:
            self.out = trajectory_arrays(ep.time_s.size)
            self.separation = np.empty((ep.time_s.size, 3))
        rows = tuple(a[k0:k1] for a in self.out)
        convert_rows(ep.time_s[k0:k1] - ep.t0, att.q_ib[k0:k1], att.cov_theta[k0:k1],
                     state[:, 0:3], state[:, 3:6], cov_pos, cov_vel, self._consider, rows)
        self.separation[k0:k1] = ned_error(ecef_to_llh(forward_pos), rows[0])

    def trajectory(self, name: str) -> Trajectory:
        """The trajectory, once every block is filled."""
        return trajectory_of(self._ep.time_s, self.out, name)


def forward_trajectory(ep: Epochs, att: AttitudeSolution, pos: PositionSolution, name: str,
                       consider: np.ndarray) -> Trajectory:
    """The forward solution's trajectory at the epochs :func:`gino.result.forward_epochs`
    (one a second, ``Result.forward``).  ``att`` and the covariances of ``pos`` are those
    of these epochs only (the forward filters keep no more with the smoother,
    :func:`.kalman.kalman_attitude`, :meth:`.position_filter.PositionForward.run`), its
    states those of every epoch."""
    keep = forward_epochs(ep.time_s)
    s = pos.state
    time_s = ep.time_s[keep]
    out = trajectory_arrays(time_s.size)
    convert_rows(time_s - ep.t0, att.q_ib, att.cov_theta, s[keep, 0:3], s[keep, 3:6],
                 pos.cov_pos, pos.cov_vel, consider, out)
    return trajectory_of(time_s, out, name)


def build_result(engine: str, ep: Epochs, initial: InitialState, att: AttitudeSolution,
                 pos: PositionSolution, tested: list[TestedObs], test: str,
                 forward: tuple[Trajectory, np.ndarray] | None, summary: dict,
                 consider: np.ndarray, traj: Trajectory | None = None) -> Result:
    """The :class:`Result` of a seed engine; ``traj`` is the solution's trajectory when
    already built, ``forward`` the forward solution's of :func:`forward_trajectory` and
    the separation (N, 3) of :class:`SolutionRows` (both trajectories with the same
    ``consider`` (9,), which is added to the variances, :mod:`.consider`)."""
    if traj is None:
        traj = solution_trajectory(ep, att, pos, engine, consider)
    innovations, outliers = {}, []
    for t in tested:
        innovations.update(t.series())
        outliers.extend(t.outliers(test))
    outliers.sort(key=lambda o: o.time_s)
    summary = {**summary, **solution_statistics(traj, outliers)}
    # with a smoother the state series are kept where the forward solution is (one epoch
    # a second, as eskf's), the separation at every epoch; copies, not views that would
    # keep the whole states in the result
    keep = slice(None) if forward is None else forward_epochs(ep.time_s)
    series = {k: np.ascontiguousarray(v) for k, v in (
        ("gyro_bias_rps", att.gyro_bias[keep]), ("omega_ib_b_rps", att.omega[keep]),
        ("accel_error_e_mps2", pos.state[keep, 9:12]))}
    series_time_s = {}
    if forward is not None:
        series_time_s = dict.fromkeys(series, forward[0].time_s)
        forward, series["separation_ned_m"] = forward
    return Result(engine=engine, trajectory=traj, initial=initial, forward=forward,
                  outliers=tuple(outliers), innovations=innovations, series=series,
                  summary=summary, series_time_s=series_time_s)
