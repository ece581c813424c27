"""The kernel pack: a run whose kernels come from a pack compiles nothing and computes the
same bits; a pack that does not fit is not copied; the portable CPU target.

One pack is built, of free-inertial only (the cheapest engine, about half a minute); the
other engines' packs are the same mechanism and too slow for the suite (bench/).
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from gino import cpu_target, kernel_cache, kernel_pack
from gino.kernel_pack import build as pack_build

ROOT = Path(__file__).resolve().parents[1]
SAMPLE = ROOT / "sample_data" / "sample_run.toml"

_COUNTING_RUN = r"""
import json, sys
import gino
from numba.core import event

compiled = []


class Compiles(event.Listener):
    def on_start(self, ev):
        py = getattr(ev.data["dispatcher"], "py_func", None)
        compiled.append(f"{getattr(py, '__module__', '?')}.{getattr(py, '__qualname__', '?')}")

    def on_end(self, ev):
        pass


event.register("numba:compile", Compiles())
from gino.cli import main
code = main(sys.argv[1:])
print(json.dumps({"code": code, "gino_compiled": [n for n in compiled if n.startswith("gino")]}))
"""


def _env(**extra):
    env = {k: v for k, v in os.environ.items()
           if not k.startswith(("NUMBA_CACHE", kernel_pack.PACK_ENV))}
    env.update(extra)
    return env


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """A pack of free-inertial, and the folder its runs worked in (a normally compiled
    ``gino process`` of the sample in ``free-inertial/out``)."""
    tmp = tmp_path_factory.mktemp("pack")
    pack_build.build(tmp / "pack", ["free-inertial"], log=lambda m: None,
                     work_dir=tmp / "work")
    return tmp / "pack", tmp / "work"


@pytest.fixture
def pack(built):
    return built[0]


def test_a_run_with_the_pack_compiles_nothing_and_gives_the_same_bits(built, tmp_path):
    pack, work = built
    run = pack_build._run_file(pack_build.Run("free-inertial"), SAMPLE, tmp_path)
    cache = tmp_path / "cache"
    r = subprocess.run([sys.executable, "-c", _COUNTING_RUN, "process", str(run),
                        "--out", str(tmp_path / "out"), "--quiet"],
                       capture_output=True, text=True, cwd=tmp_path, timeout=600,
                       env=_env(NUMBA_CACHE_DIR=str(cache), **{kernel_pack.PACK_ENV: str(pack)}))
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout.strip().splitlines()[-1]) == {"code": 0, "gino_compiled": []}
    assert list(cache.glob("gino_*/gino-kernel-pack-*"))
    compiled = work / "free-inertial" / "out" / "trajectory.csv"
    assert (tmp_path / "out" / "trajectory.csv").read_bytes() == compiled.read_bytes()


def test_the_manifest_records_what_the_kernels_were_compiled_with(pack):
    manifest = json.loads((pack / kernel_pack.MANIFEST).read_text())
    assert kernel_pack.matches(manifest)
    assert manifest["package_stamp"] == kernel_cache.package_stamp().hex()
    assert manifest["engines"] == ["free-inertial"]
    files = {p.relative_to(pack / "files").as_posix()
             for p in (pack / "files").rglob("*") if p.is_file()}
    listed = {k["index"].removeprefix("./") for k in manifest["kernels"]}
    listed |= {d.removeprefix("./") for k in manifest["kernels"] for d in k["data"]}
    assert files == listed
    assert any(name.startswith("mechanization.") for name in files)


@pytest.fixture
def user_location(tmp_path, monkeypatch):
    """This process's kernel folder made an empty per-user folder in tmp_path."""
    folder = tmp_path / "kernels"
    monkeypatch.setattr(kernel_cache, "user_folder", lambda: folder)
    monkeypatch.setattr(kernel_cache, "location",
                        lambda: kernel_cache.CacheLocation("user", folder))
    return folder


def _fake_pack(folder: Path, **manifest_changes) -> Path:
    """A pack of one kernel of ``earth.py`` (an index and one data file)."""
    manifest = kernel_pack.target()
    stamp = bytes.fromhex(manifest["package_stamp"])
    files = folder / "files" / "."
    files.mkdir(parents=True)
    pack_build._write_index(files / "earth.k-1.py311.nbi", manifest["numba"], stamp,
                            {("sig",): "earth.k-1.py311.0.nbc"})
    (files / "earth.k-1.py311.0.nbc").write_bytes(b"machine code")
    manifest.update(kernels=[{"index": "./earth.k-1.py311.nbi",
                              "data": ["./earth.k-1.py311.0.nbc"]}], **manifest_changes)
    (folder / kernel_pack.MANIFEST).write_text(json.dumps(manifest))
    return folder


