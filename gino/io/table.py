"""Read a delimited text table fast, with errors that name file, line and column.

:func:`scan_table` is the one text-table reader every text format goes through (KF-GINS,
RTKLIB .pos, generic CSV).  It reads the bytes once with the compiled scanner of
:mod:`gino.io._scan` and returns the values as a float64 array with the file line of each
row, so later checks can name lines too.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from ..errors import FileFormatError
from . import _scan
from ._scan import T_DATE, T_DATETIME, T_NUMBER, T_NUMBER_OR_NAN, T_SKIP, T_TIME

_TYPE_NAMES = {T_NUMBER: "a number", T_DATE: "a date yyyy/mm/dd",
               T_TIME: "a time hh:mm:ss.sss", T_DATETIME: "a date and time",
               T_NUMBER_OR_NAN: "a number or nan", T_SKIP: "any text"}
_DELIMS = {"whitespace": 0, " ": 0, "\t": 0, ",": 44, ";": 59, "|": 124}


@dataclass(frozen=True, eq=False)
class Table:
    """Values of a text table.

    Attributes
    ----------
    values : (n, k) float64
        One row per data line.  Dates are seconds from the GPS epoch (1980-01-06) to the
        day's midnight, times of day seconds since midnight.
    names : tuple of str
        Column names from a header line, or empty.
    path : str
        The file, for messages.
    line_no : (n,) int64
        1-based file line of each row (computed when first asked for).
    """

    values: np.ndarray
    names: tuple[str, ...]
    path: str
    _lines: tuple = ()

    def __len__(self) -> int:
        return self.values.shape[0]

    @cached_property
    def line_no(self) -> np.ndarray:
        first, gapped, data, pos, stop, comment = self._lines
        n = len(self)
        if not gapped:
            return first + np.arange(n, dtype=np.int64)
        return _scan.row_lines(np.frombuffer(data, np.uint8), pos, stop, first, comment, n)

    def fail(self, message: str, row: int | None = None, column: int | None = None):
        """Raise a FileFormatError at ``row`` (index into ``values``) and 1-based column."""
        line = None if row is None else int(self.line_no[row])
        raise FileFormatError(message, self.path, line, column)


def read_bytes(path):
    """The file's content as a read-only buffer (memory-mapped when large, which saves a
    copy of the whole file); a FileFormatError for a folder, an empty or blank file, or a
    binary one (NUL bytes near the start)."""
    import mmap
    p = Path(path)
    if p.is_dir():
        raise FileFormatError("is a folder, expected a file", str(p))
    size = p.stat().st_size
    if size == 0:
        raise FileFormatError("the file is empty", str(p))
    if size >= _MMAP_BYTES:
        with open(p, "rb") as f:
            data = mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ)
    else:
        data = p.read_bytes()
    check_text(data, str(p))
    if first_data_line(data, text_start(data), len(data), None)[0] >= len(data):
        raise FileFormatError(f"the file is empty (only blank lines, {size} bytes)", str(p))
    return data


def text_start(data) -> int:
    """Where the text starts: after a UTF-8 byte-order mark, if any."""
    return len(BOM) if data[:len(BOM)] == BOM else 0


def check_text(data, path: str) -> None:
    """Raise when the start of ``data`` holds NUL bytes (a binary file read as text)."""
    if data.find(b"\x00", 0, _TEXT_PROBE) >= 0:
        raise FileFormatError("holds NUL bytes: this is a binary file, not text (check the "
                              "file and its format)", path)


_MMAP_BYTES = 1 << 20
_TEXT_PROBE = 1 << 16
#: the UTF-8 byte-order mark some Windows programs put at the start of a text file
BOM = b"\xef\xbb\xbf"
#: longest first data line looked at to tell the columns (real ones are < 1 kB)
_MAX_LINE = 1 << 16


def split_lines(data: bytes, skip_header: int, skip_footer: int) -> tuple[int, int, int]:
    """Byte range ``[start, stop)`` left after skipping lines, and the 1-based line of start."""
    start = text_start(data)
    for _ in range(skip_header):
        k = data.find(b"\n", start)
        if k < 0:
            return len(data), len(data), skip_header + 1
        start = k + 1
    stop = len(data)
    if skip_footer:
        end = stop - 1 if data[stop - 1:stop] == b"\n" else stop
        for _ in range(skip_footer):
            k = data.rfind(b"\n", start, end)
            if k < 0:
                end = start
                break
            end = k
        stop = max(start, end)
    return start, stop, skip_header + 1


def guess_delimiter(line: str) -> str:
    """The separator of a data line: comma, semicolon, bar or whitespace."""
    for d in (",", ";", "|"):
        if d in line:
            return d
    return "whitespace"


def split_fields(line: str, delimiter: str) -> list[str]:
    """The fields of a line by the scanner's own rule (:func:`gino.io._scan.line_fields`)."""
    data = line.encode("utf-8")
    buf = np.frombuffer(data, np.uint8)
    delim = _DELIMS[delimiter] if delimiter in _DELIMS else ord(delimiter[0])
    starts, ends = _scan.line_fields(buf, 0, len(data), delim, len(data) + 1)
    return [data[a:b].decode("utf-8", "replace") for a, b in zip(starts.tolist(), ends.tolist())]


