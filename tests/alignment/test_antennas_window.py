"""Antennas alignment in a given window when the receivers are sampled at offset instants
and the files have no velocities (RTKLIB and KF-GINS positions-only files)."""

import dataclasses

import numpy as np
import pytest

from ._synthetic import fake_run
from gino.alignment import align, three_antenna_attitude
from gino.alignment.position import antenna_pos_e_at
from gino.errors import AlignmentError
from gino.pipeline import RunInputs
from gino.rotation import quat_to_rpy, wrap_pi
from gino.simulate import simulate_mmv


@pytest.fixture(scope="module")
def parked_then_driving():
    sim = simulate_mmv(120.0, imu_rate_hz=50.0, grade="tactical", antennas=3, seed=5,
                       static_start_s=30.0, static_end_s=20.0)
    # 1 Hz antennas at 0.0, 0.2 and 0.45 s past the second, positions only
    gnss = tuple(dataclasses.replace(g, vel_ned_mps=None, sd_vel_ned_mps=None)
                 for g in sim.gnss)
    return sim, RunInputs(imu=sim.imu, gnss=gnss, error_model=sim.error_model)


@pytest.mark.parametrize("window", [None, (1.0, 29.0), (0.0, 30.0), (12.3, 17.9)])
def test_parked_antennas_at_offset_epochs_give_the_attitude(parked_then_driving, window):
    sim, inputs = parked_then_driving
    t0 = float(sim.imu.time_s[0])
    cfg = {"method": "antennas"}
    if window is not None:
        cfg.update(start_s=t0 + window[0], end_s=t0 + window[1])
    rep = align(inputs, fake_run(cfg))
    s = rep.initial
    lo = t0 + (0.0 if window is None else window[0])
    assert lo <= s.time_s <= lo + 1.0
    k = int(np.searchsorted(sim.truth.time_s, s.time_s))
    err = wrap_pi(s.rpy_rad - quat_to_rpy(sim.truth.q_nb[k]))
    assert np.all(np.abs(err) < 4.0 * s.sd_rpy_rad), (np.degrees(err), np.degrees(s.sd_rpy_rad))
    assert rep.to_dict()["details"]["n_epochs_averaged"] >= 3


def test_a_moving_antenna_is_not_interpolated_linearly_across_a_second(parked_then_driving):
    sim, inputs = parked_then_driving
    g = inputs.gnss[2]
    t0 = float(sim.imu.time_s[0])
    speed = np.linalg.norm(sim.truth.vel_n, axis=1)
    moving = sim.truth.time_s[speed > 5.0]
    t = moving[(moving > t0 + 30.0)][::50]
    assert t.size > 10
    _, ok = antenna_pos_e_at(g, t)
    assert not ok.any()
    att = three_antenna_attitude(inputs.gnss, t)
    assert not att.available.any()


def test_an_antenna_that_cannot_be_placed_is_named(parked_then_driving):
    sim, inputs = parked_then_driving
    t0 = float(sim.imu.time_s[0])
    g = sim.gnss[1]
    # with velocities in the files, antenna 2 keeps one solution per 20 s during the drive
    keep = (g.time_s < t0 + 40.0) | (np.round(g.time_s - t0 - 0.2) % 20 == 0)
    gnss = (sim.gnss[0], g.select(keep), sim.gnss[2])
    cfg = {"method": "antennas", "start_s": t0 + 50.0, "end_s": t0 + 90.0}
    with pytest.raises(AlignmentError, match=r"none usable for ant2; a moving antenna is "
                                        r"interpolated across at most 1.5 s"):
        align(dataclasses.replace(inputs, gnss=gnss),
              fake_run(cfg))


def test_a_window_between_two_epochs_of_the_first_antenna_uses_the_others(parked_then_driving):
    sim, inputs = parked_then_driving
    t0 = float(sim.imu.time_s[0])
    # antennas 2 and 3 report at 5.2 and 5.45 s, antenna 1 at 5 and 6 s
    cfg = {"method": "antennas", "start_s": t0 + 5.1, "end_s": t0 + 5.5}
    rep = align(inputs, fake_run(cfg))
    assert rep.initial.time_s == pytest.approx(t0 + 5.2)
