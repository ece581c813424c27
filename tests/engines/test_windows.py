"""Long runs in overlapping windows (seed-kalman, seed-batch): the windows' plan, and joined
solutions against the one-piece solution of a run that fits."""

import math

import numpy as np
import pytest

from gino.earth import ned_error
from gino.engines.thesis import batch as seed_batch
from gino.engines.thesis import kalman as seed_kalman
from gino.engines.windows import MAX_EPOCHS, plan
from gino.errors import InputError
from gino.pipeline import RunInputs
from gino.qc.separation import epochs_compared
from gino.rotation import quat_to_rpy, wrap_pi
from gino.simulate import simulate_mmv
from gino.types import InitialState

WINDOW = {"window_s": 420.0, "window_overlap_s": 180.0}


def test_plan_keeps_a_run_that_fits_in_one_piece():
    t = np.arange(0.0, (MAX_EPOCHS - 1) * 0.005 + 1e-9, 0.005)
    assert plan(t, 0.0, 600.0) == [(t[0], t[-1], -math.inf, math.inf)]


def test_plan_covers_the_run_with_equal_overlapping_windows_joined_in_the_middle():
    t = np.arange(0.0, 28800.0, 0.01)                       # 8 h at 100 Hz
    windows = plan(t, 0.0, 600.0)
    assert len(windows) == 3
    starts, ends = [w[0] for w in windows], [w[1] for w in windows]
    assert starts[0] == 0.0 and ends[-1] == t[-1]
    for (a, b, lo, hi), (a2, b2, lo2, _) in zip(windows, windows[1:]):
        assert b - a2 == pytest.approx(600.0)               # overlap
        assert hi == lo2 == pytest.approx(a2 + 300.0)       # joined mid-overlap
        assert (b - a) / 0.01 <= MAX_EPOCHS
    with pytest.raises(InputError, match="window_s"):
        plan(t, 1000.0, 600.0)


@pytest.fixture(scope="module")
def run():
    sim = simulate_mmv(900.0, imu_rate_hz=25.0, seed=5, static_start_s=60.0,
                       static_end_s=30.0)
    tr = sim.truth
    init = InitialState(time_s=tr.time_s[0], llh=tr.llh[0], vel_n=tr.vel_n[0],
                        q_nb=tr.q_nb[0], sd_ned_m=np.array([0.02, 0.02, 0.04]),
                        sd_vel_ned_mps=np.full(3, 0.01),
                        sd_rpy_rad=np.radians([0.05, 0.05, 0.3]))
    return RunInputs(imu=sim.imu, gnss=tuple(sim.gnss), error_model=sim.error_model), init, tr


def _rms(a):
    return np.sqrt(np.mean(np.square(a), axis=0))


@pytest.mark.parametrize("engine", [seed_kalman, seed_batch], ids=lambda e: e.NAME)
def test_joined_windows_agree_with_the_one_piece_solution_within_its_sigma(run, engine):
    inputs, init, truth = run
    opts = engine.ENGINE.options
    full = engine.run(inputs, init, opts.from_table({}, "processing"))
    joined = engine.run(inputs, init, opts.from_table(WINDOW, "processing"))
    assert len(joined.summary["windows"]) == 3
    a, b = full.trajectory, joined.trajectory
    np.testing.assert_array_equal(a.time_s, b.time_s)
    d_pos = ned_error(b.llh, a.llh)
    d_att = wrap_pi(quat_to_rpy(b.q_nb) - quat_to_rpy(a.q_nb))
    # each window sees less of the run than the one piece, so the joined solution's sigma
    # (not the one-piece's) must cover the difference, at the joins too (measured on
    # seed 5: at most 0.22 of it in position, 0.9 in heading, at the second join)
    assert np.all(np.abs(d_pos) < b.sd_ned_m), np.abs(d_pos / b.sd_ned_m).max(axis=0)
    assert np.all(np.abs(d_att) < b.sd_rpy_rad), np.abs(d_att / b.sd_rpy_rad).max(axis=0)
    np.testing.assert_allclose(b.sd_ned_m, a.sd_ned_m, rtol=0.2)
    for traj in (a, b):
        assert traj.sd_ned_m.min() > 0
    # as accurate against the truth as the one-piece solution, to a quarter of its sigma
    err = {k: (_rms(ned_error(x.llh, truth.llh)),
               _rms(wrap_pi(quat_to_rpy(x.q_nb) - quat_to_rpy(truth.q_nb))))
           for k, x in (("full", a), ("joined", b))}
    sd = (np.median(a.sd_ned_m, axis=0), np.median(a.sd_rpy_rad, axis=0))
    for i in (0, 1):
        assert np.all(err["joined"][i] < err["full"][i] + 0.25 * sd[i]), err
    for name, s in joined.innovations.items():
        assert np.all(np.diff(s.time_s) >= 0), name
    assert {k: v.shape[1:] for k, v in joined.series.items()} == {
        k: v.shape[1:] for k, v in full.series.items()}
    if full.forward is not None:
        _check_joined_forward(full, joined)


def _check_joined_forward(full, joined):
    """The joined forward solution: each window's, one epoch a second, at epochs of the
    joined trajectory, all of them read by the separation check, and within its sigma of
    the one-piece forward solution where both have an epoch."""
    fwd, traj = joined.forward, joined.trajectory
    gaps = np.diff(fwd.time_s)
    assert np.all(gaps > 0) and gaps.max() < 2.0, (gaps.min(), gaps.max())
    assert np.isin(fwd.time_s, traj.time_s).all()
    assert len(epochs_compared(fwd, traj)[0]) == len(fwd)
    common, i, j = np.intersect1d(full.forward.time_s, fwd.time_s, return_indices=True)
    assert common.size > len(fwd) / 3
    d_pos = ned_error(fwd.llh[j], full.forward.llh[i])
    assert np.all(np.abs(d_pos) < fwd.sd_ned_m[j]), np.abs(d_pos / fwd.sd_ned_m[j]).max(axis=0)
