"""Scoring GNSS outages on the real recordings against the receiver's held-out RTK fixes.

Shared by ``bench_drive.py`` and ``bench_walk.py``.  An outage removes every GNSS epoch in a
window; the solution's antenna position (IMU position plus the rotated lever arm, linear
between the IMU epochs around each GNSS epoch) is compared with the withheld fixes
(quality 1) inside it.  Per outage: the largest horizontal error, forward and smoothed, and
the RMS of the north and east errors over their sigmas; per run: the share of GNSS
observations the filter rejected.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "docs" / "user-guide" / "examples"
#: Where the example run files expect the shared data (checkout/../shared/data).
SHARED_DATA = ROOT.parent / "shared" / "data"


@dataclass
class Score:
    """One processed run with outages."""

    label: str
    outages: list
    fwd_max: np.ndarray        # (k,) largest horizontal error per outage, forward (m)
    smo_max: np.ndarray        # (k,) the same, smoothed
    fwd_z: np.ndarray          # (k,) RMS of N/E error over sigma, forward
    smo_z: np.ndarray
    fwd_z_pooled: float        # over every withheld epoch of every outage
    smo_z_pooled: float
    pos_rejected: tuple        # (rejected, used) GNSS positions
    vel_rejected: tuple        # (rejected, used) GNSS velocities, (0, 0) without
    wall_s: float
    summary: dict


def antenna_errors(traj, gnss, t0: float, t1: float):
    """NED error (m) of the antenna and the trajectory's NED sigma at the RTK fixes inside
    ``(t0, t1)``."""
    from gino.earth import C_en, ecef_to_llh, llh_to_ecef, ned_error
    from gino.types import Q_FIX
    m = (gnss.time_s > t0) & (gnss.time_s < t1) & (gnss.quality == Q_FIX)
    t = gnss.time_s[m]
    k = np.clip(np.searchsorted(traj.time_s, t), 1, len(traj) - 1)
    w = ((t - traj.time_s[k - 1]) / (traj.time_s[k] - traj.time_s[k - 1]))[:, None]
    ant = []
    for j in (k - 1, k):
        lever_n = Rotation.from_quat(traj.q_nb[j]).apply(np.array(gnss.lever_arm_b, float))
        ant.append(llh_to_ecef(traj.llh[j]) + np.einsum(
            "nij,nj->ni", C_en(traj.llh[j, 0], traj.llh[j, 1]), lever_n))
    e = ned_error(ecef_to_llh((1.0 - w) * ant[0] + w * ant[1]), gnss.llh[m])
    sd = (1.0 - w) * traj.sd_ned_m[k - 1] + w * traj.sd_ned_m[k]
    return e, sd


def windows(t_first: float, starts_s, length_s: float) -> list[list[float]]:
    """Outage windows ``[start, start + length]`` at ``starts_s`` after ``t_first``."""
    return [[float(t_first + s), float(t_first + s + length_s)] for s in starts_s]


def first_gnss_s(run) -> float:
    from gino import io as gio
    return float(gio.read_gnss(run)[0].time_s[0])


def score(run, outages, label: str) -> Score:
    """Process ``run`` (a :class:`gino.runfile.RunConfig`) with GNSS removed in
    ``outages`` and score it."""
    from gino.pipeline import process
    run = run.updated({"processing": {"gnss_outages": outages}})
    tic = time.perf_counter()
    result, inputs = process(run)
    wall = time.perf_counter() - tic
    gnss = inputs.gnss_all[0]
    forward = result.forward or result.trajectory
    if len(forward) != len(result.trajectory):
        # a smoothed run keeps its forward solution once a second (Result.forward); the
        # forward filter at every epoch is the same run without the smoother
        forward = process(run.updated({"processing": {"smoother": False}}))[0].trajectory
    per = {name: ([], []) for name in ("fwd", "smo")}
    pooled = {name: [] for name in ("fwd", "smo")}
    for a, b in outages:
        for name, traj in (("fwd", forward), ("smo", result.trajectory)):
            e, sd = antenna_errors(traj, gnss, a, b)
            z = e[:, :2] / sd[:, :2]
            per[name][0].append(float(np.hypot(e[:, 0], e[:, 1]).max()))
            per[name][1].append(float(np.sqrt(np.mean(z ** 2))))
            pooled[name].append(z)

    def rejected(kind):
        inn = result.innovations.get(kind)
        return (0, 0) if inn is None else (int((~inn.accepted).sum()), len(inn.time_s))

    def rms(zs):
        return float(np.sqrt(np.mean(np.concatenate(zs) ** 2)))

    return Score(label, outages, np.array(per["fwd"][0]), np.array(per["smo"][0]),
                 np.array(per["fwd"][1]), np.array(per["smo"][1]), rms(pooled["fwd"]),
                 rms(pooled["smo"]), rejected("gnss_pos"), rejected("gnss_vel"), wall,
                 result.summary)


def share(pair) -> str:
    n_rej, n = pair
    return "—" if n == 0 else f"{n_rej}/{n} ({100.0 * n_rej / n:.1f} %)"


def table(scores: list[Score], t_first: float, peer: dict | None = None) -> str:
    """The outage table: forward and smoothed maxima per outage, the rejections and the
    RMS error/sigma pooled over the outages."""
    starts = " / ".join(f"{a - t_first:.0f}" for a, _ in scores[0].outages)
    lines = [f"Outages (s after the first GNSS epoch, each {scores[0].outages[0][1] - scores[0].outages[0][0]:.0f} s): {starts}",
             "",
             "| set-up | forward max H [m] | smoothed max H [m] | GNSS positions rejected "
             "| velocities rejected | error/σ forward, smoothed |",
             "|---|---|---|---|---|---|"]
    for name, maxima in (peer or {}).items():
        lines.append(f"| {name} | {' / '.join(f'{v:g}' for v in maxima)} | — | none (no gate) "
                     f"| — | — |")
    for s in scores:
        lines.append(f"| {s.label} | {' / '.join(f'{v:.1f}' for v in s.fwd_max)} | "
                     f"{' / '.join(f'{v:.2f}' for v in s.smo_max)} | {share(s.pos_rejected)} | "
                     f"{share(s.vel_rejected)} | {s.fwd_z_pooled:.2f}, {s.smo_z_pooled:.2f} |")
    return "\n".join(lines)


def scan(run, t_first: float, first_s: float, last_s: float, every_s: float, length_s: float,
         spacing_s: float, label: str, threshold_m: float) -> str:
    """Outages of ``length_s`` starting every ``every_s`` from ``first_s`` to ``last_s``
    (s after ``t_first``), ``spacing_s`` apart within one run; one summary line (with the
    count of outages whose smoothed maximum exceeds ``threshold_m``)."""
    rows = []
    rej = []
    for shift in np.arange(0.0, spacing_s, every_s):
        starts = np.arange(first_s + shift, last_s, spacing_s)
        s = score(run, windows(t_first, starts, length_s), label)
        rej.append(100.0 * s.pos_rejected[0] / max(s.pos_rejected[1], 1))
        rows += list(zip(starts, s.fwd_max, s.smo_max, s.fwd_z, s.smo_z))
    a = np.array(sorted(rows))
    worst = a[np.argsort(a[:, 2])[-3:][::-1]]
    return (f"| {label} | {len(a)} | {np.median(a[:, 1]):.1f} / {a[:, 1].max():.1f} | "
            f"{np.median(a[:, 2]):.2f} / {a[:, 2].max():.2f} | "
            f"{int((a[:, 2] > threshold_m).sum())} ({', '.join(f'{t:.0f}' for t in worst[:, 0])}) | "
            f"{min(rej):.1f}–{max(rej):.1f} % |")


def scan_header(threshold_m: float) -> str:
    return ("| set-up | outages | forward max H median / worst [m] | smoothed max H median / "
            f"worst [m] | smoothed above {threshold_m:g} m (worst starts, s) | GNSS positions "
            "rejected |\n|---|---|---|---|---|---|")
