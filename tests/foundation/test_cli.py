"""End to end through the command line: gino simulate, then gino process (free-inertial)."""

import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gino.cli import main
from gino.earth import ned_error
from gino.io.kfgins import read_nav
from gino.runfile import load_run

HEADER = ("time_s,lat_deg,lon_deg,h_m,vn_mps,ve_mps,vd_mps,roll_deg,pitch_deg,heading_deg,"
          "sd_n_m,sd_e_m,sd_d_m,sd_vn_mps,sd_ve_mps,sd_vd_mps,sd_roll_deg,sd_pitch_deg,"
          "sd_heading_deg")


@pytest.fixture(scope="module")
def ideal_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("sim")
    code = main(["simulate", "--kind", "mmv", "--out", str(out), "--duration", "400",
                 "--grade", "ideal", "--ideal-gnss", "--engine", "free-inertial",
                 "--rate", "100", "--seed", "3", "--json"])
    assert code == 0
    return out


def test_simulate_writes_a_valid_run_and_reports_json(ideal_run, capsys):
    cfg = load_run(ideal_run / "run.toml")
    assert cfg.engine == "free-inertial"
    assert cfg.alignment_method == "given"
    assert [g.file for g in cfg.gnss] == ["ant1.pos", "ant2.pos", "ant3.pos"]
    for name in ("imu.txt", "truth.nav", "simulation.json", "ant1.pos"):
        assert (ideal_run / name).stat().st_size > 0
    info = json.loads((ideal_run / "simulation.json").read_text())
    assert info["kind"] == "mmv" and info["info"]["seed"] == 3


def test_process_free_inertial_end_to_end_matches_the_truth(ideal_run, capsys):
    out = ideal_run / "out"
    capsys.readouterr()
    assert main(["process", str(ideal_run / "run.toml"), "--out", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["engine"] == "free-inertial"
    lines = (out / "trajectory.csv").read_text().splitlines()
    assert lines[0] == HEADER
    values = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
    truth = read_nav(ideal_run / "truth.nav")
    assert values.shape[0] == len(truth)
    assert_allclose(values[:, 0], truth.time_s, atol=1e-6)
    llh = np.column_stack([np.radians(values[:, 1]), np.radians(values[:, 2]), values[:, 3]])
    err = ned_error(llh, truth.llh)
    assert np.hypot(err[:, 0], err[:, 1]).max() < 0.05
    dh = (values[:, 9] - np.degrees(truth.rpy_rad[:, 2]) + 180.0) % 360.0 - 180.0
    assert np.abs(dh).max() < 0.001
    assert np.all((values[:, 9] >= 0) & (values[:, 9] < 360))
    sd = values[:, 10:19]
    assert np.all(np.isfinite(sd)) and np.all(sd[-1] >= sd[0])


def test_bad_run_file_exits_2_with_one_line(tmp_path, capsys):
    run = tmp_path / "run.toml"
    run.write_text('[imu]\nfile = "missing.txt"\nformat = "kfgins"\n\n[[gnss]]\n'
                   'file = "a.pos"\n\n[alignment]\nmethod = "given"\nlat_deg = 45.0\n'
                   'lon_deg = 9.0\nh_m = 0.0\nroll_deg = 0.0\npitch_deg = 0.0\n'
                   'heading_deg = 0.0\n\n[processing]\nengine = "free-inertial"\n')
    assert main(["process", str(run)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "missing.txt" in err
    assert not (tmp_path / "out" / "trajectory.csv").exists()


def test_simulate_refuses_bad_arguments(tmp_path, capsys):
    assert main(["simulate", "--out", str(tmp_path / "x"), "--antennas", "5"]) == 2
    assert "--antennas: expected a whole number in [0, 3], got 5" in capsys.readouterr().err
    assert main(["simulate", "--kind", "six-face", "--out", str(tmp_path / "y"),
                 "--duration", "10"]) == 2
    assert "--hold" in capsys.readouterr().err


def test_simulate_six_face_and_static_sessions(tmp_path):
    assert main(["simulate", "--kind", "six-face", "--out", str(tmp_path / "six"),
                 "--hold", "10", "--rate", "50"]) == 0
    cfg = load_run(tmp_path / "six" / "run.toml")
    assert cfg.imu.grade == "mems"
    assert len(cfg.static.windows) == 6
    assert main(["simulate", "--kind", "static", "--out", str(tmp_path / "st"),
                 "--duration", "60", "--rate", "50", "--engine", "free-inertial"]) == 0
    assert main(["process", str(tmp_path / "st" / "run.toml"), "--quiet"]) == 0
    lines = (tmp_path / "st" / "out" / "trajectory.csv").read_text().splitlines()
    assert len(lines) == 1 + 3001
    assert math.isclose(float(lines[-1].split(",")[0]) - float(lines[1].split(",")[0]), 60.0)
