"""Building a kernel pack (:mod:`gino.kernel_pack`): the cache files of the runs users
start with.

:func:`build` runs :data:`RUNS` (``gino process`` of the bundled sample with every engine,
with and without smoother, and the GUI's warm-up of each engine, :mod:`gino.warmup`) in
fresh processes -- each engine's runs one after the other with an empty kernel folder of
their own (``NUMBA_CACHE_DIR``), two engines at a time on two cores -- and collects GINO's
cache files by their source folder relative to the package, one index per kernel with the
entries of every engine that compiled it.  The children inherit the CPU target of this
process (:mod:`gino.cpu_target`), which the manifest records with everything else a pack
must match.  ``python -m gino.kernel_pack build DIR [--engines eskf,...]``.
"""

from __future__ import annotations

import argparse
import json
import os
import pickle
import shutil
import subprocess
import sys
import tempfile
import tomllib
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from .. import kernel_cache
from . import MANIFEST, PACK_ENV, SOURCE_DIR, _read_index, target

#: The bundled sample run of a checkout.
SAMPLE = SOURCE_DIR.parent / "sample_data" / "sample_run.toml"


@dataclass(frozen=True)
class Run:
    """One process of a pack build: ``gino process`` of the sample (``engine``,
    ``smoother``), or the warm-up of ``engine`` (``warmup``)."""

    engine: str
    smoother: bool = True
    warmup: bool = False

    @property
    def name(self) -> str:
        if self.warmup:
            return f"{self.engine} warm-up"
        return f"{self.engine}{'' if self.smoother else ' forward'}"


def _engine_runs(engine: str, forward: bool = True) -> tuple[Run, ...]:
    return (Run(engine), *([Run(engine, smoother=False)] if forward else []),
            Run(engine, warmup=True))


#: What a pack holds: per engine, the runs users start with, one after the other.
RUNS: dict[str, tuple[Run, ...]] = {
    "seed-kalman": _engine_runs("seed-kalman"),
    "eskf": _engine_runs("eskf"),
    "seed-batch": _engine_runs("seed-batch", forward=False),
    "free-inertial": _engine_runs("free-inertial", forward=False),
}


def _run_file(run: Run, sample: Path, folder: Path) -> Path:
    data = tomllib.loads(sample.read_text())
    data["processing"].update(engine=run.engine, smoother=run.smoother)
    for table in [data["imu"], data.get("reference", {}), *data["gnss"]]:
        if "file" in table:
            table["file"] = str((sample.parent / table["file"]).resolve())
    import tomli_w
    path = folder / f"{run.engine}-{int(run.smoother)}.toml"
    path.write_text(tomli_w.dumps(data))
    return path


def _command(run: Run, sample: Path, folder: Path) -> list[str]:
    if run.warmup:
        return [sys.executable, "-c",
                f"from gino.warmup import warm_up; warm_up({run.engine!r})"]
    return [sys.executable, "-m", "gino", "process", str(_run_file(run, sample, folder)),
            "--out", str(folder / "out"), "--quiet"]


