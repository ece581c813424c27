"""``gino allan RUN.toml``: overlapping Allan deviation of a static record and a fit of the
noise terms, written as the run's ``[imu.errors]`` (the largest value over the axes)."""

from __future__ import annotations

from pathlib import Path

from . import _preprocess as pp
from ._args import time_s

NAME = "allan"
HELP = "Allan deviation of a static IMU record; fit ARW/VRW, bias instability, rate random walk"


def add_arguments(p):
    pp.add_common(p, "errors.toml", "the [imu.errors] table")
    p.add_argument("--start-s", type=time_s(),
                   help="start of the static interval (default: record)")
    p.add_argument("--end-s", type=time_s(), help="end of the static interval")
    p.add_argument("--terms", default="white,gauss-markov,rate-random-walk",
                   help="comma list of white, gauss-markov, rate-random-walk")
    p.add_argument("--curves", metavar="FILE.json", help="also write the Allan curves")


def run(args) -> int:
    from ..preprocess import prepare_imu
    from ..preprocess.allan import allan_imu
    from ..runfile import load_run

    cfg = load_run(args.run)
    imu = prepare_imu(pp.read_raw_imu(cfg), cfg, "calibrated")
    if args.start_s is not None or args.end_s is not None:
        imu = imu.between(-float("inf") if args.start_s is None else args.start_s,
                          float("inf") if args.end_s is None else args.end_s)
    res = allan_imu(imu, terms=tuple(t.strip() for t in args.terms.split(",")))
    errors = res.errors_table()
    path = pp.write_toml(pp.out_path(args, cfg, "errors.toml"), pp.nest("imu.errors", errors),
                         f"gino allan {args.run}: largest of the three axes")
    if args.write:
        pp.write_run_copy(cfg, args.write, pp.nest("imu.errors", errors))
    if args.curves:
        pp.write_json(Path(args.curves), {
            "tau_s": res.gyro.tau_s, "gyro_adev_rps": res.gyro.adev, "gyro_lo": res.gyro.lo,
            "gyro_hi": res.gyro.hi, "accel_adev_mps2": res.accel.adev, "accel_lo": res.accel.lo,
            "accel_hi": res.accel.hi, "confidence": res.gyro.confidence})
    report = res.report()
    lines = [f"Allan deviation of {imu.time_s[-1] - imu.time_s[0]:.0f} s at {imu.rate_hz:.1f} Hz"]
    lines += [f"  {k} = {v:.6g}" for k, v in errors.items()]
    lines.append(f"written: {path}")
    return pp.finish(args, {"errors": errors, "axes": report, "output": str(path)}, "\n".join(lines))
