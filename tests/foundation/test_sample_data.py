"""The bundled sample data: rebuilt byte for byte by its generator, valid for every engine."""

import hashlib
import importlib.util
from pathlib import Path

import pytest

from gino.engines import ENGINES
from gino.runfile import load_run

SAMPLE = Path(__file__).resolve().parents[2] / "sample_data"


def _data_files(folder: Path) -> list[Path]:
    """Generated files: not the script, not processing outputs (``out/``), not hidden."""
    out = []
    for p in sorted(folder.rglob("*")):
        parts = p.relative_to(folder).parts
        if p.is_file() and p.suffix != ".py" and "out" not in parts[:-1] and \
                not any(x.startswith((".", "__")) for x in parts):
            out.append(p)
    return out


def _digests(folder: Path) -> dict[str, str]:
    return {p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in _data_files(folder)}


def test_generator_rebuilds_the_committed_files_byte_for_byte(tmp_path):
    spec = importlib.util.spec_from_file_location("make_sample_data",
                                                  SAMPLE / "make_sample_data.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    mod.build(tmp_path)
    rebuilt, committed = _digests(tmp_path), _digests(SAMPLE)
    differ = sorted(k for k in rebuilt.keys() | committed.keys()
                    if rebuilt.get(k) != committed.get(k))
    assert not differ, (f"sample_data differs from its generator in {differ}: after a change of "
                        f"the simulator or of a writer, run `make sample-data` and commit")


def test_sample_data_is_small():
    size = sum(p.stat().st_size for p in _data_files(SAMPLE))
    assert size < 25e6


@pytest.mark.parametrize("engine", sorted(ENGINES.names()))
def test_sample_run_file_is_valid_for_every_engine(engine):
    cfg = load_run(SAMPLE / "sample_run.toml")
    run = cfg.updated({"processing": {"engine": engine}})
    assert run.engine == engine
    assert run.warnings == ()
    assert len(run.gnss) == 3 and run.alignment_method == "given"
    for g in run.gnss:
        assert run.resolve(g.file).is_file()
    assert run.resolve(run.imu.file).is_file()
    assert run.resolve(run.reference.file).is_file()