_DATE_OR_TIME = re.compile(r"^(\d{4}[/-]\d|\d{1,2}:\d)")


def looks_numeric(field: str) -> bool:
    """A number, a date (``yyyy/mm/...``) or a time (``hh:mm...``)."""
    try:
        float(field)
    except ValueError:
        return bool(_DATE_OR_TIME.match(field))
    return True


def first_data_line(data: bytes, start: int, stop: int, comment: str | None
                    ) -> tuple[int, int, str]:
    """Offset, 1-based line increment and text (blanks around it stripped, at most
    64 kB) of the first non-blank, non-comment line."""
    buf = np.frombuffer(data, np.uint8)
    cmt = ord(comment[0]) if comment else -1
    pos, k, end = _scan.first_data_line(buf, start, stop, cmt)
    text = data[pos:min(end, pos + _MAX_LINE)].decode("utf-8", "replace")
    return pos, k, text.strip(_BLANKS)


_BLANKS = _scan.BLANKS.decode()


def scan_table(path, *, ncols: int | None = None, types=None, delimiter: str = "auto",
               comment: str | None = "#", skip_header: int = 0, skip_footer: int = 0,
               header: str = "auto", what: str = "", data: bytes | None = None) -> Table:
    """Parse a delimited text table.

    Parameters
    ----------
    path : path-like
        The file (also used in messages when ``data`` is given).
    ncols : int, optional
        Fields each data line must have; default: those of the first data line.
    types : sequence of int, optional
        Field type per column (``T_NUMBER`` default, ``T_DATE``, ``T_TIME``, ``T_DATETIME``,
        ``T_NUMBER_OR_NAN``).
    delimiter : {"auto", ",", ";", "|", "whitespace", "\\t"}
    comment : str or None
        Lines starting with it (after blanks) are skipped.
    skip_header, skip_footer : int
        Lines dropped at the top and at the end.
    header : {"auto", "yes", "no"}
        Whether the first data line holds column names; ``auto``: when it is not numeric.
    what : str
        Description of the expected fields for messages (``"t dtheta(3) dvel(3)"``).
    data : bytes, optional
        The file content when already read.

    Raises
    ------
    FileFormatError
        At the first malformed line, naming line, column and the offending text.
    """
    path = str(path)
    if data is None:
        data = read_bytes(path)
    check_text(data, path)
    start, stop, line0 = split_lines(data, skip_header, skip_footer)
    pos, skipped, text = first_data_line(data, start, stop, comment)
    if not text:
        raise FileFormatError("holds no data lines", path)
    line0 += skipped
    if delimiter == "auto":
        delimiter = guess_delimiter(text)
    if delimiter not in _DELIMS:
        raise FileFormatError(f"unsupported delimiter {delimiter!r}", path)
    fields = split_fields(text, delimiter)
    names: tuple[str, ...] = ()
    # a header line has no numeric field (a data line may hold a text column)
    is_header = header == "yes" or (header == "auto" and not any(map(looks_numeric, fields)))
    if is_header:
        names = tuple(fields)
        end = data.find(b"\n", pos, stop)
        pos = stop if end < 0 else end + 1
        nxt, skipped, text = first_data_line(data, pos, stop, comment)
        line0 += 1 + skipped
        pos = nxt
        if not text:
            raise FileFormatError("holds a header line but no data lines", path)
        fields = split_fields(text, delimiter)
    if ncols is None:
        ncols = len(types) if types is not None else len(fields)
    types_arr = np.full(ncols, T_NUMBER, np.int64) if types is None else np.asarray(types, np.int64)
    if types_arr.shape != (ncols,):
        raise ValueError("types must have one entry per column")
    buf = np.frombuffer(data, np.uint8)
    cmt = ord(comment[0]) if comment else -1
    bounds = _chunks(data, pos, stop)
    args = (buf, ncols, types_arr, _DELIMS[delimiter], cmt)
    if len(bounds) == 2:
        parts = [_scan_part(*args, bounds[0], bounds[1], line0)]
    else:
        parts = _scan_parallel(args, bounds, line0)
    for part in parts:
        if part[1] != _scan.OK:
            _raise_scan_error(path, data, *part[1:6], ncols, types_arr, delimiter, what)
    values = parts[0][0] if len(parts) == 1 else np.concatenate([p[0] for p in parts])
    gapped = any(p[7] for p in parts)
    table = Table(values, names, path, (line0, gapped, data, pos, stop, cmt))
    if any(len(p[6][0]) for p in parts):
        first_rows = np.cumsum([0] + [len(p[0]) for p in parts[:-1]])
        rows = np.concatenate([p[6][0] + k for p, k in zip(parts, first_rows)])
        offsets = np.concatenate([p[6][1] for p in parts])
        _reread_exactly(data, values, rows, offsets, types_arr, delimiter)
        bad = np.argwhere(np.isinf(values[rows]))
        if bad.size:
            r, c = int(rows[bad[0, 0]]), int(bad[0, 1])
            raise FileFormatError(f"the number in column {c + 1} is out of range "
                                  f"(overflows to infinity)", path, int(table.line_no[r]),
                                  c + 1)
    return table


