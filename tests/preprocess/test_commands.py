"""The gino subcommands of the preprocessing area, end to end on simulated and shared data."""

import json
import tomllib
from dataclasses import replace

import numpy as np
import pytest

from gino.cli import main
from gino.io import kfgins
from gino.runfile import load_run, write_run


def _json_line(capsys):
    out = capsys.readouterr().out.strip().splitlines()
    return json.loads(out[-1])


@pytest.fixture(scope="module")
def mmv_run(tmp_path_factory):
    from gino.simulate import simulate_mmv, write_run_files
    from gino.simulate.gnss import GnssOptions
    # 5 Hz Doppler velocities of 5 mm/s: the offset is determined to ~1.5 ms
    sim = simulate_mmv(300.0, antennas=1, grade="tactical", seed=3, static_start_s=40.0,
                       static_end_s=20.0, gnss=GnssOptions(rate_hz=5.0, sd_vel_mps=0.005))
    folder = tmp_path_factory.mktemp("mmv")
    return sim, write_run_files(sim, folder)


@pytest.fixture(scope="module")
def static_run(tmp_path_factory):
    from gino.simulate import simulate_static, write_run_files
    sim = simulate_static(300.0, imu_rate_hz=100.0, grade="mems", antennas=1, seed=4,
                          temperature_c=(20.0, 30.0, 200.0))
    return sim, write_run_files(sim, tmp_path_factory.mktemp("static"))


def test_sync_recovers_a_shift_of_the_imu_tags(mmv_run, tmp_path, capsys):
    sim, run_path = mmv_run
    shift = 0.0437
    # the IMU clock runs 43.7 ms behind the GNSS: add +43.7 ms to its tags
    kfgins.write_imu(tmp_path / "imu.txt", replace(sim.imu, time_s=sim.imu.time_s - shift))
    cfg = load_run(run_path)
    data = cfg.data
    data["imu"]["file"] = str(tmp_path / "imu.txt")
    data["gnss"][0]["file"] = str(cfg.resolve(data["gnss"][0]["file"]))
    data["reference"]["file"] = str(cfg.resolve(data["reference"]["file"]))
    write_run(data, tmp_path / "run.toml")
    assert main(["sync", str(tmp_path / "run.toml"), "--json", "--against", "velocities"]) == 0
    res = _json_line(capsys)
    assert res["against"] == "velocities" and "(velocities)" in res["signal"]
    # the simulated antenna sees the vehicle's vibration through its lever arm: ~2 ms sigma
    assert res["sd_offset_s"] < 0.003
    assert abs(res["offset_s"] - shift) < 3 * res["sd_offset_s"]
    assert res["correlation"] > 0.99
    snippet = tomllib.loads((tmp_path / "sync.toml").read_text())
    assert snippet["imu"]["time_offset_s"] == pytest.approx(res["offset_s"])
    # with most of the offset already applied, the total is still reported
    data["imu"]["time_offset_s"] = 0.04
    write_run(data, tmp_path / "run2.toml")
    assert main(["sync", str(tmp_path / "run2.toml"), "--json", "--against", "velocities",
                 "--write", str(tmp_path / "run3.toml")]) == 0
    res2 = _json_line(capsys)
    assert res2["offset_s"] == pytest.approx(res["offset_s"], abs=2e-4)
    assert res2["residual_offset_s"] == pytest.approx(res["offset_s"] - 0.04, abs=2e-4)
    assert load_run(tmp_path / "run3.toml").imu.time_offset_s == pytest.approx(res2["offset_s"])


def test_sync_aligns_what_the_filter_uses(mmv_run, tmp_path, capsys):
    """Positions for a position-aided run; with gnss_velocity also the velocities, whose
    lag (none in the simulation) is written as gnss_velocity_latency_s."""
    sim, run_path = mmv_run
    assert main(["sync", str(run_path), "--json", "--out", str(tmp_path / "s.toml")]) == 0
    res = _json_line(capsys)
    assert res["against"] == "positions" and "(positions)" in res["signal"]
    assert "velocity_latency_s" not in res
    # positions differenced at 5 Hz with 15 mm noise: a sigma of about 20 ms
    assert abs(res["offset_s"]) < 3 * res["sd_offset_s"] and res["sd_offset_s"] < 0.03
    cfg = load_run(run_path)
    write_run(cfg.updated({"processing": {"gnss_velocity": True}}), tmp_path / "vel.toml")
    assert main(["sync", str(tmp_path / "vel.toml"), "--json", "--write",
                 str(tmp_path / "vel2.toml")]) == 0
    res = _json_line(capsys)
    assert res["against"] == "both"
    assert abs(res["velocity_latency_s"]) < 3 * res["sd_velocity_latency_s"]
    written = load_run(tmp_path / "vel2.toml").engine_options
    assert written.gnss_velocity_latency_s == pytest.approx(res["velocity_latency_s"])


