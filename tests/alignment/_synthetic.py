"""Analytic static and GNSS inputs for the alignment tests (seeded, vectorised over runs)."""

import math

import numpy as np

from gino.earth import C_en, OMEGA_IE_E, ecef_to_llh, gravity_e, llh_to_ecef
from gino.rotation import rpy_to_dcm
from gino.types import GnssData
from gino.units import DEG

LLH_45N = np.array([45.0 * DEG, 10.0 * DEG, 100.0])


def static_truth(rpy, llh=LLH_45N):
    """True specific force and rate (body) of an IMU at rest with attitude ``rpy``."""
    C_eb = C_en(llh[0], llh[1]) @ rpy_to_dcm(rpy)
    return C_eb.T @ -gravity_e(llh_to_ecef(llh)), C_eb.T @ OMEGA_IE_E


def sensor_errors(rng, runs, n, rate_hz, x_true, bias, scale, misalignment, white):
    """(runs, n, 3) samples: turn-on bias, scale, misalignment and white noise of density
    ``white`` applied to the constant true vector ``x_true``."""
    S = (np.eye(3) + rng.normal(size=(runs, 3))[:, :, None] * scale * np.eye(3)
         + rng.normal(size=(runs, 3, 3)) * misalignment * (1.0 - np.eye(3)))
    b = rng.normal(size=(runs, 1, 3)) * bias
    noise = rng.normal(size=(runs, n, 3)) * white * math.sqrt(rate_hz)
    return (S @ x_true)[:, None, :] + b + noise


def static_gnss(llh_imu, rpy, lever_b, t0, t1, sd_m=0.02, rate_hz=1.0, rng=None, name="ant1"):
    """A static antenna at the IMU position plus its lever arm, with white noise."""
    t = np.arange(t0, t1 + 1e-9, 1.0 / rate_hz)
    C = C_en(llh_imu[0], llh_imu[1])
    p = llh_to_ecef(llh_imu) + C @ rpy_to_dcm(rpy) @ np.asarray(lever_b, float)
    noise = np.zeros((t.size, 3)) if rng is None else rng.normal(size=(t.size, 3)) * sd_m
    pos = p + noise @ C.T
    return GnssData(time_s=t, llh=ecef_to_llh(pos), sd_ned_m=np.full((t.size, 3), sd_m),
                    lever_arm_b=lever_b, name=name)


class Circle:
    """A vehicle on a circle of radius ``v / turn`` with gentle roll and pitch oscillations,
    in the NED frame of ``llh0`` (analytic position, velocity and attitude)."""

    def __init__(self, llh0=LLH_45N, speed=10.0, turn=0.02, heading0=0.5, roll_amp=2 * DEG,
                 pitch_amp=1 * DEG):
        self.llh0, self.v, self.k, self.h0 = np.asarray(llh0), speed, turn, heading0
        self.roll_amp, self.pitch_amp = roll_amp, pitch_amp

    def heading(self, t):
        return self.h0 + self.k * np.asarray(t)

    def rpy(self, t):
        t = np.asarray(t, float)
        return np.stack([self.roll_amp * np.sin(0.3 * t), self.pitch_amp * np.cos(0.2 * t),
                         self.heading(t)], axis=-1)

    def pos_n(self, t):
        rad = self.v / self.k
        h = self.heading(t)
        return np.stack([rad * (np.sin(h) - np.sin(self.h0)), -rad * (np.cos(h) - np.cos(self.h0)),
                         np.zeros_like(h)], axis=-1)

    def vel_n(self, t):
        h = self.heading(t)
        return np.stack([self.v * np.cos(h), self.v * np.sin(h), np.zeros_like(h)], axis=-1)

    def pos_e(self, t):
        return llh_to_ecef(self.llh0) + self.pos_n(t) @ C_en(self.llh0[0], self.llh0[1]).T

    def C_nb(self, t):
        """True C_nb in the local NED of each point (not of llh0)."""
        llh = ecef_to_llh(self.pos_e(t))
        C0 = C_en(self.llh0[0], self.llh0[1])
        return np.swapaxes(C_en(llh[:, 0], llh[:, 1]), -1, -2) @ C0 @ rpy_to_dcm(self.rpy(t))

    def antenna(self, rng, lever_b, t, sd_h=0.01, sd_v=0.02, name="ant"):
        """Antenna solutions at epochs ``t`` with white RTK-like noise."""
        C = self.C_nb(t)
        llh = ecef_to_llh(self.pos_e(t))
        off_n = np.einsum("nab,b->na", C, np.asarray(lever_b, float))
        Cen = C_en(llh[:, 0], llh[:, 1])
        sd = np.tile([sd_h, sd_h, sd_v], (t.size, 1))
        noise = rng.normal(size=(t.size, 3)) * sd
        pos = self.pos_e(t) + np.einsum("nab,nb->na", Cen, off_n + noise)
        return GnssData(time_s=t, llh=ecef_to_llh(pos), sd_ned_m=sd, lever_arm_b=lever_b,
                        name=name)


