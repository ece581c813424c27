"""Analytic motion models: velocity, acceleration, attitude and body rate at any instant.

A motion model is a callable ``motion(t_rel) -> MotionSample`` on times relative to the
first IMU epoch.  Everything is a closed-form function of time (smooth ``sin^4`` pulses
and sinusoids), so the simulator can evaluate velocity and attitude, and their exact time
derivatives, at the quadrature nodes it integrates over.  Position is not part of a motion
model: :mod:`gino.simulate.truth` integrates it from ``vel_n``.

Control pulses have the shape ``sin^4(pi u)``, ``u = (t - t0) / T``: value, first and
second derivatives vanish at both ends, so speed and heading are three times continuously
differentiable and the IMU quantities (which need their first derivative) are smooth enough
for Gauss-Legendre quadrature to be exact to round-off.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from ..errors import InputError
from ..rotation import rpy_to_rotation
from ..units import DEG

_MEAN_SIN4 = 3.0 / 8.0


@dataclass(frozen=True, eq=False)
class MotionSample:
    """Kinematics of the IMU body frame at ``n`` instants.

    Attributes
    ----------
    vel_n : (n, 3) velocity north, east, down (m/s)
    acc_n : (n, 3) its time derivative d(vel_n)/dt (m/s^2), NED components
    rot_nb : scipy Rotation of length n, ``C_nb``
    omega_nb_b : (n, 3) angular rate of the body w.r.t. the local NED frame, in the body
        frame (rad/s)
    """

    vel_n: np.ndarray
    acc_n: np.ndarray
    rot_nb: Rotation
    omega_nb_b: np.ndarray


# ------------------------------------------------------------------ pulse signals
@dataclass(frozen=True, eq=False)
class PulseTrain:
    """Sum of ``sin^4`` pulses ``(t0, T, area)``: value, derivative and running integral.

    Each pulse has the given area (its integral over ``[t0, t0 + T]``).
    """

    t0: np.ndarray
    T: np.ndarray
    area: np.ndarray

    @classmethod
    def of(cls, events) -> "PulseTrain":
        ev = np.asarray(list(events), dtype=np.float64).reshape(-1, 3)
        return cls(ev[:, 0].copy(), ev[:, 1].copy(), ev[:, 2].copy())

    def evaluate(self, t: np.ndarray):
        """(value, d value/dt, integral from -inf) at sorted times ``t``."""
        val = np.zeros_like(t)
        dval = np.zeros_like(t)
        integ = np.zeros_like(t)
        if self.t0.size == 0:
            return val, dval, integ
        ends = self.t0 + self.T
        order = np.argsort(ends)
        done = np.concatenate(([0.0], np.cumsum(self.area[order])))
        integ += done[np.searchsorted(ends[order], t, side="right")]
        for t0, T, area in zip(self.t0, self.T, self.area):
            i0, i1 = np.searchsorted(t, [t0, t0 + T], side="right")
            if i0 == i1:
                continue
            u = (t[i0:i1] - t0) / T
            s, c = np.sin(math.pi * u), np.cos(math.pi * u)
            peak = area / (T * _MEAN_SIN4)
            val[i0:i1] += peak * s ** 4
            dval[i0:i1] += peak * 4.0 * math.pi / T * s ** 3 * c
            integ[i0:i1] += area * (u - 2.0 * np.sin(2 * math.pi * u) / (3 * math.pi)
                                    + np.sin(4 * math.pi * u) / (12 * math.pi))
        return val, dval, integ


@dataclass(frozen=True, eq=False)
class SpeedRamps:
    """Speed as a sequence of non-overlapping ``sin^4``-acceleration ramps.

    Each ramp ``(t0, T, v_from, v_to)`` takes the speed from ``v_from`` to ``v_to``; between
    ramps the speed is exactly the last ``v_to`` (so a stopped vehicle has exactly 0, with
    no round-off from summing speed changes).
    """

    t0: np.ndarray
    T: np.ndarray
    v_from: np.ndarray
    v_to: np.ndarray

    @classmethod
    def of(cls, events) -> "SpeedRamps":
        ev = np.asarray(list(events), dtype=np.float64).reshape(-1, 4)
        return cls(*(ev[:, i].copy() for i in range(4)))

    def evaluate(self, t: np.ndarray):
        """(acceleration, its derivative, speed) at sorted times ``t``."""
        a = np.zeros_like(t)
        da = np.zeros_like(t)
        done = np.searchsorted(self.t0 + self.T, t, side="right")
        v = np.concatenate(([0.0], self.v_to))[done]
        for t0, T, v0, v1 in zip(self.t0, self.T, self.v_from, self.v_to):
            # open interval: at its ends the speed is v_from or v_to exactly
            i0 = np.searchsorted(t, t0, side="right")
            i1 = np.searchsorted(t, t0 + T, side="left")
            if i0 == i1:
                continue
            val, dval, integ = PulseTrain.of([(t0, T, v1 - v0)]).evaluate(t[i0:i1])
            a[i0:i1] = val
            da[i0:i1] = dval
            v[i0:i1] = v0 + integ
        return a, da, v


@dataclass(frozen=True, eq=False)
class BumpTrain:
    """Sum of ``sin^4`` bumps ``(t0, T, peak)``: value and derivative (road grade)."""

    t0: np.ndarray
    T: np.ndarray
    peak: np.ndarray

    @classmethod
    def of(cls, events) -> "BumpTrain":
        ev = np.asarray(list(events), dtype=np.float64).reshape(-1, 3)
        return cls(ev[:, 0].copy(), ev[:, 1].copy(), ev[:, 2].copy())

    def evaluate(self, t: np.ndarray):
        val = np.zeros_like(t)
        dval = np.zeros_like(t)
        for t0, T, peak in zip(self.t0, self.T, self.peak):
            i0, i1 = np.searchsorted(t, [t0, t0 + T], side="right")
            if i0 == i1:
                continue
            u = (t[i0:i1] - t0) / T
            s, c = np.sin(math.pi * u), np.cos(math.pi * u)
            val[i0:i1] += peak * s ** 4
            dval[i0:i1] += peak * 4.0 * math.pi / T * s ** 3 * c
        return val, dval


def _sines(t, spec):
    """Sum of sinusoids ``(amplitude, frequency_hz, phase)`` and its derivative."""
    x = np.zeros_like(t)
    dx = np.zeros_like(t)
    for amp, f, ph in spec:
        w = 2.0 * math.pi * f
        x += amp * np.sin(w * t + ph)
        dx += amp * w * np.cos(w * t + ph)
    return x, dx


def omega_nb_b_from_euler(rpy, drpy) -> np.ndarray:
    """Body rate w.r.t. NED (rad/s) from roll, pitch, heading (ZYX) and their rates."""
    sr, cr = np.sin(rpy[:, 0]), np.cos(rpy[:, 0])
    sp, cp = np.sin(rpy[:, 1]), np.cos(rpy[:, 1])
    dr, dp, dy = drpy[:, 0], drpy[:, 1], drpy[:, 2]
    return np.column_stack([dr - dy * sp, dp * cr + dy * sr * cp, -dp * sr + dy * cr * cp])


# ------------------------------------------------------------------ the MMV run
@dataclass(frozen=True, eq=False)
class VehicleMotion:
    """A land vehicle: speed, heading and road-grade controls plus body dynamics.

    The velocity points along the track ``[cos g cos psi, cos g sin psi, -sin g]`` (``g`` the
    road grade, ``psi`` the track heading) plus a vertical vibration.  The IMU body frame
    rolls outwards in curves (``roll_per_lat_acc`` rad per m/s^2 of lateral acceleration),
    pitches with the grade and with longitudinal acceleration, carries a fixed mounting
    offset and vibrates; vibration grows with speed as ``v^2 / (v^2 + 3^2)`` so the vehicle
    is exactly still whenever it stands.
    """

    speed: SpeedRamps
    yaw: PulseTrain
    grade: BumpTrain
    heading0_rad: float
    mount_rpy_rad: tuple[float, float, float] = (0.0, 0.0, 0.0)
    roll_per_lat_acc: float = 0.6 * DEG
    pitch_per_lon_acc: float = 0.3 * DEG
    vib_rpy: tuple = ((), (), ())
    vib_down: tuple = ()

    def __call__(self, t: np.ndarray) -> MotionSample:
        t = np.asarray(t, dtype=np.float64)
        a, da, v = self.speed.evaluate(t)
        r, dr, psi = self.yaw.evaluate(t)
        psi = psi + self.heading0_rad
        g, dg = self.grade.evaluate(t)
        v0 = 3.0
        s = v * v / (v * v + v0 * v0)
        ds = 2.0 * v * v0 * v0 / (v * v + v0 * v0) ** 2 * a

        def vib(spec):
            x, dx = _sines(t, spec)
            return s * x, ds * x + s * dx

        vr, dvr = vib(self.vib_rpy[0])
        vp, dvp = vib(self.vib_rpy[1])
        vy, dvy = vib(self.vib_rpy[2])
        wd, dwd = vib(self.vib_down)
        kr, kp = self.roll_per_lat_acc, self.pitch_per_lon_acc
        mr, mp, my = self.mount_rpy_rad
        rpy = np.column_stack([mr - kr * v * r + vr, mp + g + kp * a + vp, psi + my + vy])
        drpy = np.column_stack([-kr * (a * r + v * dr) + dvr, dg + kp * da + dvp, r + dvy])
        cg, sg, cs, ss = np.cos(g), np.sin(g), np.cos(psi), np.sin(psi)
        vel = np.column_stack([v * cg * cs, v * cg * ss, -v * sg + wd])
        acc = np.column_stack([a * cg * cs - v * (sg * dg * cs + cg * ss * r),
                               a * cg * ss - v * (sg * dg * ss - cg * cs * r),
                               -a * sg - v * cg * dg + dwd])
        return MotionSample(vel, acc, rpy_to_rotation(rpy),
                            omega_nb_b_from_euler(rpy, drpy))


@dataclass
class ScenarioStats:
    """What a generated MMV scenario contains (for reports and tests)."""

    stops: int = 0
    turns: int = 0
    u_turns: int = 0
    speed_bumps: int = 0
    curves: int = 0
    lane_changes: int = 0
    hills: int = 0
    motion_start_s: float = 0.0
    motion_end_s: float = 0.0
    stop_windows: list = field(default_factory=list)


def build_mmv_scenario(rng: np.random.Generator, duration_s: float, static_start_s: float,
                       static_end_s: float, cruise_speed_mps: tuple[float, float]):
    """Random drive: accelerate, cruise with curves/hills/lane changes, manoeuvre, repeat.

    Manoeuvres are 90-degree turns, U-turns, speed bumps and stops (5-40 s).  The vehicle
    stands still for ``static_start_s`` at the start and at least ``static_end_s`` at the
    end.  A drive too short for a cruise-speed leg holds one slower leg (at least 1 m/s).
    Returns ``(speed_ramps, yaw_events, grade_events, stats)`` for
    :class:`VehicleMotion` (:class:`SpeedRamps`, :class:`PulseTrain`, :class:`BumpTrain`
    events); times are relative to the first IMU epoch.
    """
    acc, yaw, grade = [], [], []
    st = ScenarioStats(motion_start_s=static_start_s)
    t_end = duration_s - static_end_s
    t = static_start_s
    v = 0.0

    def ramp(v_from, v_to):
        nonlocal t
        if abs(v_to - v_from) < 1e-12:
            return
        # sin^4 ramps peak at 8/3 of the mean: at most 2.7 m/s^2 accelerating, 2.9 braking
        mean_acc = rng.uniform(0.6, 1.0) if v_to > v_from else rng.uniform(0.7, 1.1)
        T = abs(v_to - v_from) / mean_acc
        acc.append((t, T, v_from, v_to))
        t += T

    def stop_time(v_now):
        return v_now / 0.7 + 1.0

    while True:
        vc = rng.uniform(*cruise_speed_mps)
        if t + stop_time(max(v, vc)) + (vc - v) / 0.6 + 30.0 > t_end:
            if acc:
                break
            # a short run still drives: its only leg slows to a speed whose ramps, 30 s of
            # cruise and the final stop fit between the static parts (1 s to spare)
            vc = (t_end - t - 32.0) / (1.0 / 0.7 + 1.0 / 0.6)
            if vc < 1.0:
                raise InputError(f"no drive fits between the static start ({static_start_s} s) "
                                 f"and end ({static_end_s} s) of a {duration_s} s run")
        ramp(v, vc)
        v = vc
        # cruise leg with optional curve, lane change and hill
        Tc = rng.uniform(20.0, 60.0)
        Tc = min(Tc, t_end - t - stop_time(v))
        if rng.random() < 0.5 and Tc > 15.0:
            Tcv = rng.uniform(8.0, min(20.0, Tc))
            yaw.append((t + rng.uniform(0.0, Tc - Tcv), Tcv,
                        rng.choice([-1.0, 1.0]) * rng.uniform(10.0, 40.0) * DEG))
            st.curves += 1
        elif rng.random() < 0.4 and Tc > 10.0:
            t_lc = t + rng.uniform(0.0, Tc - 7.0)
            d = rng.choice([-1.0, 1.0]) * rng.uniform(3.0, 6.0) * DEG
            yaw.extend([(t_lc, 3.0, d), (t_lc + 3.0, 3.0, -d)])
            st.lane_changes += 1
        if rng.random() < 0.5 and Tc > 20.0:
            Th = rng.uniform(15.0, min(50.0, Tc))
            grade.append((t + rng.uniform(0.0, Tc - Th), Th,
                          rng.choice([-1.0, 1.0]) * rng.uniform(0.01, 0.05)))
            st.hills += 1
        t += Tc
        # manoeuvre, if there is time for it and the run's end stop
        kind = rng.choice(["turn", "turn", "stop", "u-turn", "bump"])
        if kind == "turn":
            vt = rng.uniform(5.0, 7.0)
            need = (v - vt) / 0.7 + 12.0 + stop_time(vt)
        elif kind == "u-turn":
            vt = rng.uniform(3.0, 4.0)
            need = (v - vt) / 0.7 + 16.0 + stop_time(vt)
        elif kind == "bump":
            vt = rng.uniform(2.5, 3.5)
            need = (v - vt) / 0.7 + 5.0 + stop_time(vt)
        else:
            vt = 0.0
            need = stop_time(v) + 45.0
        if t + need > t_end:
            break
        ramp(v, vt)
        v = vt
        if kind == "turn":
            # peak lateral acceleration 2-3.5 m/s^2, as at a town crossing
            T = rng.uniform(8.0, 11.0)
            yaw.append((t, T, rng.choice([-1.0, 1.0]) * rng.uniform(85.0, 95.0) * DEG))
            t += T
            st.turns += 1
        elif kind == "u-turn":
            T = rng.uniform(12.0, 15.0)
            yaw.append((t, T, rng.choice([-1.0, 1.0]) * math.pi))
            t += T
            st.u_turns += 1
        elif kind == "bump":
            # a speed hump 6-10 cm high and 4-7 m long: a grade doublet
            length = rng.uniform(4.0, 7.0)
            height = rng.uniform(0.06, 0.10)
            Tb = length / v
            peak = height / (v * _MEAN_SIN4 * Tb / 2.0)
            t += 1.0
            grade.extend([(t, Tb / 2.0, peak), (t + Tb / 2.0, Tb / 2.0, -peak)])
            t += Tb + 1.0
            st.speed_bumps += 1
        else:
            dwell = rng.uniform(5.0, 40.0)
            st.stop_windows.append((t, t + dwell))
            t += dwell
            st.stops += 1
    ramp(v, 0.0)
    st.motion_end_s = t
    return acc, yaw, grade, st


def vibration_spec(rng: np.random.Generator, scale: float = 1.0):
    """Random phases for the vehicle's roll/pitch/yaw (rad) and vertical (m/s) vibration."""
    def sp(items, unit):
        return tuple((scale * amp * unit, f, rng.uniform(0.0, 2.0 * math.pi)) for amp, f in items)
    rpy = (sp([(0.03, 1.1), (0.01, 9.7)], DEG),
           sp([(0.04, 1.6), (0.01, 12.3)], DEG),
           sp([(0.01, 2.3)], DEG))
    down = sp([(0.01, 1.9), (0.003, 11.0)], 1.0)
    return rpy, down


