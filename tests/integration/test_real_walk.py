"""The real rtklibexplorer walk (the drive's kind of IMU and receiver, carried by hand in
tight turns) with the recommended run file ``docs/user-guide/examples/walk_0827.toml`` and
five 10 s GNSS outages on its RTK fixes."""

from pathlib import Path

import numpy as np
import pytest

from gino.earth import ned_error
from gino.io.resample import interpolate
from gino.pipeline import process
from gino.runfile import load_run
from gino.types import Q_FIX

RUN_FILE = Path(__file__).resolve().parents[2] / "docs" / "user-guide" / "examples" / \
    "walk_0827.toml"
#: 10 s outages while walking on RTK fixes: 20, 33, 46, 59, 72 s after the first GNSS epoch
T0 = 408639.749
OUTAGES = [[T0 + s, T0 + s + 10.0] for s in (20, 33, 46, 59, 72)]


@pytest.fixture(scope="module")
def walk(shared_data):
    run = load_run(RUN_FILE).updated({"processing": {"gnss_outages": OUTAGES}})
    result, inputs = process(run)
    assert inputs.gnss_all[0].time_s[0] == pytest.approx(T0, abs=1e-3)
    return result, inputs.gnss_all[0]


def test_walk_rejects_under_5_percent_and_bridges_10_s_outages_within_half_a_metre(walk):
    result, fixes = walk
    assert np.mean(~result.innovations["gnss_pos"].accepted) < 0.05
    # back_to_start: the 14 s standing start before the alignment is processed too
    # (326 GNSS epochs instead of 270)
    assert len(result.innovations["gnss_pos"].time_s) > 320
    for a, b in OUTAGES:
        m = (fixes.time_s > a) & (fixes.time_s < b) & (fixes.quality == Q_FIX)
        e = ned_error(interpolate(result.trajectory, fixes.time_s[m]).llh, fixes.llh[m])
        # measured: 0.11-0.18 m
        assert np.hypot(e[:, 0], e[:, 1]).max() < 0.5, a
    # the walker's offset from the filter: about -29 ms, a few ms sigma
    assert abs(result.summary["gnss_time_delay_s"]) < 0.05
    assert result.summary["noise_estimate"]["evaluations"] > 0
