"""Engine ``eskf``, the models for real consumer-MEMS data, on short simulated runs whose
truth is known: the GNSS-IMU time offset as a state, the NHC boresight, a gyro bias that
steps under way, the receiver's velocity latency, vehicle profiles, the noise estimate."""

from functools import lru_cache

import numpy as np
import pytest

from gino.engines import eskf
from gino.engines.vehicles import PROFILES, apply_profile, with_profile
from gino.errors import RunFileError
from gino.pipeline import RunInputs
from gino.simulate import GnssOptions, simulate_mmv
from gino.types import InitialState

RTK_5HZ = dict(rate_hz=5.0, common_fraction=0.0, float_per_h=0.0, dropouts_per_h=0.0,
               common_dropouts_per_h=0.0, sd_vel_mps=0.02)


@lru_cache(maxsize=None)
def _sim(seed, **kw):
    gnss = dict(RTK_5HZ, **dict(kw.pop("gnss", ())))
    return simulate_mmv(240.0, imu_rate_hz=100.0, grade="mems", antennas=1, seed=seed,
                        static_start_s=40.0, static_end_s=20.0, gnss=GnssOptions(**gnss), **kw)


def _run(sim, processing, sd_heading_deg=2.0, error_model=None):
    tr = sim.truth
    # at rest: the truth's first state holds at the IMU's first tag, whatever its clock
    initial = InitialState(sim.imu.time_s[0], tr.llh[0], tr.vel_n[0], tr.q_nb[0],
                           np.full(3, 0.05), np.full(3, 0.02),
                           np.radians([0.5, 0.5, sd_heading_deg]))
    inputs = RunInputs(imu=sim.imu, gnss=tuple(sim.gnss),
                       error_model=error_model or sim.error_model,
                       static_windows=tuple(sim.static_windows))
    opts = eskf.EskfOptions.from_table({"states": 21, **processing}, "processing")
    return eskf.run(inputs, initial, opts)


def test_time_offset_state_recovers_the_imu_clock_offset():
    # the IMU tags run 60 ms ahead: add -60 ms to put them on the GNSS clock
    sim = _sim(41, imu_clock_offset_s=0.06)
    res = _run(sim, {"estimate_time_offset": True, "smoother": False})
    est, sd = res.summary["gnss_time_delay_s"], res.summary["gnss_time_delay_sd_s"]
    assert 0 < sd < 0.005
    assert abs(est + 0.06) < 3 * sd
    assert res.series["gnss_time_delay_s"].shape == (len(sim.imu), 1)


def test_nhc_boresight_recovers_the_mounting_of_the_imu_in_the_vehicle():
    # the simulated IMU is mounted 0.8 deg in yaw and -0.5 deg in pitch off the vehicle axes
    sim = _sim(42)
    res = _run(sim, {"nhc": True, "nhc_boresight": True, "smoother": False})
    est = np.array(res.summary["nhc_boresight_deg"])
    sd = np.array(res.summary["nhc_boresight_sd_deg"])
    assert np.all(sd < 0.3)
    assert np.all(np.abs(est - [-0.5, 0.8]) < 3 * sd + 0.05), (est, sd)


def test_nhc_pitch_compliance_recovers_the_squat_and_dive_of_the_body():
    # the simulated body pitches 0.3 deg up per m/s^2 of forward acceleration
    sim = _sim(42)
    res = _run(sim, {"nhc": True, "nhc_boresight": True, "nhc_pitch_compliance": True,
                     "smoother": False})
    est = res.summary["nhc_pitch_compliance_deg_mps2"]
    sd = res.summary["nhc_pitch_compliance_sd_deg_mps2"]
    assert 0 < sd < 0.1
    assert abs(est - 0.3) < 3 * sd + 0.02, (est, sd)
    assert res.series["nhc_pitch_compliance_rad_mps2"].shape == (len(sim.imu), 1)


def test_gyro_bias_that_steps_under_way_is_followed_within_its_sigma():
    """A 0.15 deg/s step of the pitch gyro's bias at 150 s: the grade's slow Gauss-Markov
    bias (20 deg/h, 300 s) cannot follow it, a faster one (0.1 deg/s, 60 s) can."""
    step = np.radians([0.0, -0.15, 0.0])
    sim = _sim(43, gyro_bias_step=(150.0, tuple(step)))
    fast = sim.error_model.replace(gyro_bias_instability_rps=np.radians(0.1),
                                   gyro_bias_corr_time_s=60.0)
    t = sim.truth.time_s - sim.truth.time_s[0]
    after = (t > 175.0) & (t < 225.0)
    true = sim.imu_errors["gyro_bias_rps"][:, 1]
    rms_z = {}
    for name, model in (("grade", None), ("fast", fast)):
        res = _run(sim, {"smoother": True, "nhc": True}, error_model=model)
        # the smoothed state series are kept one epoch a second
        k = np.searchsorted(sim.truth.time_s, res.series_epochs("gyro_bias_rps") - 1e-9)
        est, sd = res.series["gyro_bias_rps"][:, 1], res.series["sd_gyro_bias_rps"][:, 1]
        rms_z[name] = float(np.sqrt(np.mean(((est - true[k]) / sd)[after[k]] ** 2)))
    assert rms_z["fast"] < 2.0 < 5.0 < rms_z["grade"], rms_z


