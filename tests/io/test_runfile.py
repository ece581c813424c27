"""Run-file parsing, validation messages, defaults and the TOML round trip."""

import pytest

from gino.errors import RunFileError
from gino.runfile import PROCESSING_KEYS, load_run, parse_run, write_run

BASE = """
[imu]
file = "imu.txt"
format = "kfgins"

[[gnss]]
file = "ant1.pos"
format = "rtklib-pos"
lever_arm_m = [0.0, 0.0, -1.2]
"""


def test_minimal_run_gets_defaults():
    run = parse_run(BASE)
    assert run.imu["kind"] == "auto"
    assert run.imu["sensor_to_body_rpy_deg"] == [0.0, 0.0, 0.0]
    assert run.gnss[0]["name"] == "ant1"
    assert run.processing["engine"] == "eskf"
    assert run.processing["smoother"] is True
    assert run.alignment["method"] == "static-coarse"
    assert run.output["formats"] == ["csv"]
    assert run.output["rate_hz"] == 0.0
    assert run.reference is None


@pytest.mark.parametrize("edit, message", [
    (("lever_arm_m = [0.0, 0.0, -1.2]", "lever_arm_m = [0.0, 0.0]"),
     r"gnss\[1\]\.lever_arm_m: expected 3 numbers, got 2"),
    (("lever_arm_m", "lever_arm"), r"gnss\[1\]\.lever_arm: unknown key \(did you mean 'lever_arm_m'\?\)"),
    (('format = "kfgins"', 'formt = "kfgins"'), r"imu\.formt: unknown key \(did you mean 'format'\?\)"),
    (('format = "kfgins"', 'format = "kfgin"'), r"imu\.format: 'kfgin' is not allowed \(did you mean 'kfgins'\?\)"),
    (('file = "imu.txt"', ''), r"imu\.file: missing \(required\)"),
])
def test_bad_keys_are_named(edit, message):
    with pytest.raises(RunFileError, match=message):
        parse_run(BASE.replace(*edit))


def test_second_antenna_is_counted_from_one():
    text = BASE + '\n[[gnss]]\nfile = "b.pos"\nlever_arm_m = [1, 2]\n'
    with pytest.raises(RunFileError, match=r"gnss\[2\]\.lever_arm_m: expected 3 numbers, got 2"):
        parse_run(text)


def test_key_in_the_wrong_table_says_where_it_belongs():
    with pytest.raises(RunFileError, match=r"processing\.lever_arm_m: unknown key \('lever_arm_m' belongs in \[gnss\]\)"):
        parse_run(BASE + "\n[processing]\nlever_arm_m = [0, 0, 0]\n")


@pytest.mark.parametrize("table, message", [
    ("[processing]\nzupt = 1", r"processing\.zupt: expected true or false, got 1"),
    ("[processing]\nstates = 18", r"processing\.states: 18 is not allowed"),
    ("[processing]\nstart_s = 10\nend_s = 5", r"processing\.end_s: must be after start_s"),
    ("[processing]\ngnss_outages = [[5, 2]]", r"processing\.gnss_outages\[1\]: start 5.0 must be before end 2.0"),
    ("[alignment]\nmethod = 'given'\nlat_deg = 1", r"alignment\.lon_deg: missing \(required\)"),
    ("[alignment]\nmethod = 'static-coarse'\nlat_deg = 1", r"alignment\.lat_deg: not used by method 'static-coarse' \(only by given\)"),
    ("[alignment]\nmethod = 'gven'", r"alignment\.method: 'gven' is not allowed \(did you mean 'given'\?\)"),
    ("[output]\nformats = ['sbat']", r"output\.formats: 'sbat' is not allowed \(did you mean 'sbet'\?\)"),
    ("[static]\nwindows = [[1, 2, 3]]", r"static\.windows\[1\]: expected 2 numbers, got 3"),
    ("[imu.csv]\ncolumns = ['time', 'ax']", r"imu\.csv\.columns: no 'gx' column"),
    ("[imu.csv]\ncolumns = ['time', 'gx', 'gy', 'gz', 'ax', 'ay', 'az']\naccel_unit = 'm/s'",
     r"imu\.csv: accel_unit and gyro_unit disagree"),
    ("[gnss.sd_scale]\nflaot = 2", r"gnss\[1\]\.sd_scale\.flaot: unknown quality \(did you mean 'float'\?\)"),
    ("[outptu]\ndir = 'x'", r"outptu: unknown table or key \(did you mean 'output'\?\)"),
])
def test_bad_values_are_named(table, message):
    with pytest.raises(RunFileError, match=message):
        parse_run(BASE + "\n" + table + "\n")