_PARALLEL_BYTES = 4 << 20


def _chunks(data: bytes, pos: int, stop: int) -> list[int]:
    """Chunk boundaries (at line starts) for a parallel scan of ``data[pos:stop]``."""
    import os
    k = min(os.cpu_count() or 1, 8)
    if k < 2 or stop - pos < _PARALLEL_BYTES:
        return [pos, stop]
    bounds = [pos]
    for j in range(1, k):
        b = data.find(b"\n", pos + (stop - pos) * j // k, stop)
        if b < 0:
            break
        if b + 1 > bounds[-1]:
            bounds.append(b + 1)
    bounds.append(stop)
    return bounds


def _scan_part(buf, ncols, types, delim, cmt, a, b, line):
    # every data row takes at least 2 * ncols bytes (a digit and a separator per field),
    # which bounds the rows without counting lines first; untouched pages cost nothing
    rows = (b - a) // (2 * ncols) + 1
    out = np.empty((rows, ncols))
    lossy_row = np.empty(rows, np.int64)
    lossy_pos = np.empty(rows, np.int64)
    n, status, eline, col, extra, offset, n_lossy, gapped = _scan.scan(
        buf, a, b, line, ncols, types, delim, cmt, out, lossy_row, lossy_pos)
    lossy = (lossy_row[:n_lossy].copy(), lossy_pos[:n_lossy].copy())
    return [out[:n], status, eline, col, extra, offset, lossy, gapped]


def _scan_parallel(args, bounds, line0):
    """Scan the chunks on threads (the scanner releases the GIL), then shift the line
    numbers of each chunk by the lines of the chunks before it."""
    from concurrent.futures import ThreadPoolExecutor
    with ThreadPoolExecutor(len(bounds) - 1) as pool:
        parts = list(pool.map(lambda ab: _scan_part(*args, ab[0], ab[1], 0),
                              zip(bounds[:-1], bounds[1:])))
    shift = line0
    for part in parts:
        part[2] += shift      # on success: the first line after the chunk
        shift = part[2]
    return parts


def _token(data: bytes, offset: int, delimiter: str) -> str:
    end = offset
    stops = b" \t\r\n" if _DELIMS[delimiter] == 0 else delimiter.encode() + b"\r\n"
    while end < len(data) and end - offset < 40 and data[end] not in stops:
        end += 1
    return data[offset:end].decode("utf-8", "replace")


def _raise_scan_error(path, data, status, line, col, extra, offset, ncols, types, delimiter,
                      what):
    described = f" ({what})" if what else ""
    if status == _scan.E_NCOLS:
        raise FileFormatError(f"expected {ncols} fields{described}, found {extra}", path, line)
    if status == _scan.E_EMPTY:
        raise FileFormatError(f"empty field in column {col}", path, line, col)
    tok = _token(data, offset, delimiter)
    if "\x00" in tok:
        raise FileFormatError("holds NUL bytes: this is a binary file, not text", path, line)
    expected = _TYPE_NAMES[int(types[col - 1])] if 0 < col <= len(types) else "a number"
    low = tok.lower().lstrip("+-")
    if low.startswith(("nan", "inf")):
        raise FileFormatError(f"found {tok!r}: NaN and infinite values are not allowed",
                              path, line, col)
    if not tok:
        raise FileFormatError(f"expected {expected} in column {col}, found a separator",
                              path, line, col)
    raise FileFormatError(f"expected {expected} in column {col}, found {tok!r}", path, line,
                          col)


def _reread_exactly(data, values, rows, offsets, types, delimiter):
    """Re-read with ``float`` the rows whose numbers are outside the exact fast path (the
    fields found by the scanner's own tokenizer, so both paths split a line alike)."""
    buf = np.frombuffer(data, np.uint8)
    delim, ncols = _DELIMS[delimiter], len(types)
    for r, start in zip(rows.tolist(), offsets.tolist()):
        starts, ends = _scan.line_fields(buf, start, len(data), delim, ncols)
        for c, t in enumerate(types):
            if t == T_NUMBER or t == T_NUMBER_OR_NAN:
                values[r, c] = float(bytes(data[int(starts[c]):int(ends[c])]))
