"""Peer comparison: engine ``eskf`` against KF-GINS and pyins on the shared land-vehicle hour.

Regenerates the data with ``../shared/bench/peer_sim/simulate.py`` (about 30 s) unless the
folder already holds it, writes a run file (KF-GINS increments and GNSS, lever arm and
initial state from ``meta.json``, engine ``eskf``), runs ``gino process`` as a separate
process and scores ``trajectory.csv`` exactly as the peer README does: errors against
``truth.nav`` at the IMU epochs; ``aided`` after 300 s excluding the outages and the 60 s
after each; ``outage1/2`` inside each outage.  The forward solution is scored from a
second run with ``smoother = false``.  Wall times are of the whole ``gino process``
(reading and writing included), as multiples of ``numpy.loadtxt('imu.txt')`` measured in
the same run, interleaved.  Three GINO configurations: GNSS only (the peers'
observations), GNSS plus ZUPT in the detected static windows, and GNSS plus ZUPT and ZARU
(zero angular rate) in them.

Usage: ``python bench/bench_peer.py [--data /tmp/peer_sim] [--repeat 3]``
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
PEER = ROOT.parent / "shared" / "bench" / "peer_sim"

#: The peers' results from ../shared/bench/peer_sim/README.md (default seed).
PEERS = {
    ("KF-GINS", "aided"): (0.024, 0.076, 0.017, 0.016, 0.026, 0.0091, 0.0090, 0.0436),
    ("KF-GINS", "outage1"): (1.570, 2.544, 0.611, 1.447, 0.129, 0.0121, 0.0089, 0.0118),
    ("KF-GINS", "outage2"): (10.161, 23.968, 10.040, 1.563, 0.369, 0.0101, 0.0188, 0.0259),
    ("pyins", "aided"): (0.023, 0.076, 0.017, 0.016, 0.026, 0.0092, 0.0091, 0.0430),
    ("pyins", "outage1"): (1.554, 2.543, 0.719, 1.377, 0.131, 0.0121, 0.0101, 0.0115),
    ("pyins", "outage2"): (9.278, 21.698, 9.173, 1.386, 0.371, 0.0091, 0.0173, 0.0249),
}
KFGINS_LOADTXT_MULTIPLE = 30.0


def ensure_data(folder: Path) -> dict:
    if not (folder / "meta.json").exists() or not (folder / "truth.nav").exists():
        subprocess.run([sys.executable, str(PEER / "simulate.py"), "--out", str(folder)],
                       check=True, stdout=subprocess.DEVNULL)
    return json.loads((folder / "meta.json").read_text())


#: GINO configurations: name -> (zupt, zaru)
CONFIGS = {"GNSS": (False, False), "+ZUPT": (True, False), "+ZUPT+ZARU": (True, True)}


def write_run(folder: Path, meta: dict, smoother: bool, config: str, out: Path) -> Path:
    """The run file of the peer data; the error model is the simulation's ("ideal tuning",
    as the peers' configuration): no axis misalignment, white GNSS errors."""
    zupt, zaru = CONFIGS[config]
    p = meta["params"]
    ug_to_mgal = 1e-6 * 9.80665 * 1e5
    lat, lon, h = meta["init_pos"]
    vel = meta["init_vel"]
    roll, pitch, heading = meta["init_att"]
    text = f"""[imu]
file = "{folder / 'imu.txt'}"
format = "kfgins"
kind = "increment"
grade = "tactical"

[imu.errors]
gyro_bias_deg_h = {1.25 * max(abs(x) for x in p['gyro_bias_dph'])}
gyro_arw_deg_sqrth = {p['arw_deg_rth']}
gyro_bias_instability_deg_h = {p['gyro_bias_gm_sigma_dph']}
gyro_bias_corr_time_s = {p['gyro_bias_gm_tau_s']}
gyro_scale_ppm = 300.0
accel_bias_mgal = {1.25 * max(abs(x) for x in p['accel_bias_ug']) * ug_to_mgal}
accel_vrw_mps_sqrth = {p['vrw_mps_rth']}
accel_bias_instability_mgal = {p['accel_bias_gm_sigma_ug'] * ug_to_mgal}
accel_bias_corr_time_s = {p['accel_bias_gm_tau_s']}
accel_scale_ppm = 300.0
gyro_misalignment_arcsec = 0.0
accel_misalignment_arcsec = 0.0

[[gnss]]
file = "{folder / 'gnss.txt'}"
format = "kfgins"
lever_arm_m = {list(p['lever_arm_frd_m'])}

[alignment]
method = "given"
lat_deg = {lat!r}
lon_deg = {lon!r}
h_m = {h!r}
vel_ned_mps = {list(vel)}
roll_deg = {roll!r}
pitch_deg = {pitch!r}
heading_deg = {heading!r}
sd_n_m = {p['init_std_pos_m']}
sd_e_m = {p['init_std_pos_m']}
sd_d_m = {p['init_std_pos_m']}
sd_vn_mps = {p['init_std_vel_mps']}
sd_ve_mps = {p['init_std_vel_mps']}
sd_vd_mps = {p['init_std_vel_mps']}
sd_roll_deg = {p['init_std_level_deg']}
sd_pitch_deg = {p['init_std_level_deg']}
sd_heading_deg = {p['init_std_heading_deg']}

[processing]
engine = "eskf"
gnss_corr_fraction = 0.0
smoother = {'true' if smoother else 'false'}
zupt = {'true' if zupt else 'false'}
zaru = {'true' if zaru else 'false'}

[output]
dir = "{out}"
formats = ["csv"]
"""
    path = out.with_suffix(".toml")
    out.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def gino_process(run: Path) -> float:
    tic = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "gino", "process", str(run), "--quiet"],
                          cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - tic
    if proc.returncode != 0:
        raise SystemExit(f"gino process {run} failed ({proc.returncode}): {proc.stderr}")
    return wall


