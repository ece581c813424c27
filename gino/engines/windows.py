"""Long runs in overlapping windows: the thesis engines' memory bounded by the window.

``seed-batch`` holds the block-banded normal matrix of every epoch, ``seed-kalman`` every
epoch's smoothed attitude and position states and the trajectory its smoother fills block
by block: their memory grows with the run (``bench/bench_long.py``; figures in
``bench/RESULTS.md``).  A run longer than :data:`MAX_EPOCHS` epochs (or than ``[processing]
window_s``) is therefore solved in windows that overlap by ``window_overlap_s``:

* window ``k + 1`` starts inside window ``k``, from window ``k``'s state at that epoch (the
  forward filter's for ``seed-kalman``, whose forward pass is thereby continued; the
  adjusted solution's for ``seed-batch``, its sigmas inflated by :data:`PRIOR_INFLATION`
  because the overlap's observations are in it and are used again: the engine's ``prior``);
* the joined solution takes each window up to the middle of its overlap with the next, so
  every epoch kept lies at least half an overlap from the end of the data its window saw
  and from the prior of the next window's start.

Each epoch's solution then differs from the one-piece solution only by what observations
more than half an overlap away add to it; with GNSS positions every second that is far
below a millimetre (``tests/engines/test_windows.py`` compares joined and one-piece
solutions on a run that fits).  The default overlap is long enough for a GNSS outage of a
few minutes inside it; a longer outage should not fall in a window's overlap.

Memory: one window's arrays at a time, plus the joined result (the join lets each
window's arrays go as it copies them).  Outliers, innovations and
per-epoch series are joined the same way.  Runs that fit (all up to about 1.5 h at 200 Hz
or 3 h at 100 Hz) are solved in one piece exactly as before.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..progress import check_stop, report, sub_progress
from ..result import InnovationSeries, Result
from ..result_join import join
from ..settings import Options, declare, setting
from ..types import InitialState, Trajectory

#: Epochs above which a run is solved in windows (``window_s = 0``): one window then holds
#: at most this many (about 1.5 h at 200 Hz, 3 h at 100 Hz).
MAX_EPOCHS = 1_100_000
#: The prior of a window from the adjusted solution of the previous one has its sigmas
#: multiplied by this (the overlap's observations are in that solution already).
PRIOR_INFLATION = 10.0


@declare("processing")
class WindowOptions(Options):
    window_s: float = setting(
        0.0, unit="s", lo=0.0, hi=1e6, advanced=True, label="Window for long runs",
        help="solve runs longer than this in overlapping windows of this length, so that "
             "memory stays bounded; 0: automatic, windows only for runs of more than 1.1 "
             "million epochs (about 1.5 h at 200 Hz, 3 h at 100 Hz)")
    window_overlap_s: float = setting(
        600.0, unit="s", lo=60.0, hi=1e5, advanced=True,
        label="Window overlap",
        help="overlap of consecutive windows; each window is kept up to the middle of its "
             "overlap with the next")


def plan(time_s: np.ndarray, window_s: float, overlap_s: float) -> list[tuple[float, float,
                                                                                float, float]]:
    """Windows ``(start, end, keep_from, keep_to)`` covering the epochs ``time_s``: one
    for a run that fits, else equal windows of at most ``window_s`` (``0``: of
    :data:`MAX_EPOCHS` epochs) overlapping by ``overlap_s``; ``[keep_from, keep_to)`` is
    the part of each window the joined solution takes."""
    t0, t1 = float(time_s[0]), float(time_s[-1])
    if window_s <= 0:
        if time_s.size <= MAX_EPOCHS:
            return [(t0, t1, -math.inf, math.inf)]
        window_s = (t1 - t0) * (MAX_EPOCHS - 1) / (time_s.size - 1)
    if t1 - t0 <= window_s:
        return [(t0, t1, -math.inf, math.inf)]
    if window_s <= 2.0 * overlap_s:
        from ..errors import InputError
        raise InputError(f"processing.window_s: {window_s:g} s must be more than twice the "
                         f"window_overlap_s ({overlap_s:g} s)")
    n = math.ceil((t1 - t0 - overlap_s) / (window_s - overlap_s))
    step = (t1 - t0 - overlap_s) / n
    starts = [t0 + k * step for k in range(n)]
    out = []
    for k, a in enumerate(starts):
        b = t1 if k == n - 1 else a + step + overlap_s
        lo = -math.inf if k == 0 else a + overlap_s / 2.0
        hi = math.inf if k == n - 1 else starts[k + 1] + overlap_s / 2.0
        out.append((a, b, lo, hi))
    return out


def state_at(traj: Trajectory, t: float, inflation: float, like: InitialState) -> InitialState:
    """The state of ``traj`` at its epoch nearest ``t`` as an initial state (sigmas times
    ``inflation``)."""
    i = int(np.clip(np.searchsorted(traj.time_s, t), 0, len(traj) - 1))
    return InitialState(time_s=traj.time_s[i], llh=traj.llh[i], vel_n=traj.vel_n[i],
                        q_nb=traj.q_nb[i], sd_ned_m=traj.sd_ned_m[i] * inflation,
                        sd_vel_ned_mps=traj.sd_vel_ned_mps[i] * inflation,
                        sd_rpy_rad=traj.sd_rpy_rad[i] * inflation, method="window",
                        warnings=like.warnings)


def _inside(t: np.ndarray, lo: float, hi: float) -> np.ndarray:
    # indices, not a slice: the kept part is copied and the window's arrays freed
    return np.flatnonzero((t >= lo) & (t < hi))


def _trim_trajectory(traj: Trajectory | None, lo: float, hi: float) -> Trajectory | None:
    """The part ``[lo, hi)`` of a trajectory at epochs of its own (the forward one's are
    a subset of the solution's)."""
    return None if traj is None else traj.select(_inside(traj.time_s, lo, hi))


def _trim(res: Result, lo: float, hi: float) -> Result:
    """The part ``[lo, hi)`` of a window's result."""
    keep = _inside(res.trajectory.time_s, lo, hi)
    innovations = {}
    for name, s in res.innovations.items():
        k = _inside(s.time_s, lo, hi)
        innovations[name] = InnovationSeries(s.time_s[k], s.value[k], s.sd[k], s.accepted[k],
                                             s.components)
    return replace(res, trajectory=res.trajectory.select(keep),
                   forward=_trim_trajectory(res.forward, lo, hi),
                   backward=_trim_trajectory(res.backward, lo, hi),
                   outliers=tuple(o for o in res.outliers if lo <= o.time_s < hi),
                   innovations=innovations,
                   series={k: np.asarray(v)[keep if k not in res.series_time_s else
                                            _inside(res.series_time_s[k], lo, hi)]
                           for k, v in res.series.items()},
                   series_time_s={k: t[_inside(t, lo, hi)]
                                  for k, t in res.series_time_s.items()})


def run_windowed(run_one, prior, inputs, initial: InitialState, opts, progress=None,
                 should_stop=None) -> Result:
    """``run_one(inputs, initial, opts, progress, should_stop)`` on the windows of
    :func:`plan` (one call for a run that fits), joined.  ``prior(result)`` gives the
    trajectory the next window starts from and the factor on its sigmas."""
    from ..pipeline import select_window

    t = inputs.imu.time_s
    windows = plan(t[t >= initial.time_s - 1e-9], opts.window_s, opts.window_overlap_s)
    if len(windows) == 1:
        return run_one(inputs, initial, opts, progress, should_stop)
    parts, start = [], initial
    n = len(windows)
    for k, (a, b, lo, hi) in enumerate(windows):
        report(progress, k / n, f"window {k + 1} of {n}")
        res = run_one(select_window(inputs, a, b), start, opts,
                      sub_progress(progress, k / n, (k + 1) / n), should_stop)
        check_stop(should_stop)
        if k + 1 < n:
            traj, inflation = prior(res)
            start = state_at(traj, windows[k + 1][0], inflation, initial)
            del traj
        parts.append(_trim(res, lo, hi))
        del res
    return join(parts, initial=initial,
                summary={"windows": [[round(a, 3), round(b, 3)] for a, b, _, _ in windows]})