def test_free_subtables_of_other_areas_are_kept():
    text = (BASE + "\n[imu.errors]\ngyro_bias_deg_h = 1.5\n[imu.denoise]\nmethod = 'fir'\n"
            "cutoff_hz = 10.0\n")
    run = parse_run(text)
    assert run.imu["errors"] == {"gyro_bias_deg_h": 1.5}
    assert run.imu["denoise"] == {"method": "fir", "cutoff_hz": 10.0}


@pytest.mark.parametrize("table, message", [
    ("[imu.denoise]\nmethod = 'wavelet'\nlevel = 0\n",
     r"imu\.denoise\.level: expected an integer 1\.\.10, got 0"),
    ("[imu.denoise]\nmethod = 'fir'\n", r"imu\.denoise\.cutoff_hz: expected a frequency > 0"),
    ("[imu.denoise]\nmetod = 'fir'\n", r"imu\.denoise\.metod: unknown key"),
    ("[imu.bias]\nmax_degree = -1\n", r"imu\.bias\.max_degree"),
    ("[imu.calibration]\nbogus = 1\n", r"imu\.calibration\.bogus"),
])
def test_preprocess_tables_are_checked_when_the_run_is_loaded(tmp_path, table, message):
    with pytest.raises(RunFileError, match=message):
        parse_run(BASE + "\n" + table)
    (tmp_path / "run.toml").write_text(BASE + "\n" + table)
    with pytest.raises(RunFileError, match=r"run\.toml: " + message):
        load_run(tmp_path / "run.toml")


def test_given_alignment_keys():
    text = BASE + """
[alignment]
method = "given"
lat_deg = 45.0
lon_deg = 9.0
h_m = 120.0
roll_deg = 0.5
pitch_deg = -0.2
heading_deg = 271.0
sd_heading_deg = 0.5
"""
    al = parse_run(text).alignment
    assert al["vel_ned_mps"] == [0.0, 0.0, 0.0]
    assert al["sd_heading_deg"] == 0.5
    assert "sd_roll_deg" not in al


def test_every_processing_key_has_a_doc_or_choices():
    for name, key in PROCESSING_KEYS.items():
        assert key.doc or key.choices, name


def test_round_trip_through_toml_text(tmp_path):
    text = BASE + """
[alignment]
method = "antennas"
antenna_b = [[0, 0, -1], [1, 0, -1], [0, 1, -1]]
[processing]
gnss_outages = [[100.0, 160.0]]
[static]
windows = [[0, 60]]
[output]
formats = ["kml", "sbet"]
"""
    run = parse_run(text, tmp_path / "run.toml")
    assert run.output["formats"] == ["csv", "kml", "sbet"]
    again = parse_run(run.to_toml(), tmp_path / "run.toml")
    assert again.data == run.data
    path = write_run(run, tmp_path / "run.toml")
    assert load_run(path).data == run.data


def test_paths_resolve_relative_to_the_run_file(tmp_path):
    run = parse_run(BASE, tmp_path / "sub" / "run.toml")
    assert run.resolve(run.imu["file"]) == (tmp_path / "sub" / "imu.txt").resolve()


def test_write_elsewhere_rebases_relative_paths(tmp_path):
    run = parse_run(BASE, tmp_path / "a" / "run.toml")
    write_run(run, tmp_path / "b" / "c" / "run.toml")
    moved = load_run(tmp_path / "b" / "c" / "run.toml")
    assert moved.resolve(moved.imu["file"]) == (tmp_path / "a" / "imu.txt").resolve()
    assert moved.resolve(moved.gnss[0]["file"]) == (tmp_path / "a" / "ant1.pos").resolve()


def test_invalid_toml_names_the_file(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[imu\nfile=1")
    with pytest.raises(RunFileError, match="bad.toml: not valid TOML"):
        load_run(p)


def test_updated_merges_and_revalidates():
    run = parse_run(BASE)
    new = run.updated({"processing": {"engine": "seed-kalman"}})
    assert new.processing["engine"] == "seed-kalman"
    assert run.processing["engine"] == "eskf"
    with pytest.raises(RunFileError, match="processing.engine"):
        run.updated({"processing": {"engine": "nope"}})


def test_properties_are_copies():
    run = parse_run(BASE)
    run.imu["file"] = "changed"
    assert run.imu["file"] == "imu.txt"
