"""Compiled one-pass scanner of delimited text tables (numbers, dates, times).

The scanner walks the bytes of a file once, parses every field into a float64 table and
stops at the first malformed line, returning where it is (line, column, what).  Numbers
with at most 15 significant digits and a decimal exponent within +-22 are converted exactly
(Clinger's fast path: one correctly rounded multiplication or division by an exact power of
ten); rows holding any other number are flagged and re-read by Python's ``float`` so the
result always equals ``numpy.loadtxt``.
"""

from __future__ import annotations

import numba
import numpy as np

#: field types
T_NUMBER, T_DATE, T_TIME, T_DATETIME, T_NUMBER_OR_NAN, T_SKIP = 0, 1, 2, 3, 4, 5
#: status codes
OK, E_NUMBER, E_NCOLS, E_EMPTY, E_DATE, E_TIME = 0, 1, 2, 3, 4, 5

_POW10 = np.array([10.0 ** k for k in range(23)])
_GPS_EPOCH_DAYS = 723_125   # days from 0000-03-01 (civil algorithm origin) to 1980-01-06


#: The one tokenizer rule of every text table: fields are separated by the delimiter byte
#: (blanks around it ignored) or, for whitespace tables, by runs of these blanks.  Nothing
#: else separates: U+00A0, U+0085, \x0b, \x0c, \x1c-\x1f are text.  Both the compiled scan
#: and every Python-side split (:func:`line_fields`) use it.
BLANKS = b" \t\r"


@numba.njit(cache=True, inline="always")
def _is_space(c):
    return c == 32 or c == 9 or c == 13


@numba.njit(cache=True, inline="always")
def _is_separator(c, delim):
    return _is_space(c) if delim == 0 else c == delim


@numba.njit(cache=True, inline="always")
def _skip_blanks(buf, pos, n):
    while pos < n and _is_space(buf[pos]):
        pos += 1
    return pos


@numba.njit(cache=True, inline="always")
def _field_end(buf, pos, n, delim):
    """End of the field starting at ``pos``: the next separator or the end of the line."""
    while pos < n and buf[pos] != 10 and not _is_separator(buf[pos], delim):
        pos += 1
    return pos


@numba.njit(cache=True)
def line_fields(buf, pos, n, delim, max_fields):
    """Byte spans ``(starts, ends)`` of the fields of the line starting at ``buf[pos]``
    (at most ``max_fields``), by the rule of :data:`BLANKS`: blanks around a field are not
    part of it, a trailing separator ends the line, two separators in a row make an empty
    field."""
    starts = np.empty(max_fields, np.int64)
    ends = np.empty(max_fields, np.int64)
    k = 0
    pos = _skip_blanks(buf, pos, n)
    while pos < n and buf[pos] != 10 and k < max_fields:
        if delim != 0 and buf[pos] == delim:
            starts[k] = pos
            ends[k] = pos
            k += 1
            pos = _skip_blanks(buf, pos + 1, n)
            continue
        start = pos
        pos = _field_end(buf, pos, n, delim)
        end = pos
        while end > start and _is_space(buf[end - 1]):
            end -= 1
        starts[k] = start
        ends[k] = end
        k += 1
        pos = _skip_blanks(buf, pos, n)
        if delim != 0 and pos < n and buf[pos] == delim:
            pos = _skip_blanks(buf, pos + 1, n)
    return starts[:k], ends[:k]


@numba.njit(cache=True)
def first_data_line(buf, pos, stop, comment):
    """``(start, skipped, end)`` of the first line of ``buf[pos:stop]`` that is neither
    blank nor a comment: its first byte, the lines skipped before it and its end (the
    newline); ``(stop, skipped, stop)`` when there is none.  One pass, no copies (a file
    of blank lines of any size takes linear time)."""
    skipped = 0
    while pos < stop:
        i = _skip_blanks(buf, pos, stop)
        if i < stop and buf[i] != 10 and buf[i] != comment:
            end = i
            while end < stop and buf[end] != 10:
                end += 1
            return pos, skipped, end
        while i < stop and buf[i] != 10:
            i += 1
        pos = i + 1
        skipped += 1
    return stop, skipped, stop


@numba.njit(cache=True)
def _days_from_civil(y, m, d):
    """Days since 0000-03-01 of a proleptic Gregorian date (H. Hinnant's algorithm)."""
    if m <= 2:
        y -= 1
    era = y // 400
    yoe = y - era * 400
    mp = m - 3 if m > 2 else m + 9
    doy = (153 * mp + 2) // 5 + d - 1
    doe = yoe * 365 + yoe // 4 - yoe // 100 + doy
    return era * 146097 + doe


