"""Initial alignment: where the IMU is, how fast it moves and how it is oriented at the start.

``[alignment] method`` of the run file selects one of

``given``
    the state typed into the run file (:mod:`.given`);
``static-coarse``
    self-alignment from a static window: gravity and the Earth rate, solved as the
    quaternion eigenvalue problem of the thesis §3 (:mod:`.coarse`);
``antennas``
    attitude from three GNSS antennas with known body-frame positions (§3, §6.1,
    :mod:`.antennas`);
``kinematic``
    roll and pitch from the accelerometers, heading from the GNSS course over ground on a
    straight stretch (:mod:`.kinematic`).

Every method returns an :class:`AlignmentReport` whose ``initial`` is the
:class:`~gino.types.InitialState` the engines start from, at ``initial.time_s``.
"""

from __future__ import annotations

from ..progress import ProgressFn, StopFn, check_stop
from ..progress import report as report_progress
from ..settings import Registry
from . import antennas, coarse, given, kinematic
from .antennas import AntennaAttitude, antennas_alignment, three_antenna_attitude
from .coarse import coarse_attitude, static_coarse_alignment
from .given import GivenOptions, given_alignment
from .kinematic import kinematic_alignment, straight_stretches
from .report import AlignmentReport

#: ``[alignment] method``: every method declares itself (``METHOD``) beside its code.
METHODS = Registry("alignment.method",
                   [given.METHOD, coarse.METHOD, antennas.METHOD, kinematic.METHOD],
                   default="static-coarse")
_RUN = {"static-coarse": static_coarse_alignment, "antennas": antennas_alignment,
        "kinematic": kinematic_alignment}

__all__ = ["METHODS", "AlignmentReport", "AntennaAttitude", "antennas_alignment",
           "three_antenna_attitude", "GivenOptions", "align", "coarse_attitude",
           "given_alignment", "kinematic_alignment", "static_coarse_alignment",
           "straight_stretches"]


def align(inputs, run, progress: ProgressFn = None, should_stop: StopFn = None) -> AlignmentReport:
    """The initial state of a run, by the method of ``[alignment] method``.

    Parameters
    ----------
    inputs : gino.pipeline.RunInputs
        Loaded and preprocessed data (IMU inside the processing window).
    run : gino.runfile.RunConfig
        The validated run (its alignment options and processing start are used).
    progress, should_stop : callable, optional
        Progress and cancel callbacks.

    Raises
    ------
    gino.errors.AlignmentError
        When the method cannot give a trustworthy state (e.g. a heading the gyros cannot
        see); the message says why and what to use instead.
    """
    method, cfg = run.alignment_method, run.alignment
    check_stop(should_stop)
    report_progress(progress, 0.0, f"alignment: {method}")
    if method == "given":
        result = given_alignment(cfg, run.processing.start_s, inputs.imu.time_s)
    else:
        result = _RUN[method](inputs, cfg)
    report_progress(progress, 1.0, "alignment done")
    return result
