"""Engine ``eskf`` on short simulated runs: every grade, 15 vs 21 states, each observation
type, outlier gating and sigma consistency (truth from :func:`gino.simulate.simulate_mmv`)."""

from dataclasses import replace
from functools import lru_cache

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from gino.earth import ned_error
from gino.engines import eskf
from gino.pipeline import RunInputs, remove_outages
from gino.simulate import simulate_mmv, simulate_static
from gino.simulate.gnss import GnssOptions
from gino.types import InitialState

WHITE_RTK = dict(common_fraction=0.0, float_per_h=0.0, dropouts_per_h=0.0,
                 common_dropouts_per_h=0.0)


@lru_cache(maxsize=None)
def _sim(grade="tactical", seed=1, duration=300.0, antennas=1, rate=100.0, **kw):
    gnss = kw.pop("gnss", None)
    return simulate_mmv(duration, imu_rate_hz=rate, grade=grade, antennas=antennas, seed=seed,
                        static_start_s=60.0, static_end_s=30.0,
                        gnss=GnssOptions(**dict(gnss)) if gnss else None, **kw)


def _opts(engine, table):
    """The engine's frozen options from a ``[processing]`` table."""
    return engine.ENGINE.options.from_table(table, "processing")


def _initial(sim, sd_heading_deg=0.5):
    tr = sim.truth
    return InitialState(tr.time_s[0], tr.llh[0], tr.vel_n[0], tr.q_nb[0], np.full(3, 0.05),
                        np.full(3, 0.02), np.radians([0.1, 0.1, sd_heading_deg]))


def _inputs(sim, gnss=None, windows=None):
    return RunInputs(imu=sim.imu, gnss=tuple(sim.gnss if gnss is None else gnss),
                     error_model=sim.error_model,
                     static_windows=tuple(sim.static_windows if windows is None else windows))


def _truth_at(traj, sim):
    """The simulated truth at the epochs of ``traj`` (every IMU epoch or, for
    ``Result.forward``, one a second)."""
    return sim.truth.select(np.searchsorted(sim.truth.time_s, traj.time_s - 1e-9))


def _after(traj, seconds):
    """The epochs of ``traj`` from ``seconds`` after its first on."""
    return traj.time_s >= traj.time_s[0] + seconds - 1e-6


def _errors(traj, sim):
    tr = _truth_at(traj, sim)
    e = ned_error(traj.llh, tr.llh)
    d_hdg = (traj.rpy_rad[:, 2] - tr.rpy_rad[:, 2] + np.pi) % (2 * np.pi) - np.pi
    return e, d_hdg


def _h_rms(e, sel=slice(None)):
    return float(np.sqrt(np.mean(e[sel, 0] ** 2 + e[sel, 1] ** 2)))


GRADES = [("strategic", 21, 0.03, 0.02, 0.01), ("navigation", 22, 0.03, 0.03, 0.01),
          ("tactical", 23, 0.06, 0.04, 0.1), ("mems", 24, 0.3, 0.08, 2.0)]


@pytest.mark.parametrize("grade, seed, fwd_h, smo_h, smo_hdg_deg", GRADES,
                         ids=[g[0] for g in GRADES])
def test_every_grade_follows_the_simulated_drive(grade, seed, fwd_h, smo_h, smo_hdg_deg):
    sim = _sim(grade, seed)
    res = eskf.run(_inputs(sim), _initial(sim, 3.0 if grade == "mems" else 0.5),
                   _opts(eskf, {"states": 21, "smoother": True}))
    moving = _after(res.trajectory, 90.0)        # after the first turns
    e_f, _ = _errors(res.forward, sim)
    e_s, d_hdg = _errors(res.trajectory, sim)
    assert _h_rms(e_f, _after(res.forward, 90.0)) < fwd_h
    assert _h_rms(e_s, moving) < smo_h
    assert _h_rms(e_s, moving) < _h_rms(e_f, _after(res.forward, 90.0))
    assert np.degrees(np.sqrt(np.mean(d_hdg[moving] ** 2))) < smo_hdg_deg
    assert res.engine == "eskf" and len(res.trajectory) == len(sim.imu)
    # the forward solution is kept one epoch a second, the separation at every epoch
    assert_allclose(np.diff(res.forward.time_s), 1.0, atol=1e-9)
    assert res.series["separation_ned_m"].shape == (len(sim.imu), 3)
    assert_allclose(res.series["separation_ned_m"][::100],
                    ned_error(res.forward.llh, res.trajectory.llh[::100]), atol=1e-6)
    # the state series too, at the forward solution's epochs
    assert res.series["gyro_bias_rps"].shape == (len(res.forward), 3)
    assert_array_equal(res.series_epochs("sd_gyro_bias_rps"), res.forward.time_s)