@numba.njit(cache=True, inline="always")
def _number(buf, i, n, pow10):
    """Parse a decimal number at ``buf[i]``; returns (value, next index, status) with status
    0 exact, 1 parsed but possibly inexact, 2 not a number."""
    neg = False
    c = buf[i]
    if c == 45:
        neg = True
        i += 1
    elif c == 43:
        i += 1
    mant = np.int64(0)
    nd = 0
    exp10 = 0
    anydigit = False
    lossy = False
    while i < n:
        c = buf[i]
        if c < 48 or c > 57:
            break
        anydigit = True
        if nd < 18:
            if mant != 0 or c != 48:
                mant = mant * 10 + (c - 48)
                nd += 1
        else:
            exp10 += 1
            lossy = True
        i += 1
    if i < n and buf[i] == 46:
        i += 1
        while i < n:
            c = buf[i]
            if c < 48 or c > 57:
                break
            anydigit = True
            if nd < 18:
                if mant != 0 or c != 48:
                    mant = mant * 10 + (c - 48)
                    nd += 1
                exp10 -= 1
            else:
                lossy = True
            i += 1
    if not anydigit:
        return 0.0, i, 2
    if i < n and (buf[i] == 101 or buf[i] == 69):
        i += 1
        eneg = False
        if i < n and (buf[i] == 45 or buf[i] == 43):
            eneg = buf[i] == 45
            i += 1
        e = 0
        anye = False
        while i < n:
            c = buf[i]
            if c < 48 or c > 57:
                break
            anye = True
            if e < 100000:
                e = e * 10 + (c - 48)
            i += 1
        if not anye:
            return 0.0, i, 2
        exp10 += -e if eneg else e
    if mant == 0:
        v = 0.0
        status = 0
    elif not lossy and mant < 9007199254740992 and -22 <= exp10 <= 22:
        v = float(mant) * pow10[exp10] if exp10 >= 0 else float(mant) / pow10[-exp10]
        status = 0
    else:
        v = float(mant) * 10.0 ** exp10
        status = 1
    return (-v if neg else v), i, status


@numba.njit(cache=True)
def _is_nan(buf, i, n):
    """``nan`` (any case) at ``buf[i]``."""
    return (i + 2 < n and (buf[i] | 32) == 110 and (buf[i + 1] | 32) == 97
            and (buf[i + 2] | 32) == 110)


@numba.njit(cache=True)
def _int_field(buf, i, n, maxdigits):
    v = 0
    k = 0
    while i < n and k < maxdigits and 48 <= buf[i] <= 57:
        v = v * 10 + (buf[i] - 48)
        i += 1
        k += 1
    return v, i, k


@numba.njit(cache=True)
def _date(buf, i, n):
    """``yyyy/mm/dd`` or ``yyyy-mm-dd`` -> seconds from the GPS epoch to its midnight."""
    y, i, k = _int_field(buf, i, n, 4)
    if k != 4 or i >= n or (buf[i] != 47 and buf[i] != 45):
        return 0.0, i, False
    sep = buf[i]
    m, i, k = _int_field(buf, i + 1, n, 2)
    if k == 0 or i >= n or buf[i] != sep:
        return 0.0, i, False
    d, i, k = _int_field(buf, i + 1, n, 2)
    if k == 0 or m < 1 or m > 12 or d < 1:
        return 0.0, i, False
    mdays = 31
    if m == 4 or m == 6 or m == 9 or m == 11:
        mdays = 30
    elif m == 2:
        leap = (y % 4 == 0 and y % 100 != 0) or y % 400 == 0
        mdays = 29 if leap else 28
    if d > mdays:
        return 0.0, i, False
    days = _days_from_civil(y, m, d) - _GPS_EPOCH_DAYS
    return days * 86400.0, i, True


@numba.njit(cache=True)
def _time(buf, i, n, pow10):
    """``hh:mm:ss[.sss]`` -> seconds of the day."""
    h, i, k = _int_field(buf, i, n, 2)
    if k == 0 or i >= n or buf[i] != 58:
        return 0.0, i, False
    m, i, k = _int_field(buf, i + 1, n, 2)
    if k == 0 or i >= n or buf[i] != 58 or h > 23 or m > 59:
        return 0.0, i, False
    i += 1
    if i >= n or buf[i] < 48 or buf[i] > 57:
        return 0.0, i, False
    s, i, status = _number(buf, i, n, pow10)
    if status == 2 or s >= 61.0:
        return 0.0, i, False
    return h * 3600.0 + m * 60.0 + s, i, True


@numba.njit(cache=True)
def row_lines(buf, pos, stop, first_line, comment, rows):
    """1-based line of each of the first ``rows`` data rows of ``buf[pos:stop]`` (lines
    that are neither blank nor comments)."""
    out = np.empty(rows, np.int64)
    line = first_line
    r = 0
    while pos < stop and r < rows:
        i = pos
        while i < stop and _is_space(buf[i]):
            i += 1
        if i < stop and buf[i] != 10 and buf[i] != comment:
            out[r] = line
            r += 1
        while i < stop and buf[i] != 10:
            i += 1
        pos = i + 1
        line += 1
    return out[:r]