# ------------------------------------------------------------------ static and six-face
@dataclass(frozen=True, eq=False)
class RotationSequence:
    """The IMU at rest on a table, turned between fixed attitudes.

    ``attitudes[j]`` holds from ``hold_start[j]`` to ``hold_end[j]``; between
    ``hold_end[j]`` and ``hold_start[j+1]`` the body turns about the fixed body axis of
    ``attitudes[j]^-1 attitudes[j+1]`` with a ``sin^4``-rate profile.  The IMU origin does
    not move.
    """

    attitudes: Rotation
    hold_start: np.ndarray
    hold_end: np.ndarray

    def __call__(self, t: np.ndarray) -> MotionSample:
        t = np.asarray(t, dtype=np.float64)
        n = t.size
        rate = np.zeros((n, 3))
        seg = np.clip(np.searchsorted(self.hold_start, t, side="right") - 1, 0, None)
        q = self.attitudes.as_quat()[seg]
        for j in range(len(self.attitudes) - 1):
            m = (seg == j) & (t > self.hold_end[j])
            if not m.any():
                continue
            t0, t1 = self.hold_end[j], self.hold_start[j + 1]
            phi = (self.attitudes[j].inv() * self.attitudes[j + 1]).as_rotvec()
            angle = float(np.linalg.norm(phi))
            w, _, alpha = PulseTrain.of([(t0, t1 - t0, angle)]).evaluate(t[m])
            turn = Rotation.from_rotvec(alpha[:, None] * (phi / angle))
            q[m] = (self.attitudes[j] * turn).as_quat()
            rate[m] = w[:, None] * (phi / angle)
        zeros = np.zeros((n, 3))
        return MotionSample(zeros, zeros.copy(), Rotation.from_quat(q), rate)


