"""The separation check reads the forward solution at one epoch a second, whether the
engine kept it at those epochs only (eskf, seed-kalman) or at every epoch."""

from dataclasses import replace

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from gino.engines.eskf import engine as eskf
from gino.pipeline import RunInputs
from gino.qc.separation import check_separation
from gino.result import forward_epochs
from gino.simulate import simulate_mmv
from gino.types import InitialState


@pytest.fixture(scope="module")
def smoothed_and_forward():
    sim = simulate_mmv(150.0, imu_rate_hz=50.0, seed=11, static_start_s=30.0,
                       static_end_s=10.0)
    tr = sim.truth
    init = InitialState(tr.time_s[0], tr.llh[0], tr.vel_n[0], tr.q_nb[0], np.full(3, 0.05),
                        np.full(3, 0.02), np.radians([0.1, 0.1, 0.5]))
    inputs = RunInputs(imu=sim.imu, gnss=tuple(sim.gnss), error_model=sim.error_model,
                       static_windows=tuple(sim.static_windows))
    opts = eskf.ENGINE.options
    smoothed = eskf.run(inputs, init, opts.from_table({"smoother": True}, "processing"))
    forward = eskf.run(inputs, init, opts.from_table({"smoother": False}, "processing"))
    return smoothed, forward.trajectory


def test_the_forward_solution_is_kept_exactly_at_one_epoch_a_second(smoothed_and_forward):
    smoothed, forward = smoothed_and_forward
    kept = forward.select(forward_epochs(smoothed.trajectory.time_s))
    assert len(smoothed.forward) == len(kept) == len(range(0, len(forward), 50))
    assert_array_equal(smoothed.forward.time_s, kept.time_s)
    # the same conversion of the same forward states (the last digit may differ where
    # numba compiled the kernel afresh in this process)
    for field in ("llh", "vel_n", "q_nb", "sd_ned_m", "sd_vel_ned_mps", "sd_rpy_rad"):
        assert_allclose(getattr(smoothed.forward, field), getattr(kept, field), rtol=1e-15,
                        atol=1e-15)


def _shifted(traj, a, b, north_m):
    """``traj`` moved ``north_m`` north over ``[a, b)``."""
    llh = traj.llh.copy()
    sel = (traj.time_s >= a) & (traj.time_s < b)
    llh[sel, 0] += north_m / 6.37e6
    return replace(traj, llh=llh)


def test_a_forward_at_one_epoch_a_second_gives_the_reasons_of_the_full_rate_one(
        smoothed_and_forward):
    smoothed, forward = smoothed_and_forward
    t0 = smoothed.trajectory.time_s[0]
    # a forward solution wrong by 1 m for 20 s: far beyond the sigma of both
    wrong = _shifted(forward, t0 + 60.0, t0 + 80.0, 1.0)
    full = check_separation(replace(smoothed, forward=wrong))
    kept = check_separation(replace(
        smoothed, forward=wrong.select(forward_epochs(smoothed.trajectory.time_s))))
    assert [r.code for r in full] == ["separation"]
    assert full == kept
    assert check_separation(smoothed) == check_separation(replace(smoothed, forward=forward))
