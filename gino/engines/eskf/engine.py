"""The ``eskf`` engine's options, its forward pass over the whole record and ``run`` (the
package docstring of :mod:`gino.engines.eskf` describes the engine)."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ...earth import C_en
from ...estimation.dense import packed_diagonal, packed_size, unpacked
from ...mechanization import initial_ecef
from ...errors import InputError
from ...progress import check_stop, report, sub_progress
from ...settings import Choice, declare, setting
from ...result import InnovationSeries, Outlier, Result, forward_epochs
from ...types import Trajectory
from . import measurements as meas
from ..consider import ConsiderOptions, consider_variance
from .bundles import (Epochs, FilterState, Increments, Innovations, Nodes, Schedule,
                      Tuning)
from .kernels import (I_NODE, STAT_NIS, ecef_to_navigation, forward_chunk, ned_difference,
                      sigma9)
from .model import BA, BG, StateLayout, state_layout
from .smoother import rts, smooth_epochs
from ..options import ATTITUDE_ANTENNAS, AntennaAttitudeOption, SmootherOption
from ..vehicles import VEHICLES, apply_profile


#: Covariance propagation block (s): the error dynamics are linearised once per block
#: (observations end a block early; 0.1, 0.2 and 0.5 s give the same peer-benchmark errors).
BLOCK_S = 0.5
#: Longest interval between two smoother nodes (s).
NODE_SPACING_S = 1.0
#: Rate of ZUPT/ZARU observations inside static windows and of NHC observations (Hz).
ZUPT_RATE_HZ = 5.0
NHC_RATE_HZ = 2.0
#: Static-window detection for ZUPT: a long variance window and a threshold close to the
#: noise floor, because a smooth stop shows almost no extra variance in its last metres
#: (the preprocessing defaults, meant for alignment, let those in).
STATIC_DETECTION = dict(window_s=2.0, threshold_factor=2.0, margin_s=0.5)
#: Consecutive rejections of one observation type after which the next is accepted.
MAX_REJECT = 10
#: IMU epochs per compiled call of the forward pass and the output conversion, and nodes
#: per call of the smoother: the progress and cancel granularity (a few tens of ms each).
CHUNK = 20_000
NODE_CHUNK = 500
#: Heading sigma used when the alignment could not determine the heading (rad).
UNKNOWN_HEADING_SD = math.pi / 2


def noise_array(model, time_drift_s_sqrth: float = 0.0) -> np.ndarray:
    """The noise array of the kernels (indexed by ``model.N_*``) from an ImuErrorModel.

    White rate and specific-force densities squared, bias driving densities, 1/tau of the
    biases and the time-delay random walk density (from its growth per sqrt(hour)).  A
    first-order Gauss-Markov bias of steady sigma ``s`` and time ``tau`` has the driving
    density ``2 s^2 / tau``; an infinite ``tau`` makes it a random walk whose sigma grows
    by ``s`` per hour.
    """
    out = []
    for s, tau in ((model.gyro_bias_instability_rps, model.gyro_bias_corr_time_s),
                   (model.accel_bias_instability_mps2, model.accel_bias_corr_time_s)):
        if math.isinf(tau):
            out.append((s * s / 3600.0, 0.0))
        else:
            out.append((2.0 * s * s / tau, 1.0 / tau))
    (qbg, itg), (qba, ita) = out
    return np.array([model.gyro_arw_rad_sqrts ** 2, model.accel_vrw_mps_sqrts ** 2,
                     qbg, qba, itg, ita, time_drift_s_sqrth ** 2 / 3600.0])


@declare("processing")
class EskfOptions(ConsiderOptions, AntennaAttitudeOption, SmootherOption):
    """``[processing]`` keys of engine ``eskf``."""

    vehicle: str = setting("none", choices=VEHICLES, label="Vehicle",
                           help="the carrier, whose constraints (NHC with its boresight, ZUPT "
                                "and ZARU at stops) and their sigmas the filter uses where "
                                "this table sets nothing (gino.engines.vehicles); none: only "
                                "the keys given")
    states: int = setting(21, choices=(15, 21), label="Navigation and sensor states",
                          help="15: position, velocity, attitude, gyro and accelerometer "
                               "biases; 21: also their scale factors. The time offset (1), "
                               "the NHC boresight (2) and its pitch compliance (1) add their "
                               "own when they are estimated (the run report counts them all)")
    zupt: bool = setting(False, label="Zero-velocity updates",
                         help="zero velocity in the static windows (the run's [static] "
                              "windows and the stops found in the IMU record)")
    zaru: bool = setting(True, needs={"zupt": True}, label="Zero angular-rate updates",
                         help="with ZUPT, zero angular rate in the same windows")
    zupt_sd_mps: float = setting(0.01, unit="m/s", lo=0.0, hi=10.0, lo_open=True,
                                 needs={"zupt": True}, advanced=True, label="ZUPT sigma",
                                 help="sigma of a zero-velocity observation")
    nhc: bool = setting(False, label="Non-holonomic constraint",
                        help="a land vehicle does not move sideways or vertically in its "
                             "own frame")
    nhc_sd_mps: float = setting(0.1, unit="m/s", lo=0.0, hi=10.0, lo_open=True,
                                needs={"nhc": True}, advanced=True, label="NHC sigma",
                                help="sigma of the lateral and vertical velocity")
    outlier_test: str = setting("chi2", choices=("none", "chi2"), label="Outlier test",
                                help="chi2: chi-square test of each observation's "
                                     "innovation; rejected ones are reported")
    outlier_alpha: float = setting(1e-4, lo=0.0, hi=1.0, lo_open=True, hi_open=True,
                                   needs={"outlier_test": "chi2"}, advanced=True,
                                   label="Significance level",
                                   help="probability of rejecting a good observation")
    gating_chi2: float | None = setting(None, lo=0.0, hi=1.0e6, lo_open=True,
                                        needs={"outlier_test": "chi2"}, advanced=True,
                                        label="Chi-square gate",
                                        help="a fixed gate on the normalised innovation "
                                             "squared instead of the one of the "
                                             "significance level")
    gnss_velocity: bool = setting(False, label="GNSS velocity",
                                  help="use the GNSS velocity when the file has it")
    gnss_velocity_latency_s: float = setting(
        0.0, unit="s", lo=-1.0, hi=1.0, lo_open=True, hi_open=True,
        needs={"gnss_velocity": True}, label="GNSS velocity latency",
        help="how long the receiver's velocities lag its positions (gino sync --against "
             "both; a u-blox receiver: about 0.13 s)")
    estimate_time_offset: bool = setting(
        False, label="Estimate the time offset",
        help="estimate the GNSS-IMU time offset left after [imu] time_offset_s as a filter "
             "state (a random walk); the summary reports it as gnss_time_delay_s")
    time_offset_sd_s: float = setting(0.05, unit="s", lo=0.0, hi=10.0, lo_open=True,
                                      needs={"estimate_time_offset": True}, advanced=True,
                                      label="Time offset sigma",
                                      help="prior sigma of that residual offset")
    time_offset_drift_s_sqrth: float = setting(
        0.01, unit="s/sqrt(h)", lo=0.0, hi=10.0, needs={"estimate_time_offset": True},
        advanced=True, label="Time offset drift",
        help="random walk of the offset (the two clocks drifting apart)")
    estimate_noise: bool = setting(
        False, label="Estimate the noise model",
        help="choose the IMU white noises, bias instabilities and correlation times, factors "
             "on the GNSS sigmas and the NHC sigma by maximum likelihood over the filter's "
             "innovations, inside the grade's ranges; the summary says what changed")
    nhc_boresight: bool = setting(False, needs={"nhc": True}, label="Estimate the NHC boresight",
                                  help="estimate the pitch and yaw of the IMU in the vehicle, "
                                       "whose frame the non-holonomic constraint holds in")
    nhc_boresight_sd_deg: float = setting(1.0, unit="deg", lo=0.0, hi=30.0, lo_open=True,
                                          needs={"nhc_boresight": True}, advanced=True,
                                          label="Boresight sigma",
                                          help="prior sigma of the NHC boresight")
    nhc_pitch_compliance: bool = setting(
        False, needs={"nhc_boresight": True}, label="Estimate the pitch compliance",
        help="estimate how far the body pitches on its suspension per m/s^2 of forward "
             "acceleration (squat and dive), which tilts the frame the NHC holds in")
    nhc_pitch_compliance_sd_deg_mps2: float = setting(
        0.5, unit="deg/(m/s^2)", lo=0.0, hi=10.0, lo_open=True,
        needs={"nhc_pitch_compliance": True}, advanced=True, label="Pitch compliance sigma",
        help="prior sigma of the pitch compliance")


ENGINE = Choice("eskf", "Error-state Kalman filter and smoother",
                "a 15- or 21-state error-state filter with an RTS smoother, ZUPT and NHC: the "
                "usual choice, for one to three antennas", EskfOptions,
                facts={"min_antennas": 1})
NAME = ENGINE.name

def layout_for(opts: EskfOptions) -> StateLayout:
    """The error-state layout the options ask for."""
    boresight = opts.nhc and opts.nhc_boresight
    return state_layout(opts.states == 21, opts.estimate_time_offset, boresight,
                        boresight and opts.nhc_pitch_compliance)


def _static_windows(inputs, enabled: bool):
    windows = list(inputs.static_windows)
    if enabled:
        from ...preprocess.static import detect_static_windows, merge_windows
        windows = merge_windows(windows + detect_static_windows(inputs.imu, **STATIC_DETECTION))
    return windows


def _gnss_parts(inputs, opts):
    """Antenna positions, or with three antennas their joint position and attitude."""
    if opts.use_antenna_attitude and len(inputs.gnss) >= ATTITUDE_ANTENNAS:
        from ...alignment import three_antenna_attitude
        att = three_antenna_attitude(inputs.gnss)
        return meas.antenna_parts(inputs.gnss, att)
    return meas.gnss_parts(inputs.gnss, opts.gnss_velocity, opts.gnss_velocity_latency_s)


def schedule_for(inputs, opts, t0: float, t1: float) -> meas.Schedule:
    """All observations of a run inside ``(t0, t1]``."""
    imu = inputs.imu
    windows = _static_windows(inputs, opts.zupt)
    parts = _gnss_parts(inputs, opts)
    if opts.zupt and windows:
        gyro, _ = imu.rates()
        parts += meas.static_parts(imu.time_s, gyro, windows, ZUPT_RATE_HZ, opts.zupt_sd_mps,
                                   inputs.error_model.gyro_arw_rad_sqrts, opts.zaru)
    if opts.nhc:
        force = imu.rates()[1] if layout_for(opts).nc >= 0 else None
        parts += meas.nhc_parts(imu.time_s, windows, NHC_RATE_HZ, opts.nhc_sd_mps, force)
    parts = [(tt[(tt > t0) & (tt <= t1)], kind, pay[(tt > t0) & (tt <= t1)], src)
             for tt, kind, pay, src in parts]
    alpha = None if opts.outlier_test == "none" else opts.outlier_alpha
    sched = meas.build_schedule(parts, alpha)
    if opts.gating_chi2 is not None and alpha is not None:
        sched.gate[sched.gate > 0] = opts.gating_chi2
    return sched


def initial_covariance(initial, model, lay: StateLayout, opts: EskfOptions | None = None
                       ) -> np.ndarray:
    """P0 in ECEF from the alignment sigmas (NED), the IMU error model and, for the time
    delay, the NHC boresight and its pitch compliance, the prior sigmas of ``opts``."""
    nx = lay.nx
    lat, lon = initial.llh[0], initial.llh[1]
    Cen = C_en(lat, lon)
    sd_att = np.array(initial.sd_rpy_rad, dtype=float)
    if not np.isfinite(sd_att[2]):
        sd_att[2] = UNKNOWN_HEADING_SD
    P = np.zeros((nx, nx))
    for i, sd in enumerate((initial.sd_ned_m, initial.sd_vel_ned_mps, sd_att)):
        P[3 * i:3 * i + 3, 3 * i:3 * i + 3] = Cen @ np.diag(np.asarray(sd) ** 2) @ Cen.T
    # states that no sigma constrains would make the smoother's solves singular
    floor = np.zeros(nx)
    floor[:BG] = [1e-6] * 6 + [1e-9] * 3
    blocks = [(BG, 3, model.gyro_bias_rps, 1e-14), (BA, 3, model.accel_bias_mps2, 1e-12),
              (lay.sg, 3, model.gyro_scale, 1e-12), (lay.sa, 3, model.accel_scale, 1e-12)]
    if opts is not None:
        blocks += [(lay.td, 1, opts.time_offset_sd_s, 1e-12),
                   (lay.nb, 2, math.radians(opts.nhc_boresight_sd_deg), 1e-12),
                   (lay.nc, 1, math.radians(opts.nhc_pitch_compliance_sd_deg_mps2), 1e-12)]
    for slot, size, sd, low in blocks:
        if slot >= 0:
            P[slot:slot + size, slot:slot + size] = np.diag(
                np.broadcast_to(np.asarray(sd, float), (size,)) ** 2)
            floor[slot:slot + size] = low
    d = np.diag(P).copy()
    P[np.diag_indices(nx)] = np.maximum(d, floor)
    return P


def _trajectory_in_place(time_s, sol: Epochs, name, consider, should_stop) -> Trajectory:
    """The trajectory of the ECEF solution ``sol``, converted in its own arrays (``sol``
    holds the navigation values afterwards: the caller lets it go)."""
    n = time_s.size
    for a in range(0, n, CHUNK):
        check_stop(should_stop)
        b = min(n, a + CHUNK)
        ecef_to_navigation(sol.r[a:b], sol.v[a:b], sol.q[a:b], sol.sig[:, a:b], consider,
                           sol.r[a:b], sol.v[a:b], sol.q[a:b], sol.sig[:, a:b])
    return Trajectory(time_s, sol.r, sol.v, sol.q, sd_ned_m=sol.sig[0],
                      sd_vel_ned_mps=sol.sig[1], sd_rpy_rad=sol.sig[2], name=name)


def _innovations(sched, inn_val, inn_sd, inn_ok, used) -> dict:
    out = {}
    for kind, name in enumerate(meas.TYPE_NAMES):
        sel = (sched.kind == kind) & used
        if not sel.any():
            continue
        m = int(meas.TYPE_DIMS[kind])
        out[name] = InnovationSeries(sched.time_s[sel], inn_val[sel, :m], inn_sd[sel, :m],
                                     inn_ok[sel].copy(), meas.COMPONENTS[kind])
    return out


def _outliers(sched, inn_nis, inn_ok, used) -> tuple:
    rows = np.flatnonzero(used & ~inn_ok)
    return tuple(Outlier(float(sched.time_s[i]), sched.source[i], "all",
                         float(inn_nis[i]), "chi2") for i in rows)


def _blocks(lay: StateLayout) -> tuple:
    """``(series name, slot, size)`` of the non-navigation state blocks of ``lay``."""
    blocks = (("gyro_bias_rps", BG, 3), ("accel_bias_mps2", BA, 3),
              ("gyro_scale", lay.sg, 3), ("accel_scale", lay.sa, 3),
              ("gnss_time_delay_s", lay.td, 1), ("nhc_boresight_rad", lay.nb, 2),
              ("nhc_pitch_compliance_rad_mps2", lay.nc, 1))
    return tuple(b for b in blocks if b[1] >= 0)


def _state_series(errors: np.ndarray, node_sd: np.ndarray, fp: "ForwardPass",
                  rows: slice = slice(None)) -> dict:
    """Series of the non-navigation states at the IMU epochs ``rows`` and, for those that
    vary (not the scale factors: their sigma only shrinks), their 1-sigma ``sd_<name>``,
    held from one node to the next.  ``errors`` (m, nx - BG) holds state ``BG + i`` in
    column ``i`` at those epochs; ``node_sd`` (nodes, nx) is the 1-sigma at the nodes, of
    which only the columns of the series are spread to the epochs, one small array
    each."""
    lay = fp.lay
    node = _node_of_epochs(fp, rows)
    out = {}
    for name, slot, size in _blocks(lay):
        out[name] = errors[:, slot - BG:slot - BG + size]
        if slot not in (lay.sg, lay.sa):
            out["sd_" + name] = node_sd[:, slot:slot + size][node]
    return out


def _node_of_epochs(fp, rows: slice = slice(None)) -> np.ndarray:
    """Index of the node at or before each IMU epoch of ``rows`` (node 0 is epoch 0, one
    node per epoch at most)."""
    epochs = np.arange(*rows.indices(fp.t.size))
    return np.searchsorted(fp.node_k[:fp.n_nodes], epochs, side="right") - 1


def _estimates(err: np.ndarray, P: np.ndarray, lay: StateLayout) -> dict:
    """The time delay, the NHC boresight (pitch and yaw of the IMU body frame in the
    vehicle frame) and its pitch compliance at the last epoch, with their 1-sigma (for a
    constant the forward filter's last value uses all the data)."""
    out = {}
    if lay.td >= 0:
        out["gnss_time_delay_s"] = round(float(err[lay.td]), 5)
        out["gnss_time_delay_sd_s"] = round(math.sqrt(P[lay.td, lay.td]), 5)
    if lay.nb >= 0:
        # the state rotates the body into the vehicle frame; reported is the IMU's mounting
        # in the vehicle, its opposite (as [imu] sensor_to_body_rpy_deg would correct it)
        sd = np.sqrt(np.diag(P)[lay.nb:lay.nb + 2])
        out["nhc_boresight_deg"] = [round(-math.degrees(v), 4) for v in err[lay.nb:lay.nb + 2]]
        out["nhc_boresight_sd_deg"] = [round(math.degrees(v), 4) for v in sd]
    if lay.nc >= 0:
        # likewise the body's pitch on its suspension per m/s^2 of forward acceleration
        out["nhc_pitch_compliance_deg_mps2"] = round(-math.degrees(err[lay.nc]), 4)
        out["nhc_pitch_compliance_sd_deg_mps2"] = round(math.degrees(math.sqrt(
            P[lay.nc, lay.nc])), 4)
    return out


@dataclass(eq=False)
class ForwardPass:
    """Everything the forward filter leaves for the smoother and the report.

    ``out_*`` are the nominal ECEF position, velocity, ``q_eb`` of every IMU epoch ``t``
    and the 1-sigma of every epoch, or of the forward trajectory's when the smoother runs
    (the arrays of :class:`.bundles.Epochs`); ``node_*`` the smoother's
    nodes (:mod:`.kernels`);
    ``inn_*`` per schedule row the innovation, its sigma, acceptance, statistics
    (``STAT_NIS``, ``STAT_LOGDET``) and the IMU epoch it was applied at (-1: not used).
    """

    lay: StateLayout
    sched: meas.Schedule
    t: np.ndarray
    dtheta: np.ndarray
    dvel: np.ndarray
    scale: np.ndarray
    out_r: np.ndarray
    out_v: np.ndarray
    out_q: np.ndarray
    out_sig: np.ndarray
    node_k: np.ndarray
    node_Ppred: np.ndarray
    node_Ppost: np.ndarray
    node_Phi: np.ndarray
    node_delta: np.ndarray
    node_err: np.ndarray
    n_nodes: int
    inn_val: np.ndarray
    inn_sd: np.ndarray
    inn_ok: np.ndarray
    inn_stat: np.ndarray
    inn_k: np.ndarray

    @property
    def used(self) -> np.ndarray:
        return self.inn_k >= 0

    def increments(self) -> Increments:
        return Increments(self.t, self.dtheta, self.dvel)

    def epochs(self) -> Epochs:
        return Epochs(self.out_r, self.out_v, self.out_q, self.out_sig)

    def nodes(self) -> Nodes:
        return Nodes(self.node_k, self.node_Ppred, self.node_Ppost, self.node_Phi,
                     self.node_delta, self.node_err)

    def release_covariances(self) -> None:
        """Let the nodes' covariances and transitions go once the RTS pass has used them
        (``nodes()`` then holds empty ones; the epochs' smoothing reads none)."""
        self.node_Ppred = self.node_Ppost = np.empty((0,) + self.node_Ppost.shape[1:])
        self.node_Phi = np.empty((0,) + self.node_Phi.shape[1:])

    def take_solution(self) -> Epochs:
        """The forward solution, which this pass lets go (it becomes the forward trajectory
        in place, :func:`_trajectory_in_place`)."""
        sol = self.epochs()
        self.out_r = self.out_v = self.out_q = self.out_sig = None
        return sol

    def innovation_arrays(self) -> Innovations:
        return Innovations(self.inn_val, self.inn_sd, self.inn_ok, self.inn_stat, self.inn_k)


def forward_pass(inputs, initial, opts: EskfOptions, progress=None, should_stop=None,
                 weight: float = 0.95) -> ForwardPass:
    """The forward filter over the whole record; progress runs from 0 to ``weight``."""
    lay = layout_for(opts)
    nx = lay.nx
    imu = inputs.imu
    i0 = int(np.searchsorted(imu.time_s, initial.time_s - 1e-6))
    if i0 >= len(imu) - 1:
        raise InputError(f"the initial state at t = {initial.time_s:.3f} s leaves fewer than "
                         f"two IMU samples (the IMU ends at {imu.time_s[-1]:.3f} s)")
    if initial.time_s < imu.time_s[0] - float(imu.dt_s[0]):
        raise InputError(f"the initial state at t = {initial.time_s:.3f} s is before the IMU "
                         f"record, which starts at {imu.time_s[0]:.3f} s")
    if i0 > 0:
        imu = imu.select(slice(i0, None))
    t = imu.time_s
    n = t.size
    dtheta, dvel = imu.increments()
    dtheta = np.ascontiguousarray(dtheta)
    dvel = np.ascontiguousarray(dvel)
    model = inputs.error_model
    noise = noise_array(model, opts.time_offset_drift_s_sqrth)

    sched = schedule_for(inputs, opts, t[0], t[-1])
    m_t = np.ascontiguousarray(sched.time_s)
    m_kind = np.ascontiguousarray(sched.kind)
    m_pay = np.ascontiguousarray(sched.payload)
    m_gate = np.ascontiguousarray(sched.gate)
    epochs = np.unique(np.searchsorted(t, m_t - 1e-9))
    n_nodes_max = epochs.size + int((t[-1] - t[0]) / NODE_SPACING_S) + 3

    # nominal state and filter state
    nav = np.concatenate(initial_ecef(initial))
    # the filter starts at the first IMU epoch at or after the initial state's epoch
    nav[0:3] += nav[3:6] * (t[0] - initial.time_s)
    err = np.zeros(nx)
    prev = np.zeros(6)
    P = initial_covariance(initial, model, lay, opts)
    scale = np.sqrt(np.diag(P))
    Phi_chain = np.eye(nx)
    blk = np.zeros(6)
    ist = np.zeros(4, np.int64)
    fst = np.array([t[0], 0.0])
    block_len = max(1, int(round(BLOCK_S * imu.rate_hz)))
    # the smoother's sigma comes from its nodes: a smoothed run keeps the forward one at
    # the forward trajectory's epochs only
    sig_step = forward_epochs(t).step if opts.smoother else 1

    n_m = m_t.size
    fp = ForwardPass(
        lay=lay, sched=sched, t=t, dtheta=dtheta, dvel=dvel, scale=scale,
        out_r=np.empty((n, 3)), out_v=np.empty((n, 3)), out_q=np.empty((n, 4)),
        out_sig=np.empty((3, len(range(0, n, sig_step)), 3)), node_k=np.zeros(n_nodes_max, np.int64),
        node_Ppred=np.empty((n_nodes_max, packed_size(nx))),
        node_Ppost=np.empty((n_nodes_max, packed_size(nx))),
        node_Phi=np.empty((n_nodes_max, nx, nx)), node_delta=np.zeros((n_nodes_max, nx)),
        node_err=np.zeros((n_nodes_max, nx)), n_nodes=0, inn_val=np.zeros((n_m, 3)),
        inn_sd=np.ones((n_m, 3)), inn_ok=np.ones(n_m, bool), inn_stat=np.zeros((n_m, 2)),
        inn_k=np.full(n_m, -1, np.int64))
    reject_run = np.zeros(len(meas.TYPE_NAMES), np.int64)

    fp.out_r[0], fp.out_v[0], fp.out_q[0] = nav[0:3], nav[3:6], nav[6:10]
    sig = sigma9(P, nav[0:3])
    fp.out_sig[:, 0] = sig.reshape(3, 3)
    fp.node_Ppred[0] = fp.node_Ppost[0] = P[np.triu_indices(nx)]
    fp.node_Phi[0] = np.eye(nx)
    ist[I_NODE] = 1
    state = FilterState(nav, err, prev, P, Phi_chain, blk, ist, fst, reject_run, sig)
    tuning = Tuning(noise, lay, block_len, NODE_SPACING_S, MAX_REJECT, sig_step)
    schedule = Schedule(m_t, m_kind, m_pay, m_gate)
    imu, epochs, nodes, inn = fp.increments(), fp.epochs(), fp.nodes(), fp.innovation_arrays()
    for k0 in range(1, n, CHUNK):
        check_stop(should_stop)
        report(progress, weight * k0 / n, "forward filter")
        forward_chunk(k0, min(n, k0 + CHUNK), imu, state, tuning, schedule, epochs, nodes,
                      inn)
    fp.n_nodes = int(ist[I_NODE])
    return fp


def _smoothed(fp: ForwardPass, consider, should_stop):
    """The RTS pass over the nodes and the smoothed solution at every epoch: the smoothed
    trajectory, the forward trajectory at the epochs :func:`gino.result.forward_epochs`,
    the separation (n, 3) of the two (NED, m), the smoothed non-navigation states
    (m, nx - BG) at the forward trajectory's epochs (:func:`_state_series`) and their
    1-sigma at the nodes (nodes, nx).

    Memory: the RTS pass keeps of the smoothed covariances only their sigmas, and after it
    only the nodes' corrections and nominal states stay of what the forward pass stored
    there; the epochs are smoothed ``NODE_CHUNK`` node intervals at a time into small ECEF
    buffers, and each piece of the forward solution, once the forward trajectory's epochs
    in it are converted and the separation is taken, is overwritten by the smoothed
    trajectory (the forward pass kept its sigma at the forward trajectory's epochs only):
    beside the forward solution's arrays only the smoothed sigma and the separation are
    allocated at the full rate, once the nodes' covariances are let go.
    """
    lay, n_nodes, node_k = fp.lay, fp.n_nodes, fp.node_k
    n, nx = fp.t.size, lay.nx
    dxs, sig_nodes, var_nodes = rts(fp.node_Ppred, fp.node_Ppost, fp.node_Phi, fp.node_delta,
                                    n_nodes, fp.scale, fp.out_r[node_k[:n_nodes]], NODE_CHUNK,
                                    should_stop)
    node_sd = np.sqrt(np.maximum(var_nodes, 0.0))
    fp.release_covariances()
    step = forward_epochs(fp.t).step
    m_fwd = len(range(0, n, step))
    f_llh, f_vel, f_q = np.empty((m_fwd, 3)), np.empty((m_fwd, 3)), np.empty((m_fwd, 4))
    sd = np.empty((3, n, 3))
    separation = np.empty((n, 3))
    errors = np.empty((m_fwd, nx - BG))
    starts = np.append(node_k[0:n_nodes:NODE_CHUNK], n)
    m = int(np.diff(starts).max())
    buf = Epochs(np.empty((m, 3)), np.empty((m, 3)), np.empty((m, 4)), np.empty((3, m, 3)))
    llh_buf, err_buf = np.empty((m, 3)), np.empty((m, nx - BG))
    imu, fwd, nodes = fp.increments(), fp.epochs(), fp.nodes()
    for c, j0 in enumerate(range(0, n_nodes, NODE_CHUNK)):
        check_stop(should_stop)
        a, b = starts[c], starts[c + 1]
        # the forward trajectory's epochs in [a, b), before the smoothed one overwrites them
        i0, i1 = -(-a // step), -(-b // step)
        if i1 > i0:
            rows = slice(i0 * step, b, step)
            # (the forward pass kept its sigma at these epochs only)
            ecef_to_navigation(np.ascontiguousarray(fwd.r[rows]),
                               np.ascontiguousarray(fwd.v[rows]),
                               np.ascontiguousarray(fwd.q[rows]), fwd.sig[:, i0:i1], consider,
                               f_llh[i0:i1], f_vel[i0:i1], f_q[i0:i1], fwd.sig[:, i0:i1])
        sm = Epochs(buf.r[:b - a], buf.v[:b - a], buf.q[:b - a], buf.sig[:, :b - a])
        smooth_epochs(j0, min(n_nodes, j0 + NODE_CHUNK), imu, fwd, nodes, dxs, sig_nodes,
                      n_nodes, lay, sm, err_buf[:b - a])
        errors[i0:i1] = err_buf[i0 * step - a:b - a:step]
        llh = llh_buf[:b - a]
        ecef_to_navigation(sm.r, sm.v, sm.q, sm.sig, consider, llh, sm.v, sm.q, sd[:, a:b])
        ned_difference(llh, fwd.r[a:b], sm.r, separation[a:b])
        fwd.r[a:b], fwd.v[a:b], fwd.q[a:b] = llh, sm.v, sm.q
    sol = fp.take_solution()
    trajectory = Trajectory(fp.t, sol.r, sol.v, sol.q, sd_ned_m=sd[0], sd_vel_ned_mps=sd[1],
                            sd_rpy_rad=sd[2], name="eskf smoothed")
    forward = Trajectory(fp.t[::step], f_llh, f_vel, f_q, sd_ned_m=sol.sig[0],
                         sd_vel_ned_mps=sol.sig[1], sd_rpy_rad=sol.sig[2], name="eskf forward")
    return trajectory, forward, separation, errors, node_sd


def run(inputs, initial, opts: EskfOptions, progress=None, should_stop=None) -> Result:
    """Process ``inputs`` from ``initial`` with the options ``opts`` (module docstring)."""
    t_start = time.perf_counter()
    opts = apply_profile(opts)
    noise_estimate = None
    if opts.estimate_noise:
        from .noise import estimate_noise
        inputs, opts, noise_estimate = estimate_noise(
            inputs, initial, opts, sub_progress(progress, 0.0, 0.5), should_stop)
        progress = sub_progress(progress, 0.5, 1.0)
    weight_fwd = 0.8 if opts.smoother else 0.95
    fp = forward_pass(inputs, initial, opts, progress, should_stop, weight_fwd)
    lay, sched, t, n_nodes = fp.lay, fp.sched, fp.t, fp.n_nodes
    nx = lay.nx
    t_forward = time.perf_counter() - t_start
    used = fp.used
    consider = consider_variance(inputs.gnss, inputs.error_model, opts.gnss_corr_fraction,
                                 opts.gnss_corr_time_s)
    series = {}
    summary = dict(vehicle=opts.vehicle, states=nx, n_nodes=n_nodes,
                   forward_time_s=round(t_forward, 3),
                   n_observations={name: int(((sched.kind == k) & used).sum())
                                   for k, name in enumerate(meas.TYPE_NAMES)
                                   if ((sched.kind == k) & used).any()})
    estimates = _estimates(fp.node_err[n_nodes - 1], unpacked(fp.node_Ppost[n_nodes - 1], nx),
                           lay)
    if opts.smoother:
        check_stop(should_stop)
        report(progress, weight_fwd, "smoother")
        trajectory, forward, series["separation_ned_m"], errors, node_sd = _smoothed(
            fp, consider, should_stop)
        summary["smoother_time_s"] = round(time.perf_counter() - t_start - t_forward, 3)
        series_rows = forward_epochs(t)
    else:
        node_sd = np.sqrt(np.maximum(packed_diagonal(fp.node_Ppost[:n_nodes], nx), 0.0))
        errors = fp.node_err[:n_nodes, BG:][_node_of_epochs(fp)]
        trajectory = _trajectory_in_place(t, fp.take_solution(), "eskf forward", consider,
                                          should_stop)
        forward, series_rows = None, slice(None)
    state_series = _state_series(errors, node_sd, fp, series_rows)
    series.update(state_series)
    summary.update(estimates)
    outliers = _outliers(sched, fp.inn_stat[:, STAT_NIS], fp.inn_ok, used)
    innovations = _innovations(sched, fp.inn_val, fp.inn_sd, fp.inn_ok, used)
    summary["n_rejected"] = len(outliers)
    if noise_estimate is not None:
        summary["noise_estimate"] = noise_estimate.to_dict()
    report(progress, 1.0, "eskf done")
    return Result(engine=NAME, trajectory=trajectory, initial=initial, forward=forward,
                  outliers=outliers, innovations=innovations, series=series,
                  series_time_s={} if forward is None else dict.fromkeys(state_series,
                                                                          forward.time_s),
                  summary=summary)
