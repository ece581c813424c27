"""RTKLIB solution files (``.pos``): read every layout from its column header, and write.

The column header is the last ``%`` line before the data, e.g.::

    %  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m) ...

Times are ``GPST``, ``UTC`` or ``JST``, written as ``yyyy/mm/dd hh:mm:ss.sss`` or ``week
tow``; positions as lat/lon/height (degrees or d m s) or ECEF x/y/z; velocity columns are
optional.  Q, ns and the sigmas are kept; ECEF sigmas (with RTKLIB's signed square roots of
the covariances) are rotated to north/east/down.  Times come out as GPS seconds of the week
of the first epoch.
"""

from __future__ import annotations

import re

import numpy as np

from ..earth import C_ne, ecef_to_llh
from ..errors import FileFormatError
from ..types import GnssData
from ..units import DEG
from ._format import format_table
from ._scan import T_DATE, T_NUMBER, T_TIME
from .atomic import atomic_write
from .checks import LoadReport, check_positive, check_time
from .gpstime import gps_datetime_text, sow_from_parts
from .table import first_data_line, read_bytes, scan_table, text_start

_TIME_LABELS = ("GPST", "UTC", "JST")
#: RTKLIB writes some 25 header lines
_MAX_HEADER_LINES = 1000
_DMS = ("latitude(d'\")", "longitude(d'\")")


def _column_header(data: bytes, path: str) -> tuple[str, list[str], str, int]:
    """(time label, column names after the time, the whole header text, data start)."""
    label, names, header = None, [], []
    pos = text_start(data)
    while pos < len(data):
        line, _, text = first_data_line(data, pos, len(data), None)
        if not text.startswith("%"):
            pos = line
            break
        if len(header) >= _MAX_HEADER_LINES:
            raise FileFormatError(f"more than {_MAX_HEADER_LINES} '%' header lines: not an "
                                  f"RTKLIB solution file", path)
        header.append(text)
        tokens = text[1:].split()
        if tokens and tokens[0] in _TIME_LABELS:
            label, names = tokens[0], tokens[1:]
        end = data.find(b"\n", line)
        pos = len(data) if end < 0 else end + 1
    if label is None:
        raise FileFormatError(
            "no RTKLIB column header (a '%  GPST  latitude(deg) ...' line before the data); "
            "write the solution with the header on (RTKLIB: Output Header = ON)", path)
    return label, names, "\n".join(header), pos


def _base(name: str) -> str:
    return re.sub(r"\(.*\)$", "", name).lower()


