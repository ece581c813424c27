#!/usr/bin/env python3
"""The distributions: the sdist, the pure wheel, and the platform wheel with a kernel pack.

1. the sdist and, from it, the pure wheel (``setuptools.build_meta`` without build
   isolation, as ``python -m build --no-isolation`` does: offline, with this environment's
   setuptools): they compile the kernels on the first run, on every platform and Python;
2. the kernel pack (:mod:`gino.kernel_pack.build`) of that pure wheel: built in a
   temporary venv where the wheel is installed (so it is stamped with exactly the files
   the wheel carries), on the checkout's ``sample_data``;
3. the platform wheel: a copy of the pure wheel with the pack in ``gino/_kernel_pack/``,
   numba and llvmlite pinned to the pack's versions in its ``METADATA``, its ``RECORD``
   rewritten and its tag ``cpXY-cpXY-<platform>`` (the pack holds machine
   code for this Python, platform and numba; it loads only where its manifest matches and
   the kernels compile as without it elsewhere).

The platform wheel only on an x86-64-v3 host (:mod:`gino.cpu_target`): a pack for the
host's own CPU would load on that CPU model only; elsewhere the sdist and the pure wheel.

Usage: ``python tools/build_wheel.py [--out dist] [--engines eskf,...]`` (``make wheel``).
"""

from __future__ import annotations

import argparse
import base64
import hashlib
import json
import shutil
import subprocess
import sys
import sysconfig
import tarfile
import tempfile
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SOURCES = ("pyproject.toml", "README.md", "gino", "gino_gui", "resources", "docs/user-guide")
PACK_IN_WHEEL = "gino/_kernel_pack"


def _run(cmd, **kw) -> str:
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kw)
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(map(str, cmd))} failed:\n{r.stdout}\n{r.stderr}")
    return r.stdout


def _backend(call: str, source: Path, out: Path) -> Path:
    code = ("import sys; from setuptools import build_meta as b; "
            f"print(b.{call}(sys.argv[1]))")
    return out / _run([sys.executable, "-c", code, out], cwd=source).split()[-1]


def build_pure(out: Path, tmp: Path) -> tuple[Path, Path]:
    """The sdist from a clean copy of the sources, and the pure wheel from the sdist."""
    src = tmp / "src"
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.nbi", "*.nbc", "_kernel_pack")
    for name in SOURCES:
        if (ROOT / name).is_dir():
            shutil.copytree(ROOT / name, src / name, ignore=ignore)
        else:
            (src / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, src / name)
    sdist = _backend("build_sdist", src, out)
    with tarfile.open(sdist) as tar:
        tar.extractall(tmp / "unpacked", filter="data")
    (unpacked,) = (tmp / "unpacked").iterdir()
    return sdist, _backend("build_wheel", unpacked, out)


