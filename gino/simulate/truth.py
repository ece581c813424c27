"""Truth trajectory and ideal IMU output from a motion model.

Time is split into IMU intervals ``(t_k - dt, t_k]``.  On each interval the motion model is
evaluated at ``m`` Gauss-Legendre nodes, and

* position (latitude, longitude, height) is integrated from ``vel_n`` with the same nodes:
  interval integrals by the Gauss rule, node values by the node-interpolating polynomial
  integrated from the interval start; latitude and longitude depend on the radii of
  curvature at the position, so they are iterated three times (the fixed point converges
  by a factor ~1e-5 per iteration);
* the body quantities the IMU senses are derived exactly from the kinematics, with the same
  WGS84 normal gravity (:func:`gino.earth.gravity_n`) the mechanization uses::

      omega_ib_b = omega_nb_b + C_bn (omega_ie_n + omega_en_n)
      f_b        = C_bn (dv_n/dt + (2 omega_ie_n + omega_en_n) x v_n - g_n)

* the ideal increments are the Gauss integrals of ``omega_ib_b`` and ``f_b`` over each
  interval - the exact integrals to round-off, since the motion is smooth.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


from ..earth import OMEGA_E, C_en, ecef_to_llh, gravity_n, llh_to_ecef, radii
from ..progress import ProgressFn, report
from .motion import MotionSample

_LAT_ITERATIONS = 3


def nodes_01(m: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes ``x`` and weights ``w`` on [0, 1], and the matrix ``P`` with
    ``P[i, j] = integral_0^x_i L_j(x) dx`` (``L_j`` the Lagrange basis on the nodes)."""
    x, w = np.polynomial.legendre.leggauss(m)
    x = 0.5 * (x + 1.0)
    w = 0.5 * w
    coef = np.linalg.inv(np.vander(x, m, increasing=True))
    k = np.arange(1, m + 1)
    P = (x[:, None] ** k / k) @ coef
    return x, w, P


def nodes_per_interval(rate_hz: float) -> int:
    """Quadrature nodes per IMU interval: 3 at >= 134 Hz, 4 at 100 Hz, up to 8 at 50 Hz."""
    return int(np.clip(np.ceil(400.0 / rate_hz), 3, 8))


def sample_sorted(motion, t: np.ndarray) -> MotionSample:
    """Evaluate ``motion`` at times in any order (the models want sorted times)."""
    order = np.argsort(t, kind="stable")
    if np.all(order == np.arange(t.size)):
        return motion(t)
    s = motion(t[order])
    inv = np.empty_like(order)
    inv[order] = np.arange(t.size)
    return MotionSample(s.vel_n[inv], s.acc_n[inv], s.rot_nb[inv], s.omega_nb_b[inv])


def _cross(a, b):
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def earth_rates_n(lat, h, vel_n):
    """``omega_ie_n`` and ``omega_en_n`` (rad/s), each (n, 3)."""
    rm, rn = radii(lat)
    z = np.zeros_like(lat)
    w_ie = np.stack([OMEGA_E * np.cos(lat), z, -OMEGA_E * np.sin(lat)], axis=-1)
    w_en = np.stack([vel_n[..., 1] / (rn + h), -vel_n[..., 0] / (rm + h),
                     -vel_n[..., 1] * np.tan(lat) / (rn + h)], axis=-1)
    return w_ie, w_en


def body_measurements(lat, h, s: MotionSample):
    """Ideal ``omega_ib_b`` (rad/s) and ``f_b`` (m/s^2), each (n, 3), of a motion sample."""
    w_ie, w_en = earth_rates_n(lat, h, s.vel_n)
    omega_ib_b = s.omega_nb_b + s.rot_nb.apply(w_ie + w_en, inverse=True)
    f_n = s.acc_n + _cross(2.0 * w_ie + w_en, s.vel_n) - gravity_n(lat, h)
    return omega_ib_b, s.rot_nb.apply(f_n, inverse=True)


@dataclass(frozen=True, eq=False)
class IdealRun:
    """Truth at the IMU epochs and the ideal increments ending there.

    Attributes
    ----------
    t_rel : (N,) epoch times relative to the first epoch (s)
    dt : IMU interval (s)
    llh : (N, 3) lat, lon (rad), h (m) of the IMU origin
    vel_n : (N, 3) velocity NED (m/s)
    q_nb : (N, 4) attitude, scalar-last
    dtheta_b : (N, 3) exact integral of omega_ib_b over (t_k - dt, t_k] (rad)
    dvel_b : (N, 3) exact integral of f_b over the same interval (m/s)
    llh_before : (3,) position at t = -dt (start of the first interval)
    """

    t_rel: np.ndarray
    dt: float
    llh: np.ndarray
    vel_n: np.ndarray
    q_nb: np.ndarray
    dtheta_b: np.ndarray
    dvel_b: np.ndarray
    llh_before: np.ndarray