def _compile(runs: tuple[Run, ...], sample: Path, folder: Path, log) -> Path:
    """Run ``runs`` one after the other with the empty kernel folder ``folder/cache``."""
    cache = folder / "cache"
    cache.mkdir(parents=True)
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_CACHE")}
    env["NUMBA_CACHE_DIR"] = str(cache)
    env.pop(PACK_ENV, None)
    for run in runs:
        r = subprocess.run(_command(run, sample, folder), env=env, cwd=folder,
                           capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(f"kernel pack: {run.name} failed:\n{r.stderr}")
        log(f"kernel pack: {run.name} compiled")
    return cache


def _source_folders() -> dict[str, str]:
    """numba's cache subfolder name of each source folder of the package -> that
    folder relative to the package (``.`` for the package itself)."""
    names = {}
    for init in SOURCE_DIR.rglob("__init__.py"):
        folder = init.parent
        names[caching_subpath(folder)] = folder.relative_to(SOURCE_DIR).as_posix()
    return names


def caching_subpath(folder: Path) -> str:
    """The subfolder numba's ``NUMBA_CACHE_DIR`` locator keeps ``folder``'s kernels in."""
    return kernel_cache.UserProvidedLocator.get_suitable_cache_subpath(
        str(folder / "__init__.py"))


def _write_index(path: Path, version, stamp, overloads) -> None:
    """An index file as numba writes it (``IndexDataCacheFile._save_index``)."""
    with open(path, "wb") as f:
        pickle.dump(version, f, protocol=-1)
        f.write(pickle.dumps((stamp, overloads), protocol=-1))


def _merge(caches: list[Path], out_files: Path) -> list[dict]:
    """Every GINO kernel of the ``caches`` into ``out_files/<folder>/``, one index per
    kernel with the entries of all caches (renumbered data files); the manifest's list."""
    folders = _source_folders()
    merged: dict[str, tuple] = {}       # relative index path -> (version, stamp, {key: src})
    for cache in caches:
        for index in sorted(cache.glob("*/*.nbi")):
            rel_folder = folders.get(index.parent.name)
            if rel_folder is None:
                continue                # another package's kernels
            rel = f"{rel_folder}/{index.name}"
            version, stamp, overloads = _read_index(index)
            entry = merged.setdefault(rel, (version, stamp, {}))
            if (version, stamp) != entry[:2]:
                raise RuntimeError(f"kernel pack: {index} is of another build")
            for key, data_name in overloads.items():
                entry[2].setdefault(key, index.parent / data_name)
    kernels = []
    for rel, (version, stamp, sources) in sorted(merged.items()):
        folder = out_files / rel.rsplit("/", 1)[0]
        folder.mkdir(parents=True, exist_ok=True)
        base = rel.rsplit("/", 1)[1][:-len(".nbi")]
        overloads, data = {}, []
        for number, (key, src) in enumerate(sources.items()):
            name = f"{base}.{number}.nbc"
            shutil.copyfile(src, folder / name)
            overloads[key] = name
            data.append(f"{rel.rsplit('/', 1)[0]}/{name}")
        _write_index(folder / f"{base}.nbi", version, stamp, overloads)
        kernels.append({"index": rel, "data": data})
    return kernels


def build(out_dir, engines=None, sample=SAMPLE, jobs: int = 2, log=print,
          work_dir=None) -> dict:
    """Build a kernel pack into ``out_dir`` (new, empty, or an earlier pack, which is
    replaced; any other folder is refused) from the runs of ``engines``
    (keys of :data:`RUNS`; all by default) on ``sample``, ``jobs`` engines at a time;
    returns the manifest.  The runs work in ``work_dir/<engine>/`` when given (their run
    files, ``out/`` of the last ``gino process`` and ``cache/``), else in a temporary
    folder."""
    engines = list(RUNS) if engines is None else list(engines)
    unknown = set(engines) - set(RUNS)
    if unknown:
        raise ValueError(f"kernel pack: unknown engines {sorted(unknown)}; "
                         f"expected some of {list(RUNS)}")
    sample = Path(sample).resolve()
    if not sample.is_file():
        raise FileNotFoundError(f"kernel pack: the sample run {sample} is not there "
                                f"(give the checkout's sample_data/sample_run.toml)")
    out_dir = Path(out_dir)
    if out_dir.exists() and any(out_dir.iterdir()) and not (out_dir / MANIFEST).is_file():
        raise ValueError(f"kernel pack: {out_dir} is not empty and holds no kernel pack "
                         f"({MANIFEST}): give an empty or new folder, or an earlier pack "
                         f"to replace")
    shutil.rmtree(out_dir, ignore_errors=True)
    (out_dir / "files").mkdir(parents=True)
    with tempfile.TemporaryDirectory(prefix="gino-kernel-pack-") as tmp:
        work = Path(work_dir or tmp)
        folders = [work / engine for engine in engines]
        with ThreadPoolExecutor(max_workers=jobs) as pool:
            caches = list(pool.map(lambda e, f: _compile(RUNS[e], sample, f, log),
                                   engines, folders))
        kernels = _merge(caches, out_dir / "files")
    if not kernels:
        raise RuntimeError("kernel pack: the runs compiled no GINO kernel")
    manifest = {**target(), "engines": engines,
                "runs": [run.name for e in engines for run in RUNS[e]], "kernels": kernels}
    (out_dir / MANIFEST).write_text(json.dumps(manifest, indent=1))
    return manifest


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m gino.kernel_pack",
                                description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    b = sub.add_parser("build", help="build a kernel pack into DIR")
    b.add_argument("dir", type=Path)
    b.add_argument("--engines", default=",".join(RUNS),
                   help=f"comma-separated, of {','.join(RUNS)} (default: all)")
    b.add_argument("--sample", type=Path, default=SAMPLE, help="the sample run file")
    b.add_argument("--jobs", type=int, default=2, help="engines compiled at a time")
    args = p.parse_args(argv)
    try:
        manifest = build(args.dir, args.engines.split(","), args.sample, args.jobs,
                         log=lambda m: print(m, file=sys.stderr, flush=True))
    except (ValueError, FileNotFoundError, RuntimeError) as exc:
        print(exc, file=sys.stderr)
        return 2
    size = sum(f.stat().st_size for f in args.dir.rglob("*") if f.is_file())
    print(f"kernel pack: {len(manifest['kernels'])} kernels, {size / 1e6:.1f} MB, "
          f"for {manifest['cpu_name']} ({manifest['python']}, numba {manifest['numba']})"
          f" in {args.dir}")
    return 0