def test_sigma_is_consistent_with_the_errors():
    sim = _sim("tactical", 31, 600.0, gnss=tuple(WHITE_RTK.items()))
    res = eskf.run(_inputs(sim), _initial(sim), _opts(eskf, {"states": 21, "smoother": True}))
    for traj in (res.forward, res.trajectory):
        moving = _after(traj, 90.0)
        e, d_hdg = _errors(traj, sim)
        z = np.sqrt(np.mean((e[moving] / traj.sd_ned_m[moving]) ** 2, axis=0))
        z_hdg = np.sqrt(np.mean((d_hdg[moving] / traj.sd_rpy_rad[moving, 2]) ** 2))
        assert np.all((z > 0.5) & (z < 2.0)), z
        assert 0.5 < z_hdg < 2.0, z_hdg
    inn = res.innovations["gnss_pos"]
    assert 0.7 < np.sqrt(np.mean(inn.normalised ** 2)) < 1.4


def test_15_and_21_states_agree_when_scale_factors_are_zero():
    sim = _sim("tactical", 41)
    model = sim.error_model.replace(gyro_scale=0.0, accel_scale=0.0)
    inputs = replace(_inputs(sim), error_model=model)
    r15 = eskf.run(inputs, _initial(sim), _opts(eskf, {"states": 15, "smoother": True}))
    r21 = eskf.run(inputs, _initial(sim), _opts(eskf, {"states": 21, "smoother": True}))
    for a, b in ((r15.forward, r21.forward), (r15.trajectory, r21.trajectory)):
        assert np.abs(ned_error(a.llh, b.llh)).max() < 2e-3
        assert np.abs(a.vel_n - b.vel_n).max() < 2e-4
        assert np.abs(a.sd_ned_m - b.sd_ned_m).max() < 1e-3
    assert "gyro_scale" in r21.series and "gyro_scale" not in r15.series


def test_lever_arm_is_applied_to_gnss_positions():
    sim = _sim("tactical", 51)
    good = eskf.run(_inputs(sim), _initial(sim), _opts(eskf, {"states": 21, "smoother": False}))
    wrong = [replace(g, lever_arm_b=np.zeros(3)) for g in sim.gnss]
    bad = eskf.run(_inputs(sim, wrong), _initial(sim), _opts(eskf, {"states": 21, "smoother": False}))
    moving = slice(int(90 * 100), None)
    assert _h_rms(_errors(good.trajectory, sim)[0], moving) < 0.06
    # 0.5 m of horizontal lever arm ignored moves the solution by about that much
    assert _h_rms(_errors(bad.trajectory, sim)[0], moving) > 0.3


def test_gnss_velocity_observations_are_consistent():
    sim = _sim("tactical", 61, gnss=tuple(WHITE_RTK.items()))
    res = eskf.run(_inputs(sim), _initial(sim),
                   _opts(eskf, {"states": 21, "smoother": False, "gnss_velocity": True}))
    inn = res.innovations["gnss_vel"]
    assert len(inn.time_s) > 200
    assert inn.accepted.mean() > 0.99
    assert 0.5 < np.sqrt(np.mean(inn.normalised ** 2)) < 1.5


def test_three_antenna_attitude_observations():
    sim = _sim("tactical", 71, antennas=3, gnss=tuple(WHITE_RTK.items()))
    res = eskf.run(_inputs(sim), _initial(sim, 2.0), _opts(eskf, {"states": 21, "smoother": True}))
    inn = res.innovations["attitude"]
    assert len(inn.time_s) > 200 and inn.accepted.mean() > 0.98
    assert 0.3 < np.sqrt(np.mean(inn.normalised ** 2)) < 2.0
    _, d_hdg = _errors(res.trajectory, sim)
    # the antennas fix the heading from the first second on, before any turn
    assert np.degrees(np.abs(d_hdg[100:3000])).max() < 0.1


def test_zupt_holds_a_static_imu_without_gnss():
    sim = simulate_static(200.0, imu_rate_hz=100.0, grade="tactical", seed=81)
    windows = (sim.static_windows[0],)
    free = eskf.run(_inputs(sim, (), ()), _initial(sim), _opts(eskf, {"states": 15, "smoother": False}))
    held = eskf.run(_inputs(sim, (), windows), _initial(sim),
                    _opts(eskf, {"states": 15, "smoother": True, "zupt": True}))
    assert _h_rms(_errors(free.trajectory, sim)[0]) > 5.0
    e, _ = _errors(held.trajectory, sim)
    assert np.abs(e).max() < 0.05
    assert np.abs(held.trajectory.vel_n).max() < 0.02
    assert held.summary["n_observations"]["zupt"] > 500
    assert "zaru" in held.innovations


