"""``gino align`` and ``gino boresight`` on simulated run files."""

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gino.cli import main
from gino.runfile import load_run, write_run
from gino.simulate import simulate_mmv, simulate_static, write_run_files

KEYS = ("time_s", "lat_deg", "lon_deg", "h_m", "roll_deg", "pitch_deg", "heading_deg",
        "sd_roll_deg", "sd_pitch_deg", "sd_heading_deg", "method")


@pytest.fixture(scope="module")
def mmv_run(tmp_path_factory):
    sim = simulate_mmv(150.0, grade="tactical", antennas=3, seed=3, static_start_s=30.0,
                       static_end_s=10.0)
    folder = tmp_path_factory.mktemp("mmv")
    return sim, write_run_files(sim, folder, alignment="antennas")


def _json_last_line(capsys):
    out = capsys.readouterr().out.strip().splitlines()
    return json.loads(out[-1])


def test_align_json_has_the_design_keys(mmv_run, capsys):
    sim, run = mmv_run
    assert main(["align", str(run), "--json"]) == 0
    d = _json_last_line(capsys)
    for k in KEYS:
        assert k in d
    assert d["method"] == "antennas"
    rpy0 = np.degrees(sim.truth.rpy_rad[0])
    assert abs((d["heading_deg"] - rpy0[2] + 180) % 360 - 180) < 4 * d["sd_heading_deg"] + 0.05


def test_align_write_gives_a_given_run_that_reproduces_it(mmv_run, capsys, tmp_path):
    sim, run = mmv_run
    out = run.parent / "aligned.toml"
    assert main(["align", str(run), "--json", "--write", str(out)]) == 0
    first = _json_last_line(capsys)
    cfg = load_run(out)
    assert cfg.alignment_method == "given"
    assert main(["align", str(out), "--json"]) == 0
    again = _json_last_line(capsys)
    for k in ("time_s", "lat_deg", "lon_deg", "h_m", "roll_deg", "pitch_deg", "heading_deg",
              "sd_heading_deg"):
        assert_allclose(again[k], first[k], rtol=1e-9, atol=1e-9)


def test_align_text_output(mmv_run, capsys):
    _, run = mmv_run
    assert main(["align", str(run)]) == 0
    text = capsys.readouterr().out
    assert "method   antennas" in text and "heading" in text


def test_mems_static_alignment_fails_with_one_line(tmp_path, capsys):
    sim = simulate_static(120.0, grade="mems", seed=4, temperature_c=(20.0, 20.0, 900.0))
    run = write_run_files(sim, tmp_path, alignment="static-coarse")
    assert main(["align", str(run), "--json"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "hides the horizontal Earth rate" in err[0] and "kinematic" in err[0]


def test_boresight_recovers_the_simulated_lever_arms(mmv_run, capsys):
    sim, run = mmv_run
    out = run.parent / "calibrated.toml"
    assert main(["boresight", str(run), "--json", "--write", str(out)]) == 0
    d = _json_last_line(capsys)
    truth = np.array([g.lever_arm_b for g in sim.gnss])
    est = np.array([a["lever_arm_m"] for a in d["antennas"]])
    sd = np.array([a["sd_lever_arm_m"] for a in d["antennas"]])
    assert np.all(np.abs(est - truth) < 4 * sd + 0.005), (est - truth, sd)
    # the antennas' frame is the body frame here: the boresight is the identity
    sd_bore = np.array(d["sd_vehicle_to_body_rpy_deg"])
    assert np.all(np.abs(d["vehicle_to_body_rpy_deg"]) < 4 * sd_bore + 0.05)
    cfg = load_run(out)
    assert_allclose([g.lever_arm_m for g in cfg.gnss], est, atol=1e-4)


def test_boresight_without_a_trajectory_refuses_to_write_a_weak_yaw(mmv_run, capsys):
    _, run = mmv_run
    noref = run.parent / "noref.toml"
    write_run({k: v for k, v in load_run(run).data.items() if k != "reference"}, noref)
    assert main(["boresight", str(noref), "--json"]) == 0
    d = _json_last_line(capsys)
    assert d["source"] == "imu" and len(d["vehicle_to_body_rpy_deg"]) == 3
    out = run.parent / "bore.toml"
    assert main(["boresight", str(noref), "--write", str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "too weak to write" in err[0] and "--trajectory" in err[0]
    assert not out.exists()
