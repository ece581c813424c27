"""A short simulated MMV run (150 s, 50 Hz, tactical IMU, three antennas) written as run
files, shared by the integration tests, and a helper running the ``gino`` command."""

import shutil

import pytest

from gino.cli import main
from gino.simulate import simulate_mmv, write_run_files


@pytest.fixture(scope="session")
def sim_folder(tmp_path_factory):
    """Folder holding run.toml, imu.txt, ant1..3.pos and truth.nav (10 Hz)."""
    sim = simulate_mmv(150.0, imu_rate_hz=50.0, grade="tactical", seed=3, static_start_s=30.0,
                       static_end_s=20.0)
    folder = tmp_path_factory.mktemp("sim")
    write_run_files(sim, folder, truth_rate_hz=10.0)
    return folder


@pytest.fixture
def run_copy(sim_folder, tmp_path):
    """A private copy of the simulated run's folder (to damage)."""
    dest = tmp_path / "run"
    shutil.copytree(sim_folder, dest)
    return dest


class Gino:
    """``gino ARGS`` in this process: exit code, stdout, stderr lines."""

    def __init__(self, capsys):
        self.capsys = capsys

    def __call__(self, *args):
        self.capsys.readouterr()
        code = main([str(a) for a in args])
        out, err = self.capsys.readouterr()
        return code, out, err.strip().splitlines()


@pytest.fixture
def gino(capsys):
    return Gino(capsys)