class Line:
    """At rest until ``t_go``, then accelerating at ``accel`` along a straight road of
    course ``heading`` and slope ``pitch`` (nose up > 0) with camber ``roll``, up to ``v_max``."""

    def __init__(self, llh0=LLH_45N, heading=60 * DEG, pitch=2 * DEG, roll=1 * DEG, t_go=10.0,
                 accel=1.5, v_max=12.0):
        self.llh0 = np.asarray(llh0)
        self.rpy_v = np.array([roll, pitch, heading])
        self.d = np.array([math.cos(heading) * math.cos(pitch),
                           math.sin(heading) * math.cos(pitch), -math.sin(pitch)])
        self.t_go, self.a, self.v_max = t_go, accel, v_max
        self.t_top = t_go + v_max / accel

    def along(self, t):
        t = np.asarray(t, float)
        tau = np.clip(t - self.t_go, 0.0, self.t_top - self.t_go)
        s = 0.5 * self.a * tau ** 2 + self.v_max * np.maximum(t - self.t_top, 0.0)
        v = np.where(t < self.t_go, 0.0,
                     np.where(t < self.t_top, self.a * (t - self.t_go), self.v_max))
        a = np.where((t >= self.t_go) & (t < self.t_top), self.a, 0.0)
        return s, v, a

    def imu(self, rng, t, model_accel_bias=0.0, accel_white=0.0, gyro_white=0.0):
        """(f_b, w_b) rates: gravity and acceleration, the Earth rate, white noise."""
        from gino.earth import gravity_n, OMEGA_E
        C_nb = rpy_to_dcm(self.rpy_v)
        _, _, a = self.along(t)
        f_n = a[:, None] * self.d - gravity_n(self.llh0[0], self.llh0[2])
        w_n = OMEGA_E * np.array([math.cos(self.llh0[0]), 0.0, -math.sin(self.llh0[0])])
        rate = 1.0 / np.median(np.diff(t))
        f = f_n @ C_nb + rng.normal(size=3) * model_accel_bias
        f = f + rng.normal(size=f.shape) * accel_white * math.sqrt(rate)
        w = (np.tile(C_nb.T @ w_n, (t.size, 1))
             + rng.normal(size=(t.size, 3)) * gyro_white * math.sqrt(rate))
        return f, w

    def antenna(self, rng, t, lever_b, sd_pos=0.01, sd_vel=0.02):
        s, v, _ = self.along(t)
        C0 = C_en(self.llh0[0], self.llh0[1])
        off = rpy_to_dcm(self.rpy_v) @ np.asarray(lever_b, float)
        pos = (llh_to_ecef(self.llh0) + (s[:, None] * self.d + off) @ C0.T
               + rng.normal(size=(t.size, 3)) * sd_pos @ C0.T)
        vel = v[:, None] * self.d + rng.normal(size=(t.size, 3)) * sd_vel
        return GnssData(time_s=t, llh=ecef_to_llh(pos), sd_ned_m=np.full((t.size, 3), sd_pos),
                        vel_ned_mps=vel, sd_vel_ned_mps=np.full((t.size, 3), sd_vel),
                        lever_arm_b=lever_b, name="ant1")


def fake_run(alignment: dict, start_s=None):
    """The parts of a RunConfig that :func:`gino.alignment.align` reads, from an
    ``[alignment]`` table (``method`` included)."""
    from types import SimpleNamespace

    from gino.alignment import METHODS
    table = dict(alignment)
    method = table.pop("method", METHODS.default)
    opts = METHODS.get(method).options.from_table(table, "alignment")
    return SimpleNamespace(alignment_method=method, alignment=opts,
                           processing=SimpleNamespace(start_s=start_s))
