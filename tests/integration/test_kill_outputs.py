"""Kill injection: ``gino process``, ``gino export`` and a project save killed at each named
point of their commit leave the folder holding the complete previous set or, once GINO has
touched the folder again, the complete new set, and no staging leftovers.

The writer runs in a subprocess with ``GINO_FAULT_PAUSE=<point>``; it announces the pause
on stderr and the test kills it there with SIGKILL (or SIGTERM).
"""

import json
import os
import select
import signal
import subprocess
import sys

import pytest

from gino.cli import main
from gino.io.outputset import RECORD, settle

from ._edit import set_keys

PAUSE_TIMEOUT_S = 240.0     # a cold numba cache compiles the engine first


def _paused(args, point, sig=signal.SIGKILL):
    """Run ``python -m gino ARGS`` (or ``python -c`` when args[0] == "-c") until it pauses
    at ``point``, then send ``sig``; returns the exit code."""
    cmd = [sys.executable, *args] if args[0] == "-c" else [sys.executable, "-m", "gino",
                                                            *map(str, args)]
    env = {**os.environ, "GINO_FAULT_PAUSE": point}
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)
    marker = f"gino-fault-pause: {point}\n".encode()
    seen = b""
    try:
        # raw reads: no buffered line may hide the marker from select
        while marker not in seen:
            ready, _, _ = select.select([proc.stderr], [], [], PAUSE_TIMEOUT_S)
            chunk = os.read(proc.stderr.fileno(), 65536) if ready else b""
            if not chunk:
                pytest.fail(f"no pause at {point}; stderr: {seen.decode(errors='replace')}")
            seen += chunk
        proc.send_signal(sig)
        return proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        proc.stderr.close()


OLD = {"trajectory.csv": b"old trajectory\n", "summary.json": b"{}\n",
       "trajectory.kml": b"<kml/>\n"}


def _old_set(out):
    out.mkdir(parents=True)
    for name, data in OLD.items():
        (out / name).write_bytes(data)
    (out / RECORD).write_text(json.dumps({"files": sorted(OLD), "generation": 7}))


def _visible(out):
    return {p.name: p.read_bytes() for p in out.iterdir() if not p.name.startswith(".")}


def _hidden(out):
    return sorted(p.name for p in out.iterdir() if p.name.startswith("."))


def _assert_all_new(out, reference, compare=("trajectory.csv",)):
    now = _visible(out)
    assert sorted(now) == sorted(reference), (sorted(now), sorted(reference))
    for name in compare:
        assert now[name] == reference[name], name
    assert _hidden(out) == [RECORD]
    assert json.loads((out / RECORD).read_text())["files"] == sorted(reference)


@pytest.fixture(scope="module")
def fast_run(sim_folder, tmp_path_factory):
    """The simulated run, processed without smoothing (quick), and its uninterrupted
    outputs as the reference of the new set."""
    import shutil
    folder = tmp_path_factory.mktemp("kill") / "run"
    shutil.copytree(sim_folder, folder)
    set_keys(folder / "run.toml", processing={"smoother": False}, output={"formats": ["csv"]})
    assert main(["process", str(folder / "run.toml"), "--out", str(folder / "ref"),
                 "--quiet"]) == 0
    return folder, _visible(folder / "ref")


BEFORE_COMMIT = ["outputs-staged"]
AFTER_COMMIT = ["outputs-committed", "outputs-moving", "outputs-moved"]


@pytest.mark.parametrize("point", BEFORE_COMMIT + AFTER_COMMIT)
def test_killed_process_leaves_old_or_new_set(fast_run, tmp_path, point):
    folder, reference = fast_run
    out = tmp_path / "out"
    _old_set(out)
    code = _paused(["process", folder / "run.toml", "--out", out, "--quiet"], point)
    assert code == -signal.SIGKILL
    if point in BEFORE_COMMIT:
        assert _visible(out) == OLD       # untouched even before anyone cleans up
        settle(out)                       # what the next GINO command does first
        assert _visible(out) == OLD and _hidden(out) == [RECORD]
    else:
        settle(out)
        _assert_all_new(out, reference)   # the old kml is gone with the old set


def test_next_run_cleans_a_killed_stage_and_commits(fast_run, tmp_path):
    folder, reference = fast_run
    out = tmp_path / "out"
    _old_set(out)
    _paused(["process", folder / "run.toml", "--out", out, "--quiet"], "outputs-staged")
    assert any(n.startswith(".gino-stage.") for n in _hidden(out))
    assert main(["process", str(folder / "run.toml"), "--out", str(out), "--quiet"]) == 0
    _assert_all_new(out, reference)


def test_sigterm_removes_the_stage_and_keeps_the_old_set(fast_run, tmp_path):
    folder, _ = fast_run
    out = tmp_path / "out"
    _old_set(out)
    code = _paused(["process", folder / "run.toml", "--out", out, "--quiet"], "outputs-staged",
                   sig=signal.SIGTERM)
    assert code == 130
    assert _visible(out) == OLD and _hidden(out) == [RECORD]


@pytest.fixture(scope="module")
def export_reference(fast_run):
    folder, _ = fast_run
    ref = folder / "export-ref"
    assert main(["export", str(folder / "truth.nav"), "--out", str(ref), "--formats", "csv",
                 "sbet", "pos-att"]) == 0
    return _visible(ref)


@pytest.mark.parametrize("point", ["outputs-staged", "outputs-moving", "outputs-moved"])
def test_killed_export_leaves_old_or_new_set(fast_run, export_reference, tmp_path, point):
    folder, _ = fast_run
    out = tmp_path / "out"
    _old_set(out)
    code = _paused(["export", folder / "truth.nav", "--out", out, "--formats", "csv", "sbet",
                    "pos-att"], point)
    assert code == -signal.SIGKILL
    if point == "outputs-staged":
        assert _visible(out) == OLD
        settle(out)
        assert _visible(out) == OLD and _hidden(out) == [RECORD]
    else:
        # a GINO reader of the folder (here a re-export of it) finishes the commit first
        assert main(["export", str(out / "trajectory.csv"), "--out",
                     str(tmp_path / "again")]) == 0
        _assert_all_new(out, export_reference, compare=sorted(export_reference))


SAVE = ("import sys; from gino.project import save_project; from gino.runfile import "
        "load_run; save_project(sys.argv[1], load_run(sys.argv[2]), settings={'k': 2})")


def test_killed_project_save_keeps_the_old_project_and_the_next_save_cleans_up(fast_run,
                                                                                tmp_path):
    from gino.project import load_project, save_project
    from gino.runfile import load_run
    folder, _ = fast_run
    path = tmp_path / "p.h5"
    save_project(path, load_run(folder / "run.toml"), settings={"k": 1})
    old = path.read_bytes()
    code = _paused(["-c", SAVE, str(path), str(folder / "run.toml")], "project-written")
    assert code == -signal.SIGKILL
    assert path.read_bytes() == old
    assert [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")]
    assert load_project(path).settings == {"k": 1}
    save_project(path, load_run(folder / "run.toml"), settings={"k": 3})
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.h5"]
    assert load_project(path).settings == {"k": 3}