def install_into_venv(wheel: Path, venv: Path) -> Path:
    """A fresh venv with ``wheel`` installed and nothing downloaded: it sees this
    environment's dependencies through a ``.pth`` line.  Its Python."""
    _run([sys.executable, "-m", "venv", "--without-pip", venv])
    py = venv / "bin" / "python"
    _run([sys.executable, "-m", "pip", "--python", py, "install", "--no-deps", "--no-index",
          "--quiet", wheel])
    site = _run([py, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"])
    (Path(site.strip()) / "gino-deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    return py


def build_pack(wheel: Path, pack: Path, tmp: Path, engines: str | None) -> dict:
    """The kernel pack of ``wheel``, built where it is installed."""
    py = install_into_venv(wheel, tmp / "venv")
    cmd = [py, "-m", "gino.kernel_pack", "build", pack,
           "--sample", ROOT / "sample_data" / "sample_run.toml"]
    if engines:
        cmd += ["--engines", engines]
    subprocess.run([str(c) for c in cmd], check=True, cwd=tmp)
    return json.loads((pack / "manifest.json").read_text())


def _record_line(name: str, data: bytes) -> str:
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    return f"{name},sha256={digest},{len(data)}"


def platform_tag() -> str:
    """``cpXY-cpXY-<platform>`` of this interpreter."""
    py = f"cp{sys.version_info.major}{sys.version_info.minor}"
    plat = sysconfig.get_platform().replace("-", "_").replace(".", "_")
    return f"{py}-{py}-{plat}"


def _pinned(metadata: str, manifest: dict) -> bytes:
    """``metadata`` with numba and llvmlite required at the versions the pack was built
    with: a newer numba would refuse the pack, and the first run would compile again."""
    pins = {name: manifest[name] for name in ("numba", "llvmlite") if manifest.get(name)}
    lines = [line for line in metadata.splitlines()
             if not any(line.replace(" ", "").startswith(f"Requires-Dist:{name}")
                        for name in pins)]
    at = next((i for i, line in enumerate(lines) if line.startswith("Requires-Dist:")),
              len(lines))
    lines[at:at] = [f"Requires-Dist: {name}=={version}" for name, version in pins.items()]
    return ("\n".join(lines) + "\n").encode()


def add_pack(wheel: Path, pack: Path, out: Path) -> Path:
    """A copy of the pure ``wheel`` with ``pack`` in it, tagged for this platform."""
    tag = platform_tag()
    name, version = wheel.name.split("-")[:2]
    target = out / f"{name}-{version}-{tag}.whl"
    dist_info = f"{name}-{version}.dist-info"
    files: dict[str, bytes] = {}
    with zipfile.ZipFile(wheel) as z:
        for info in z.infolist():
            if not info.is_dir() and info.filename != f"{dist_info}/RECORD":
                files[info.filename] = z.read(info)
    files[f"{dist_info}/METADATA"] = _pinned(files[f"{dist_info}/METADATA"].decode(),
                                             json.loads((pack / "manifest.json").read_text()))
    wheel_meta = files[f"{dist_info}/WHEEL"].decode().splitlines()
    wheel_meta = [line for line in wheel_meta if not line.startswith(("Tag:", "Root-Is-"))]
    wheel_meta[1:1] = ["Root-Is-Purelib: false", f"Tag: {tag}"]
    files[f"{dist_info}/WHEEL"] = ("\n".join(wheel_meta) + "\n").encode()
    for path in sorted(pack.rglob("*")):
        if path.is_file():
            files[f"{PACK_IN_WHEEL}/{path.relative_to(pack).as_posix()}"] = path.read_bytes()
    record = [_record_line(n, d) for n, d in files.items()] + [f"{dist_info}/RECORD,,"]
    files[f"{dist_info}/RECORD"] = ("\n".join(record) + "\n").encode()
    with zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as z:
        for n, d in files.items():
            z.writestr(n, d)
    return target


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=ROOT / "dist")
    p.add_argument("--engines", help="engines of the pack (default: all)")
    args = p.parse_args(argv)
    args.out = args.out.resolve()
    sys.path.insert(0, str(ROOT))
    from gino.cpu_target import PORTABLE_CPU, host_supports_portable_target
    args.out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="gino-wheel-") as tmp:
        tmp = Path(tmp)
        sdist, pure = build_pure(args.out, tmp)
        if not host_supports_portable_target():
            print(f"this CPU is not {PORTABLE_CPU}: no platform wheel (build it on one "
                  f"that is; the pure wheel works anywhere)", file=sys.stderr)
            for f in (sdist, pure):
                print(f"{f.stat().st_size / 1e6:7.1f} MB  {f}")
            return 0
        manifest = build_pack(pure, tmp / "pack", tmp, args.engines)
        if manifest["cpu_name"] != PORTABLE_CPU:
            raise SystemExit(f"the pack was built for {manifest['cpu_name']}, not "
                             f"{PORTABLE_CPU} (NUMBA_CPU_NAME set?)")
        wheel = add_pack(pure, tmp / "pack", args.out)
    for f in (sdist, pure, wheel):
        print(f"{f.stat().st_size / 1e6:7.1f} MB  {f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