def loadtxt_time(folder: Path) -> float:
    tic = time.perf_counter()
    np.loadtxt(folder / "imu.txt")
    return time.perf_counter() - tic


def ned_errors(est_llh_deg: np.ndarray, true_llh_deg: np.ndarray) -> np.ndarray:
    from gino.earth import ned_error
    from gino.units import DEG
    conv = np.array([DEG, DEG, 1.0])
    return ned_error(est_llh_deg * conv, true_llh_deg * conv)


def score(csv: Path, folder: Path, meta: dict) -> tuple[dict, dict]:
    """Per window: (H2D rms, max, N/E/D rms, r/p/y rms) and the RMS of error/sigma."""
    est = np.loadtxt(csv, delimiter=",", skiprows=1)
    truth = np.loadtxt(folder / "truth.nav")
    t_true = truth[:, 1]
    idx = np.searchsorted(est[:, 0], t_true)
    ok = (idx < len(est))
    ok[ok] &= np.abs(est[idx[ok], 0] - t_true[ok]) < 1e-4
    est, truth, t = est[idx[ok]], truth[ok], t_true[ok]
    e = ned_errors(est[:, 1:4], truth[:, 2:5])
    d_att = (est[:, 7:10] - truth[:, 8:11] + 180.0) % 360.0 - 180.0
    windows = {"aided": t > t_true[0] + 300.0}
    for a, b in meta["outages_sow"]:
        windows["aided"] &= ~((t >= a) & (t <= b + 60.0))
    for i, (a, b) in enumerate(meta["outages_sow"], 1):
        windows[f"outage{i}"] = (t >= a) & (t <= b)
    # consistency is a property of the whole run: one outage is one draw of a slow error
    windows["after300s"] = t > t_true[0] + 300.0
    rows, consistency = {}, {}
    for name, m in windows.items():
        h = np.hypot(e[m, 0], e[m, 1])
        rows[name] = (np.sqrt(np.mean(h ** 2)), h.max(), *np.sqrt(np.mean(e[m] ** 2, axis=0)),
                      *np.sqrt(np.mean(d_att[m] ** 2, axis=0)))
        z_pos = np.sqrt(np.mean((e[m] / est[m, 10:13]) ** 2, axis=0))
        z_hdg = np.sqrt(np.mean((d_att[m, 2] / est[m, 18]) ** 2))
        consistency[name] = (*z_pos, z_hdg)
    return rows, consistency


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default="/tmp/peer_sim", help="peer data folder")
    ap.add_argument("--repeat", type=int, default=3, help="timed runs of each kind")
    args = ap.parse_args(argv)
    folder = Path(args.data)
    meta = ensure_data(folder)
    work = Path("/tmp/gino_bench_peer")
    runs = {(smoother, config): write_run(folder, meta, smoother, config,
                                          work / f"{'smoothed' if smoother else 'forward'}"
                                                 f"_{config.strip('+').replace('+', '_')}")
            for smoother in (True, False) for config in CONFIGS}
    for key, run in runs.items():
        if key != (False, "+ZUPT"):         # the timed ones warm the numba cache below
            gino_process(run)
    gino_process(runs[(False, "+ZUPT")])
    t_load, t_s, t_f = [], [], []
    for _ in range(args.repeat):
        t_load.append(loadtxt_time(folder))
        t_s.append(gino_process(runs[(True, "+ZUPT")]))
        t_load.append(loadtxt_time(folder))
        t_f.append(gino_process(runs[(False, "+ZUPT")]))
    scores = {}
    for key, run in runs.items():
        csv = run.with_suffix("") / "trajectory.csv"
        scores[key] = score(csv, folder, meta)

    print(f"Peer benchmark ({folder}), GINO eskf 21 states; 'GNSS' = GNSS only as the peers, "
          f"'+ZUPT' = with ZUPT in detected static windows, '+ZUPT+ZARU' = and zero "
          f"angular rate there")
    print()
    print("| solution | window | H2D rms / max [m] | N/E/D rms [m] | r/p/y rms [deg] |")
    print("|---|---|---|---|---|")
    labels = [("KF-GINS", None), ("pyins", None)]
    labels += [(f"GINO {'smoothed' if smoother else 'forward'}, {config}", (smoother, config))
               for smoother in (False, True) for config in CONFIGS]
    for window in ("aided", "outage1", "outage2"):
        for label, key in labels:
            r = PEERS[(label, window)] if key is None else scores[key][0][window]
            print(f"| {label} | {window} | {r[0]:.3f} / {r[1]:.3f} | {r[2]:.3f} / {r[3]:.3f} / "
                  f"{r[4]:.3f} | {r[5]:.4f} / {r[6]:.4f} / {r[7]:.4f} |")
    print()
    print("RMS of error/sigma (N, E, D, heading):")
    for label, key in labels[2:]:
        for window, v in scores[key][1].items():
            print(f"  {label:28s} {window:8s} " + " ".join(f"{x:.2f}" for x in v))
    print()
    lt = float(np.median(t_load))
    print(f"numpy.loadtxt('imu.txt'): {lt:.2f} s (median of {len(t_load)})")
    for label, ts in (("gino process +ZUPT, smoother", t_s),
                      ("gino process +ZUPT, forward only", t_f)):
        med = float(np.median(ts))
        print(f"{label}: {med:.2f} s = {med / lt:.1f} x loadtxt "
              f"(runs {', '.join(f'{x:.2f}' for x in ts)})")
    print(f"KF-GINS (README): about {KFGINS_LOADTXT_MULTIPLE:.0f} x loadtxt")
    return 0


if __name__ == "__main__":
    sys.exit(main())