def test_static_command_writes_the_run_file_windows(mmv_run, tmp_path, capsys):
    sim, run_path = mmv_run
    out = tmp_path / "static.toml"
    assert main(["static", str(run_path), "--out", str(out), "--json"]) == 0
    res = _json_line(capsys)
    windows = tomllib.loads(out.read_text())["static"]["windows"]
    assert res["n"] == len(windows) >= 2
    first, last = sim.static_windows[0], sim.static_windows[-1]
    # the vehicle starts and stops gently: the edges may reach ~2 s into the motion
    np.testing.assert_allclose(windows[0], [first.start_s, first.end_s], atol=3.0)
    np.testing.assert_allclose(windows[-1], [last.start_s, last.end_s], atol=3.0)


def test_allan_bias_denoise_and_drift_commands_on_a_static_run(static_run, tmp_path, capsys):
    sim, run_path = static_run
    assert main(["allan", str(run_path), "--out", str(tmp_path / "errors.toml"), "--json"]) == 0
    errors = tomllib.loads((tmp_path / "errors.toml").read_text())["imu"]["errors"]
    arw = sim.error_model.gyro_arw_rad_sqrts / (np.pi / 180 / 60)
    assert errors["gyro_arw_deg_sqrth"] == pytest.approx(arw, rel=0.15)
    assert _json_line(capsys)["errors"] == pytest.approx(errors)

    assert main(["bias", str(run_path), "--variable", "time", "--out",
                 str(tmp_path / "bias.toml"), "--write", str(tmp_path / "run_bias.toml")]) == 0
    capsys.readouterr()
    bias = tomllib.loads((tmp_path / "bias.toml").read_text())["imu"]["bias"]
    assert bias["variable"] == "time" and len(bias["gyro_coeffs_deg_h"]) == 3
    assert load_run(tmp_path / "run_bias.toml").imu.bias.variable == "time"

    assert main(["denoise", str(run_path), "--method", "wavelet", "--wavelet", "db4", "--level",
                 "5", "--out", str(tmp_path / "denoise.toml"), "--json"]) == 0
    res = _json_line(capsys)
    assert len(res["bands_hz"]) == 5 and max(res["std_ratio"]["gyro"]) < 0.9
    assert tomllib.loads((tmp_path / "denoise.toml").read_text())["imu"]["denoise"]["level"] == 5

    assert main(["drift", str(run_path), "--out", str(tmp_path / "drift.json"), "--json",
                 "--series", str(tmp_path / "drift.csv")]) == 0
    res = _json_line(capsys)
    assert set(res) >= {"roll", "pitch", "heading", "duration_s"}
    assert (tmp_path / "drift.csv").read_text().startswith("time_s,roll_err_deg")


def test_calibrate_six_face_from_an_imu_file(tmp_path, capsys):
    from gino.simulate import simulate_six_face
    sim = simulate_six_face(grade="mems", seed=5, hold_s=40.0, lead_s=10.0)
    kfgins.write_imu(tmp_path / "session.txt", sim.imu)
    assert main(["calibrate", "--imu", str(tmp_path / "session.txt"), "--lat-deg", "45",
                 "--h-m", "100", "--json"]) == 0
    res = _json_line(capsys)
    assert sorted(res["faces"]) == ["x+", "x-", "y+", "y-", "z+", "z-"]
    assert not res["gyro_scale_resolved"] and "not estimated" in res["messages"][0]
    table = tomllib.loads((tmp_path / "calibration.toml").read_text())["imu"]["calibration"]
    true_scale_ppm = sim.imu_errors["accel_scale"] * 1e6
    np.testing.assert_allclose(table["accel_scale_ppm"], true_scale_ppm,
                               atol=4 * max(table["accel_scale_sd_ppm"]))


