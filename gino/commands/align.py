"""``gino align RUN.toml [--json] [--write OUT.toml]``: the initial state ``process`` would use."""

from __future__ import annotations

import json
import sys

NAME = "align"
HELP = "compute the initial alignment of a run (method of [alignment]) and show its accuracy"


def add_arguments(p):
    p.add_argument("run", help="run file (TOML)")
    p.add_argument("--json", action="store_true",
                   help="print the alignment as one JSON object on the last line")
    p.add_argument("--write", metavar="OUT.toml",
                   help="write a copy of the run file whose [alignment] is this result "
                        "(method = 'given'), so later runs start from it")


def format_report(rep) -> str:
    d = rep.to_dict()

    def sd(k):
        return "undetermined" if d[k] is None else f"{d[k]:.4g}"

    lines = [f"method   {d['method']}"]
    if rep.window is not None:
        lines.append(f"window   {d['window_start_s']:.3f} .. {d['window_end_s']:.3f} s "
                     f"({d['window_end_s'] - d['window_start_s']:.1f} s)")
    lines += [
        f"epoch    {d['time_s']:.3f} s",
        f"position lat {d['lat_deg']:.9f} lon {d['lon_deg']:.9f} deg  h {d['h_m']:.3f} m  "
        f"(sd {sd('sd_n_m')} {sd('sd_e_m')} {sd('sd_d_m')} m)",
        f"velocity {d['vn_mps']:.3f} {d['ve_mps']:.3f} {d['vd_mps']:.3f} m/s NED",
        f"roll     {d['roll_deg']:9.4f} deg  sd {sd('sd_roll_deg')}",
        f"pitch    {d['pitch_deg']:9.4f} deg  sd {sd('sd_pitch_deg')}",
        f"heading  {d['heading_deg']:9.4f} deg  sd {sd('sd_heading_deg')}",
    ]
    lines += [f"warning: {w}" for w in rep.warnings]
    return "\n".join(lines)


def run(args) -> int:
    from ..alignment import align
    from ..pipeline import load_inputs
    from ..runfile import load_run, write_run

    cfg = load_run(args.run)
    rep = align(load_inputs(cfg), cfg)
    if args.write:
        # relative paths are kept as written, so OUT.toml belongs next to RUN.toml
        write_run({**cfg.data, "alignment": rep.as_given()}, args.write)
    if args.json:
        print(json.dumps(rep.to_dict(), allow_nan=False))
    else:
        print(format_report(rep))
    sys.stdout.flush()
    return 0