def test_velocity_latency_makes_the_gnss_velocity_consistent():
    sim = _sim(44, gnss=(("vel_latency_s", 0.15),))
    nis = {}
    for latency in (0.0, 0.15):
        res = _run(sim, {"gnss_velocity": True, "gnss_velocity_latency_s": latency,
                         "smoother": False, "outlier_test": "none"})
        inn = res.innovations["gnss_vel"]
        nis[latency] = float(np.sqrt(np.mean(inn.normalised[:, :2] ** 2)))
    assert nis[0.15] < 1.5 < nis[0.0]


def test_no_profile_keeps_the_processing_table_as_it_is():
    proc = {"states": 15, "zupt": True}
    assert with_profile(proc) == proc
    opts = eskf.EskfOptions.from_table(proc, "processing")
    assert apply_profile(opts) is opts


def test_profile_fills_only_what_the_run_file_leaves_open():
    car = apply_profile(eskf.EskfOptions.from_table({"vehicle": "car", "nhc_sd_mps": 0.3},
                                                    "processing"))
    assert car.nhc and car.zupt and car.nhc_boresight and car.nhc_sd_mps == 0.3
    assert car.nhc_pitch_compliance
    walker = with_profile({"vehicle": "pedestrian"})
    assert not walker["nhc"] and walker["zupt"] and not walker["zaru"]
    assert set(PROFILES) == {"none", "car", "van", "rail-trolley", "survey-cart", "pedestrian"}
    assert eskf.EskfOptions.setting_named("vehicle").allowed() == tuple(PROFILES)
    with pytest.raises(RunFileError, match="processing.vehicle: 'bike' is not allowed"):
        eskf.EskfOptions.from_table({"vehicle": "bike"}, "processing")


def test_car_profile_switches_the_constraints_on():
    res = _run(_sim(42), {"vehicle": "car", "smoother": False})
    assert res.summary["vehicle"] == "car"
    assert {"nhc", "zupt", "zaru"} <= set(res.summary["n_observations"])
    assert "nhc_boresight_deg" in res.summary and "nhc_pitch_compliance_deg_mps2" in res.summary


def test_noise_estimate_stays_inside_the_grade_ranges_and_reports_what_it_changed(
        monkeypatch):
    from gino.engines.eskf import noise as eskf_noise
    from gino.grades import grade_ranges
    monkeypatch.setattr(eskf_noise, "EVALUATIONS_PER_PARAMETER", 5)     # a short search
    sim = simulate_mmv(130.0, imu_rate_hz=50.0, grade="mems", antennas=1, seed=45,
                       static_start_s=40.0, static_end_s=20.0, gnss=GnssOptions(**RTK_5HZ))
    res = _run(sim, {"estimate_noise": True, "smoother": False})
    rep = res.summary["noise_estimate"]
    ranges = grade_ranges("mems")
    for key, v in rep["parameters"].items():
        assert v["low"] <= v["after"] <= v["high"], key
        if key in ranges:
            assert (v["low"], v["high"]) == ranges[key]
    before, after = rep["neg_log_likelihood"]
    assert after <= before and rep["evaluations"] >= len(rep["parameters"])
    # the simulation's white gyro noise is the grade's: the estimate stays within a factor 3
    arw = rep["parameters"]["gyro_arw_deg_sqrth"]
    assert arw["before"] / 3 < arw["after"] < 3 * arw["before"]


def test_noise_estimate_that_finds_nothing_better_keeps_the_runs_own_values(monkeypatch):
    from scipy.optimize import OptimizeResult

    from gino.engines.eskf import noise as eskf_noise

    # a search that ends worse than where it began: the run keeps its own sigma (factor 1),
    # not the search's starting point, and reports the run's values as "before"
    monkeypatch.setattr(eskf_noise, "minimize",
                        lambda f, x0, **kw: OptimizeResult(x=x0, fun=np.inf, nfev=0))
    sim = simulate_mmv(100.0, imu_rate_hz=50.0, grade="mems", antennas=1, seed=46,
                       static_start_s=20.0, static_end_s=10.0, gnss=GnssOptions(**RTK_5HZ))
    res = _run(sim, {"estimate_noise": True, "smoother": False})
    rep = res.summary["noise_estimate"]
    before, after = rep["neg_log_likelihood"]
    assert after == before and rep["evaluations"] == 1
    gnss = {k: v for k, v in rep["parameters"].items() if k.startswith("gnss_")}
    assert gnss and all(v["before"] == v["after"] == 1.0 for v in gnss.values()), gnss
    assert all(v["before"] == pytest.approx(v["after"], rel=1e-6)
               for v in rep["parameters"].values())