def test_a_fitting_pack_is_copied_once_where_the_locator_looks(tmp_path, user_location):
    pack = _fake_pack(tmp_path / "pack")
    assert kernel_pack._unpack(pack)
    subfolder = pack_build.caching_subpath(kernel_pack.SOURCE_DIR)
    assert (user_location / subfolder / "earth.k-1.py311.0.nbc").read_bytes() == b"machine code"
    assert (user_location / subfolder / "earth.k-1.py311.nbi").is_file()
    assert not kernel_pack._unpack(pack)        # the marker: done once per package stamp


@pytest.mark.parametrize("change", [{"package_stamp": "00" * 32}, {"numba": "0.1.0"},
                                    {"cpu_name": "znver4"}, {"python": "cpython-312"}])
def test_a_pack_that_does_not_fit_is_not_copied(tmp_path, user_location, change):
    pack = _fake_pack(tmp_path / "pack", **change)
    assert not kernel_pack._unpack(pack)
    assert not user_location.exists() or not any(user_location.rglob("*.nb*"))


def test_a_kernel_compiled_here_for_this_package_is_kept(tmp_path, user_location):
    pack = _fake_pack(tmp_path / "pack")
    subfolder = user_location / pack_build.caching_subpath(kernel_pack.SOURCE_DIR)
    subfolder.mkdir(parents=True)
    manifest = kernel_pack.target()
    pack_build._write_index(subfolder / "earth.k-1.py311.nbi", manifest["numba"],
                            bytes.fromhex(manifest["package_stamp"]),
                            {("other sig",): "earth.k-1.py311.0.nbc"})
    (subfolder / "earth.k-1.py311.0.nbc").write_bytes(b"compiled here")
    assert kernel_pack._unpack(pack)
    assert (subfolder / "earth.k-1.py311.0.nbc").read_bytes() == b"compiled here"


def test_a_broken_pack_means_no_pack(tmp_path, user_location, monkeypatch):
    (tmp_path / "pack").mkdir()
    (tmp_path / "pack" / kernel_pack.MANIFEST).write_text("{not json")
    monkeypatch.setenv(kernel_pack.PACK_ENV, str(tmp_path / "pack"))
    assert kernel_pack.unpack() is False


def test_the_portable_target_is_chosen_on_an_x86_64_v3_cpu(monkeypatch):
    monkeypatch.setattr(cpu_target, "numba_imported", lambda: False)
    monkeypatch.setattr(cpu_target, "host_supports_portable_target", lambda: True)
    env = {}
    assert cpu_target.select(env) == "x86-64-v3"
    assert env == {"NUMBA_CPU_NAME": "x86-64-v3", "NUMBA_CPU_FEATURES": ""}
    monkeypatch.setattr(cpu_target, "host_supports_portable_target", lambda: False)
    env = {}
    assert cpu_target.select(env) is None and env == {}


def test_the_users_cpu_name_wins_and_numba_imported_first_is_left_alone(monkeypatch):
    monkeypatch.setattr(cpu_target, "host_supports_portable_target", lambda: True)
    monkeypatch.setattr(cpu_target, "numba_imported", lambda: False)
    env = {"NUMBA_CPU_NAME": "haswell"}
    assert cpu_target.select(env) == "haswell" and env == {"NUMBA_CPU_NAME": "haswell"}
    # the user's features alone win too (the host CPU with them, as numba would do)
    env = {"NUMBA_CPU_FEATURES": "-avx512f"}
    assert cpu_target.select(env) is None and env == {"NUMBA_CPU_FEATURES": "-avx512f"}
    monkeypatch.setattr(cpu_target, "numba_imported", lambda: True)
    env = {}
    assert cpu_target.select(env) is None and env == {}


def test_importing_gino_sets_the_target_before_numba_reads_it():
    code = ("import gino; from numba.core import config; "
            "print(config.CPU_NAME, repr(config.CPU_FEATURES))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env=_env(NUMBA_CPU_NAME="haswell"), timeout=120)
    assert r.stdout.split()[0] == "haswell", r.stderr
    if cpu_target.host_supports_portable_target():
        env = {k: v for k, v in _env().items() if not k.startswith("NUMBA_CPU")}
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           env=env, timeout=120)
        assert r.stdout.split() == ["x86-64-v3", "''"], r.stderr


def test_building_into_a_folder_that_is_not_a_pack_is_refused_and_leaves_it_alone(tmp_path):
    folder = tmp_path / "Documents"
    folder.mkdir()
    (folder / "report.txt").write_text("keep me")
    with pytest.raises(ValueError, match="not empty and holds no kernel pack"):
        pack_build.build(folder, ["free-inertial"], log=lambda m: None)
    assert (folder / "report.txt").read_text() == "keep me"
    r = subprocess.run([sys.executable, "-m", "gino.kernel_pack", "build", str(folder),
                        "--engines", "free-inertial"], capture_output=True, text=True,
                       env=_env(), timeout=120)
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
    assert "holds no kernel pack" in r.stderr and (folder / "report.txt").exists()
