"""The distribution: every package listed, and a wheel that works outside the checkout.

The wheel test builds an sdist from a copy of the sources and the pure wheel from that sdist
(``tools/build_wheel.py``, as ``make wheel`` does: so the sdist is proved to carry
everything), installs the wheel without dependencies into a
fresh venv in a temporary folder and runs ``gino process`` there on a copy of the sample
(free-inertial over its first minute, no reference: the compile of a cold cache is most of
the time).
The venv sees the dependencies already installed through a ``.pth`` line naming this
environment's site-packages, so nothing is downloaded (about a minute).  The platform
wheel is checked with a stand-in pack (a real one takes minutes to build: ``make wheel``).
"""

import importlib.util
import json
import os
import shutil
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest
import tomli_w

ROOT = Path(__file__).resolve().parents[1]
DATA = ("imu_grades.toml", "gino.svg", "gino.desktop")


def _pyproject() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text())


def test_every_package_of_the_checkout_is_listed_in_pyproject():
    listed = set(_pyproject()["tool"]["setuptools"]["packages"])
    found = {"gino.resources", "gino_gui.guide"}
    for top in ("gino", "gino_gui"):
        for folder in [ROOT / top, *(ROOT / top).rglob("*")]:
            if folder.is_dir() and folder.name != "__pycache__" and any(folder.glob("*.py")):
                found.add(".".join(folder.relative_to(ROOT).parts))
    assert listed == found, f"add to [tool.setuptools] packages: {sorted(found - listed)}"


def _run(cmd, **kw):
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=600,
                       **kw)
    assert r.returncode == 0, f"{cmd}\n{r.stdout}\n{r.stderr}"
    return r


def _build_wheel_tool():
    spec = importlib.util.spec_from_file_location("build_wheel", ROOT / "tools" / "build_wheel.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    """The pure wheel, built from the sdist as ``make wheel`` builds it."""
    tmp = tmp_path_factory.mktemp("dist")
    return _build_wheel_tool().build_pure(tmp, tmp / "work")[1]


def test_wheel_carries_the_run_time_data_as_package_data(wheel):
    names = zipfile.ZipFile(wheel).namelist()
    for name in DATA:
        assert f"gino/resources/{name}" in names
    assert not any(n.startswith(("resources/", "tests/", "sample_data/")) for n in names)
    assert not any(n.startswith("gino/_kernel_pack") for n in names)   # platform wheel only
    assert wheel.name.startswith("gino_ins-")


def test_the_platform_wheel_is_the_pure_one_with_the_pack_a_valid_record_and_its_tag(
        wheel, tmp_path):
    tool = _build_wheel_tool()
    pack = tmp_path / "pack"
    (pack / "files" / "engines").mkdir(parents=True)
    (pack / "manifest.json").write_text('{"numba": "0.68.1", "llvmlite": "0.50.0"}')
    (pack / "files" / "engines" / "k-1.py311.nbi").write_bytes(b"index")
    platform_wheel = tool.add_pack(wheel, pack, tmp_path)
    py = f"cp{sys.version_info.major}{sys.version_info.minor}"
    assert platform_wheel.name.startswith(f"gino_ins-0.1.0-{py}-{py}-")
    with zipfile.ZipFile(platform_wheel) as z, zipfile.ZipFile(wheel) as pure:
        names = set(z.namelist())
        assert names - set(pure.namelist()) == {"gino/_kernel_pack/manifest.json",
                                                "gino/_kernel_pack/files/engines/k-1.py311.nbi"}
        dist_info = next(n.split("/")[0] for n in names if n.endswith(".dist-info/WHEEL"))
        meta = z.read(f"{dist_info}/WHEEL").decode()
        assert "Root-Is-Purelib: false" in meta and f"Tag: {py}-{py}-" in meta
        requires = [line for line in z.read(f"{dist_info}/METADATA").decode().splitlines()
                    if line.startswith("Requires-Dist: ")]
        # the pack loads with the numba it was built with only
        assert "Requires-Dist: numba==0.68.1" in requires
        assert "Requires-Dist: llvmlite==0.50.0" in requires
        assert not any(r.startswith("Requires-Dist: numba>") for r in requires)
        assert len(requires) == len([line for line in pure.read(f"{dist_info}/METADATA")
                                     .decode().splitlines()
                                     if line.startswith("Requires-Dist: ")]) + 1
        record = z.read(f"{dist_info}/RECORD").decode().splitlines()
        assert {line.split(",")[0] for line in record} == names
        for line in record:
            name = line.split(",")[0]
            if name != f"{dist_info}/RECORD":
                assert line == tool._record_line(name, z.read(name))


def test_wheel_carries_the_user_guide_with_its_pictures(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    guide = ROOT / "docs" / "user-guide"
    shipped = [p for p in guide.rglob("*") if p.is_file() and p.suffix in (".md", ".png",
                                                                           ".toml", ".py")]
    assert {p.name for p in shipped} >= {"index.md", "__init__.py"}
    missing = [str(p.relative_to(guide)) for p in shipped
               if f"gino_gui/guide/{p.relative_to(guide).as_posix()}" not in names]
    assert missing == []
    assert not any(n.startswith("docs/") for n in names)


def test_wheel_installed_outside_the_checkout_processes_the_sample(wheel, tmp_path):
    venv = tmp_path / "venv"
    py = _build_wheel_tool().install_into_venv(wheel, venv)

    sample = tmp_path / "sample"
    shutil.copytree(ROOT / "sample_data", sample,
                    ignore=shutil.ignore_patterns("out", "six_face", "*.py"))
    run = sample / "sample_run.toml"
    data = tomllib.loads(run.read_text())
    data["processing"].update(engine="free-inertial", end_s=388860.0)
    del data["reference"]           # fewer kernels to compile: the comparison is not tested here
    run.write_text(tomli_w.dumps(data))
    env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "PYTHON"))}
    where = _run([py, "-c", "import gino, gino_gui; print(gino.__file__)"], cwd=tmp_path,
                 env=env)
    assert Path(where.stdout.strip()).is_relative_to(venv)
    guide = _run([py, "-c", "from gino_gui.state.guide import guide_folder as g; "
                            "print(g() / 'index.md')"], cwd=tmp_path, env=env)
    index = Path(guide.stdout.strip())
    assert index.is_relative_to(venv) and index.is_file()
    r = _run([venv / "bin" / "gino", "process", run, "--out", tmp_path / "out", "--json"],
             cwd=tmp_path, env=env)
    summary = json.loads(r.stdout.strip().splitlines()[-1])
    assert summary["engine"] == "free-inertial"
    assert (tmp_path / "out" / "trajectory.csv").is_file()
    assert "Traceback" not in r.stderr
    r = _run([venv / "bin" / "gino-gui", "--help"], cwd=tmp_path, env=env)
    assert "desktop" in r.stdout
