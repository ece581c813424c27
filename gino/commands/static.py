"""``gino static RUN.toml``: detect the stationary windows of the IMU record.

Writes ``[static] windows = [[start_s, end_s], ...]`` for the run file (edit it by hand or
in the GUI); bias fitting, zero-velocity updates and calibration use them.
"""

from __future__ import annotations

from . import _preprocess as pp
from ._args import number

NAME = "static"
HELP = "detect static windows from gyro and accelerometer variance"


def add_arguments(p):
    pp.add_common(p, "static.toml", "the [static] windows", imu_only=True)
    p.add_argument("--window-s", type=number(0, 3600, "s", open_low=True), default=1.0,
                   help="variance window (s)")
    p.add_argument("--min-duration-s", type=number(0, 86400, "s"), default=2.0,
                   help="shortest window kept (s)")
    p.add_argument("--factor", type=number(0, 1e6, open_low=True), default=10.0,
                   help="threshold as a multiple of the noise floor")
    p.add_argument("--margin-s", type=number(0, 3600, "s"), default=0.0,
                   help="trim from both ends (s)")
    p.add_argument("--merge-gap-s", type=number(0, 3600, "s"), default=0.0,
                   help="merge windows closer than this (s)")


def run(args) -> int:
    from ..preprocess.static import detect_static, merge_windows, windows_to_list
    cfg, imu = pp.load_source(args)
    det = detect_static(imu, window_s=args.window_s, min_duration_s=args.min_duration_s,
                        threshold_factor=args.factor, margin_s=args.margin_s)
    windows = merge_windows(det.windows, args.merge_gap_s) if args.merge_gap_s > 0 else det.windows
    table = {"static": {"windows": windows_to_list(windows)}}
    path = pp.write_toml(pp.out_path(args, cfg, "static.toml"), table, "gino static")
    if args.write and cfg is not None:
        pp.write_run_copy(cfg, args.write, table)
    total = sum(w.duration_s for w in windows)
    lines = [f"{len(windows)} static windows, {total:.1f} s in all"]
    lines += [f"  {w.start_s:.3f} .. {w.end_s:.3f} s ({w.duration_s:.1f} s)" for w in windows]
    lines.append(f"written: {path}")
    return pp.finish(args, {"n": len(windows), "windows": windows_to_list(windows),
                            "total_s": total, "gyro_threshold": det.gyro_threshold,
                            "accel_threshold": det.accel_threshold, "output": str(path)},
                     "\n".join(lines))
