"""``gino drift RUN.toml``: static drift analysis (thesis §6.3, Fig. 6).

Aligns as the run says, integrates the (preprocessed) static record free-inertially and
reports the attitude drift in deg/min per axis with the random-walk part; writes a JSON
report and, with ``--series``, the angle errors as CSV for plots.
"""

from __future__ import annotations

from . import _preprocess as pp

NAME = "drift"
HELP = "drift of the free-inertial attitude of a static record (deg/min, random walk)"


def add_arguments(p):
    pp.add_common(p, "drift.json", "the drift report (JSON)")
    p.add_argument("--mode", choices=("attitude", "full"), default="attitude",
                   help="attitude only at the static site, or full free-inertial navigation")
    p.add_argument("--series", metavar="FILE.csv", help="also write time and angle errors")


def run(args) -> int:
    import numpy as np

    from ..alignment import align
    from ..io.atomic import atomic_write
    from ..pipeline import load_inputs
    from ..preprocess.drift import drift_analysis
    from ..runfile import load_run

    cfg = load_run(args.run)
    inputs = load_inputs(cfg)
    initial = align(inputs, cfg).initial
    res = drift_analysis(inputs.imu, initial, mode=args.mode)
    report = res.to_dict()
    path = pp.write_json(pp.out_path(args, cfg, "drift.json"), report)
    if args.series:
        with atomic_write(args.series) as f:
            f.write("time_s,roll_err_deg,pitch_err_deg,heading_err_deg\n")
            np.savetxt(f, np.column_stack([res.time_s, res.angle_error_deg]), delimiter=",",
                       fmt="%.6f")
    lines = [f"free-inertial attitude over {report['duration_s']:.0f} s ({args.mode})"]
    for name in ("roll", "pitch", "heading"):
        r = report[name]
        lines.append(f"  {name:8s} drift {r['drift_deg_min']:+.4f} +- {r['drift_sd_deg_min']:.4f} "
                     f"deg/min, random walk {r['random_walk_deg_sqrth']:.4f} deg/sqrt(h)")
    lines.append(f"written: {path}")
    return pp.finish(args, {**report, "output": str(path)}, "\n".join(lines))
