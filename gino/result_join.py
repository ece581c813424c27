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

from .result import InnovationSeries, Result, solution_statistics
from .types import Trajectory

#: The arrays of a :class:`Trajectory`, in the order of its fields.
_TRAJECTORY_ARRAYS = ("time_s", "llh", "vel_n", "q_nb", "sd_ned_m", "sd_vel_ned_mps",
                      "sd_rpy_rad", "cov")
_INNOVATION_ARRAYS = ("time_s", "value", "sd", "accepted")


def _series_kept(parts: list[Result]) -> list[str]:
    """The series every piece has at its epochs (a piece too short for a series' epochs
    lacks it or has it at others)."""
    return [k for k in parts[0].series
            if all(k in p.series and np.shape(p.series[k])[:1] == p.series_epochs(k).shape
                   for p in parts)]


def _arrays(res: Result, trajectories, series, own_epochs) -> dict:
    """The arrays of one piece, by a key naming where each goes in the joined result."""
    out = {}
    for name in trajectories:
        traj = getattr(res, name)
        out.update({(name, f): getattr(traj, f) for f in _TRAJECTORY_ARRAYS})
    for name, s in res.innovations.items():
        out.update({("innovations", name, f): getattr(s, f) for f in _INNOVATION_ARRAYS})
    for k in series:
        out[("series", k)] = res.series[k]
        if k in own_epochs:
            out[("series_time_s", k)] = res.series_epochs(k)
    return out


def _drained(pieces: list[dict], key):
    """The pieces' arrays under ``key`` joined, each let go once copied; None when a piece
    that has the key holds None there (a sigma or covariance not every piece has)."""
    values = [w.pop(key) for w in pieces if key in w]
    return None if any(v is None for v in values) else np.concatenate(values)


def _adds_up(key: str) -> bool:
    """Whether a summary figure of the pieces adds up over them: counts and times."""
    return key.startswith("n_") or key.endswith("_time_s") or key.endswith("iterations")


def join_summaries(parts: list[Result]) -> dict:
    """The summary of the joined pieces: the first piece's, with the counts and times
    (:func:`_adds_up`; a dict of counts key by key) added up over the pieces and every
    piece's warnings, once each.  Other figures (an engine's estimates, its settings) are
    the first piece's.  :func:`join` then states the figures that follow from the joined
    solution again (:func:`gino.result.solution_statistics`): added up over overlapping
    windows they would count the overlaps twice, and medians do not add up."""
    out = dict(parts[0].summary)
    for p in parts[1:]:
        for k, v in p.summary.items():
            old = out.get(k)
            if k == "warnings":
                out[k] = list(dict.fromkeys([*(old or []), *v]))
            elif not _adds_up(k) or isinstance(v, bool):
                continue
            elif isinstance(v, int) and isinstance(old, int):
                out[k] = old + v
            elif isinstance(v, (int, float)) and isinstance(old, (int, float)):
                out[k] = round(old + v, 6)          # times: no 1.2650000000000001
            elif isinstance(v, dict) and isinstance(old, dict):
                out[k] = {c: old.get(c, 0) + v.get(c, 0) for c in dict.fromkeys([*old, *v])}
    return out


def _restated(summary: dict, res: Result) -> dict:
    """``summary`` with the figures of :func:`gino.result.solution_statistics` and the
    counts of the joined observations it holds stated from the joined result."""
    out = dict(summary)
    out.update({k: v for k, v in solution_statistics(res.trajectory, res.outliers).items()
                if k in summary})
    if "n_rejected" in summary:
        out["n_rejected"] = len(res.outliers)
    if "n_antenna_attitudes" in summary and "attitude" in res.innovations:
        out["n_antenna_attitudes"] = len(res.innovations["attitude"].time_s)
    return out


def join(parts: list[Result], **changes) -> Result:
    """One result from the results of consecutive pieces of a run (``parts``, which this
    empties).

    The trajectory is joined, and the forward and backward ones when every piece has
    them; a trajectory's sigmas and covariance when every piece has them.  Innovation
    series are joined by name over the pieces that have them, series when every piece has
    them at its epochs; outliers are put one after the other; the summaries as
    :func:`join_summaries` says, with the figures ``changes["summary"]`` adds.  The other
    fields are the first piece's, except those ``changes`` gives (the ``initial`` state).
    """
    first = parts[0]
    changes["summary"] = {**join_summaries(parts), **changes.get("summary", {})}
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
    own_epochs = [k for k in series if any(k in p.series_time_s for p in parts)]
    outliers = tuple(o for p in parts for o in p.outliers)
    skeleton = replace(first, trajectory=None, forward=None, backward=None, innovations={},
                       series={}, series_time_s={})
    pieces = [_arrays(p, trajectories, series, own_epochs) for p in parts]
    del first
    parts.clear()
    keys = list(dict.fromkeys(k for w in pieces for k in w))
    joined = {key: _drained(pieces, key) for key in keys}
    traj = {n: Trajectory(**{f: joined[(n, f)] for f in _TRAJECTORY_ARRAYS}, name=name)
            for n, name in trajectories.items()}
    innovations = {name: InnovationSeries(*(joined[("innovations", name, f)]
                                            for f in _INNOVATION_ARRAYS), c)
                   for name, c in components.items()}
    res = replace(skeleton, trajectory=traj["trajectory"], forward=traj.get("forward"),
                  backward=traj.get("backward"), outliers=outliers, innovations=innovations,
                  series={k: joined[("series", k)] for k in series},
                  series_time_s={k: joined[("series_time_s", k)] for k in own_epochs},
                  **changes)
    return replace(res, summary=_restated(res.summary, res))
