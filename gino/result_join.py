"""Consecutive pieces of a run joined into one result.

The windows of a long run (:mod:`gino.engines.windows`) and the pieces between IMU gaps
(:mod:`gino.segments`) each give a :class:`~gino.result.Result`; :func:`join` puts them one
after the other.  It empties the list it is given and lets each piece's arrays go as it
copies them: the join holds the pieces' arrays and the joined arrays of one key at a time,
not two results, which is what bounds a windowed run's memory.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .result import InnovationSeries, Result
from .types import Trajectory

#: The arrays of a :class:`Trajectory`, in the order of its fields.
_TRAJECTORY_ARRAYS = ("time_s", "llh", "vel_n", "q_nb", "sd_ned_m", "sd_vel_ned_mps",
                      "sd_rpy_rad", "cov")
_INNOVATION_ARRAYS = ("time_s", "value", "sd", "accepted")


def concat_trajectories(parts: list[Trajectory], name: str) -> Trajectory:
    """The trajectories one after the other (sigmas kept where every part has them)."""
    def cat(attr):
        values = [getattr(p, attr) for p in parts]
        return None if any(v is None for v in values) else np.concatenate(values)
    return Trajectory(*(cat(f) for f in _TRAJECTORY_ARRAYS), name=name)


def _series_kept(parts: list[Result]) -> list[str]:
    """The series every piece has at its epochs (a piece too short for a series' epochs
    lacks it or has it at others)."""
    return [k for k in parts[0].series
            if all(k in p.series and np.shape(p.series[k])[:1] == p.series_epochs(k).shape
                   for p in parts)]


def _arrays(res: Result, trajectories, series) -> dict:
    """The arrays of one piece, by a key naming where each goes in the joined result."""
    out = {}
    for name in trajectories:
        traj = getattr(res, name)
        out.update({(name, f): getattr(traj, f) for f in _TRAJECTORY_ARRAYS})
    for name, s in res.innovations.items():
        out.update({("innovations", name, f): getattr(s, f) for f in _INNOVATION_ARRAYS})
    for k in series:
        out[("series", k)] = res.series[k]
        if k in res.series_time_s:
            out[("series_time_s", k)] = res.series_time_s[k]
    return out


def _drained(pieces: list[dict], key):
    """The pieces' arrays under ``key`` joined, each let go once copied; None when a piece
    that has the key holds None there (a sigma or covariance not every piece has)."""
    values = [w.pop(key) for w in pieces if key in w]
    return None if any(v is None for v in values) else np.concatenate(values)


def join(parts: list[Result], **changes) -> Result:
    """One result from the results of consecutive pieces of a run (``parts``, which this
    empties).

    The trajectory is joined, and the forward and backward ones when every piece has
    them; a trajectory's sigmas and covariance when every piece has them.  Innovation
    series are joined by name over the pieces that have them, series when every piece has
    them at its epochs; outliers are put one after the other.  The other fields are the
    first piece's, except those ``changes`` gives (a joined ``summary``, the ``initial``
    state).
    """
    first = parts[0]
    if len(parts) == 1:
        parts.clear()
        return replace(first, **changes)
    trajectories = {n: getattr(first, n).name for n in ("trajectory", "forward", "backward")
                    if all(getattr(p, n) is not None for p in parts)}
    components = {}
    for p in parts:
        for name, s in p.innovations.items():
            components.setdefault(name, s.components)
    series = _series_kept(parts)
    own_epochs = [k for k in series if k in first.series_time_s]
    outliers = tuple(o for p in parts for o in p.outliers)
    skeleton = replace(first, trajectory=None, forward=None, backward=None, innovations={},
                       series={}, series_time_s={})
    pieces = [_arrays(p, trajectories, series) for p in parts]
    del first
    parts.clear()
    keys = list(dict.fromkeys(k for w in pieces for k in w))
    joined = {key: _drained(pieces, key) for key in keys}
    traj = {n: Trajectory(**{f: joined[(n, f)] for f in _TRAJECTORY_ARRAYS}, name=name)
            for n, name in trajectories.items()}
    innovations = {name: InnovationSeries(*(joined[("innovations", name, f)]
                                            for f in _INNOVATION_ARRAYS), c)
                   for name, c in components.items()}
    return replace(skeleton, trajectory=traj["trajectory"], forward=traj.get("forward"),
                   backward=traj.get("backward"), outliers=outliers, innovations=innovations,
                   series={k: joined[("series", k)] for k in series},
                   series_time_s={k: joined[("series_time_s", k)] for k in own_epochs},
                   **changes)