def test_calibrate_a_session_run_file_without_gnss_and_write_a_copy(tmp_path, capsys):
    """A calibration table has no GNSS: ``gino calibrate`` takes a run file of only [imu]
    and ``--write`` keeps it one; ``gino process`` still
    needs the antennas."""
    from gino.errors import RunFileError
    from gino.simulate import simulate_six_face
    sim = simulate_six_face(grade="mems", seed=5, hold_s=40.0, lead_s=10.0)
    kfgins.write_imu(tmp_path / "session.txt", sim.imu)
    run = tmp_path / "table.toml"
    run.write_text('[imu]\nfile = "session.txt"\nformat = "kfgins"\n')
    assert main(["calibrate", str(run), "--lat-deg", "45", "--h-m", "100", "--write",
                 str(tmp_path / "calibrated.toml"), "--json"]) == 0
    assert sorted(_json_line(capsys)["faces"]) == ["x+", "x-", "y+", "y-", "z+", "z-"]
    copy = load_run(tmp_path / "calibrated.toml", need_gnss=False)
    assert copy.gnss == () and "gnss" not in copy.data
    assert copy.imu.calibration is not None
    with pytest.raises(RunFileError, match=r"gnss: missing \(required\)"):
        load_run(run)


def test_calibrate_multi_position_on_the_xsens_files(shared_data, tmp_path, capsys):
    folder = shared_data / "imu_tk_xsens_multipos"
    assert main(["calibrate", "--method", "multi-position", "--xyz", str(folder / "xsens_acc.mat"),
                 str(folder / "xsens_gyro.mat"), "--gravity", "9.81744", "--nominal-offset",
                 "32768", "--nominal-scale", "auto", "--out", str(tmp_path / "cal.toml"),
                 "--json"]) == 0
    res = _json_line(capsys)
    assert res["accel_rms_after_pct_g"] < 0.5 < res["accel_rms_before_pct_g"]
    table = tomllib.loads((tmp_path / "cal.toml").read_text())["imu"]["calibration"]
    assert np.array(table["accel_matrix"]).shape == (3, 3)


def test_bad_inputs_exit_with_code_2(tmp_path, capsys):
    assert main(["calibrate"]) == 2
    assert "exactly one input" in capsys.readouterr().err
    (tmp_path / "junk.txt").write_text("hello\n")
    assert main(["static", "--imu", str(tmp_path / "junk.txt")]) == 2


def test_sync_json_contract_on_drive_0708(shared_data, tmp_path, capsys):
    folder = shared_data / "rtklibexplorer_gnss_imu" / "drive_0708"
    write_run({"imu": {"file": str(folder / "DERIVED_imu_1934_gpst_si.csv"), "format": "csv",
                       "csv": {"columns": ["time", "ax", "ay", "az", "gx", "gy", "gz"],
                               "time_format": "unix-gpst"}},
               "gnss": [{"file": str(folder / "gnss_1934_sf.pos"), "format": "rtklib-pos"}]},
              tmp_path / "drive.toml")
    assert main(["sync", str(tmp_path / "drive.toml"), "--json", "--against", "both"]) == 0
    res = _json_line(capsys)
    # FINDINGS.md: -0.195 s against the fix positions, -0.076 s against the velocities,
    # which lag the positions by about 0.127 s
    assert res["against"] == "both"
    assert -0.23 < res["offset_s"] < -0.17 and res["correlation"] > 0.99
    assert -0.1 < res["offset_velocities_s"] < -0.05
    assert res["velocity_latency_s"] == pytest.approx(0.127, abs=0.015)


def test_sync_on_the_three_antenna_heading_of_the_sample_run(tmp_path, capsys):
    from pathlib import Path
    run = Path(__file__).resolve().parents[2] / "sample_data" / "sample_run.toml"
    assert main(["sync", str(run), "--signal", "antennas", "--out", str(tmp_path / "s.toml"),
                 "--json"]) == 0
    res = _json_line(capsys)
    # the sample run has no offset; 1 Hz antennas give a sigma of 7-10 ms
    assert res["sd_offset_s"] < 0.015
    assert abs(res["offset_s"]) < 3 * res["sd_offset_s"]
    assert res["correlation"] > 0.99 and "antenna heading" in res["signal"]
