"""``gino process`` with the seed engines on the bundled sample run."""

import copy
import csv
from pathlib import Path

import numpy as np
import pytest

from gino.earth import ned_error
from gino.pipeline import process, write_outputs
from gino.runfile import load_run, parse_run

SAMPLE = Path(__file__).resolve().parents[2] / "sample_data" / "sample_run.toml"
HEADER = ("time_s,lat_deg,lon_deg,h_m,vn_mps,ve_mps,vd_mps,roll_deg,pitch_deg,heading_deg,"
          "sd_n_m,sd_e_m,sd_d_m,sd_vn_mps,sd_ve_mps,sd_vd_mps,sd_roll_deg,sd_pitch_deg,"
          "sd_heading_deg")


def _run(engine, tmp_path):
    if not SAMPLE.is_file():
        pytest.fail(f"the sample run {SAMPLE} is missing")
    data = copy.deepcopy(load_run(SAMPLE).data)
    data["processing"]["engine"] = engine
    data["processing"]["outlier_test"] = "slippage"
    return parse_run(data, SAMPLE)


def test_seed_kalman_processes_the_sample_run(tmp_path):
    run = _run("seed-kalman", tmp_path)
    result, inputs = process(run)
    paths = write_outputs(result, run, tmp_path)
    with open(tmp_path / "trajectory.csv", newline="") as f:
        assert f.readline().strip() == HEADER
        rows = list(csv.reader(f))
    assert len(rows) == len(result.trajectory)
    assert result.engine == "seed-kalman" and any(p.name == "summary.json" for p in paths)
    ref = inputs.reference
    i = np.searchsorted(ref.time_s, result.trajectory.time_s).clip(0, len(ref) - 1)
    close = np.abs(ref.time_s[i] - result.trajectory.time_s) < 1e-6
    err = ned_error(result.trajectory.llh[close], ref.llh[i[close]])
    # the last seconds have one float antenna: judge the run up to its last fixed epochs
    body = result.trajectory.time_s[close] < ref.time_s[-1] - 15.0
    rms = np.sqrt(np.mean(err[body] ** 2, axis=0))
    assert np.all(rms < 1.5 * np.array([0.015, 0.015, 0.03])), rms
