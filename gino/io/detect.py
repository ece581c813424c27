"""Tell the format of an input file from its content (and, for binaries, its size)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import FileFormatError

#: names returned by :func:`detect_format`
FORMATS = ("imr", "sbet", "smrmsg", "rtklib-pos", "trajectory-csv", "kfgins-imu",
           "kfgins-gnss", "kfgins-nav", "csv")
_HEAD = 1 << 16


def _is_text(head: bytes) -> bool:
    if b"\x00" in head:
        return False
    try:
        head.decode("utf-8")
    except UnicodeDecodeError as exc:
        # a multi-byte character cut at the end of the sample is still text
        return exc.start > len(head) - 4
    return True


def _plausible_sbet(path: Path, size: int) -> bool:
    if size == 0 or size % 136:
        return False
    rec = np.fromfile(path, "<f8", count=17)
    return (rec.size == 17 and np.all(np.isfinite(rec)) and 0 <= rec[0] < 2e6
            and abs(rec[1]) <= np.pi / 2 and abs(rec[2]) <= 2 * np.pi and abs(rec[3]) < 1e5)


def _plausible_smrmsg(path: Path, size: int) -> bool:
    if size == 0 or size % 80:
        return False
    rec = np.fromfile(path, "<f8", count=10)
    return rec.size == 10 and np.all(np.isfinite(rec)) and np.all(rec[1:] >= 0) and \
        0 <= rec[0] < 2e6


def detect_format(path) -> str:
    """One of :data:`FORMATS`; ``csv`` means "delimited text of no known layout".

    Raises
    ------
    FileFormatError
        For a binary file of no known format.
    """
    from .export import TRAJECTORY_HEADER
    p = Path(path)
    if p.is_dir():
        raise FileFormatError("is a folder, expected a file", str(p))
    size = p.stat().st_size
    with open(p, "rb") as f:
        head = f.read(_HEAD)
    if head.startswith(b"$IMURAW\x00"):
        return "imr"
    if not _is_text(head):
        if _plausible_sbet(p, size):
            return "sbet"
        if _plausible_smrmsg(p, size):
            return "smrmsg"
        raise FileFormatError("is a binary file of no known format (IMR, SBET, smrmsg)", str(p))
    text = head.decode("utf-8", "replace")
    lines = [ln.strip() for ln in text.splitlines()[:200]]
    if lines and lines[0] == TRAJECTORY_HEADER:
        return "trajectory-csv"
    for ln in lines:
        tokens = ln[1:].split() if ln.startswith("%") else []
        if tokens and tokens[0] in ("GPST", "UTC", "JST"):
            return "rtklib-pos"
    data = [ln for ln in lines if ln and not ln.startswith(("#", "%"))]
    if not data:
        return "csv"
    tokens = data[0].split()
    try:
        values = [float(x) for x in tokens]
    except ValueError:
        return "csv"
    if len(values) == 11 and float(values[0]).is_integer():
        return "kfgins-nav"
    if len(values) == 13:
        return "kfgins-gnss"
    if len(values) == 7:
        # GNSS has degrees in columns 2-3; IMU increments are far below 1
        return "kfgins-gnss" if abs(values[1]) > 1.0 or abs(values[2]) > 1.0 else "kfgins-imu"
    return "csv"
