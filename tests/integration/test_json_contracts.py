"""``--json`` subcommands (DESIGN §3): the last stdout line is one JSON object with the
documented keys; the numbers agree with what ``gino process`` uses."""

import json
import tomllib

import numpy as np
import pytest
import tomli_w

ALIGN_KEYS = {"time_s", "lat_deg", "lon_deg", "h_m", "roll_deg", "pitch_deg", "heading_deg",
              "sd_roll_deg", "sd_pitch_deg", "sd_heading_deg", "method"}
SYNC_KEYS = {"offset_s", "correlation"}
INSPECT_KEYS = {"format", "n", "t0_s", "t1_s", "rate_hz", "gaps", "problems"}


def _last_json(out):
    return json.loads(out.strip().splitlines()[-1])


@pytest.mark.parametrize("method", ["given", "static-coarse", "antennas"])
def test_align_json_is_the_initial_state_of_process(run_copy, gino, method):
    run = run_copy / "run.toml"
    if method != "given":
        data = tomllib.loads(run.read_text())
        data["alignment"] = {"method": method, "start_s": 388800.0, "end_s": 388828.0}
        run.write_text(tomli_w.dumps(data))
    code, out, err = gino("align", run, "--json")
    assert code == 0, err
    aligned = _last_json(out)
    assert ALIGN_KEYS <= set(aligned) and aligned["method"] == method
    code, out, err = gino("process", run, "--json")
    assert code == 0, err
    used = _last_json(out)["alignment"]
    assert used["method"] == method
    for key in ALIGN_KEYS - {"method"}:
        assert used[key] == pytest.approx(aligned[key], rel=1e-9, abs=1e-9), key
    assert 0.0 <= aligned["heading_deg"] < 360.0


def test_sync_json(sim_folder, gino, tmp_path):
    import shutil
    shutil.copytree(sim_folder, tmp_path / "run")
    code, out, err = gino("sync", tmp_path / "run" / "run.toml", "--json")
    assert code == 0, err
    d = _last_json(out)
    assert SYNC_KEYS <= set(d)
    # the simulated clocks agree: the offset is zero within a few IMU intervals
    assert abs(d["offset_s"]) < 0.06 and 0.5 < d["correlation"] <= 1.0


@pytest.mark.parametrize("name, fmt, n, rate", [("imu.txt", "kfgins-imu", 7501, 50.0),
                                                ("ant1.pos", "rtklib-pos", 151, 1.0),
                                                ("truth.nav", "kfgins-nav", 1501, 10.0)])
def test_inspect_json(sim_folder, gino, name, fmt, n, rate):
    code, out, err = gino("inspect", sim_folder / name, "--json")
    assert code == 0, err
    d = _last_json(out)
    assert INSPECT_KEYS <= set(d)
    assert d["format"] == fmt and d["n"] == n
    np.testing.assert_allclose(d["rate_hz"], rate, rtol=1e-6)
    assert d["t0_s"] == 388800.0 and d["t1_s"] == 388950.0


def test_inspect_of_a_broken_file_is_one_line(run_copy, gino):
    lines = (run_copy / "imu.txt").read_text().splitlines(keepends=True)
    lines[10] = "388800.2 1 2 x 4 5 6\n"
    (run_copy / "imu.txt").write_text("".join(lines))
    code, out, err = gino("inspect", run_copy / "imu.txt", "--format", "kfgins-imu", "--json")
    assert code == 2 and len(err) == 1 and "imu.txt:11" in err[0]