def integrate(motion, n_epochs: int, dt: float, llh0, nodes: int, chunk: int = 40000,
              progress: ProgressFn = None) -> IdealRun:
    """Integrate ``motion`` from ``llh0`` (position at ``t = -dt``) over ``n_epochs``."""
    x, w, P = nodes_01(nodes)
    m = nodes
    lat0, lon0, h0 = (float(v) for v in llh0)
    t_all = np.arange(n_epochs) * dt
    llh = np.empty((n_epochs, 3))
    vel = np.empty((n_epochs, 3))
    q = np.empty((n_epochs, 4))
    dth = np.empty((n_epochs, 3))
    dv = np.empty((n_epochs, 3))
    carry = np.zeros(3)          # dlat, dlon, dh at the chunk start, relative to llh0

    def cum(f, c):
        # einsum: several times faster than matmul on these thin non-contiguous operands
        inc = np.einsum("nm,m->n", f, w) * dt
        ends = c + np.cumsum(inc)
        starts = np.concatenate(([c], ends[:-1]))
        return ends, starts[:, None] + np.einsum("nm,im->ni", f, P) * dt

    for k0 in range(0, n_epochs, chunk):
        k1 = min(n_epochs, k0 + chunk)
        te = t_all[k0:k1]
        nc = te.size
        tn = ((te - dt)[:, None] + x[None, :] * dt).ravel()
        s = motion(tn)
        vn = s.vel_n.reshape(nc, m, 3)
        dh_end, dh_nodes = cum(-vn[..., 2], carry[2])
        h_nodes = h0 + dh_nodes
        lat_nodes = np.full((nc, m), lat0 + carry[0])
        for _ in range(_LAT_ITERATIONS):
            rm, _rn = radii(lat_nodes)
            dlat_end, dlat_nodes = cum(vn[..., 0] / (rm + h_nodes), carry[0])
            lat_nodes = lat0 + dlat_nodes
        _rm, rn = radii(lat_nodes)
        dlon_end, _ = cum(vn[..., 1] / ((rn + h_nodes) * np.cos(lat_nodes)), carry[1])
        w_b, f_b = body_measurements(lat_nodes.ravel(), h_nodes.ravel(), s)
        dth[k0:k1] = np.einsum("nmj,m->nj", w_b.reshape(nc, m, 3), w) * dt
        dv[k0:k1] = np.einsum("nmj,m->nj", f_b.reshape(nc, m, 3), w) * dt
        llh[k0:k1, 0] = lat0 + dlat_end
        llh[k0:k1, 1] = lon0 + dlon_end
        llh[k0:k1, 2] = h0 + dh_end
        carry = np.array([dlat_end[-1], dlon_end[-1], dh_end[-1]])
        se = motion(te)
        vel[k0:k1] = se.vel_n
        q[k0:k1] = se.rot_nb.as_quat()
        report(progress, k1 / n_epochs, "simulating IMU")
    return IdealRun(t_all, dt, llh, vel, q, dth, dv, np.array([lat0, lon0, h0]))


def llh_at(run: IdealRun, motion, t_rel: np.ndarray, nodes: int = 4) -> np.ndarray:
    """Position (lat, lon, h) at arbitrary times inside the run, (n, 3).

    Integrates ``vel_n`` from the last IMU epoch at or before each time with a Gauss rule;
    the radii are taken at that epoch (they change by < 1e-12 relative within a sample).
    """
    t_rel = np.asarray(t_rel, dtype=np.float64)
    t_ep = np.concatenate(([-run.dt], run.t_rel))
    llh_ep = np.vstack([run.llh_before, run.llh])
    k = np.clip(np.searchsorted(t_ep, t_rel, side="right") - 1, 0, t_ep.size - 1)
    span = t_rel - t_ep[k]
    x, w, _ = nodes_01(nodes)
    tn = (t_ep[k][:, None] + x[None, :] * span[:, None]).ravel()
    vn = sample_sorted(motion, tn).vel_n.reshape(t_rel.size, nodes, 3)
    mean_v = np.einsum("nmj,m->nj", vn, w)
    base = llh_ep[k]
    rm, rn = radii(base[:, 0])
    out = base.copy()
    out[:, 0] += mean_v[:, 0] * span / (rm + base[:, 2])
    out[:, 1] += mean_v[:, 1] * span / ((rn + base[:, 2]) * np.cos(base[:, 0]))
    out[:, 2] -= mean_v[:, 2] * span
    return out


def antenna_states(run: IdealRun, motion, t_rel: np.ndarray, lever_b) -> tuple:
    """True position (lat, lon, h) and NED velocity of an antenna at ``lever_b`` (body, m)."""
    lever_b = np.asarray(lever_b, dtype=np.float64)
    llh = llh_at(run, motion, t_rel)
    s = sample_sorted(motion, np.asarray(t_rel, dtype=np.float64))
    c_en = C_en(llh[:, 0], llh[:, 1])
    lever_n = s.rot_nb.apply(lever_b)
    pos_e = llh_to_ecef(llh) + np.einsum("nij,nj->ni", c_en, lever_n)
    _w_ie, w_en = earth_rates_n(llh[:, 0], llh[:, 2], s.vel_n)
    w_eb_b = s.omega_nb_b + s.rot_nb.apply(w_en, inverse=True)
    vel_ant = s.vel_n + s.rot_nb.apply(_cross(w_eb_b, np.broadcast_to(lever_b, w_eb_b.shape)))
    return ecef_to_llh(pos_e), vel_ant


