"""HDF5 project: exact round trip of run, inputs, settings and results; atomic writes."""

import numpy as np
import pytest

from gino.errors import FileFormatError
from gino.pipeline import RunInputs
from gino.project import load_project, save_project
from gino.result import InnovationSeries, Outlier, Result
from gino.runfile import parse_run
from gino.types import ImuErrorModel, InitialState, StaticWindow

from io_testdata import gnss, static_imu, trajectory

RUN = """
[imu]
file = "imu.txt"
[imu.denoise]
method = "wavelet"
level = 4
[[gnss]]
file = "a.pos"
lever_arm_m = [0.0, 0.5, -1.2]
[static]
windows = [[0.0, 60.0]]
[processing]
engine = "seed-kalman"
gnss_outages = [[100.0, 160.0]]
"""


def _result():
    tr = trajectory()
    n = len(tr)
    cov = np.tile(np.eye(9) * 1e-4, (n, 1, 1))
    tr_cov = type(tr)(time_s=tr.time_s, llh=tr.llh, vel_n=tr.vel_n, q_nb=tr.q_nb,
                      sd_ned_m=tr.sd_ned_m, sd_vel_ned_mps=tr.sd_vel_ned_mps,
                      sd_rpy_rad=tr.sd_rpy_rad, cov=cov, name="smoothed")
    init = InitialState(time_s=tr.time_s[0], llh=tr.llh[0], vel_n=tr.vel_n[0], q_nb=tr.q_nb[0],
                        sd_ned_m=[0.1] * 3, sd_vel_ned_mps=[0.01] * 3,
                        sd_rpy_rad=[0.01, 0.01, np.inf], method="given",
                        warnings=("short window",))
    rng = np.random.default_rng(5)
    innov = InnovationSeries(time_s=tr.time_s[::10], value=rng.normal(size=(30, 3)),
                             sd=np.ones((30, 3)), accepted=rng.random(30) > 0.1,
                             components=("N", "E", "D"))
    return Result(engine="seed-kalman", trajectory=tr_cov, initial=init, forward=tr,
                  backward=None,
                  outliers=(Outlier(1.0, "ant1", "N", 4.2, "slippage"),
                            Outlier(2.5, "attitude", "heading", 3.9, "w-test")),
                  innovations={"ant1": innov},
                  series={"gyro_bias_rps": rng.normal(size=(n, 3)), "a/b": np.arange(3.0)},
                  summary={"rms_m": 0.012, "n_imu": 400, "alignment": {"method": "given",
                                                                       "sd_heading_deg": None},
                           "flags": [True, False], "name": "run"})


def _same(a, b):
    if isinstance(a, np.ndarray):
        assert isinstance(b, np.ndarray) and a.dtype == b.dtype and np.array_equal(a, b, equal_nan=True)
    elif hasattr(a, "__dataclass_fields__"):
        assert type(a) is type(b)
        for k in a.__dataclass_fields__:
            _same(getattr(a, k), getattr(b, k))
    elif isinstance(a, dict):
        assert list(a) == list(b)
        for k in a:
            _same(a[k], b[k])
    elif isinstance(a, (list, tuple)):
        assert type(a) is type(b) and len(a) == len(b)
        for x, y in zip(a, b):
            _same(x, y)
    else:
        assert a == b or (a != a and b != b), (a, b)


def test_round_trip_is_exact(tmp_path):
    run = parse_run(RUN, tmp_path / "run.toml")
    imu = static_imu()
    inputs = RunInputs(imu=imu, gnss=(gnss(),), error_model=ImuErrorModel(gyro_bias_rps=1e-5),
                       static_windows=(StaticWindow(0.0, 60.0, "given"),), imu_raw=imu,
                       gnss_all=(gnss(), gnss(name="ant2")), reference=trajectory(),
                       gnss_outages=((100.0, 160.0),))
    result = _result()
    settings = {"calibration": {"accel_bias_mps2": np.array([0.01, -0.02, 0.03])},
                "detected_static": [[0.0, 59.5]], "threshold": 0.02}
    p = save_project(tmp_path / "p.h5", run, inputs=inputs, result=result, settings=settings,
                     extras={"gui": {"tab": 3}})
    back = load_project(p)
    assert back.run.data == run.data and back.run.path == run.path
    _same(inputs, back.inputs)
    _same(result, back.result)
    _same(settings, back.settings)
    assert back.extras == {"gui": {"tab": 3}}
    _same(inputs.imu_raw, back.imu)
    _same(inputs.gnss_all, back.gnss)
    assert back.result.outliers[1].source == "attitude"
    assert back.result.initial.sd_rpy_rad[2] == np.inf


def test_optional_parts_may_be_absent(tmp_path):
    run = parse_run(RUN, tmp_path / "run.toml")
    back = load_project(save_project(tmp_path / "p.h5", run))
    assert back.result is None and back.inputs is None and back.gnss == ()


def test_failed_save_leaves_the_old_project(tmp_path):
    run = parse_run(RUN, tmp_path / "run.toml")
    p = save_project(tmp_path / "p.h5", run, settings={"a": 1})
    before = p.read_bytes()
    with pytest.raises(Exception):
        save_project(p, run, settings={"bad": object()})
    assert p.read_bytes() == before
    assert [x.name for x in tmp_path.iterdir()] == ["p.h5"]


def test_not_a_project(tmp_path):
    p = tmp_path / "x.h5"
    p.write_bytes(b"not hdf5")
    with pytest.raises(FileFormatError, match="not an HDF5 project"):
        load_project(p)


def test_gui_types_round_trip_through_a_core_that_never_imports_the_gui(tmp_path):
    import subprocess
    import sys
    from gino_gui.state.calibration import CalibrationSession
    run = parse_run(RUN, tmp_path / "run.toml")
    session = CalibrationSession(path="six.txt", imu=static_imu(), lat_deg=46.0)
    p = save_project(tmp_path / "p.h5", run, extras={"calibration": session})
    assert load_project(p).extras["calibration"].lat_deg == 46.0
    script = ("import sys; from gino.project import load_project, save_project; "
              "p = load_project(sys.argv[1]); rec = p.extras['calibration']; "
              "assert type(rec).__name__ == 'UnregisteredRecord', rec; "
              "save_project(sys.argv[2], p.run, extras=p.extras); "
              "assert not [m for m in sys.modules if m.startswith('gino_gui')]")
    subprocess.run([sys.executable, "-c", script, str(p), str(tmp_path / "q.h5")], check=True,
                   timeout=120)
    back = load_project(tmp_path / "q.h5").extras["calibration"]
    assert isinstance(back, CalibrationSession) and back.lat_deg == 46.0
    _same(session.imu, back.imu)


def test_a_project_entry_of_the_wrong_type_is_named(tmp_path):
    import h5py
    run = parse_run(RUN, tmp_path / "run.toml")
    p = save_project(tmp_path / "p.h5", run, imu=static_imu())
    with h5py.File(p, "r+") as f:
        f.move("imu", "result")
    with pytest.raises(FileFormatError, match="/result holds a .*ImuData, not a Result"):
        load_project(p)