def read_pos(path, report: LoadReport | None = None, lever_arm_b=(0.0, 0.0, 0.0),
             name: str = "ant1") -> GnssData:
    """Read an RTKLIB ``.pos`` file into :class:`GnssData`."""
    path = str(path)
    data = read_bytes(path)
    label, names, header, _ = _column_header(data, path)
    _, _, first = first_data_line(data, text_start(data), len(data), "%")
    if not first:
        raise FileFormatError("holds a header but no solution lines", path)
    datetime_layout = "/" in first.split()[0] or "-" in first.split()[0][1:]
    fields, types = ["date", "tod"] if datetime_layout else ["week", "tow"], \
        [T_DATE, T_TIME] if datetime_layout else [T_NUMBER, T_NUMBER]
    for n in names:
        if n in _DMS:
            fields += [f"{_base(n)}_d", f"{_base(n)}_m", f"{_base(n)}_s"]
            types += [T_NUMBER] * 3
        else:
            fields.append(_base(n))
            types.append(T_NUMBER)
    col = {f: i for i, f in enumerate(fields)}
    tab = scan_table(path, data=data, types=types, delimiter="whitespace", comment="%",
                     header="no", what=f"{label} " + " ".join(names))
    v = tab.values
    rep = report if report is not None else LoadReport()
    rep.path, rep.format = path, "rtklib-pos"
    rep.columns = [label] + names
    rep.units = {"time": f"{label} " + ("date time" if datetime_layout else "week tow")}

    # time -> seconds of the GPS week, keeping whole seconds apart from the fraction so
    # that the 1e9 s of the epoch do not eat the millisecond digits
    if datetime_layout:
        whole, frac = v[:, 0] + np.floor(v[:, 1]), v[:, 1] - np.floor(v[:, 1])
    else:
        whole, frac = v[:, 0] * 604800.0 + np.floor(v[:, 1]), v[:, 1] - np.floor(v[:, 1])
    t, rep.gps_week = sow_from_parts(whole, frac, label.lower())

    if {"latitude_d", "longitude_d"} <= col.keys():
        lat = _dms(v, col, "latitude")
        lon = _dms(v, col, "longitude")
        llh = np.column_stack((lat, lon, v[:, col["height"]]))
        rep.units["position"] = "d m s, m"
    elif {"latitude", "longitude", "height"} <= col.keys():
        llh = np.column_stack((v[:, col["latitude"]] * DEG, v[:, col["longitude"]] * DEG,
                               v[:, col["height"]]))
        rep.units["position"] = "deg, m"
    elif {"x-ecef", "y-ecef", "z-ecef"} <= col.keys():
        pos_e = v[:, [col["x-ecef"], col["y-ecef"], col["z-ecef"]]]
        llh = ecef_to_llh(pos_e) if len(v) else np.zeros((0, 3))
        rep.units["position"] = "ECEF m"
    else:
        raise FileFormatError(
            f"the columns {' '.join(names)} hold no position (latitude/longitude/height or "
            f"x/y/z-ecef); ENU baselines are not supported: output positions instead", path)
    if np.any(np.abs(llh[:, 0]) > np.pi / 2) or np.any(np.abs(llh[:, 1]) > 2 * np.pi):
        r = int(np.flatnonzero((np.abs(llh[:, 0]) > np.pi / 2) |
                               (np.abs(llh[:, 1]) > 2 * np.pi))[0])
        tab.fail("latitude or longitude out of range", r)
    if "geodetic" in header.lower() and "height" in col:
        rep.warn("heights are geodetic (above the geoid), not ellipsoidal: set RTKLIB's "
                 "height output to ellipsoidal, or the trajectory will be offset vertically")

    sd = _sigmas(v, col, llh, tab)
    q = v[:, col["q"]].astype(np.int64) if "q" in col else None
    ns = v[:, col["ns"]].astype(np.int64) if "ns" in col else None
    vel, sd_vel = _velocity(v, col, llh, tab)
    keep = check_time(t, path, tab.line_no, rep, what="GNSS epochs")
    if q is not None:
        counts = {k: int(np.sum(q == k)) for k in np.unique(q)}
        rep.units["Q"] = ", ".join(f"{k}: {c}" for k, c in counts.items())

    def k(a):
        return None if a is None else a[keep]

    return GnssData(time_s=t[keep], llh=llh[keep], sd_ned_m=sd[keep], quality=k(q),
                    vel_ned_mps=k(vel), sd_vel_ned_mps=k(sd_vel), num_sats=k(ns),
                    lever_arm_b=lever_arm_b, name=name, source=path)


def _dms(v, col, which) -> np.ndarray:
    d, m, s = (v[:, col[f"{which}_{x}"]] for x in "dms")
    sign = np.where(np.signbit(d), -1.0, 1.0)
    return sign * (np.abs(d) + m / 60.0 + s / 3600.0) * DEG


def _signed_square(x):
    return np.sign(x) * x * x


def _sigmas(v, col, llh, tab) -> np.ndarray:
    if {"sdn", "sde", "sdu"} <= col.keys():
        c = [col["sdn"], col["sde"], col["sdu"]]
        check_positive(v[:, c], tab.path, tab.line_no, ("sdn", "sde", "sdu"),
                       tuple(i + 1 for i in c))
        return v[:, c]
    if {"sdx", "sdy", "sdz"} <= col.keys():
        c = [col["sdx"], col["sdy"], col["sdz"]]
        check_positive(v[:, c], tab.path, tab.line_no, ("sdx", "sdy", "sdz"),
                       tuple(i + 1 for i in c))
        return _ecef_sigma_to_ned(v, col, llh, ("sdx", "sdy", "sdz", "sdxy", "sdyz", "sdzx"))
    tab.fail("no sigma columns (sdn sde sdu or sdx sdy sdz): GINO needs the position "
             "uncertainty of every epoch", 0)


def _ecef_sigma_to_ned(v, col, llh, keys) -> np.ndarray:
    n = v.shape[0]
    P = np.zeros((n, 3, 3))
    for i, k in enumerate(keys[:3]):
        P[:, i, i] = v[:, col[k]] ** 2
    for (i, j), k in zip(((0, 1), (1, 2), (2, 0)), keys[3:]):
        if k in col:
            P[:, i, j] = P[:, j, i] = _signed_square(v[:, col[k]])
    C = C_ne(llh[:, 0], llh[:, 1])
    P_n = C @ P @ np.swapaxes(C, 1, 2)
    return np.sqrt(np.maximum(np.diagonal(P_n, axis1=1, axis2=2), 1e-12))


