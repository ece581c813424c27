"""What an engine returns: the trajectory, its quality measures and the outliers found."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .types import InitialState, Trajectory


def forward_epochs(time_s: np.ndarray) -> slice:
    """The epochs of a trajectory at ``time_s`` (n,) where ``Result.forward`` is kept: one
    a second, every ``round(1 / dt)``-th epoch from the first (``dt`` the median interval),
    the epochs the separation check reads."""
    dt = float(np.median(np.diff(time_s))) if len(time_s) > 1 else 1.0
    return slice(None, None, max(1, int(round(1.0 / dt))))


def solution_statistics(trajectory: Trajectory, outliers) -> dict:
    """The summary's figures of a solution that follow from its trajectory and outliers:
    the epoch count, the outliers by source and the median horizontal and heading sigma
    (the seed engines' summaries; :func:`gino.result_join.join_summaries` states them
    again for a joined result)."""
    out = {"n_epochs": len(trajectory),
           "n_outliers_by_source": {s: sum(o.source == s for o in outliers)
                                    for s in sorted({o.source for o in outliers})}}
    if trajectory.sd_ned_m is not None:
        out["median_sd_horizontal_m"] = float(np.median(np.hypot(trajectory.sd_ned_m[:, 0],
                                                                 trajectory.sd_ned_m[:, 1])))
    if trajectory.sd_rpy_rad is not None:
        out["median_sd_heading_deg"] = float(np.degrees(np.median(trajectory.sd_rpy_rad[:, 2])))
    return out


@dataclass(frozen=True)
class Outlier:
    """One observation rejected by a statistical test.

    Attributes
    ----------
    time_s : float
        Epoch of the observation.
    source : str
        What was observed: an antenna name (``"ant1"``), ``"attitude"``, ``"gyro"``,
        ``"accel"``, ``"zupt"``, ``"nhc"``, ...
    component : str
        Which component (``"N"``, ``"E"``, ``"D"``, ``"x"``, ``"heading"``, ``"all"``).
    statistic : float
        The test statistic (normalised innovation, w-test value or chi-square value).
    test : str
        ``"chi2"``, ``"slippage"`` or ``"w-test"``.
    """

    time_s: float
    source: str
    component: str
    statistic: float
    test: str


@dataclass(frozen=True, eq=False)
class InnovationSeries:
    """Innovations of one measurement type.

    Attributes
    ----------
    time_s : (m,) float64
    value : (m, k) float64
        Innovation (measurement minus prediction) in SI units.
    sd : (m, k) float64
        Its predicted 1-sigma (square root of the innovation covariance diagonal).
    accepted : (m,) bool
        False where the observation was rejected.
    components : tuple of str
        Names of the k components.
    """

    time_s: np.ndarray
    value: np.ndarray
    sd: np.ndarray
    accepted: np.ndarray
    components: tuple[str, ...]

    @property
    def normalised(self) -> np.ndarray:
        return self.value / self.sd


@dataclass(frozen=True, eq=False)
class Result:
    """Output of one processing run.

    Attributes
    ----------
    engine : str
        Engine name (``"eskf"``, ``"seed-kalman"``, ``"seed-batch"``, ``"free-inertial"``).
    trajectory : Trajectory
        The final solution (smoothed when the smoother ran) at every IMU epoch processed.
    initial : InitialState
        The initial state the engine started from.
    forward : Trajectory or None
        The forward-only solution when a smoother ran, for the separation check
        (:mod:`gino.qc.separation`) and the window joins, at the epochs
        :func:`forward_epochs` of ``trajectory.time_s`` (one a second; in a windowed run
        each window's own): the engines keep no forward solution at every epoch.  Its
        epochs are a subset of the trajectory's; readers match them by time.
    backward : Trajectory or None
        The backward-only solution when the engine made one.
    outliers : tuple of Outlier
    innovations : dict of str -> InnovationSeries
    series : dict of str -> (m, k) arrays
        Engine-specific series (e.g. ``"gyro_bias_rps"``, ``"accel_bias_mps2"``,
        ``"separation_ned_m"``: the forward minus the smoothed position, NED), each at
        the epochs :meth:`series_epochs` gives: ``trajectory.time_s`` unless
        ``series_time_s`` names its own.
    summary : dict
        Scalars for the report (run time, counts, RMS values ...), JSON-serialisable;
        ``summary["qc"]`` is the QC verdict (:mod:`gino.qc`).
    quality : (n,) int8 or None
        Quality class (1 best ... 6 unusable) of every trajectory epoch, set by the QC.
    series_time_s : dict of str -> (m,) float64
        The epochs of the series that are not at every trajectory epoch, by name (``eskf``
        and ``seed-kalman`` with smoother: their state series (and eskf's sigmas) at
        ``forward.time_s``, one a second; the separation stays at every epoch).
    """

    engine: str
    trajectory: Trajectory
    initial: InitialState
    forward: Trajectory | None = None
    backward: Trajectory | None = None
    outliers: tuple[Outlier, ...] = ()
    innovations: dict = field(default_factory=dict)
    series: dict = field(default_factory=dict)
    summary: dict = field(default_factory=dict)
    quality: np.ndarray | None = None
    series_time_s: dict = field(default_factory=dict)

    def series_epochs(self, name: str) -> np.ndarray:
        """The epochs of ``series[name]``."""
        return self.series_time_s.get(name, self.trajectory.time_s)
