"""Shared plumbing of the preprocessing subcommands (calibrate, static, denoise, bias, allan,
drift, sync): arguments, reading the run's IMU, writing TOML snippets and JSON lines."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

from ..errors import InputError


def add_common(p, default_out: str, what: str, imu_only: bool = False) -> None:
    if imu_only:
        p.add_argument("run", nargs="?", help="run file (TOML); or give --imu / --xyz instead")
        p.add_argument("--imu", metavar="FILE", help="a KF-GINS IMU file, without a run file")
        p.add_argument("--xyz", nargs=2, metavar=("ACCEL", "GYRO"),
                       help="two raw text files of 't x y z' rows (accelerometer, gyro), as "
                            "recorded, e.g. ADC counts")
    else:
        p.add_argument("run", help="run file (TOML)")
    p.add_argument("--out", metavar="FILE",
                   help=f"where to write {what} (default: {default_out} next to the input)")
    p.add_argument("--write", metavar="OUT.toml",
                   help="also write a copy of the run file that holds the result")
    p.add_argument("--json", action="store_true",
                   help="print the result as one JSON object on the last line")


def out_path(args, cfg, default_name: str) -> Path:
    if args.out:
        return Path(args.out)
    if cfg is not None:
        return cfg.resolve(default_name)
    source = getattr(args, "imu", None) or args.xyz[0]
    return Path(source).resolve().parent / default_name


def load_source(args):
    """``(RunConfig or None, raw ImuData)`` from a run file, ``--imu`` or ``--xyz``."""
    from ..runfile import load_run
    given = [x for x in (args.run, args.imu, args.xyz) if x]
    if len(given) != 1:
        raise InputError("give exactly one input: a run file, --imu FILE or --xyz ACCEL GYRO")
    if args.run:
        cfg = load_run(args.run, need_gnss=False)      # a calibration table has no GNSS
        return cfg, read_raw_imu(cfg)
    if args.imu:
        from ..io.detect import detect_format
        found = detect_format(args.imu)
        if found == "kfgins-imu":
            from ..io.kfgins import read_imu
            return None, read_imu(args.imu)
        raise InputError(f"--imu {args.imu}: not a KF-GINS IMU file (detected: {found}); "
                         "describe it in a run file instead")
    return None, read_xyz(*args.xyz)


def read_xyz(accel_path, gyro_path):
    """Raw-count rate ImuData from two 't x y z' text files with the same epochs."""
    from ..io.text import read_imu_csv
    return read_imu_csv(accel_path, {"columns": ["time", "ax", "ay", "az"],
                                     "gyro_file": str(gyro_path),
                                     "gyro_columns": ["time", "gx", "gy", "gz"],
                                     "accel_unit": "counts", "gyro_unit": "counts"}, kind="rate")


def read_raw_imu(cfg):
    """The run's IMU as read (no calibration, bias or denoising)."""
    from .. import io as gio
    return gio.read_imu(cfg)


def static_windows(cfg, imu, **options):
    """``[static] windows`` of the run, or detected ones when there are none."""
    from ..preprocess.static import detect_static_windows
    given = [] if cfg is None else cfg.static.static_windows()
    return given or detect_static_windows(imu, **options)


def nest(dotted: str, table: dict) -> dict:
    """``{"imu": {"calibration": table}}`` from ``"imu.calibration"``."""
    out: dict = table
    for key in reversed(dotted.split(".")):
        out = {key: out}
    return out


def _clean(obj):
    """Plain Python values for TOML/JSON (numpy scalars and arrays, no NaN/inf)."""
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items() if v is not None}
    if isinstance(obj, (list, tuple, np.ndarray)):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def write_toml(path: Path, data: dict, comment: str = "") -> Path:
    import tomli_w

    from ..io.atomic import atomic_write
    text = tomli_w.dumps(_clean(data))
    header = "".join(f"# {line}\n" for line in comment.splitlines()) if comment else ""
    with atomic_write(path) as f:
        f.write(header + text)
    return path


def write_json(path: Path, data: dict) -> Path:
    from ..io.atomic import atomic_write
    with atomic_write(path) as f:
        json.dump(_clean(data), f, indent=2, allow_nan=False)
    return path


def merge(base: dict, extra: dict) -> dict:
    out = dict(base)
    for k, v in extra.items():
        out[k] = merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def write_run_copy(cfg, path, extra: dict) -> None:
    """A copy of the run with ``extra`` merged in (relative paths kept as written)."""
    from ..runfile import write_run
    write_run(merge(cfg.data, _clean(extra)), path, need_gnss=bool(cfg.gnss))


def finish(args, result: dict, text: str) -> int:
    if args.json:
        print(json.dumps(_clean(result), allow_nan=False))
    else:
        print(text)
    sys.stdout.flush()
    return 0


def site_lat_h(cfg, lat_deg, h_m):
    """Latitude (rad) and height of the session: the option, else ``[alignment]``."""
    al = None if cfg is None else cfg.alignment
    lat = lat_deg if lat_deg is not None else getattr(al, "lat_deg", None)
    h = h_m if h_m is not None else getattr(al, "h_m", None) or 0.0
    if lat is None:
        raise InputError("the six-face calibration needs the latitude of the session: give "
                         "--lat-deg or [alignment] lat_deg")
    return math.radians(float(lat)), float(h)
