"""gino.compare on a hand-made case: a reference offset from the solution by known amounts,
sampled on other epochs, with a gap, and a solution that drifts inside an outage."""

import numpy as np
import pytest

from gino.compare import compare
from gino.earth import C_en, ecef_to_llh, llh_to_ecef
from gino.errors import InputError
from gino.report import compare_with_reference
from gino.rotation import rpy_to_quat
from gino.types import Trajectory

LLH0 = np.array([np.radians(45.0), np.radians(9.0), 120.0])
VEL_N = np.array([3.0, 4.0, 0.0])
D_NED = np.array([1.0, -2.0, 0.5])          # solution − reference, m
D_RPY = np.array([0.002, 0.0, 0.01])        # rad
D_VEL = np.array([0.1, 0.0, -0.05])         # m/s
SD_NED = np.array([0.5, 0.5, 1.0])
OUTAGE = (30.0, 40.0)
DRIFT_MPS = 0.05                            # extra north error per second inside the outage


def _track(t, shift_ned=np.zeros(3), extra_north=None, rpy_shift=np.zeros(3),
           vel_shift=np.zeros(3), sd=None, name=""):
    """Straight line in ECEF (exact for linear interpolation), heading turning at a constant
    rate (exact for slerp)."""
    C = C_en(LLH0[0], LLH0[1])
    north = np.zeros_like(t) if extra_north is None else extra_north
    ned = np.outer(t, VEL_N) + shift_ned + np.outer(north, [1.0, 0.0, 0.0])
    pos_e = llh_to_ecef(LLH0) + ned @ C.T
    rpy = np.column_stack((np.zeros_like(t), np.zeros_like(t), 0.1 + 0.02 * t)) + rpy_shift
    return Trajectory(time_s=t, llh=ecef_to_llh(pos_e), vel_n=np.tile(VEL_N + vel_shift,
                                                                     (t.size, 1)),
                      q_nb=rpy_to_quat(rpy), sd_ned_m=sd, name=name)


@pytest.fixture
def pair():
    t = np.arange(0.0, 60.0 + 1e-9, 0.1)
    drift = DRIFT_MPS * np.clip(t - OUTAGE[0], 0.0, OUTAGE[1] - OUTAGE[0])
    sol = _track(t, extra_north=drift, sd=np.tile(SD_NED, (t.size, 1)))
    # reference on other epochs (3 Hz, shifted), with a 6 s hole, past the solution's end
    t_ref = np.arange(0.05, 65.0, 1.0 / 3.0)
    t_ref = t_ref[(t_ref < 20.0) | (t_ref > 26.0)]
    ref = _track(t_ref, shift_ned=-D_NED, rpy_shift=-D_RPY, vel_shift=-D_VEL, name="truth")
    return sol, ref, drift


def test_errors_per_solution_epoch_recover_the_offsets(pair):
    sol, ref, drift = pair
    c = compare(sol, ref)
    # every solution epoch inside the reference's span and out of its hole, and no other
    last_before, first_after = ref.time_s[ref.time_s < 20.0][-1], ref.time_s[ref.time_s > 26.0][0]
    inside = ((sol.time_s >= ref.time_s[0]) & ((sol.time_s <= last_before) |
                                              (sol.time_s >= first_after)))
    np.testing.assert_allclose(c.time_s, sol.time_s[inside])
    expected = D_NED + np.outer(np.interp(c.time_s, sol.time_s, drift), [1.0, 0.0, 0.0])
    np.testing.assert_allclose(c.d_ned_m, expected, atol=1e-3)
    np.testing.assert_allclose(c.d_rpy_rad, np.tile(D_RPY, (c.n, 1)), atol=1e-9)
    np.testing.assert_allclose(c.d_vel_ned_mps, np.tile(D_VEL, (c.n, 1)), atol=1e-9)
    np.testing.assert_allclose(c.ned_over_sd, expected / SD_NED, atol=2e-3)


def test_summary_and_drift_in_the_outage(pair):
    sol, ref, _ = pair
    c = compare(sol, ref)
    s = c.summary()
    base = np.hypot(D_NED[0], D_NED[1])
    assert s["n"] == c.n
    np.testing.assert_allclose(s["max_horizontal_m"],
                               np.hypot(D_NED[0] + DRIFT_MPS * 10.0, D_NED[1]), atol=1e-3)
    assert s["rms_horizontal_m"] > base
    np.testing.assert_allclose(s["rms_vertical_m"], D_NED[2], atol=1e-3)
    np.testing.assert_allclose(s["rms_rpy_deg"], np.degrees(D_RPY), atol=1e-7)
    np.testing.assert_allclose(s["rms_vel_ned_mps"], np.abs(D_VEL), atol=1e-9)
    assert "rms_error_over_sd_rpy" not in s
    np.testing.assert_allclose(s["rms_error_over_sd_ned"][2], D_NED[2] / SD_NED[2], atol=1e-3)
    before, during = c.outage_drift([(5.0, 15.0), OUTAGE, (100.0, 110.0)])
    np.testing.assert_allclose(before["max_horizontal_m"], base, atol=1e-3)
    np.testing.assert_allclose(during["max_horizontal_m"],
                               np.hypot(D_NED[0] + DRIFT_MPS * 10.0, D_NED[1]), atol=1e-3)
    assert (during["start_s"], during["end_s"]) == OUTAGE
    np.testing.assert_allclose(during["max_heading_deg"], np.degrees(D_RPY[2]), atol=1e-7)
    np.testing.assert_allclose(during["max_vertical_m"], D_NED[2], atol=1e-3)
    w = c.window(*OUTAGE)
    np.testing.assert_allclose(w.horizontal_m[-1] - w.horizontal_m[0],
                               np.hypot(1.5, 2.0) - base, atol=1e-3)


def test_at_reference_epochs_interpolates_the_solution(pair):
    sol, ref, _ = pair
    c = compare(sol, ref, at="reference")
    # reference epochs inside the solution's span (the hole is the reference's own)
    np.testing.assert_allclose(c.time_s, ref.time_s[ref.time_s <= 60.0])
    np.testing.assert_allclose(c.d_rpy_rad, np.tile(D_RPY, (c.n, 1)), atol=1e-9)
    assert compare_with_reference(sol, ref) == c.summary()


def test_no_common_span_and_bad_choice(pair):
    sol, ref, _ = pair
    later = _track(ref.time_s + 1000.0)
    assert compare(sol, later).n == 0
    assert compare_with_reference(sol, later) == {"n": 0}
    with pytest.raises(InputError, match="'solution' or 'reference'"):
        compare(sol, ref, at="both")