@numba.njit(cache=True, nogil=True)
def scan(buf, pos, stop, first_line, ncols, types, delim, comment, out, lossy_row,
         lossy_pos):
    """Parse lines of ``buf[pos:stop]`` into ``out``.

    Parameters
    ----------
    buf : (N,) uint8
    pos, stop : int
        Byte range to parse; ``pos`` is the start of line ``first_line`` (1-based).
    ncols : int
        Fields every data line must have.
    types : (ncols,) int64
        Field type per column (T_NUMBER, T_DATE, T_TIME, T_DATETIME, T_NUMBER_OR_NAN,
        T_SKIP).
    delim : int
        Field separator byte, 0 for runs of spaces/tabs.
    comment : int
        Lines whose first non-blank byte is this are skipped (-1 = none).
    out : (rows, ncols) float64
        The values.
    lossy_row, lossy_pos : (rows,) int64
        Rows to re-read exactly (numbers outside the fast path) and their byte offsets;
        only the first ``n_lossy`` are written.

    Returns
    -------
    (rows, status, line, column, extra, offset, n_lossy, gapped)
        ``status`` is OK or an error code; ``line``/``column`` (1-based) locate the error,
        ``extra`` is the number of fields found (E_NCOLS), ``offset`` the error's byte;
        on success ``line`` is the line after the last one.  ``gapped`` is True when blank
        or comment lines lie between data rows (row ``k`` is then not on line
        ``first_line + k``).
    """
    pow10 = _POW10
    n = stop
    row = 0
    line = first_line
    n_lossy = 0
    gapped = False
    while pos < n:
        while pos < n and _is_space(buf[pos]):
            pos += 1
        if pos >= n:
            break
        c = buf[pos]
        if c == 10:
            pos += 1
            line += 1
            gapped = True
            continue
        if c == comment:
            while pos < n and buf[pos] != 10:
                pos += 1
            pos += 1
            line += 1
            gapped = True
            continue
        if row >= out.shape[0]:
            return row, E_NCOLS, line, 0, -1, pos, n_lossy, gapped
        line_start = pos
        col = 0
        lossy = False
        while True:
            # one field starts at pos (leading blanks skipped)
            if pos >= n or buf[pos] == 10:
                break
            if delim != 0 and buf[pos] == delim:
                return row, E_EMPTY, line, col + 1, 0, pos, n_lossy, gapped
            if col >= ncols:
                # count the surplus fields for the message
                extra = col
                while pos < n and buf[pos] != 10:
                    pos = _field_end(buf, pos, n, delim)
                    extra += 1
                    while pos < n and buf[pos] != 10 and (
                            _is_space(buf[pos]) or (delim != 0 and buf[pos] == delim)):
                        pos += 1
                return row, E_NCOLS, line, col + 1, extra, line_start, n_lossy, gapped
            t = types[col]
            start = pos
            if t == T_NUMBER or t == T_NUMBER_OR_NAN:
                v, pos, st = _number(buf, pos, n, pow10)
                if st == 2:
                    if t == T_NUMBER_OR_NAN and _is_nan(buf, start, n):
                        v, pos = np.nan, start + 3
                    else:
                        return row, E_NUMBER, line, col + 1, 0, start, n_lossy, gapped
                if st == 1:
                    lossy = True
            elif t == T_SKIP:
                # any text up to the separator; the value is not used
                pos = _field_end(buf, pos, n, delim)
                v = np.nan
            elif t == T_DATE:
                v, pos, good = _date(buf, pos, n)
                if not good:
                    return row, E_DATE, line, col + 1, 0, start, n_lossy, gapped
            elif t == T_TIME:
                v, pos, good = _time(buf, pos, n, pow10)
                if not good:
                    return row, E_TIME, line, col + 1, 0, start, n_lossy, gapped
            else:
                v, pos, good = _date(buf, pos, n)
                if not good or pos >= n or (buf[pos] != 84 and buf[pos] != 32):
                    return row, E_DATE, line, col + 1, 0, start, n_lossy, gapped
                s, pos, good = _time(buf, pos + 1, n, pow10)
                if not good:
                    return row, E_TIME, line, col + 1, 0, start, n_lossy, gapped
                v += s
                if pos < n and buf[pos] == 90:
                    pos += 1
            # the field must end at a separator, a blank or the end of the line
            if pos < n:
                c = buf[pos]
                if not (c == 10 or _is_space(c) or (delim != 0 and c == delim)):
                    return row, (E_NUMBER if t == T_NUMBER or t == T_NUMBER_OR_NAN else
                                 (E_TIME if t == T_TIME else E_DATE)), line, col + 1, 0, start, \
                        n_lossy, gapped
            out[row, col] = v
            col += 1
            while pos < n and _is_space(buf[pos]):
                pos += 1
            if delim != 0 and pos < n and buf[pos] != 10:
                if buf[pos] != delim:
                    return row, E_NUMBER, line, col, 0, start, n_lossy, gapped
                pos += 1
                while pos < n and _is_space(buf[pos]):
                    pos += 1
                if pos >= n or buf[pos] == 10:
                    break  # a trailing separator is tolerated
        if col != ncols:
            return row, E_NCOLS, line, col + 1, col, line_start, n_lossy, gapped
        if lossy:
            lossy_row[n_lossy] = row
            lossy_pos[n_lossy] = line_start
            n_lossy += 1
        row += 1
        pos += 1
        line += 1
    return row, OK, line, 0, 0, pos, n_lossy, gapped