def _velocity(v, col, llh, tab):
    if {"vn", "ve", "vu"} <= col.keys():
        vel = np.column_stack((v[:, col["vn"]], v[:, col["ve"]], -v[:, col["vu"]]))
        sd = None
        if {"sdvn", "sdve", "sdvu"} <= col.keys():
            sd = v[:, [col["sdvn"], col["sdve"], col["sdvu"]]]
        return vel, _usable_sigma(sd)
    if {"vx-ecef", "vy-ecef", "vz-ecef"} <= col.keys():
        v_e = v[:, [col["vx-ecef"], col["vy-ecef"], col["vz-ecef"]]]
        C = C_ne(llh[:, 0], llh[:, 1])
        vel = np.einsum("nij,nj->ni", C, v_e)
        sd = None
        if {"sdvx", "sdvy", "sdvz"} <= col.keys():
            sd = _ecef_sigma_to_ned(v, col, llh, ("sdvx", "sdvy", "sdvz", "sdvxy", "sdvyz",
                                                  "sdvzx"))
        return vel, _usable_sigma(sd)
    return None, None


def _usable_sigma(sd):
    """Velocity sigmas, or None when some are not > 0 (receivers write 0 for unknown)."""
    if sd is None or not np.all(sd > 0):
        return None
    return sd


POS_NAMES = ("latitude(deg)", "longitude(deg)", "height(m)", "Q", "ns", "sdn(m)", "sde(m)",
             "sdu(m)", "sdne(m)", "sdeu(m)", "sdun(m)", "age(s)", "ratio")
VEL_NAMES = ("vn(m/s)", "ve(m/s)", "vu(m/s)", "sdvn", "sdve", "sdvu", "sdvne", "sdveu",
             "sdvun")


def write_pos(path, gnss: GnssData, week: int | None = None) -> None:
    """Write ``gnss`` as an RTKLIB ``.pos`` file (GPST, lat/lon/height), atomically.

    With ``week`` the time is written as ``yyyy/mm/dd hh:mm:ss.sss``; without it as ``week
    tow`` with week 0.  Unknown fields (cross-covariances, age, ratio) are written as 0, as
    RTKLIB does.
    """
    n = len(gnss)
    zeros = np.zeros(n)
    q = gnss.quality.astype(float)
    ns = gnss.num_sats.astype(float) if gnss.num_sats is not None else zeros
    cols = [np.degrees(gnss.llh[:, 0]), np.degrees(gnss.llh[:, 1]), gnss.llh[:, 2], q, ns,
            gnss.sd_ned_m, zeros, zeros, zeros, zeros, zeros]
    dec = [9, 9, 4, 0, 0, 4, 4, 4, 4, 4, 4, 2, 1]
    names = list(POS_NAMES)
    if gnss.vel_ned_mps is not None:
        sdv = gnss.sd_vel_ned_mps if gnss.sd_vel_ned_mps is not None else np.zeros((n, 3))
        cols += [gnss.vel_ned_mps[:, :2], -gnss.vel_ned_mps[:, 2], sdv, zeros, zeros, zeros]
        dec += [4] * 9
        names += VEL_NAMES
    values = np.column_stack(cols)
    w = 0 if week is None else int(week)
    sow = gnss.time_s
    week_of = w + np.floor(sow / 604800.0)
    tow = sow - (week_of - w) * 604800.0
    body = b"".join(bytes(c) for c in format_table(values, dec, sep=" ")).decode().splitlines()
    if week is None:
        times = [f"{int(a):4d} {b:11.3f}" for a, b in zip(week_of, tow)]
        head = f"%  GPST{' ' * 12}"
    else:
        times = gps_datetime_text(w, sow)
        head = f"%  GPST{' ' * 19}"
    lines = ["% program   : GINO",
             "% (lat/lon/height=WGS84/ellipsoidal,Q=1:fix,2:float,3:sbas,4:dgps,5:single,"
             "6:ppp,ns=# of satellites)",
             head + " ".join(names)]
    lines += [f"{a} {b}" for a, b in zip(times, body)]
    with atomic_write(path) as f:
        f.write("\n".join(lines) + "\n")
