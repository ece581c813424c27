"""What the GUI and CLI need of :func:`gino.pipeline.process`: progress reaching 1.0,
cancelling in every engine (exit 130 on the command line), no partial output."""

import json

import pytest

from gino.engines import ENGINES as ENGINE_REGISTRY
from gino.errors import Cancelled, ProcessingError
from gino.pipeline import load_inputs, process, write_outputs
from gino.runfile import load_run

ENGINES = ENGINE_REGISTRY.names()


@pytest.fixture(scope="module")
def loaded(sim_folder):
    run = load_run(sim_folder / "run.toml")
    return run, load_inputs(run)


def _with_engine(run, engine):
    return run.updated({"processing": {"engine": engine}})


@pytest.mark.parametrize("engine", ENGINES)
def test_progress_rises_to_one(loaded, engine):
    run, inputs = loaded
    seen = []
    process(_with_engine(run, engine), progress=lambda f, msg: seen.append(f), inputs=inputs)
    assert seen == sorted(seen) and seen[0] >= 0.0 and seen[-1] == 1.0 and len(seen) >= 4


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("after", [0, 2, 3])
def test_should_stop_cancels_every_engine(loaded, engine, after):
    # after 0 polls: before alignment; 2: before the engine; 3: inside the engine
    run, inputs = loaded
    polls = []

    def stop():
        polls.append(1)
        return len(polls) > after

    with pytest.raises(Cancelled):
        process(_with_engine(run, engine), should_stop=stop, inputs=inputs)


def test_progress_while_loading(sim_folder):
    seen = []
    process(load_run(sim_folder / "run.toml"), progress=lambda f, msg: seen.append((f, msg)))
    fractions = [f for f, _ in seen]
    assert fractions == sorted(fractions) and fractions[-1] == 1.0
    assert "reading IMU" in [m for _, m in seen]


@pytest.mark.parametrize("exc", [Cancelled("cancelled by the user"), KeyboardInterrupt()])
def test_cancel_exits_130_and_writes_nothing(run_copy, gino, monkeypatch, exc):
    def cancelled(*args, **kwargs):
        raise exc

    monkeypatch.setattr("gino.pipeline.process", cancelled)
    code, _, err = gino("process", run_copy / "run.toml")
    assert code == 130 and err in (["gino: cancelled"], ["gino: interrupted"])
    assert not (run_copy / "out").exists()


def test_failing_export_leaves_the_previous_outputs(loaded, tmp_path, monkeypatch):
    run, inputs = loaded
    result, inputs = process(run, inputs=inputs)
    run_kml = run.updated({"output": {"formats": ["csv", "kml"]}})
    out = tmp_path / "out"
    out.mkdir()
    (out / "trajectory.csv").write_text("previous run\n")

    def disk_full(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("gino.io.export.write_kml", disk_full)
    with pytest.raises(ProcessingError, match=f"no space left on the disk of the output "
                                              f"folder {out}"):
        write_outputs(result, run_kml, out, inputs=inputs)
    assert sorted(p.name for p in out.iterdir()) == ["trajectory.csv"]
    assert (out / "trajectory.csv").read_text() == "previous run\n"


def test_disk_full_is_one_line_exit_1(run_copy, gino, monkeypatch):
    def disk_full(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("gino.io.export.write_trajectory_csv", disk_full)
    code, _, err = gino("process", run_copy / "run.toml")
    folder = run_copy / "out"
    assert code == 1 and len(err) == 1
    assert err[0].startswith(f"gino process: no space left on the disk of the output folder "
                             f"{folder} (No space left on device); the previous outputs")
    assert list((run_copy / "out").iterdir()) == []


def test_process_json_last_line(run_copy, gino):
    code, out, err = gino("process", run_copy / "run.toml", "--json")
    assert code == 0 and err == []
    summary = json.loads(out.strip().splitlines()[-1])
    assert {"engine", "alignment", "n_imu", "n_gnss", "n_outliers", "warnings", "reference",
            "process_time_s", "outputs"} <= set(summary)
