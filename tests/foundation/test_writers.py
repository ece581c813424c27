"""write_run_files: the files read back as what was simulated."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gino import io as gio
from gino.errors import InputError
from gino.runfile import load_run
from gino.simulate import GnssOptions, simulate_mmv, simulate_six_face, simulate_static
from gino.simulate.writers import write_run_files


@pytest.fixture(scope="module")
def small_mmv():
    return simulate_mmv(300.0, imu_rate_hz=50.0, grade="tactical", seed=9, static_start_s=60.0,
                        static_end_s=30.0, gnss=GnssOptions(outlier_prob=0.02))


def test_kfgins_and_rtklib_files_read_back(small_mmv, tmp_path):
    cfg = load_run(write_run_files(small_mmv, tmp_path, alignment="antennas"))
    imu = gio.read_imu(cfg)
    assert_allclose(imu.time_s, small_mmv.imu.time_s, rtol=0, atol=1e-9)
    assert_allclose(imu.gyro, small_mmv.imu.gyro, rtol=0, atol=1e-12)
    assert_allclose(imu.accel, small_mmv.imu.accel, rtol=0, atol=1e-12)
    gnss = gio.read_gnss(cfg)
    for g, s in zip(gnss, small_mmv.gnss):
        assert g.name == s.name
        assert_allclose(g.lever_arm_b, s.lever_arm_b)
        assert_allclose(g.time_s, s.time_s, atol=1e-3)
        assert_allclose(g.llh[:, :2], s.llh[:, :2], atol=1e-10)
        assert_allclose(g.llh[:, 2], s.llh[:, 2], atol=1e-4)
        assert np.array_equal(g.quality, s.quality)
    ref = gio.read_reference(cfg)
    assert len(ref) == len(small_mmv.truth)
    assert cfg.alignment_method == "antennas"
    assert cfg.alignment.end_s == small_mmv.static_windows[0].end_s
    assert [list(w) for w in cfg.static.windows] == \
        [[w.start_s, w.end_s] for w in small_mmv.static_windows]


def test_imr_holds_the_pulse_counts_exactly(tmp_path):
    sim = simulate_six_face(hold_s=5.0, turn_s=5.0, lead_s=0.0, imu_rate_hz=50.0, seed=1)
    cfg = load_run(write_run_files(sim, tmp_path, imu_format="imr"))
    imu = gio.read_imu(cfg)
    assert cfg.imu.format == "imr"
    assert np.array_equal(imu.gyro, sim.imu.gyro)
    assert np.array_equal(imu.accel, sim.imu.accel)
    assert_allclose(imu.gyro / sim.pulses["gyro_quantum_rad"], sim.pulses["gyro_counts"],
                    rtol=0, atol=1e-6)


def test_truth_rate_thins_the_reference(small_mmv, tmp_path):
    cfg = load_run(write_run_files(small_mmv, tmp_path, truth_rate_hz=5.0))
    assert len(gio.read_reference(cfg)) == (len(small_mmv.truth) - 1) // 10 + 1


def test_writer_refuses_what_a_run_file_cannot_hold(small_mmv, tmp_path):
    with pytest.raises(InputError, match="needs one to three GNSS antennas"):
        write_run_files(simulate_static(10.0, imu_rate_hz=20.0, antennas=0), tmp_path)
    with pytest.raises(InputError, match="gnss_format must be one of"):
        write_run_files(small_mmv, tmp_path, gnss_format="nmea")
    with pytest.raises(InputError, match="imu_format must be one of"):
        write_run_files(small_mmv, tmp_path, imu_format="csv")
    one = simulate_static(10.0, imu_rate_hz=20.0, antennas=1)
    with pytest.raises(InputError, match="'antennas' needs 3 antennas"):
        write_run_files(one, tmp_path, alignment="antennas")
