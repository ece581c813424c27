"""``method = "given"``: the state typed into the run file, with documented default sigmas."""

import json
from types import SimpleNamespace

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gino.alignment import AlignmentReport, GivenOptions, align
from gino.errors import InputError
from gino.pipeline import RunInputs
from gino.types import ImuData, ImuErrorModel

KEYS = ("time_s", "lat_deg", "lon_deg", "h_m", "roll_deg", "pitch_deg", "heading_deg",
        "sd_roll_deg", "sd_pitch_deg", "sd_heading_deg", "method")


def _inputs(t0=100.0, n=50):
    t = t0 + 0.01 * np.arange(n)
    imu = ImuData(time_s=t, gyro=np.zeros((n, 3)), accel=np.tile([0, 0, -9.8], (n, 1)),
                  kind="rate")
    return RunInputs(imu=imu, gnss=(), error_model=ImuErrorModel())


def _run(alignment, processing=None):
    return SimpleNamespace(alignment_method="given",
                           alignment=GivenOptions.from_table(alignment, "alignment"),
                           processing=SimpleNamespace(start_s=(processing or {}).get("start_s")))


STATE = {"lat_deg": 44.8, "lon_deg": 10.3, "h_m": 60.0, "roll_deg": 1.5, "pitch_deg": -2.0,
         "heading_deg": 350.0, "vel_ned_mps": [3.0, -1.0, 0.2]}


def test_given_state_is_returned_in_si_with_default_sigmas():
    rep = align(_inputs(), _run(STATE))
    assert isinstance(rep, AlignmentReport)
    s = rep.initial
    assert_allclose(np.degrees(s.llh[:2]), [44.8, 10.3], atol=1e-12)
    assert_allclose(s.llh[2], 60.0)
    assert_allclose(s.vel_n, [3.0, -1.0, 0.2])
    assert_allclose(np.degrees(s.rpy_rad), [1.5, -2.0, 350.0], atol=1e-9)
    assert_allclose(s.sd_ned_m, [GivenOptions.defaults()["sd_n_m"]] * 3)
    assert_allclose(np.degrees(s.sd_rpy_rad[2]), GivenOptions.defaults()["sd_heading_deg"])
    assert rep.method == s.method == "given" and rep.window is None
    assert s.time_s == 100.0


def test_given_sigmas_override_defaults_and_start_s_picks_the_epoch():
    rep = align(_inputs(), _run({**STATE, "sd_heading_deg": 0.2, "sd_n_m": 0.05},
                                {"start_s": 100.105}))
    assert_allclose(np.degrees(rep.initial.sd_rpy_rad), [1.0, 1.0, 0.2])
    assert_allclose(rep.initial.sd_ned_m, [0.05, 1.0, 1.0])
    assert_allclose(rep.initial.time_s, 100.11)


def test_given_time_s_outside_the_record_is_refused():
    with pytest.raises(InputError, match="alignment.time_s"):
        align(_inputs(), _run({**STATE, "time_s": 10.0}))


def test_given_missing_angle_names_the_key():
    from gino.errors import RunFileError
    state = dict(STATE)
    del state["heading_deg"]
    with pytest.raises(RunFileError, match=r"alignment\.heading_deg: missing \(required\)"):
        _run(state)


def test_report_dict_has_the_design_keys_and_is_json():
    d = align(_inputs(), _run(STATE)).to_dict()
    for k in KEYS:
        assert k in d
    assert_allclose([d["roll_deg"], d["pitch_deg"], d["heading_deg"]], [1.5, -2.0, 350.0],
                    atol=1e-9)
    json.loads(json.dumps(d, allow_nan=False))


def test_as_given_round_trips_through_align():
    rep = align(_inputs(), _run({**STATE, "sd_heading_deg": 0.3}))
    table = rep.as_given()
    assert table.pop("method") == "given" and table["sd_heading_deg"] == pytest.approx(0.3)
    again = align(_inputs(), _run(table))
    assert_allclose(again.initial.q_nb, rep.initial.q_nb, atol=1e-12)
    assert_allclose(again.initial.llh, rep.initial.llh, atol=1e-12)
    assert again.initial.time_s == rep.initial.time_s


def test_progress_is_reported_and_cancel_is_honoured():
    from gino.errors import Cancelled
    seen = []
    align(_inputs(), _run(STATE), progress=lambda f, m: seen.append(f))
    assert seen[0] == 0.0 and seen[-1] == 1.0
    with pytest.raises(Cancelled):
        align(_inputs(), _run(STATE), should_stop=lambda: True)