def six_face_sequence(heading_rad: float, hold_s: float, turn_s: float, lead_s: float):
    """Attitudes and holds of a six-face session: each body axis up, then down.

    Faces in the order ``z-`` (level, the usual FRD mounting: -z up), ``z+``, ``x+``, ``x-``,
    ``y+``, ``y-`` (label = the body axis that points up).  Returns
    ``(RotationSequence, labels)``.
    """
    level = Rotation.from_euler("ZYX", [heading_rad, 0.0, 0.0])
    faces = {
        "z-": Rotation.identity(),
        "z+": Rotation.from_euler("x", math.pi),
        "x+": Rotation.from_euler("y", math.pi / 2),
        "x-": Rotation.from_euler("y", -math.pi / 2),
        "y+": Rotation.from_euler("x", -math.pi / 2),
        "y-": Rotation.from_euler("x", math.pi / 2),
    }
    labels = ["z-", "z+", "x+", "x-", "y+", "y-"]
    att = Rotation.concatenate([level * faces[k] for k in labels])
    starts = lead_s + np.arange(len(labels)) * (hold_s + turn_s)
    starts[0] = 0.0
    ends = lead_s + np.arange(len(labels)) * (hold_s + turn_s) + hold_s
    return RotationSequence(att, starts, ends), labels
