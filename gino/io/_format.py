"""Fast fixed-point formatting of float tables into text (numba).

``numpy.savetxt`` formats value by value in Python and takes seconds for an hour of 200 Hz
output.  Here each column has a number of decimals; a value is rounded to an integer count of
its last decimal and the digits are written straight into a byte buffer, on as many threads
as there are cores.  Non-finite values are written as ``nan``.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

import numba
import numpy as np

_EXACT_INT = 9.0e15   # beyond this a float64 no longer holds every integer


_POW10 = np.array([10.0 ** k for k in range(23)])
_TEN = np.uint64(10)
_HUNDRED = np.uint64(100)
#: "00" "01" ... "99" as bytes: digits of a number below 100, tens first
_PAIRS = np.frombuffer("".join(f"{k:02d}" for k in range(100)).encode(), np.uint8).copy()


@numba.njit(cache=True, nogil=True)
def _format_rows(values, decimals, sep, out):
    """Write ``values`` (n, k) as text rows into ``out``; returns the bytes written."""
    n, k = values.shape
    pos = 0
    digits = np.empty(40, np.uint8)
    pow10 = _POW10
    pairs = _PAIRS
    for r in range(n):
        for c in range(k):
            if c > 0:
                out[pos] = sep
                pos += 1
            v = values[r, c]
            if not np.isfinite(v):
                out[pos] = 110
                out[pos + 1] = 97
                out[pos + 2] = 110
                pos += 3
                continue
            d = decimals[c]
            a = abs(v)
            while d > 0 and a * pow10[d] >= _EXACT_INT:
                d -= 1
            zeros = 0
            while a >= _EXACT_INT:
                # beyond exact integers: the leading 15 digits, then zeros
                a /= 10.0
                zeros += 1
            m = np.uint64(a * pow10[d] + 0.5)
            if v < 0 and (m != 0 or zeros > 0):
                out[pos] = 45
                pos += 1
            # digits from the right, two per division (the divisions dominate the cost)
            nd = 0
            while m >= _HUNDRED:
                q = m // _HUNDRED
                rem = m - q * _HUNDRED
                digits[nd] = pairs[2 * rem + 1]
                digits[nd + 1] = pairs[2 * rem]
                m = q
                nd += 2
            while m > 0 or nd <= d:
                q = m // _TEN
                digits[nd] = 48 + np.uint8(m - q * _TEN)
                m = q
                nd += 1
            for j in range(nd - 1, -1, -1):
                out[pos] = digits[j]
                pos += 1
                if j == d and d > 0:
                    out[pos] = 46
                    pos += 1
            for j in range(zeros):
                out[pos] = 48
                pos += 1
        out[pos] = 10
        pos += 1
    return pos


@numba.njit(cache=True, nogil=True)
def _max_abs(values):
    """Largest finite |value| of each column."""
    n, k = values.shape
    big = np.zeros(k)
    for r in range(n):
        for c in range(k):
            a = abs(values[r, c])
            if a > big[c] and np.isfinite(a):
                big[c] = a
    return big


def _row_bound(values: np.ndarray, decimals: np.ndarray) -> int:
    """Bytes a row can take at most: sign, integer digits, point, decimals, separator."""
    if values.size == 0:
        return 1
    big = _max_abs(values)
    int_digits = np.floor(np.log10(np.maximum(big, 1.0))).astype(np.int64) + 2
    return int(np.sum(np.maximum(int_digits + decimals + 3, 4))) + 1


#: Rows per piece of a long table: pieces are formatted on worker threads while the ones
#: before them are written.
PIECE_ROWS = 50_000


def _pieces(values, decimals, sep: str):
    """Text of ``values`` in pieces of rows, in order (formatted ahead on threads)."""
    values = np.ascontiguousarray(values, dtype=np.float64)
    if values.ndim != 2:
        raise ValueError("values must be 2-D")
    dec = np.broadcast_to(np.asarray(decimals, np.int64), (values.shape[1],)).copy()
    bound = _row_bound(values, dec)
    n = values.shape[0]
    edges = np.append(np.arange(0, max(n, 1), PIECE_ROWS), n)

    def one(i):
        block = values[edges[i]:edges[i + 1]]
        buf = np.empty(block.shape[0] * bound + 1, np.uint8)
        used = _format_rows(block, dec, ord(sep), buf)
        return memoryview(buf)[:used]

    if edges.size <= 2:
        yield one(0)
        return
    with ThreadPoolExecutor(min(os.cpu_count() or 1, 8)) as pool:
        yield from pool.map(one, range(edges.size - 1))


def format_table(values, decimals, sep: str = ",") -> list[memoryview]:
    """Text of ``values`` (n, k), one line per row, as a list of byte chunks.

    Parameters
    ----------
    values : (n, k) array_like of float
    decimals : int or (k,) ints
        Decimals per column (0 writes integers).
    sep : str
        One-character field separator.
    """
    return list(_pieces(values, decimals, sep))


def write_table(f, values, decimals, sep: str = ",") -> None:
    """Write ``values`` as text rows to the binary file ``f`` (each piece as soon as it is
    formatted, while the next ones are)."""
    for chunk in _pieces(values, decimals, sep):
        f.write(chunk)
