"""GPS time: the run clock is GPS seconds of week (of the week of the first epoch).

A record that crosses a week boundary keeps counting past 604800 s rather than jumping
back to 0, so time always increases.  UTC is converted with the leap-second table below
(GPS - UTC; valid until the next leap second is announced).
"""

from __future__ import annotations

import calendar

import numpy as np

WEEK_S = 604800.0
#: Unix time of the GPS epoch 1980-01-06 00:00:00 UTC.
GPS_EPOCH_UNIX = 315964800.0

# UTC dates from which GPS - UTC is the given number of seconds.
_LEAPS = [(1981, 7, 1), (1982, 7, 1), (1983, 7, 1), (1985, 7, 1), (1988, 1, 1), (1990, 1, 1),
          (1991, 1, 1), (1992, 7, 1), (1993, 7, 1), (1994, 7, 1), (1996, 1, 1), (1997, 7, 1),
          (1999, 1, 1), (2006, 1, 1), (2009, 1, 1), (2012, 7, 1), (2015, 7, 1), (2017, 1, 1)]
_LEAP_UNIX = np.array([calendar.timegm((y, m, d, 0, 0, 0)) for y, m, d in _LEAPS], float)


def leap_seconds(unix_utc) -> np.ndarray:
    """GPS - UTC (s) at the given UTC Unix times."""
    return np.searchsorted(_LEAP_UNIX, np.asarray(unix_utc, float), side="right").astype(float)


def gps_seconds_from_unix(unix_s, utc: bool) -> np.ndarray:
    """Seconds since the GPS epoch from Unix-style seconds on GPST (``utc=False``) or UTC."""
    u = np.asarray(unix_s, float)
    g = u - GPS_EPOCH_UNIX
    return g + leap_seconds(u) if utc else g


def week_seconds(gps_s, week: int | None = None) -> tuple[np.ndarray, int]:
    """Seconds of week (of ``week``, default the week of the first epoch) and that week."""
    g = np.asarray(gps_s, float)
    if week is None:
        week = int(np.floor(g.flat[0] / WEEK_S)) if g.size else 0
    return g - week * WEEK_S, week


def sow_from_parts(whole_s, frac_s, system: str = "gpst") -> tuple[np.ndarray, int]:
    """Seconds of week from whole seconds since the GPS epoch (on ``system`` gpst, utc or
    jst) plus a fraction, keeping the fraction's digits that a sum near 1e9 s would lose."""
    whole = np.asarray(whole_s, float)
    if system == "utc":
        whole = gps_seconds_from_unix(whole + GPS_EPOCH_UNIX, utc=True)
    elif system == "jst":
        whole = gps_seconds_from_unix(whole - 9 * 3600.0 + GPS_EPOCH_UNIX, utc=True)
    t, week = week_seconds(whole)
    return t + np.asarray(frac_s, float), week


def gps_datetime_text(week: int, sow: np.ndarray) -> list[str]:
    """``yyyy/mm/dd hh:mm:ss.sss`` GPST strings (RTKLIB style)."""
    import datetime as dt
    base = dt.datetime(1980, 1, 6)
    out = []
    for s in np.asarray(sow, float):
        ms = int(round((week * WEEK_S + s) * 1000.0))
        t = base + dt.timedelta(milliseconds=ms)
        out.append(t.strftime("%Y/%m/%d %H:%M:%S.") + f"{t.microsecond // 1000:03d}")
    return out