def test_zupt_without_zaru_observes_velocity_only():
    sim = simulate_static(200.0, imu_rate_hz=100.0, grade="tactical", seed=81)
    res = eskf.run(_inputs(sim, (), (sim.static_windows[0],)), _initial(sim),
                   _opts(eskf, {"states": 15, "smoother": False, "zupt": True, "zaru": False}))
    assert "zaru" not in res.innovations and "zaru" not in res.summary["n_observations"]
    assert res.summary["n_observations"]["zupt"] > 500
    assert np.abs(_errors(res.trajectory, sim)[0]).max() < 0.05


def test_nhc_reduces_the_drift_in_a_gnss_outage():
    sim = _sim("tactical", 91, 400.0, mount_rpy_deg=(0.0, 0.0, 0.0))
    t0 = sim.truth.time_s[0]
    outage = (t0 + 250.0, t0 + 310.0)
    gnss = [remove_outages(g, [outage]) for g in sim.gnss]
    inside = (sim.truth.time_s >= outage[0]) & (sim.truth.time_s <= outage[1])
    worst = {}
    for nhc in (False, True):
        res = eskf.run(_inputs(sim, gnss), _initial(sim),
                       _opts(eskf, {"states": 21, "smoother": False, "nhc": nhc}))
        e, _ = _errors(res.trajectory, sim)
        worst[nhc] = np.hypot(e[inside, 0], e[inside, 1]).max()
    assert worst[True] < 0.7 * worst[False], worst


def test_chi2_gate_rejects_injected_gnss_outliers():
    opts = dict(WHITE_RTK, outlier_prob=0.03)
    sim = _sim("tactical", 101, gnss=tuple(opts.items()))
    g = sim.gnss[0]
    injected = set(np.round(g.time_s[sim.gnss_outliers[g.name]], 3))
    assert len(injected) > 3
    res = eskf.run(_inputs(sim), _initial(sim), _opts(eskf, {"states": 21, "smoother": True}))
    rejected = {round(o.time_s, 3) for o in res.outliers if o.source == g.name}
    assert len(injected & rejected) >= 0.9 * len(injected)
    assert len(rejected - injected) <= 0.01 * len(g)
    assert all(o.test == "chi2" and o.statistic > 20.0 for o in res.outliers)
    e, _ = _errors(res.trajectory, sim)
    assert _h_rms(e, slice(9000, None)) < 0.05
    none = eskf.run(_inputs(sim), _initial(sim),
                    _opts(eskf, {"states": 21, "smoother": True, "outlier_test": "none"}))
    assert not none.outliers
    assert _h_rms(_errors(none.trajectory, sim)[0], slice(9000, None)) > _h_rms(
        e, slice(9000, None))


def test_bad_options_are_refused():
    sim = _sim("tactical", 1)
    with pytest.raises(Exception, match="processing.states"):
        eskf.run(_inputs(sim), _initial(sim), _opts(eskf, {"states": 18}))
    with pytest.raises(Exception, match="outlier_test"):
        eskf.run(_inputs(sim), _initial(sim), _opts(eskf, {"outlier_test": "w-test"}))


def test_progress_is_reported_and_a_cancel_stops_the_run():
    from gino.errors import Cancelled
    sim = _sim("tactical", 1)
    seen = []
    eskf.run(_inputs(sim), _initial(sim), _opts(eskf, {"states": 15, "smoother": True}),
             progress=lambda f, msg: seen.append((f, msg)))
    fractions = [f for f, _ in seen]
    assert fractions == sorted(fractions) and fractions[-1] == 1.0
    assert any("smoother" in m for _, m in seen)
    with pytest.raises(Cancelled):
        eskf.run(_inputs(sim), _initial(sim), _opts(eskf, {"states": 15}), should_stop=lambda: True)


def test_an_initial_state_between_imu_epochs_is_carried_to_the_next_one():
    sim = _sim("tactical", 1)
    tr = sim.truth
    k = 9100                                    # driving
    half = 0.5 * (tr.time_s[k] - tr.time_s[k - 1])
    shifted = replace(_initial(sim), time_s=tr.time_s[k] - half,
                      llh=0.5 * (tr.llh[k - 1] + tr.llh[k]), vel_n=tr.vel_n[k], q_nb=tr.q_nb[k])
    exact = replace(_initial(sim), time_s=tr.time_s[k], llh=tr.llh[k], vel_n=tr.vel_n[k],
                    q_nb=tr.q_nb[k])
    inputs = _inputs(sim)
    a = eskf.run(inputs, shifted, _opts(eskf, {"states": 15, "smoother": False}))
    b = eskf.run(inputs, exact, _opts(eskf, {"states": 15, "smoother": False}))
    assert a.trajectory.time_s[0] == tr.time_s[k]
    # half a sample at 14 m/s is 7 cm; carried with the velocity it lands within 5 mm
    assert np.abs(ned_error(a.trajectory.llh[:1], b.trajectory.llh[:1])).max() < 5e-3
    with pytest.raises(Exception, match="before the IMU record"):
        eskf.run(inputs, replace(exact, time_s=tr.time_s[0] - 10.0), _opts(eskf, {"states": 15}))


