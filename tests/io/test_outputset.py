"""Output sets: a new set replaces the previous one as a whole; leftovers of killed
writers (this version's and older ones') are cleaned; files of the user are not touched."""

import json
import os
import subprocess
import sys

import pytest

from gino.io.atomic import atomic_write
from gino.io.outputset import RECORD, disown, output_set, read_record, settle


def _write(stage, **files):
    for name, text in files.items():
        (stage / name.replace("_", ".")).write_text(text)


def test_a_new_set_replaces_the_previous_and_leaves_other_files(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with output_set(tmp_path, "test") as stage:
        _write(stage, a_csv="1", b_kml="1")
    with output_set(tmp_path, "test") as stage:
        _write(stage, a_csv="2", c_json="2")
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == [RECORD, "a.csv", "c.json", "notes.txt"]
    assert (tmp_path / "a.csv").read_text() == "2"
    record = read_record(tmp_path)
    assert record["files"] == ["a.csv", "c.json"] and record["generation"] == 2


def test_a_failing_writer_leaves_the_previous_set(tmp_path):
    with output_set(tmp_path, "test") as stage:
        _write(stage, a_csv="1")
    with pytest.raises(RuntimeError):
        with output_set(tmp_path, "test") as stage:
            _write(stage, a_csv="2")
            raise RuntimeError("later format failed")
    assert sorted(p.name for p in tmp_path.iterdir()) == [RECORD, "a.csv"]
    assert (tmp_path / "a.csv").read_text() == "1"


def test_leftovers_of_dead_writers_are_removed_and_live_ones_kept(tmp_path):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True).stdout.strip()
    (tmp_path / f".gino-stage.{dead}.ab12").mkdir()
    (tmp_path / f".gino-stage.{os.getpid()}.cd34").mkdir()
    (tmp_path / ".gino-output.x1y2z3").mkdir()                 # older GINO versions
    (tmp_path / f".p.h5.gino{dead}.abcdefgh.tmp").write_text("half")
    (tmp_path / ".p.h5.a1b2c3d4.tmp").write_text("half, older GINO")
    (tmp_path / f".q.h5.gino{os.getpid()}.abcdefgh.tmp").write_text("being written")
    settle(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        f".gino-stage.{os.getpid()}.cd34", f".q.h5.gino{os.getpid()}.abcdefgh.tmp"]


def test_an_interrupted_commit_is_finished_by_settle(tmp_path):
    commit = tmp_path / ".gino-commit.3"
    commit.mkdir()
    (commit / "a.csv").write_text("new")
    (tmp_path / "b.csv").write_text("moved already")
    (tmp_path / "old.kml").write_text("old")
    (commit / ".manifest.json").write_text(json.dumps(
        {"files": ["a.csv", "b.csv"], "remove": ["old.kml", "../escape"], "writer": "t",
         "generation": 3, "written_utc": "x"}))
    settle(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == [RECORD, "a.csv", "b.csv"]
    assert read_record(tmp_path)["generation"] == 3


def test_a_file_saved_on_its_own_leaves_the_set(tmp_path):
    with output_set(tmp_path, "test") as stage:
        _write(stage, a_csv="1", p_h5="set")
    with atomic_write(tmp_path / "p.h5") as f:
        f.write("saved by the user")
    disown(tmp_path / "p.h5")
    with output_set(tmp_path, "test") as stage:
        _write(stage, a_csv="2")
    assert (tmp_path / "p.h5").read_text() == "saved by the user"
