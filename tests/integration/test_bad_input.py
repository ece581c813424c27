"""Bad input end to end: ``gino process`` exits non-zero with one line on stderr naming the
file (line, key) and what was expected, and writes no output file."""

import numpy as np
import pytest

from ._edit import edit_rows, replace_line, scale_columns, set_keys


def _insert(i, row):
    return lambda lines: lines[:i] + [row] + lines[i + 1:]


def _swap(i):
    return lambda lines: lines[:i] + [lines[i + 1], lines[i]] + lines[i + 2:]


def _nan_in_row(i):
    def fn(lines):
        v = lines[i].split()
        v[2] = "nan"
        return lines[:i] + [" ".join(v) + "\n"] + lines[i + 1:]
    return fn


def _zero_sigma(lines):
    i = next(k for k, line in enumerate(lines) if not line.startswith("%")) + 5
    v = lines[i].split()
    v[7] = "0.0000"      # sdn: date, time, lat, lon, h, Q, ns, sdn
    return lines[:i] + [" ".join(v) + "\n"] + lines[i + 1:]


CASES = {
    # name: (damage(folder), exit code, words the one-line message must hold)
    "missing IMU file": (lambda d: (d / "imu.txt").unlink(), 2,
                         ["imu.txt", "file not found", "imu.file"]),
    "empty IMU file": (lambda d: (d / "imu.txt").write_text(""), 2, ["imu.txt", "empty"]),
    "empty GNSS file": (lambda d: (d / "ant2.pos").write_text(""), 2, ["ant2.pos", "empty"]),
    "missing GNSS file": (lambda d: (d / "ant3.pos").unlink(), 2,
                          ["ant3.pos", "file not found", "gnss[3].file"]),
    "malformed IMU line": (lambda d: edit_rows(d / "imu.txt", _insert(
        100, "388802.0 0.1 abc 0.2 0.1 0.1 0.1\n")), 2, ["imu.txt:101:3", "number", "'abc'"]),
    "short IMU line": (lambda d: edit_rows(d / "imu.txt", _insert(100, "388802.0 0.1 0.2\n")),
                       2, ["imu.txt:101", "expected 7 fields", "found 3"]),
    "NaN in IMU": (lambda d: edit_rows(d / "imu.txt", _nan_in_row(100)), 2,
                   ["imu.txt:101:3", "NaN"]),
    "IMU time backwards": (lambda d: edit_rows(d / "imu.txt", _swap(100)), 2,
                           ["imu.txt:102", "time goes backwards", "sorted"]),
    "GNSS time backwards": (lambda d: edit_rows(d / "ant1.pos", _swap(40)), 2,
                            ["ant1.pos:42", "time goes backwards"]),
    "zero GNSS sigma": (lambda d: edit_rows(d / "ant1.pos", _zero_sigma), 2,
                        ["ant1.pos:", "sdn must be > 0"]),
    "unknown run-file key": (lambda d: replace_line(d / "run.toml", r"^smoother = true",
                                                    "smoothr = true"), 2,
                             ["run.toml", "processing.smoothr", "did you mean 'smoother'"]),
    "unknown run-file table": (lambda d: replace_line(d / "run.toml", r"^\[processing\]",
                                                      "[procesing]"), 2,
                               ["run.toml", "procesing", "did you mean 'processing'"]),
    "wrong engine name": (lambda d: set_keys(d / "run.toml", processing={"engine": "ekf"}), 2,
                          ["run.toml", "processing.engine", "'ekf'", "eskf, seed-kalman"]),
    "not TOML": (lambda d: replace_line(d / "run.toml", r'^engine = "eskf"', "engine = eskf"),
                 2, ["run.toml", "TOML", "line"]),
    "wrong value type": (lambda d: set_keys(d / "run.toml", processing={"smoother": "yes"}), 2,
                         ["processing.smoother", "true or false"]),
    "IMU and GNSS do not overlap": (lambda d: set_keys(d / "run.toml",
                                                       imu={"time_offset_s": 5000.0}), 2,
                                    ["IMU spans", "do not overlap", "time_offset_s"]),
    "window outside the record": (lambda d: set_keys(d / "run.toml", processing={
        "start_s": 1.0, "end_s": 2.0}), 2, ["processing window", "0 IMU samples"]),
    "IMU rate differs from the run file": (lambda d: set_keys(d / "run.toml",
                                                              imu={"rate_hz": 200.0}), 2,
                                           ["imu.txt", "50 Hz", "rate_hz = 200"]),
    "accelerometers in g": (lambda d: scale_columns(d / "imu.txt", (4, 5, 6), 1 / 9.80665),
                            2, ["imu.txt", "look like g"]),
    "increments read as rates": (lambda d: set_keys(d / "run.toml", imu={"kind": "rate"}), 2,
                                 ["imu.txt", "velocity increments"]),
    "gyros in deg/s": (lambda d: scale_columns(d / "imu.txt", (1, 2, 3), np.degrees(1.0)), 1,
                       ["rejected", "GNSS positions", "gyro deg/s"]),
    "output folder is a file": (lambda d: (d / "out").write_text("not a folder"), 2,
                                ["output folder", "not a folder"]),
}


@pytest.mark.parametrize("name", list(CASES))
def test_bad_input_gives_one_line_and_no_output(run_copy, gino, name):
    damage, expected_code, words = CASES[name]
    damage(run_copy)
    code, out, err = gino("process", run_copy / "run.toml")
    assert code == expected_code, (code, err)
    assert len(err) == 1, err
    assert err[0].startswith("gino process: ")
    for w in words:
        assert w in err[0], (w, err[0])
    out_dir = run_copy / "out"
    assert not out_dir.is_dir() or list(out_dir.iterdir()) == []


def test_duplicated_epochs_are_dropped_with_a_warning(run_copy, gino):
    edit_rows(run_copy / "imu.txt", lambda lines: lines[:101] + [lines[100]] + lines[101:])
    code, out, err = gino("process", run_copy / "run.toml")
    assert code == 0 and err == []
    assert "warning       imu.txt: 1 duplicated IMU epochs dropped (first on line 102)" in out
    t = np.loadtxt(run_copy / "out" / "trajectory.csv", delimiter=",", skiprows=1, usecols=0)
    assert t.size == 7501


def test_installed_command_prints_one_line(run_copy):
    import subprocess
    import sys
    from pathlib import Path

    (run_copy / "imu.txt").unlink()
    exe = Path(sys.executable).with_name("gino")
    r = subprocess.run([str(exe), "process", str(run_copy / "run.toml")], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and "imu.txt" in r.stderr and "Traceback" not in r.stderr
