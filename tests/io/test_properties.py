"""Property tests: every reader (and ``load_project``) returns correct data or raises a
gino.errors exception, whatever the bytes (garbage, truncation, corrupted bytes, shuffled
columns, hostile characters, forged project structures)."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from gino.errors import GinoError
from gino.io import export, imr, kfgins, rtklib, sbet, text
from gino.io.detect import detect_format
from gino.io.table import scan_table
from gino.project import load_project, save_project
from gino.runfile import parse_run

from io_testdata import gnss, static_imu, trajectory

SETTINGS = settings(max_examples=40, deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])
CSV_CFG = {"columns": ["time", "ax", "ay", "az", "gx", "gy", "gz"], "delimiter": ","}
GNSS_CFG = {"columns": ["time", "lat", "lon", "h", "sd_n", "sd_e", "sd_d"], "delimiter": ","}
RUN = '[imu]\nfile = "imu.txt"\n[[gnss]]\nfile = "a.pos"\n'


def _readers():
    return {
        "kfgins-imu": kfgins.read_imu,
        "kfgins-gnss": kfgins.read_gnss,
        "kfgins-nav": kfgins.read_nav,
        "rtklib-pos": rtklib.read_pos,
        "imr": imr.read_imr,
        "sbet": sbet.read_sbet,
        "trajectory-csv": export.read_trajectory_csv,
        "csv-imu": lambda p: text.read_imu_csv(p, CSV_CFG),
        "csv-gnss": lambda p: text.read_gnss_csv(p, GNSS_CFG),
        "project": load_project,
        "detect": detect_format,
    }


def _valid_files(folder):
    """One valid file per reader."""
    imu, g, tr = static_imu(n=60), gnss(n=20, vel=True), trajectory(n=30)
    kfgins.write_imu(folder / "kfgins-imu", imu)
    kfgins.write_gnss(folder / "kfgins-gnss", g)
    kfgins.write_nav(folder / "kfgins-nav", tr)
    rtklib.write_pos(folder / "rtklib-pos", g, week=2300)
    imr.write_imr(folder / "imr", imu)
    sbet.write_sbet(folder / "sbet", tr)
    export.write_trajectory_csv(folder / "trajectory-csv", tr)
    rates = np.column_stack((imu.time_s, *imu.rates()[::-1]))
    np.savetxt(folder / "csv-imu", rates, delimiter=",", fmt="%.9g")
    np.savetxt(folder / "csv-gnss", np.column_stack((g.time_s, np.degrees(g.llh[:, :2]),
                                                     g.llh[:, 2], g.sd_ned_m)),
               delimiter=",", fmt="%.10g")
    save_project(folder / "project", parse_run(RUN, folder / "run.toml"), imu=imu, gnss=(g,),
                 reference=tr, settings={"windows": [[0.0, 1.0]]})
    return {k: (folder / ("kfgins-imu" if k == "detect" else k)).read_bytes()
            for k in _readers()}


@pytest.fixture(scope="module")
def valid(tmp_path_factory):
    return _valid_files(tmp_path_factory.mktemp("valid"))


def _call(reader, path):
    try:
        reader(path)
    except GinoError:
        pass


@SETTINGS
@given(data=st.binary(max_size=2000), which=st.sampled_from(sorted(_readers())))
def test_garbage_bytes(tmp_path, data, which):
    p = tmp_path / "garbage"
    p.write_bytes(data)
    _call(_readers()[which], p)


@SETTINGS
@given(data=st.text(alphabet=" \t\n,;%#.-+eE0123456789:/naNxGPST", max_size=600),
       which=st.sampled_from(sorted(_readers())))
def test_garbage_text_that_looks_numeric(tmp_path, data, which):
    p = tmp_path / "text"
    p.write_text(data)
    _call(_readers()[which], p)


@SETTINGS
@given(cut=st.floats(0.0, 1.0), which=st.sampled_from(sorted(_readers())))
def test_truncated_files(tmp_path, valid, cut, which):
    data = valid[which]
    p = tmp_path / "cut"
    p.write_bytes(data[:int(len(data) * cut)])
    _call(_readers()[which], p)


@SETTINGS
@given(pos=st.floats(0.0, 1.0), byte=st.integers(0, 255),
       which=st.sampled_from(sorted(_readers())))
def test_one_corrupted_byte(tmp_path, valid, pos, byte, which):
    data = bytearray(valid[which])
    data[min(int(len(data) * pos), len(data) - 1)] = byte
    p = tmp_path / "bad"
    p.write_bytes(bytes(data))
    _call(_readers()[which], p)


@SETTINGS
@given(order=st.permutations(["time", "ax", "ay", "az", "gx", "gy", "gz", "-"]),
       delim=st.sampled_from([",", ";", "whitespace"]), header=st.booleans())
def test_random_column_orders(tmp_path, order, delim, header):
    imu = static_imu(n=30).as_kind("rate")
    cols = {"time": imu.time_s, "-": np.full(len(imu), 7.0)}
    for i, a in enumerate("xyz"):
        cols["g" + a], cols["a" + a] = imu.gyro[:, i], imu.accel[:, i]
    sep = " " if delim == "whitespace" else delim
    lines = [sep.join(order)] if header else []
    lines += [sep.join(repr(float(cols[c][k])) for c in order) for k in range(len(imu))]
    p = tmp_path / "imu.csv"
    p.write_text("\n".join(lines) + "\n")
    spec = {c: order.index(c) + 1 for c in order if c != "-"}
    if header:
        spec = {c: c for c in spec}
    back = text.read_imu_csv(p, {"columns": spec, "delimiter": delim})
    assert np.array_equal(back.time_s, imu.time_s)
    assert np.array_equal(back.gyro, imu.gyro) and np.array_equal(back.accel, imu.accel)


@SETTINGS
@given(values=st.lists(st.floats(-1e6, 1e6, allow_nan=False, allow_subnormal=False),
                       min_size=12, max_size=12),
       fmt=st.sampled_from(["%r", "%.3f", "%.12e", "%.17g", "%g"]))
def test_numbers_read_exactly_as_python_float(tmp_path, values, fmt):
    rows = [[100.0 + k] + values[k * 6:(k + 1) * 6] for k in range(2)]
    text_ = "".join(" ".join(fmt % v if fmt != "%r" else repr(v) for v in r) + "\n" for r in rows)
    p = tmp_path / "imu.txt"
    p.write_text(text_)
    # the table layer (values of any size; the IMU reader also bounds them physically)
    values = scan_table(p, ncols=7, delimiter="whitespace", header="no").values
    ref = np.array([[float(x) for x in line.split()] for line in text_.splitlines()])
    assert np.array_equal(values, ref)


@SETTINGS
@given(data=st.text(max_size=400))
def test_run_file_garbage(data):
    try:
        parse_run(data)
    except GinoError:
        pass


def test_valid_files_read(valid, tmp_path):
    for which, data in valid.items():
        p = tmp_path / which
        p.write_bytes(data)
        _readers()[which](p)
    assert_allclose(kfgins.read_imu(tmp_path / "kfgins-imu").time_s[0], 456300.0)


@SETTINGS
@given(values=st.lists(st.floats(-1e12, 1e12, allow_nan=False), min_size=1, max_size=30),
       decimals=st.integers(0, 12))
def test_fixed_point_formatting_is_within_half_a_last_digit(values, decimals):
    from gino.io._format import format_table
    v = np.array(values)[:, None]
    text = b"".join(bytes(c) for c in format_table(v, decimals)).decode().split()
    back = np.array([float(x) for x in text])
    # decimals are dropped while |v| x 10^d would not be an exact float integer (9e15)
    eff = np.array([next((d for d in range(decimals, 0, -1) if abs(x) * 10.0 ** d < 9e15), 0)
                    for x in v[:, 0]])
    tol = 0.5 * 10.0 ** -eff + np.abs(v[:, 0]) * 1e-15   # plus the float error of v x 10^d
    assert np.all(np.abs(back - v[:, 0]) <= tol + 1e-300)
    assert all(("." in x) == (decimals > 0 and abs(val) * 10 < 9e15)
               for x, val in zip(text, v[:, 0]))


# ----------------------------------------------------------------- one tokenizer

#: characters Python's str.split() takes for whitespace but the scanner does not
HOSTILE = "\u00a0\u0085\x1c\x1d\x1e\x1f\x0b\x0c\u2028\u3000"


def test_fast_and_exact_paths_split_a_row_alike(tmp_path):
    # the reproduction of issue 16: a skipped text column holding U+00A0 and a >= 20-digit
    # number on the same row (which sends the row to the exact re-read)
    p = tmp_path / "imu.txt"
    rows = [f"{100 + k}.0 name\u00a05.0 0.001 0.002 0.003 0.1 0.2 0.300000000000000000001"
            for k in range(3)]
    p.write_text("\n".join(rows) + "\n", encoding="utf-8")
    cfg = {"columns": ["time", "-", "gx", "gy", "gz", "ax", "ay", "az"],
           "delimiter": "whitespace", "gyro_unit": "rad", "accel_unit": "m/s"}
    imu = text.read_imu_csv(p, cfg)
    assert_allclose(imu.gyro, [[0.001, 0.002, 0.003]] * 3, rtol=0, atol=0)
    assert_allclose(imu.accel[:, 2], 0.3, rtol=0, atol=0)


@SETTINGS
@given(junk=st.text(alphabet=HOSTILE + "ab_", min_size=1, max_size=6),
       digits=st.integers(15, 30), delim=st.sampled_from([",", ";", "whitespace"]),
       seed=st.integers(0, 2**32 - 1))
def test_rows_with_hostile_characters_read_as_python_float_of_the_scanner_fields(
        tmp_path, junk, digits, delim, seed):
    rng = np.random.default_rng(seed)
    vals = rng.normal(size=(4, 3))
    sep = " " if delim == "whitespace" else delim
    long = "0." + "1" * digits
    lines = [sep.join([f"{k}.5", f"x{junk}y", repr(float(vals[k, 0])), long,
                       repr(float(vals[k, 2]))]) for k in range(4)]
    p = tmp_path / "t.txt"
    p.write_text("\n".join(lines) + "\n", encoding="utf-8")
    try:
        tab = scan_table(p, ncols=5, types=[0, 5, 0, 0, 0], delimiter=delim, header="no")
    except GinoError:
        # the junk held a separator of its own (never with whitespace: none is in HOSTILE)
        assert delim != "whitespace" and any(c in junk for c in delim)
        return
    assert_allclose(tab.values[:, [2, 3, 4]],
                    np.column_stack((vals[:, 0], np.full(4, float(long)), vals[:, 2])),
                    rtol=0, atol=0)


# ----------------------------------------------------------------- forged projects

_TAGS = st.sampled_from(["gino.types:ImuData", "gino.result:Result", "gino.__main__:main",
                         "os:system", "builtins:eval", "", "gino_gui.state.calibration:"
                         "CalibrationSession", "gino.types:Trajectory"])
_ATTR = st.one_of(st.integers(-2**62, 2**62), st.floats(allow_nan=True),
                  # HDF5 strings are UTF-8: no NUL, no lone surrogates (h5py cannot write them)
                  st.text(st.characters(blacklist_characters="\x00",
                                        blacklist_categories=("Cs",)), max_size=8),
                  st.binary(min_size=1, max_size=8), st.booleans())


@st.composite
def _tree(draw, depth=0):
    """A random group layout: meta attributes of the project encoding, plain attributes,
    datasets and sub-groups."""
    node = {"attrs": {}, "data": {}, "groups": {}}
    if draw(st.booleans()):
        node["attrs"]["__class__"] = draw(_TAGS)
    if draw(st.booleans()):
        node["attrs"]["__type__"] = draw(st.sampled_from(
            ["dict", "list", "tuple", "list-records", "tuple-records", "set", ""]))
    if draw(st.booleans()):
        node["attrs"]["__len__"] = draw(st.integers(-3, 2**40))
    if draw(st.booleans()):
        node["attrs"]["__keys__"] = draw(st.sampled_from(['["a"]', "[1]", "{", '"x"', "[]"]))
    for name in draw(st.lists(st.sampled_from(["a", "0", "1", "time_s", "gyro", "tag"]),
                              max_size=3, unique=True)):
        node["attrs"][name] = draw(_ATTR)
    for name in draw(st.lists(st.sampled_from(["time_s", "0", "x", "llh"]), max_size=2,
                              unique=True)):
        node["data"][name] = draw(st.lists(st.floats(allow_nan=True), max_size=5))
    if depth < 2:
        for name in draw(st.lists(st.sampled_from(["0", "1", "a", "trajectory"]), max_size=2,
                                  unique=True)):
            node["groups"][name] = draw(_tree(depth + 1))
    return node


def _write_tree(group, node):
    for k, v in node["attrs"].items():
        group.attrs[k] = np.void(v) if isinstance(v, bytes) else v
    for k, v in node["data"].items():
        group.create_dataset(k, data=np.array(v, float))
    for k, sub in node["groups"].items():
        if k not in group:
            _write_tree(group.create_group(k), sub)


@SETTINGS
@given(entry=st.sampled_from(["imu", "gnss", "reference", "result", "alignment", "settings",
                              "extras", "inputs"]),
       tree=_tree())
def test_forged_project_structures_give_a_named_error(tmp_path, entry, tree):
    import h5py
    p = tmp_path / "forged.h5"
    save_project(p, parse_run(RUN, tmp_path / "run.toml"))
    with h5py.File(p, "r+") as f:
        if entry in f.attrs:
            del f.attrs[entry]
        if entry in f:
            del f[entry]
        _write_tree(f.create_group(entry), tree)
    try:
        load_project(p)
    except GinoError:
        pass
