"""Shared plumbing of the preprocessing subcommands (calibrate, static, denoise, bias, allan,
drift, sync): arguments, reading the run's IMU, writing TOML snippets and JSON lines."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

from ..errors import InputError


def add_common(p, default_out: str, what: str) -> None:
    p.add_argument("run", help="run file (TOML)")
    p.add_argument("--out", metavar="FILE",
                   help=f"where to write {what} (default: {default_out} next to the run file)")
    p.add_argument("--write", metavar="OUT.toml",
                   help="also write a copy of the run file that holds the result")
    p.add_argument("--json", action="store_true",
                   help="print the result as one JSON object on the last line")


def out_path(args, cfg, default_name: str) -> Path:
    return Path(args.out) if args.out else cfg.resolve(default_name)


def read_raw_imu(cfg):
    """The run's IMU as read (no calibration, bias or denoising)."""
    from .. import io as gio
    return gio.read_imu(cfg)


def static_windows(cfg, imu, **options):
    """``[static] windows`` of the run, or detected ones when there are none."""
    from ..preprocess.static import detect_static_windows
    from ..types import StaticWindow
    given = cfg.data.get("static", {}).get("windows", ())
    if given:
        return [StaticWindow(float(a), float(b), "given") for a, b in given]
    return detect_static_windows(imu, **options)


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
    write_run(merge(cfg.data, _clean(extra)), path)


def finish(args, result: dict, text: str) -> int:
    if args.json:
        print(json.dumps(_clean(result), allow_nan=False))
    else:
        print(text)
    sys.stdout.flush()
    return 0


def site_lat_h(cfg, lat_deg, h_m):
    """Latitude (rad) and height of the session: the option, else ``[alignment]``."""
    al = cfg.alignment
    lat = lat_deg if lat_deg is not None else al.get("lat_deg")
    h = h_m if h_m is not None else al.get("h_m", 0.0)
    if lat is None:
        raise InputError("the six-face calibration needs the latitude of the session: give "
                         "--lat-deg or [alignment] lat_deg")
    return math.radians(float(lat)), float(h)
