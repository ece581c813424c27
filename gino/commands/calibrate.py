"""``gino calibrate RUN.toml``: six-face (thesis §6.2) or multi-position calibration.

Reads the run's IMU as recorded (a calibration session), uses its ``[static] windows`` or
detects them, and writes an ``[imu.calibration]`` table that processing applies.
"""

from __future__ import annotations

from . import _preprocess as pp
from ._args import number

NAME = "calibrate"
HELP = "estimate bias/scale (six-face) or bias/scale/misalignment (multi-position) of the IMU"


def add_arguments(p):
    pp.add_common(p, "calibration.toml", "the [imu.calibration] table", imu_only=True)
    p.add_argument("--method", choices=("six-face", "multi-position"), default="six-face",
                   help="six-face: bias and scale per axis from the six faces (thesis §6.2); "
                        "multi-position: bias, scale and misalignment from many static poses")
    p.add_argument("--lat-deg", type=number(-90, 90, "deg"),
                   help="latitude of the session (default [alignment])")
    p.add_argument("--h-m", type=number(-12000, 100000, "m"),
                   help="height of the session (default [alignment] or 0)")
    p.add_argument("--pulses", action="store_true",
                   help="six-face: the output is in pulses, estimate (A - b) * s")
    p.add_argument("--gravity", type=number(9.7, 9.9, "m/s^2"),
                   help="multi-position: local gravity in m/s^2 (default: normal gravity at "
                        "--lat-deg/--h-m, else 9.80665)")
    p.add_argument("--nominal-offset", type=number(-1e12, 1e12, "counts"), default=0.0,
                   help="multi-position: raw offset of the 'before' figure (32768 for 16-bit counts)")
    p.add_argument("--nominal-scale", default=1.0,
                   type=number(0, 1e12, "SI per count", open_low=True, extra=("auto",)),
                   help="multi-position: raw-to-SI scale of the 'before' figure, or 'auto'")
    p.add_argument("--no-gyro", action="store_true", help="multi-position: accelerometers only")


def run(args) -> int:
    from ..grades import error_model
    from ..preprocess.calibration import local_gravity, six_face
    from ..preprocess.multipos import multi_position
    from ..units import G0

    cfg, imu = pp.load_source(args)
    windows = pp.static_windows(cfg, imu)
    if args.method == "six-face":
        lat, h = pp.site_lat_h(cfg, args.lat_deg, args.h_m)
        model = None if cfg is None else error_model(cfg.imu.grade, cfg.imu.errors)
        cal = six_face(imu, windows, lat, h, error_model=model, pulses=args.pulses)
        stats = {"faces": cal.stats["faces"], "gravity_mps2": cal.stats["gravity_mps2"],
                 "gyro_scale_resolved": cal.stats["gyro_scale_resolved"]}
        lines = [f"six-face calibration, local gravity {cal.stats['gravity_mps2']:.5f} m/s^2"]
    else:
        if args.gravity is not None:
            g = args.gravity
        elif args.lat_deg is not None:
            g = local_gravity(*pp.site_lat_h(cfg, args.lat_deg, args.h_m))
        else:
            g = G0
        scale = None if args.nominal_scale == "auto" else float(args.nominal_scale)
        res = multi_position(imu, windows if cfg is not None and cfg.static.windows else None,
                             gravity_mps2=g, nominal_offset=args.nominal_offset,
                             nominal_scale=scale, calibrate_gyro=not args.no_gyro)
        cal = res.calibration
        stats = res.summary()
        lines = [f"multi-position calibration, g = {g:.5f} m/s^2", *res.describe()]
    table = cal.to_table()
    path = pp.write_toml(pp.out_path(args, cfg, "calibration.toml"), pp.nest("imu.calibration", table),
                         f"gino calibrate --method {args.method}")
    if args.write and cfg is not None:
        pp.write_run_copy(cfg, args.write, pp.nest("imu.calibration", table))
    lines += [f"note: {m}" for m in cal.messages]
    lines += [f"  {k} = {v}" for k, v in table.items()]
    lines.append(f"written: {path}")
    return pp.finish(args, {"method": args.method, "calibration": table, "messages": list(cal.messages),
                            **stats, "output": str(path)}, "\n".join(lines))