def test_run_file_default_is_21_states():
    from gino.runfile import parse_run
    run = parse_run({"imu": {"file": "imu.txt"}, "gnss": [{"file": "gnss.pos"}]})
    assert run.engine_options.states == 21
    sim = _sim("tactical", 1)
    res = eskf.run(_inputs(sim), _initial(sim), _opts(eskf, {"smoother": False}))
    assert res.summary["states"] == 21 and "accel_scale" in res.series


def _z(traj, sim, sel):
    e, _ = _errors(traj, sim)
    tr = _truth_at(traj, sim)
    d_att = (traj.rpy_rad - tr.rpy_rad + np.pi) % (2 * np.pi) - np.pi
    return np.sqrt(np.mean((np.hstack([e / traj.sd_ned_m, d_att / traj.sd_rpy_rad])[sel]) ** 2,
                           axis=0))


def test_sigma_covers_misalignment_and_correlated_gnss_errors():
    """The simulator's default GNSS (half of the error correlated over 120 s) and the
    tactical grade's axis misalignment: without their consider variance the smoothed
    down and roll error/sigma were 3.5 and 10 on the sample run."""
    sim = _sim("tactical", 20260614, 400.0, antennas=3)
    res = eskf.run(_inputs(sim), _initial(sim), _opts(eskf, {"smoother": True}))
    for traj in (res.forward, res.trajectory):
        z = _z(traj, sim, _after(traj, 120.0))
        assert np.all((z[[0, 1, 2, 5]] > 0.5) & (z[[0, 1, 2, 5]] < 2.0)), z
        # roll and pitch errors are one constant draw of the misalignment per run
        assert np.all(z[3:5] < 2.0), z
    white = eskf.run(_inputs(sim), _initial(sim),
                     _opts(eskf, {"smoother": True, "gnss_corr_fraction": 0.0}))
    assert np.all(white.trajectory.sd_ned_m < res.trajectory.sd_ned_m)
    assert_allclose(white.trajectory.llh, res.trajectory.llh, rtol=0, atol=1e-12)


def test_cancel_is_honoured_inside_the_forward_pass_and_the_smoother(monkeypatch):
    from gino.errors import Cancelled
    monkeypatch.setattr(eskf.engine, "CHUNK", 2_000)
    monkeypatch.setattr(eskf.engine, "NODE_CHUNK", 20)
    sim = _sim("tactical", 1)
    phases = []

    def polled(progress_log):
        def should_stop():
            phases.append(progress_log[-1] if progress_log else "")
            return False
        return should_stop

    log = []
    eskf.run(_inputs(sim), _initial(sim), _opts(eskf, {"smoother": True}),
             progress=lambda f, msg: log.append(msg), should_stop=polled(log))
    n = len(sim.imu)
    assert phases.count("forward filter") >= n // 2_000
    assert phases.count("smoother") >= 300 // 20
    for stop_at in (5, len(phases) - 3):
        calls = []

        def should_stop():
            calls.append(1)
            return len(calls) >= stop_at
        with pytest.raises(Cancelled):
            eskf.run(_inputs(sim), _initial(sim), _opts(eskf, {"smoother": True}), should_stop=should_stop)
        assert len(calls) == stop_at


def test_smoothing_in_pieces_equals_smoothing_in_one(monkeypatch):
    """The smoother converts its epochs a few node intervals at a time into small buffers;
    where the pieces join changes no bit of the trajectory, the separation or the series."""
    sim = _sim("tactical", 1)
    opts = _opts(eskf, {"smoother": True, "estimate_time_offset": True})
    one = eskf.run(_inputs(sim), _initial(sim), opts)
    monkeypatch.setattr(eskf.engine, "NODE_CHUNK", 7)
    monkeypatch.setattr(eskf.engine, "CHUNK", 1_013)
    pieces = eskf.run(_inputs(sim), _initial(sim), opts)
    for name in ("trajectory", "forward"):
        a, b = getattr(one, name), getattr(pieces, name)
        for field in ("llh", "vel_n", "q_nb", "sd_ned_m", "sd_vel_ned_mps", "sd_rpy_rad"):
            np.testing.assert_array_equal(getattr(a, field), getattr(b, field), err_msg=field)
    assert list(one.series) == list(pieces.series)
    for key, value in one.series.items():
        np.testing.assert_array_equal(value, pieces.series[key], err_msg=key)
