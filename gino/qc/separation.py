"""Forward-backward separation of smoothed runs against the sigma of both solutions.

The forward filter and the smoothed solution see the same data differently (the smoother
also uses what comes later); where their difference is many times the sigma of the two
together, at least one is wrong and its sigma does not say so.  The test statistic per axis
(north, east, down; roll, pitch, heading) is ``|forward - smoothed| / sqrt(sd_f^2 + sd_s^2)``
at one epoch per second; only what lasts is tested (the smallest ratio over
:data:`SUSTAIN_S` seconds around each epoch): a forward filter's sigma is briefly
optimistic after every manoeuvre on real data, which says nothing about the smoothed result.
"""

from __future__ import annotations

import numpy as np
from scipy.ndimage import minimum_filter1d

from ..earth import ned_error
from ..result import forward_epochs
from ..rotation import quat_to_rpy, wrap_pi
from .reasons import GRADE_CLASS, Reason, graded_spans, span_text

WARN_RATIO = 6.0
FAIL_RATIO = 20.0
SUSTAIN_S = 5.0
AXES = ("north", "east", "down", "roll", "pitch", "heading")


def separation_ratio(forward, smoothed) -> np.ndarray:
    """(m, 6) separation over its sigma of two trajectories at the same m epochs."""
    d = np.column_stack((ned_error(forward.llh, smoothed.llh),
                         wrap_pi(quat_to_rpy(forward.q_nb) - quat_to_rpy(smoothed.q_nb))))
    cols = []
    for f, s in ((forward.sd_ned_m, smoothed.sd_ned_m), (forward.sd_rpy_rad, smoothed.sd_rpy_rad)):
        cols.append(np.full((d.shape[0], 3), np.inf) if f is None or s is None
                    else np.sqrt(f ** 2 + s ** 2))
    sd = np.maximum(np.column_stack(cols), 1e-12)
    return np.abs(d) / sd


def epochs_compared(forward, smoothed):
    """The forward and smoothed solutions at the tested epochs: those of
    :func:`gino.result.forward_epochs` (one a second) that the forward solution has
    (all of them when it is kept at every epoch, or one a second, or each window's own
    second in a windowed run), matched by time; None when they share none."""
    if len(forward) == len(smoothed) and np.array_equal(forward.time_s, smoothed.time_s):
        # only the tested epochs are converted to Euler angles (a 200 Hz hour has 720 000)
        forward = forward.select(forward_epochs(smoothed.time_s))
    i = np.clip(np.searchsorted(smoothed.time_s, forward.time_s), 0, len(smoothed) - 1)
    found = smoothed.time_s[i] == forward.time_s
    if not found.any():
        return None
    if not found.all():
        forward = forward.select(found)
    return forward, smoothed.select(i[found])


def check_separation(result) -> list[Reason]:
    fwd, traj = result.forward, result.trajectory
    pair = None if fwd is None or len(traj) == 0 else epochs_compared(fwd, traj)
    if pair is None:
        return []
    fwd, traj = pair
    t = traj.time_s
    ratio = separation_ratio(fwd, traj)
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 1.0
    size = max(1, int(round(SUSTAIN_S / dt)))
    worst = minimum_filter1d(ratio.max(axis=1), size=size, mode="nearest")
    out = []
    for a, b, severity, sel in graded_spans(t, worst, WARN_RATIO, FAIL_RATIO, join_s=5.0):
        j = int(np.argmax(ratio[sel].max(axis=0)))
        out.append(Reason("separation", severity,
                          f"forward and smoothed solutions differ {span_text(a, b)} by up "
                          f"to {float(ratio[sel, j].max()):.3g} times the sigma of both "
                          f"({AXES[j]}): at least one of them is wrong there and its sigma "
                          f"does not show it", a, b, GRADE_CLASS[severity]))
    return out
