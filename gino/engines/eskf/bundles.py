"""The arrays the compiled ``eskf`` loops share, bundled by what they hold.

numba passes a :class:`typing.NamedTuple` of arrays to a compiled function as one typed
argument whose fields are read by name, so the kernels take a few bundles instead of
thirty arrays, and no caller counts positions.  A bundle only refers to arrays: building
one copies nothing, and a kernel writes into the caller's arrays through it.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class Increments(NamedTuple):
    """The IMU record the filter runs on.

    t : (n,) s; dtheta : (n, 3) rad; dvel : (n, 3) m/s (increments over the sample before
    each epoch, C-contiguous).
    """

    t: np.ndarray
    dtheta: np.ndarray
    dvel: np.ndarray


class Epochs(NamedTuple):
    """A solution at every IMU epoch, written by the kernels.

    r : (n, 3) ECEF position, m; v : (n, 3) ECEF velocity, m/s; q : (n, 4) ``q_eb``
    (scalar last); sig : (3, n, 3) 1-sigma NED position, velocity (m, m/s) and attitude
    (rad), each block (n, 3) contiguous so that it can become a trajectory's sigma in place
    (the forward pass of a smoothed run writes it at one epoch a second only:
    ``Tuning.sig_step``).
    """

    r: np.ndarray
    v: np.ndarray
    q: np.ndarray
    sig: np.ndarray


class Nodes(NamedTuple):
    """What the RTS pass needs at each smoother node (an observation epoch, or 1 s apart).

    k : (m,) int IMU epoch of the node; Ppred, Ppost : (m, nx (nx + 1) / 2) covariance
    before and after its observations, each the packed upper triangle of the symmetric
    matrix (:func:`gino.estimation.dense.put_packed`: a third of the nodes' memory
    saved; the filter keeps its covariances exactly symmetric, the initial one only to
    about 1e-19 of its rotation from NED); Phi : (m, nx, nx) transition from the previous node; delta :
    (m, nx) the correction fed back there; err : (m, nx) the nominal values of the
    non-navigation states (biases, scale factors, ...) after it.
    """

    k: np.ndarray
    Ppred: np.ndarray
    Ppost: np.ndarray
    Phi: np.ndarray
    delta: np.ndarray
    err: np.ndarray


class Schedule(NamedTuple):
    """Every observation of the run in time order (:mod:`.measurements`).

    t : (p,) s; kind : (p,) int observation type; pay : (p, w) its payload; gate : (p,)
    chi-square threshold (0: no test).
    """

    t: np.ndarray
    kind: np.ndarray
    pay: np.ndarray
    gate: np.ndarray


class Innovations(NamedTuple):
    """Per observation, written by the forward pass.

    val, sd : (p, 3) innovation and its sigma; ok : (p,) bool accepted; stat : (p, 2)
    normalised innovation squared and log det of its covariance (``STAT_*`` columns);
    k : (p,) int IMU epoch where it was used (-1: never reached).
    """

    val: np.ndarray
    sd: np.ndarray
    ok: np.ndarray
    stat: np.ndarray
    k: np.ndarray


class FilterState(NamedTuple):
    """The forward filter's running state, carried from one chunk to the next.

    nav : (10,) ECEF position, velocity and ``q_eb``; err : (nx,) nominal values of the
    non-navigation states; prev : (6,) the previous corrected increments (coning and
    sculling); P : (nx, nx) covariance; Phi_chain : (nx, nx) transition since the last
    node; blk : (6,) increments summed over the open propagation block; ist : (4,) int
    and fst : (2,) float counters at the ``I_*`` and ``F_*`` slots of :mod:`.kernels`;
    reject_run : (types,) int consecutive rejections per observation type; sig : (9,)
    the 1-sigma NED position, velocity and attitude of the last epoch.
    """

    nav: np.ndarray
    err: np.ndarray
    prev: np.ndarray
    P: np.ndarray
    Phi_chain: np.ndarray
    blk: np.ndarray
    ist: np.ndarray
    fst: np.ndarray
    reject_run: np.ndarray
    sig: np.ndarray


class Tuning(NamedTuple):
    """The fixed settings of a forward pass.

    noise : (7,) at the ``N_*`` slots of :mod:`.model`; lay : the state layout;
    block_len : samples per covariance propagation block; node_spacing_s : longest
    interval between nodes; max_reject : rejections in a row after which the next
    observation is accepted untested; sig_step : the 1-sigma is written at every
    ``sig_step``-th epoch only (row ``k // sig_step`` of :attr:`Epochs.sig`).
    """

    noise: np.ndarray
    lay: tuple
    block_len: int
    node_spacing_s: float
    max_reject: int
    sig_step: int
